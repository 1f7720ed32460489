//! `rotcal simulate`: closed-loop tracking with computed-torque control and/or PID on a
//! simulated arm whose controllers work from a mismatched model and noisy sensors (the setup
//! of the paper's §4.2, [`TrackingExperiment`]), along the default five-waypoint trajectory or
//! a CSV file.
//!
//! Trajectory file: a header row `t,<one column per joint>` (the joint columns may carry any
//! names, e.g. the joint names), then one waypoint per line: time (s, strictly increasing) and
//! joint positions (rad or m) within the robot's limits. The reference passes through every
//! waypoint on a clamped cubic spline, at rest at both ends ([`JointTrajectory`]); a densely
//! sampled trajectory is therefore also a valid file.
//!
//! Outputs in `--out DIR`: `ctc.csv` and/or `pid.csv` with columns `t`, then per joint `j`
//! `qref_j` (desired position), `q_j` (position), `qd_j` (velocity q̇), `tau_j` (commanded
//! torque) and `error_j` (`qref_j − q_j`); `summary.json` with the settings and the Table-7
//! style maximum and final errors per joint (and the reductions CTC against PID when both
//! run).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use rotcal_core::control::Controller;
use rotcal_core::model::dh::DhTable;
use rotcal_core::model::urdf::{load_urdf_str, MissingMeshPolicy, UrdfOptions};
use rotcal_core::simulation::{
    simulate, Integrator, JointTrajectory, SensorNoise, SimulationOptions, SimulationResult,
    TrackingComparison, TrackingExperiment, TrackingSummary,
};
use rotcal_core::{robots, Inertia, Robot};
use serde_json::{json, Value};

use super::csv_input;
use super::output::{check_writable, in_file, print_line, print_out};
use super::staging::Staged;

/// Arguments of `rotcal simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The arm: a built-in name, a D-H `.toml` or a `.urdf` file.
    #[arg(long, default_value = "rotcal6")]
    robot: String,
    /// Search roots for `package://` mesh paths of a URDF.
    #[arg(long = "package-dir")]
    package_dirs: Vec<PathBuf>,
    /// Waypoint CSV: a header `t,<one column per joint>`, then per line the time (s, strictly
    /// increasing) and the joint positions (rad or m, within the limits); `#` lines are
    /// comments. Default: the five rotcal6 waypoints of the paper experiment, 1 s apart.
    #[arg(long)]
    trajectory: Option<PathBuf>,
    /// Stretch the waypoint times so that the last one is this long after the first (s).
    #[arg(long)]
    duration: Option<f64>,
    /// Control and integration period (s).
    #[arg(long, default_value_t = rotcal_core::simulation::DEFAULT_STEP)]
    step: f64,
    /// Integration method.
    #[arg(long, value_enum, default_value_t = IntegratorArg::Rk4)]
    integrator: IntegratorArg,
    /// Time simulated after the last waypoint (s).
    #[arg(long, default_value_t = 0.5)]
    settle: f64,
    /// Which controllers run.
    #[arg(long, value_enum, default_value_t = ControllerArg::Both)]
    controller: ControllerArg,
    /// Relative error of the controllers' link masses and inertias, applied +/- alternately
    /// from joint 1.
    #[arg(long, default_value_t = 0.1)]
    mass_error: f64,
    /// Mass of the tool the real arm carries (kg; centre of mass 7 cm out on the flange axis).
    #[arg(long, default_value_t = 3.0)]
    payload: f64,
    /// Tool mass the controllers believe in (kg; centre of mass 5 cm out).
    #[arg(long, default_value_t = 2.4)]
    believed_payload: f64,
    /// A perfect model: no mass error, the believed tool is the real one.
    #[arg(long)]
    exact_model: bool,
    /// Standard deviation of the position sensor noise (rad or m).
    #[arg(long, default_value_t = 1e-4)]
    noise_q: f64,
    /// Standard deviation of the velocity sensor noise (rad/s or m/s).
    #[arg(long, default_value_t = 1e-3)]
    noise_v: f64,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 42)]
    seed: u64,
    /// Closed-loop bandwidth ω (rad/s): a triple pole at −ω for both controllers.
    #[arg(long, default_value_t = 20.0)]
    bandwidth: f64,
    /// Write every N-th sample to the CSV files.
    #[arg(long, default_value_t = 1)]
    every: usize,
    /// Output directory.
    #[arg(long, default_value = "out/simulate")]
    out: PathBuf,
    /// Also write an MCAP log for Foxglove (robot scene, link poses, desired and measured
    /// joint states at 100 Hz) to this file.
    #[arg(long)]
    mcap: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
}

