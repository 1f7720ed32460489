//! `rotcal bench mbm`: any MotionBenchMaker problem files (`mbm-json-v1`) on any robot.

use std::path::{Path, PathBuf};
use std::time::Duration;

use clap::{Args, ValueEnum};
use rotcal_plan::collision::MotionCheck;
use rotcal_plan::motionbench::{
    load_robot, reports_to_markdown, run_scenario_problems, MbmOptions, MbmRobot, MbmScenario,
};
use serde_json::json;

use super::output::{in_file, print_line};
use super::staging::Staged;

/// The longest time limit per problem `--max-time` accepts (s): a day.
const MAX_TIME_S: f64 = 86_400.0;
/// The `--resolution` range (rad): finer steps would make one motion check outlast any time
/// limit (the limit is checked between motions), coarser ones skip whole links.
const RESOLUTION_RAD: (f64, f64) = (1e-4, 1.0);
/// The `--range` bounds (rad): RRT-Connect's longest extension; a step below the resolution
/// range would never leave a tree's node, beyond a few turns every extension is a straight try.
const RANGE_RAD: (f64, f64) = (1e-3, 10.0);

/// Arguments of `rotcal bench mbm`.
#[derive(Debug, Args)]
pub struct MbmArgs {
    /// Problem files in the `mbm-json-v1` format (one scenario each).
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// The robot: `ur5` or `panda` (the sphere model `robot/<name>_spherized.urdf` and
    /// `<name>.srdf` beside each file, as MotionBenchMaker lays them out), or a URDF file.
    #[arg(long)]
    robot: String,
    /// With a URDF `--robot`: an SRDF whose `disable_collisions` pairs are allowed.
    #[arg(long)]
    srdf: Option<PathBuf>,
    /// How motions are checked.
    #[arg(long, value_enum, default_value_t = Check::CertifiedPath)]
    motion_check: Check,
    /// Problems per file (default: all).
    #[arg(long)]
    max_problems: Option<usize>,
    /// Seed of the first problem (problem k uses seed + k).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Time limit per problem (s, at most a day).
    #[arg(long, default_value_t = 2.0)]
    max_time: f64,
    /// Largest joint-space step between sampled states of a motion (rad, 1e-4 to 1; default
    /// VAMP's 1/32).
    #[arg(long, default_value_t = MbmOptions::default().resolution)]
    resolution: f64,
    /// RRT-Connect range: the longest extension of a tree (rad, 1e-3 to 10; VAMP's settings
    /// are 1.0 for the Panda and 1.5 for the UR5).
    #[arg(long, default_value_t = MbmOptions::default().step)]
    range: f64,
    /// Write `<scenario>.json` per file into this directory: the summary and each problem's
    /// outcome (valid, solved, time, length, path in the file's joint order, clearance).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace `--out` if it exists.
    #[arg(long)]
    force: bool,
}

/// The motion checks, by their command-line names.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum Check {
    /// Motions sampled while searching, every segment of a returned path certified.
    CertifiedPath,
    /// Every motion certified.
    Certified,
    /// Motions sampled every `resolution` rad only.
    Discrete,
}

impl From<Check> for MotionCheck {
    fn from(c: Check) -> Self {
        match c {
            Check::CertifiedPath => MotionCheck::CertifiedPath,
            Check::Certified => MotionCheck::Certified,
            Check::Discrete => MotionCheck::Discrete,
        }
    }
}

/// The robot of `--robot` for problem file `file`.
fn robot_for(args: &MbmArgs, file: &Path) -> Result<MbmRobot, String> {
    if matches!(args.robot.as_str(), "ur5" | "panda") {
        let dir = file
            .parent()
            .and_then(Path::parent)
            .ok_or_else(|| format!("{}: no folder above the file", file.display()))?;
        return load_robot(dir, &args.robot)
            .map_err(|e| format!("robot '{}' beside {}: {e}", args.robot, file.display()));
    }
    let urdf = PathBuf::from(&args.robot);
    MbmRobot::from_urdf(&urdf, args.srdf.as_deref()).map_err(in_file(&urdf))
}

/// Runs every file and prints the summary table; writes per-problem JSON with `--out`.
pub fn run(args: MbmArgs) -> Result<(), String> {
    let max_time = Duration::try_from_secs_f64(args.max_time)
        .ok()
        .filter(|t| !t.is_zero() && args.max_time <= MAX_TIME_S)
        .ok_or_else(|| {
            format!(
                "--max-time must be positive and at most {MAX_TIME_S} s, got {}",
                args.max_time
            )
        })?;
    if !(RESOLUTION_RAD.0..=RESOLUTION_RAD.1).contains(&args.resolution) {
        return Err(format!(
            "--resolution must be from {} to {} rad, got {}",
            RESOLUTION_RAD.0, RESOLUTION_RAD.1, args.resolution
        ));
    }
    if !(RANGE_RAD.0..=RANGE_RAD.1).contains(&args.range) {
        return Err(format!(
            "--range must be from {} to {} rad, got {}",
            RANGE_RAD.0, RANGE_RAD.1, args.range
        ));
    }
    let options = MbmOptions {
        step: args.range,
        resolution: args.resolution,
        max_problems: args.max_problems,
        seed: args.seed,
        max_time,
        motion_check: args.motion_check.into(),
        per_problem: args.out.is_some(),
        ..MbmOptions::default()
    };
    let staged = args
        .out
        .as_ref()
        .map(|out| Staged::dir(out, args.force))
        .transpose()?;
    let mut reports = Vec::new();
    let mut robot: Option<MbmRobot> = None;
    for file in &args.files {
        let scenario = MbmScenario::from_file(file).map_err(in_file(file))?;
        // A named robot is looked up beside each file; a URDF is loaded once.
        let r = match &robot {
            Some(r) if !matches!(args.robot.as_str(), "ur5" | "panda") => r.clone(),
            _ => robot_for(&args, file)?,
        };
        let (report, problems) =
            run_scenario_problems(&r, &scenario, &options).map_err(in_file(file))?;
        if let Some(out) = staged.as_ref().map(Staged::path) {
            let path = out.join(format!("{}.json", scenario.scenario));
            let text = serde_json::to_string_pretty(&json!({
                "file": file.display().to_string(),
                "robot": args.robot,
                "joint_names": scenario.joint_names,
                "summary": report,
                "problems": problems,
            }))
            .map_err(|e| e.to_string())?;
            std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        }
        reports.push(report);
        robot = Some(r);
    }
    print_line(&reports_to_markdown(&reports))?;
    if let Some(staged) = staged {
        staged.commit()?;
    }
    Ok(())
}
