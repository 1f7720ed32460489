//! The command-line interface: argument parsing and the subcommands.

mod calibrate;
mod csv_input;
mod mbm;
mod output;
mod planning;
mod pose;
mod reproduce;
mod robot;
mod simulate;
pub(crate) mod staging;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// rotcal: kinematics, calibration, planning and dynamics for vision-guided robot cells.
#[derive(Debug, Parser)]
#[command(name = "rotcal", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run the paper's experiments on the built-in rotcal6 arm and write a report.
    Reproduce(reproduce::ReproduceArgs),
    /// Plan on a 2-D or 3-D scenario file with the improved RRT.
    Plan(planning::PlanArgs),
    /// The planner benchmark (Tables 5 and 6 by default), with ablations.
    Bench(planning::BenchArgs),
    /// Closed-loop tracking, computed torque and/or PID, on a mismatched model with noise;
    /// writes ctc.csv / pid.csv (t, then per joint qref, q, qd = velocity, tau, error) and
    /// summary.json (Table 7 style) into --out.
    Simulate(simulate::SimulateArgs),
    /// Calibrate from measurements in a CSV file.
    Calibrate {
        #[command(subcommand)]
        command: calibrate::CalibrateCommand,
    },
    /// Find a part in a depth scan (PLY/PCD) and write its pose, success flag and scores.
    Pose(pose::PoseArgs),
    /// Inspect and convert robot models.
    Robot {
        #[command(subcommand)]
        command: robot::RobotCommand,
    },
}

/// Parses the command line and runs the chosen subcommand; errors go to stderr. Outputs are
/// written whole or not at all ([`staging`]), also when the run is interrupted.
pub fn run() -> ExitCode {
    let cli = Cli::parse();
    staging::install_interrupt_handler();
    let result = match cli.command {
        Command::Reproduce(args) => reproduce::run(args),
        Command::Plan(args) => planning::plan(args),
        Command::Bench(args) => planning::bench(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Calibrate { command } => calibrate::run(command),
        Command::Robot { command } => robot::run(command),
        Command::Pose(args) => pose::run(args),
    };
    if staging::interrupted() {
        // The handler is removing the temporary output and exits with its own status.
        std::thread::sleep(std::time::Duration::from_secs(60));
        std::process::exit(staging::INTERRUPTED);
    }
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            output::print_err(&format!("error: {e}"));
            ExitCode::FAILURE
        }
    }
}