/// `--controller`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ControllerArg {
    /// Computed-torque control with an integral outer loop.
    Ctc,
    /// Per-joint PID.
    Pid,
    /// Both, on the same noise, with the comparison.
    Both,
}

/// `--integrator`.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum IntegratorArg {
    /// Classical fourth-order Runge–Kutta.
    Rk4,
    /// Semi-implicit Euler.
    Euler,
}

/// A model and what its mismatched twin is built from.
enum Model {
    /// A D-H table (built-in or `.toml`).
    Dh(DhTable),
    /// A URDF file, parsed.
    Urdf {
        urdf: urdf_rs::Robot,
        path: PathBuf,
        options: UrdfOptions,
    },
}

fn load(model: &str, package_dirs: &[PathBuf]) -> Result<(Model, Robot), String> {
    let path = Path::new(model);
    match path.extension().and_then(|e| e.to_str()) {
        Some("toml") => {
            let table = DhTable::from_toml_file(path).map_err(in_file(path))?;
            let robot = table.to_robot().map_err(in_file(path))?;
            Ok((Model::Dh(table), robot))
        }
        Some("urdf") => {
            let text =
                rotcal_core::files::read_text_file(path, rotcal_core::files::MAX_TEXT_FILE_BYTES)
                    .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
            let options = UrdfOptions {
                package_dirs: package_dirs.to_vec(),
                missing_meshes: MissingMeshPolicy::Skip,
                tip: None,
                ..UrdfOptions::default()
            };
            let robot = load_urdf_str(&text, model, path.parent(), &options)
                .map_err(in_file(path))?
                .robot;
            let urdf = urdf_rs::read_from_string(&text)
                .map_err(|e| format!("{}: malformed URDF: {e}", path.display()))?;
            Ok((
                Model::Urdf {
                    urdf,
                    path: path.to_path_buf(),
                    options,
                },
                robot,
            ))
        }
        _ => {
            if model != "rotcal6" {
                robots::builtin(model)
                    .map_err(|e| format!("{e} (give a built-in name, a .toml or a .urdf file)"))?;
            }
            let table = robots::rotcal6_table();
            let robot = table.to_robot().map_err(|e| e.to_string())?;
            Ok((Model::Dh(table), robot))
        }
    }
}

/// The controllers' model: link masses and inertias scaled by `1 + error` for links moved by
/// joints 1, 3, 5, … and `1 − error` for joints 2, 4, 6, … (as
/// [`TrackingExperiment::mismatched_model`] does for D-H tables).
fn mismatched(model: &Model, plant: &Robot, error: f64) -> Result<Robot, String> {
    match model {
        Model::Dh(table) => {
            TrackingExperiment::mismatched_model(table, error).map_err(|e| e.to_string())
        }
        Model::Urdf {
            urdf,
            path,
            options,
        } => {
            let mut urdf = urdf.clone();
            for link in &mut urdf.links {
                let joint = plant
                    .frame_index(&link.name)
                    .ok()
                    .and_then(|f| plant.frames()[f].parent_joint);
                let Some(k) = joint else { continue };
                let s = if k % 2 == 0 { 1.0 + error } else { 1.0 - error };
                let i = &mut link.inertial;
                i.mass.value *= s;
                for v in [
                    &mut i.inertia.ixx,
                    &mut i.inertia.ixy,
                    &mut i.inertia.ixz,
                    &mut i.inertia.iyy,
                    &mut i.inertia.iyz,
                    &mut i.inertia.izz,
                ] {
                    *v *= s;
                }
            }
            let text = urdf_rs::write_to_string(&urdf).map_err(|e| e.to_string())?;
            let source = format!("{} (mismatched)", path.display());
            load_urdf_str(&text, &source, path.parent(), options)
                .map(|l| l.robot)
                .map_err(|e| e.to_string())
        }
    }
}

