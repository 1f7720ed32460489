//! `rotcal robot ...`: model information and conversion.

use std::path::{Path, PathBuf};

use clap::Subcommand;
use rotcal_core::kinematics::ClosedFormIk;
use rotcal_core::model::dh::DhTable;
use rotcal_core::model::urdf::{load_urdf_file, MissingMeshPolicy, UrdfOptions};
use rotcal_core::{robots, Robot};

use super::output::{check_writable, in_file, print_err, print_out, write_new};

/// Subcommands of `rotcal robot`.
#[derive(Debug, Subcommand)]
pub enum RobotCommand {
    /// Joints, limits, frames and IK class of a model (a built-in name such as `rotcal6`, a
    /// D-H `.toml` file or a `.urdf` file).
    Info {
        /// Built-in name, `.toml` or `.urdf` path.
        model: String,
        /// Search roots for `package://` mesh paths.
        #[arg(long = "package-dir")]
        package_dirs: Vec<PathBuf>,
    },
    /// Print a model as URDF (or write it to `--out`).
    Urdf {
        /// Built-in name or D-H `.toml` path.
        model: String,
        /// Write the URDF to this file instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Overwrite `--out` if it exists.
        #[arg(long)]
        force: bool,
    },
}

/// Runs a `rotcal robot` subcommand.
pub fn run(command: RobotCommand) -> Result<(), String> {
    match command {
        RobotCommand::Info {
            model,
            package_dirs,
        } => {
            let robot = load_model(&model, &package_dirs)?;
            print_out(&describe(&robot))?;
            Ok(())
        }
        RobotCommand::Urdf { model, out, force } => {
            if let Some(out) = &out {
                check_writable(out, force)?;
            }
            let robot = load_model(&model, &[])?;
            match out {
                Some(out) => write_new(&out, &robot.to_urdf_string(), force),
                None => {
                    print_out(&robot.to_urdf_string())?;
                    Ok(())
                }
            }
        }
    }
}

/// Loads a model by built-in name or from a `.toml` (D-H) or `.urdf` file. Missing meshes are
/// skipped (and listed on stderr) so that kinematic information is always available.
pub fn load_model(model: &str, package_dirs: &[PathBuf]) -> Result<Robot, String> {
    let path = Path::new(model);
    match path.extension().and_then(|e| e.to_str()) {
        Some("toml") => DhTable::from_toml_file(path)
            .and_then(|t| t.to_robot())
            .map_err(in_file(path)),
        Some("urdf") => {
            let options = UrdfOptions {
                package_dirs: package_dirs.to_vec(),
                missing_meshes: MissingMeshPolicy::Skip,
                tip: None,
                ..UrdfOptions::default()
            };
            let load = load_urdf_file(path, &options).map_err(in_file(path))?;
            for warning in &load.warnings {
                print_err(&format!("warning: {warning}"));
            }
            Ok(load.robot)
        }
        _ => robots::builtin(model)
            .map_err(|e| format!("{e} (give a built-in name, a .toml or a .urdf file)")),
    }
}

fn describe(robot: &Robot) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "robot {}: {} joints, {} frames",
        robot.name(),
        robot.dof(),
        robot.frames().len()
    );
    let _ = writeln!(
        s,
        "{:<24} {:>9} {:>11} {:>11} {:>10} {:>10}",
        "joint", "type", "lower", "upper", "velocity", "effort"
    );
    for (k, l) in robot.coordinate_limits().iter().enumerate() {
        let j = robot.coordinate_joint(k);
        let kind = match j.kind {
            rotcal_core::JointKind::Revolute if j.continuous => "continuous",
            rotcal_core::JointKind::Revolute => "revolute",
            rotcal_core::JointKind::Prismatic => "prismatic",
        };
        let _ = writeln!(
            s,
            "{:<24} {:>9} {:>11.5} {:>11.5} {:>10.4} {:>10.4}",
            j.name, kind, l.lower, l.upper, l.velocity, l.effort
        );
    }
    for m in robot.mimics() {
        let _ = writeln!(
            s,
            "mimic joint {} = {} * {} + {}",
            m.joint, m.multiplier, m.leader, m.offset
        );
    }
    let tip = &robot.frames()[robot.tip()].name;
    let (joints, coordinates) = (robot.chain().len(), robot.chain_coordinates().len());
    let coupled = if coordinates == joints {
        String::new()
    } else {
        format!(" ({coordinates} coordinates: mimic joints follow their leader)")
    };
    let _ = writeln!(s, "tip frame: {tip}; TCP chain: {joints} joints{coupled}");
    let moving: f64 = robot.joints().iter().map(|j| j.inertia.mass).sum();
    let _ = writeln!(s, "moving mass: {moving:.3} kg");
    match ClosedFormIk::new(robot) {
        Ok(ik) => {
            let _ = writeln!(s, "IK: closed form ({})", ik.family_name());
        }
        Err(e) => {
            let _ = writeln!(s, "IK: numeric only ({e})");
        }
    }
    s
}