/// The waypoints: times and row-major positions.
fn waypoints(args: &SimulateArgs, robot: &Robot) -> Result<(Vec<f64>, Vec<f64>), String> {
    let n = robot.dof();
    let (mut times, positions) = match &args.trajectory {
        Some(path) => {
            let csv = csv_input::read(path)?;
            if csv.header.len() != n + 1 || !csv.header[0].eq_ignore_ascii_case("t") {
                return Err(format!(
                    "{}:{}: expected the header t followed by {n} joint columns (robot {} has {n} joints), got '{}'",
                    csv.source,
                    csv.header_line,
                    robot.name(),
                    csv.header.join(",")
                ));
            }
            if csv.rows.len() < 2 {
                return Err(format!(
                    "{}: a trajectory needs at least 2 waypoints",
                    csv.source
                ));
            }
            for k in 1..csv.rows.len() {
                if csv.rows[k].values[0] <= csv.rows[k - 1].values[0] {
                    return Err(format!(
                        "{}: time {} does not increase (previous {})",
                        csv.at(k),
                        csv.rows[k].values[0],
                        csv.rows[k - 1].values[0]
                    ));
                }
            }
            for (k, r) in csv.rows.iter().enumerate() {
                let limits = robot.coordinate_limits();
                for (j, (v, l)) in r.values[1..].iter().zip(limits).enumerate() {
                    if !l.contains(*v) {
                        return Err(format!(
                            "{}, column {} ({}): {v} is outside the limits [{}, {}] of {}",
                            csv.at(k),
                            j + 2,
                            csv.header[j + 1],
                            l.lower,
                            l.upper,
                            robot.coordinate_joint(j).name
                        ));
                    }
                }
            }
            let times = csv.rows.iter().map(|r| r.values[0]).collect();
            let positions = csv
                .rows
                .iter()
                .flat_map(|r| r.values[1..].to_vec())
                .collect();
            (times, positions)
        }
        None => {
            let e = TrackingExperiment::default();
            let positions: Vec<f64> = e.waypoints.iter().flatten().copied().collect();
            if n != 6 || !e.waypoints.iter().all(|w| robot.within_limits(w)) {
                return Err(format!(
                    "the default trajectory is rotcal6's and does not fit robot {} ({n} joints); give --trajectory FILE",
                    robot.name()
                ));
            }
            (e.times, positions)
        }
    };
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(format!("--duration must be positive, got {d}"));
        }
        let (t0, t1) = (times[0], times[times.len() - 1]);
        for t in &mut times {
            *t = t0 + (*t - t0) * d / (t1 - t0);
        }
    }
    Ok((times, positions))
}

/// A tool of `mass` kg with its centre of mass `com` m out on the flange axis, its inertia
/// that of the experiment's tool scaled by mass.
fn tool(reference: &Inertia, mass: f64, what: &str) -> Result<Inertia, String> {
    if !(mass.is_finite() && mass >= 0.0) {
        return Err(format!("{what} must be a finite mass >= 0, got {mass}"));
    }
    let scale = if reference.mass > 0.0 {
        mass / reference.mass
    } else {
        0.0
    };
    Ok(Inertia {
        mass,
        com: reference.com,
        inertia_com: reference.inertia_com * scale,
    })
}

/// Runs `rotcal simulate`.
pub fn run(args: SimulateArgs) -> Result<(), String> {
    if args.every == 0 {
        return Err("--every must be at least 1".into());
    }
    if !(args.mass_error.is_finite() && (0.0..1.0).contains(&args.mass_error)) {
        return Err(format!(
            "--mass-error must be in [0, 1), got {}",
            args.mass_error
        ));
    }
    if let Some(path) = &args.mcap {
        check_writable(path, args.force)?;
    }
    let (model, plant) = load(&args.robot, &args.package_dirs)?;
    let (times, positions) = waypoints(&args, &plant)?;
    let defaults = TrackingExperiment::default();
    let mass_error = if args.exact_model {
        0.0
    } else {
        args.mass_error
    };
    let true_payload = tool(&defaults.true_payload, args.payload, "--payload")?;
    let believed_payload = if args.exact_model {
        true_payload
    } else {
        tool(
            &defaults.believed_payload,
            args.believed_payload,
            "--believed-payload",
        )?
    };
    // The experiment's settings with the chosen trajectory's times; its rotcal6 waypoints are
    // not used (the trajectory is built below from `positions`).
    let experiment = TrackingExperiment {
        times: times.clone(),
        waypoints: Vec::new(),
        true_payload,
        believed_payload,
        model_mass_error: mass_error,
        bandwidth: args.bandwidth,
        noise_q: args.noise_q,
        noise_v: args.noise_v,
        settle_time: args.settle,
        seed: args.seed,
    };
    let controller_model = mismatched(&model, &plant, mass_error)?;
    let n = plant.dof();
    let trajectory =
        JointTrajectory::from_samples(&times, &positions, n).map_err(|e| e.to_string())?;
    let (ctc, pid) = experiment
        .controllers(&controller_model, &positions[..n])
        .map_err(|e| e.to_string())?;
    let options = SimulationOptions {
        step: args.step,
        integrator: match args.integrator {
            IntegratorArg::Rk4 => Integrator::Rk4,
            IntegratorArg::Euler => Integrator::SemiImplicitEuler,
        },
        noise: Some(SensorNoise {
            q_std: args.noise_q,
            v_std: args.noise_v,
            seed: args.seed,
        }),
        settle_time: args.settle,
    };
    // Written under a temporary name, renamed into place at the end (see `staging`).
    let staged = Staged::dir(&args.out, args.force)?;
    let out = staged.path().to_path_buf();
    let mut plant_options = rotcal_core::DynamicsOptions::default();
    plant_options
        .set_payload(Some(true_payload))
        .map_err(|e| e.to_string())?;
    let mut controllers: Vec<(&str, Box<dyn Controller>)> = Vec::new();
    if args.controller != ControllerArg::Pid {
        controllers.push(("ctc", Box::new(ctc)));
    }
    if args.controller != ControllerArg::Ctc {
        controllers.push(("pid", Box::new(pid)));
    }
    let mut runs = Vec::new();
    let mut run_names = Vec::new();
    for (file, mut c) in controllers {
        let r = simulate(&plant, &plant_options, c.as_mut(), &trajectory, &options)
            .map_err(|e| format!("{} run: {e}", c.name()))?;
        let path = out.join(format!("{file}.csv"));
        std::fs::write(&path, series_csv(&r, &trajectory, args.every))
            .map_err(|e| format!("{}: {e}", path.display()))?;
        runs.push(r);
        run_names.push(file);
    }
    let mut staged_mcap = None;
    if let Some(path) = &args.mcap {
        let file = Staged::file(path, args.force)?;
        let mut log = crate::mcap_log::McapLog::create(file.path())?;
        let named: Vec<(&str, &SimulationResult)> = run_names.iter().copied().zip(&runs).collect();
        let stride = (0.01 / args.step).round().max(1.0) as usize;
        log.closed_loop_runs(&plant, &trajectory, &named, stride)?;
        log.finish()?;
        staged_mcap = Some(file);
    }
    let summaries: Vec<TrackingSummary> = runs.iter().map(SimulationResult::summary).collect();
    let comparison = (summaries.len() == 2).then(|| TrackingComparison {
        candidate: summaries[0].clone(),
        baseline: summaries[1].clone(),
    });
    let mut text = String::new();
    let _ = writeln!(
        text,
        "robot {}: {} waypoints over {:.3} s (+ {:.3} s settling), step {} s, mass error ±{:.0} %, tool {:.2} kg (believed {:.2} kg), noise {:.1e} rad / {:.1e} rad/s, seed {}",
        plant.name(),
        times.len(),
        times[times.len() - 1] - times[0],
        args.settle,
        args.step,
        100.0 * mass_error,
        true_payload.mass,
        believed_payload.mass,
        args.noise_q,
        args.noise_v,
        args.seed
    );
    match &comparison {
        Some(c) => {
            let _ = write!(text, "{c}");
        }
        None => {
            for s in &summaries {
                let _ = writeln!(
                    text,
                    "{}: joint, max error / rad, final error / rad",
                    s.controller
                );
                for (j, name) in s.joint_names.iter().enumerate() {
                    let _ = writeln!(
                        text,
                        "  {name}: {:.4e} {:.4e}",
                        s.max_error[j], s.final_error[j]
                    );
                }
            }
        }
    }
    print_out(&text)?;
    let summary = summary_json(&args, &plant, &experiment, &summaries, comparison.as_ref());
    let path = out.join("summary.json");
    let body = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
    std::fs::write(&path, body + "\n").map_err(|e| format!("{}: {e}", path.display()))?;
    staged.commit()?;
    if let Some(file) = staged_mcap {
        file.commit()?;
    }
    print_line(&format!("written to {}", args.out.display()))?;
    Ok(())
}

/// The time series of one run (see the module docs).
fn series_csv(r: &SimulationResult, trajectory: &JointTrajectory, every: usize) -> String {
    let n = r.dof();
    let mut s = String::from("t");
    for j in 1..=n {
        let _ = write!(s, ",qref_{j},q_{j},qd_{j},tau_{j},error_{j}");
    }
    s.push('\n');
    let (mut q, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for k in (0..r.samples()).step_by(every) {
        let t = r.time[k];
        trajectory.sample(t, &mut q, &mut v, &mut a);
        let _ = write!(s, "{t:.6}");
        for (j, qref) in q.iter().enumerate() {
            let i = k * n + j;
            let _ = write!(
                s,
                ",{qref:.9},{:.9},{:.9},{:.6},{:.9e}",
                r.q[i], r.v[i], r.tau[i], r.error[i]
            );
        }
        s.push('\n');
    }
    s
}

fn summary_json(
    args: &SimulateArgs,
    plant: &Robot,
    e: &TrackingExperiment,
    summaries: &[TrackingSummary],
    comparison: Option<&TrackingComparison>,
) -> Value {
    let controllers: Vec<Value> = summaries
        .iter()
        .map(|s| json!({"controller": s.controller, "max_error": s.max_error, "final_error": s.final_error}))
        .collect();
    let joints: Vec<Value> = (0..plant.dof())
        .map(|j| {
            let mut row = json!({"joint": j + 1, "name": plant.coordinate_joint(j).name});
            for s in summaries {
                let c = s.controller.to_lowercase();
                row[format!("{c}_max")] = json!(s.max_error[j]);
                row[format!("{c}_final")] = json!(s.final_error[j]);
            }
            if let Some(c) = comparison {
                row["max_reduction_percent"] = json!(c.max_reduction_percent()[j]);
                row["final_reduction_percent"] = json!(c.final_reduction_percent()[j]);
            }
            row
        })
        .collect();
    json!({
        "robot": plant.name(),
        "settings": {
            "waypoint_times": e.times,
            "trajectory": args.trajectory.as_ref().map(|p| p.display().to_string()),
            "step": args.step,
            "settle_time": e.settle_time,
            "model_mass_error": e.model_mass_error,
            "true_payload_kg": e.true_payload.mass,
            "believed_payload_kg": e.believed_payload.mass,
            "noise_q": e.noise_q,
            "noise_v": e.noise_v,
            "bandwidth": e.bandwidth,
            "seed": e.seed,
        },
        "controllers": controllers,
        "joints": joints,
    })
}
