//! `rotcal calibrate nine-point|tcp|hand-eye FILE.csv`: the calibration solvers of
//! `rotcal_calib` on measured data in CSV files.
//!
//! File formats (a header row with exactly these names, then one record per line; SI units;
//! quaternions `(x, y, z, w)`, normalised on reading; see `data/examples/`):
//!
//! | subcommand | header | one row is |
//! |---|---|---|
//! | `nine-point` | `u,v,x,y` | a mark's pixel coordinates (px) and the robot's coordinates of it (m) |
//! | `tcp` | `x,y,z,qx,qy,qz,qw` | a flange pose (world ← flange) with the TCP on the fixed pivot point |
//! | `hand-eye` | `x,y,z,qx,qy,qz,qw,tx,ty,tz,tqx,tqy,tqz,tqw` | a robot pose (base ← gripper) and the target seen by the camera (camera ← target) |

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::{Args, Subcommand, ValueEnum};
use nalgebra::{Isometry3, Point2, Quaternion, Translation3, UnitQuaternion};
use rotcal_calib::hand_eye::{self, Method, RefineOptions, Setup};
use rotcal_calib::nine_point::{fit_map, fit_robust, MapFit, MapModel, Robust};
use rotcal_calib::tcp::{pivot_calibration, PivotOptions};
use serde_json::{json, Value};

use super::csv_input::{self, NumericCsv};
use super::output::{check_not_input, check_writable, print_line, print_out, write_new};

/// Header of a pose: translation (m) and unit quaternion (x, y, z, w).
const POSE_COLUMNS: [&str; 7] = ["x", "y", "z", "qx", "qy", "qz", "qw"];
/// Header of a hand-eye record: robot pose, then the target pose in the camera.
const HAND_EYE_COLUMNS: [&str; 14] = [
    "x", "y", "z", "qx", "qy", "qz", "qw", "tx", "ty", "tz", "tqx", "tqy", "tqz", "tqw",
];
/// A quaternion whose norm is further than this from 1 is refused (a typo, not rounding).
const QUATERNION_NORM_TOL: f64 = 1e-3;

/// Subcommands of `rotcal calibrate`.
#[derive(Debug, Subcommand)]
pub enum CalibrateCommand {
    /// Nine-point (N-point) pixel → robot-plane map from a CSV with header `u,v,x,y`
    /// (pixels; metres).
    NinePoint(NinePointArgs),
    /// Tool centre point by pivot calibration from a CSV of flange poses touching one fixed
    /// point, header `x,y,z,qx,qy,qz,qw` (metres; unit quaternion x, y, z, w).
    Tcp(CommonArgs),
    /// Hand–eye calibration from a CSV of robot poses and target poses seen by the camera,
    /// header `x,y,z,qx,qy,qz,qw,tx,ty,tz,tqx,tqy,tqz,tqw`.
    HandEye(HandEyeArgs),
}

/// Input and output shared by every calibration.
#[derive(Debug, Args)]
pub struct CommonArgs {
    /// The measurements (CSV, see `rotcal calibrate <kind> --help` and `data/examples/`).
    file: PathBuf,
    /// Also write the result as JSON to this file.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Overwrite `--out` if it exists.
    #[arg(long)]
    force: bool,
}

/// Arguments of `rotcal calibrate nine-point`.
#[derive(Debug, Args)]
pub struct NinePointArgs {
    #[command(flatten)]
    common: CommonArgs,
    /// Map family.
    #[arg(long, value_enum, default_value_t = ModelArg::Affine)]
    model: ModelArg,
    /// Outlier handling.
    #[arg(long, value_enum, default_value_t = RobustArg::None)]
    robust: RobustArg,
    /// Inlier threshold of RANSAC / outlier threshold of Huber, metres.
    #[arg(long, default_value_t = 1e-3)]
    threshold: f64,
    /// Seed of RANSAC.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

/// Arguments of `rotcal calibrate hand-eye`.
#[derive(Debug, Args)]
pub struct HandEyeArgs {
    #[command(flatten)]
    common: CommonArgs,
    /// Where the camera sits: on the gripper (X = gripper ← camera, T = base ← target) or
    /// fixed in the cell with the target on the gripper (X = base ← camera, T = gripper ←
    /// target).
    #[arg(long, value_enum)]
    mode: ModeArg,
    /// Closed-form solver.
    #[arg(long, value_enum, default_value_t = MethodArg::ParkMartin)]
    method: MethodArg,
    /// Skip the Gauss–Newton refinement after the closed form.
    #[arg(long)]
    no_refine: bool,
}

/// `--model` of nine-point.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum ModelArg {
    /// Rotation, one scale, translation (mirroring allowed).
    Similarity,
    /// The paper's six-parameter map (eq. 28).
    Affine,
    /// Projective map, for a camera that does not look straight at the plane.
    Homography,
}

/// `--robust` of nine-point.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum RobustArg {
    /// Plain least squares.
    None,
    /// RANSAC, then least squares on the inliers.
    Ransac,
    /// Huber-weighted least squares.
    Huber,
}

/// `--mode` of hand-eye.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum ModeArg {
    /// Camera on the gripper.
    EyeInHand,
    /// Camera fixed in the cell.
    EyeToHand,
}

/// `--method` of hand-eye.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum MethodArg {
    /// Tsai and Lenz (1989).
    TsaiLenz,
    /// Park and Martin (1994).
    ParkMartin,
    /// Daniilidis (1999), dual quaternions.
    Daniilidis,
    /// Horaud and Dornaika (1995), as OpenCV's CALIB_HAND_EYE_HORAUD.
    Horaud,
    /// Andreff, Horaud and Espiau (1999), as OpenCV's CALIB_HAND_EYE_ANDREFF.
    Andreff,
}

/// The command-line spelling of a value (`eye-in-hand`, `park-martin`, …).
fn spelling(v: &impl ValueEnum) -> String {
    v.to_possible_value()
        .map_or_else(String::new, |p| p.get_name().to_string())
}

/// Runs a `rotcal calibrate` subcommand.
pub fn run(command: CalibrateCommand) -> Result<(), String> {
    let common = match &command {
        CalibrateCommand::NinePoint(a) => &a.common,
        CalibrateCommand::Tcp(a) => a,
        CalibrateCommand::HandEye(a) => &a.common,
    };
    if let Some(out) = &common.out {
        check_not_input(out, &common.file)?;
        check_writable(out, common.force)?;
    }
    let (common, (text, json)) = match command {
        CalibrateCommand::NinePoint(a) => {
            let r = nine_point(&a)?;
            (a.common, r)
        }
        CalibrateCommand::Tcp(a) => {
            let r = tcp(&a.file)?;
            (a, r)
        }
        CalibrateCommand::HandEye(a) => {
            let r = hand_eye(&a)?;
            (a.common, r)
        }
    };
    print_out(&text)?;
    if let Some(out) = &common.out {
        let body = serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?;
        write_new(out, &(body + "\n"), common.force)?;
        print_line(&format!("result written to {}", out.display()))?;
    }
    Ok(())
}

/// Reads a file and checks its header.
fn read_with_header(path: &Path, names: &[&str]) -> Result<NumericCsv, String> {
    let csv = csv_input::read(path)?;
    csv.expect_header(names)?;
    Ok(csv)
}

/// A pose from `x, y, z, qx, qy, qz, qw`; the quaternion must be unit length within
/// [`QUATERNION_NORM_TOL`] and is normalised.
fn pose(v: &[f64], at: &str) -> Result<Isometry3<f64>, String> {
    let q = Quaternion::new(v[6], v[3], v[4], v[5]);
    let norm = q.norm();
    if (norm - 1.0).abs() > QUATERNION_NORM_TOL {
        return Err(format!(
            "{at}: the quaternion ({}, {}, {}, {}) has norm {norm:.6}, not 1",
            v[3], v[4], v[5], v[6]
        ));
    }
    Ok(Isometry3::from_parts(
        Translation3::new(v[0], v[1], v[2]),
        UnitQuaternion::from_quaternion(q),
    ))
}

/// A pose as JSON: translation (m), quaternion (x, y, z, w) and the 4x4 matrix (row-major).
fn pose_to_json(p: &Isometry3<f64>) -> Value {
    let t = p.translation.vector;
    let q = p.rotation.coords;
    let m = p.to_homogeneous();
    let rows: Vec<Vec<f64>> = (0..4)
        .map(|i| (0..4).map(|j| m[(i, j)]).collect())
        .collect();
    json!({"translation": [t.x, t.y, t.z], "quaternion_xyzw": [q.x, q.y, q.z, q.w], "matrix": rows})
}

/// A pose as text: translation in mm, rotation as roll-pitch-yaw in degrees and quaternion.
fn pose_text(p: &Isometry3<f64>) -> String {
    let t = p.translation.vector * 1e3;
    let (r, pi, y) = p.rotation.euler_angles();
    let q = p.rotation.coords;
    format!(
        "translation [{:.4}, {:.4}, {:.4}] mm, rpy [{:.4}, {:.4}, {:.4}]°, quaternion (x, y, z, w) [{:.6}, {:.6}, {:.6}, {:.6}]",
        t.x,
        t.y,
        t.z,
        r.to_degrees(),
        pi.to_degrees(),
        y.to_degrees(),
        q.x,
        q.y,
        q.z,
        q.w
    )
}

fn nine_point(a: &NinePointArgs) -> Result<(String, Value), String> {
    let csv = read_with_header(&a.common.file, &["u", "v", "x", "y"])?;
    let pixels: Vec<Point2<f64>> = csv
        .rows
        .iter()
        .map(|r| Point2::new(r.values[0], r.values[1]))
        .collect();
    let robot: Vec<Point2<f64>> = csv
        .rows
        .iter()
        .map(|r| Point2::new(r.values[2], r.values[3]))
        .collect();
    let model = match a.model {
        ModelArg::Similarity => MapModel::Similarity,
        ModelArg::Affine => MapModel::Affine,
        ModelArg::Homography => MapModel::Homography,
    };
    let solver_error = |e: rotcal_calib::CalibError| format!("{}: {e}", csv.source);
    let (fit, outliers): (MapFit, Vec<usize>) = match a.robust {
        RobustArg::None => (
            fit_map(&pixels, &robot, model).map_err(solver_error)?,
            vec![],
        ),
        RobustArg::Ransac | RobustArg::Huber => {
            let robust = if matches!(a.robust, RobustArg::Ransac) {
                Robust::Ransac {
                    threshold: a.threshold,
                    iterations: 500,
                    seed: a.seed,
                }
            } else {
                Robust::Huber {
                    delta: a.threshold / 2.0,
                    outlier_threshold: a.threshold,
                    max_iterations: 50,
                }
            };
            let r = fit_robust(&pixels, &robot, model, &robust).map_err(solver_error)?;
            (r.fit, r.outliers)
        }
    };
    let h = fit.map.matrix();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "nine-point calibration ({} map, {} points from {}):",
        spelling(&a.model),
        pixels.len(),
        csv.source
    );
    let _ = writeln!(s, "  [x y 1]ᵀ ∝ H [u v 1]ᵀ with H =");
    for i in 0..3 {
        let _ = writeln!(
            s,
            "    [{:>14.8e} {:>14.8e} {:>14.8e}]",
            h[(i, 0)],
            h[(i, 1)],
            h[(i, 2)]
        );
    }
    let _ = writeln!(
        s,
        "  residuals: RMS {:.4} mm, max {:.4} mm{}",
        fit.rms * 1e3,
        fit.max * 1e3,
        if outliers.is_empty() {
            String::new()
        } else {
            " (inliers only)".to_string()
        }
    );
    for (k, r) in fit.residuals.iter().enumerate() {
        let flag = if outliers.contains(&k) {
            "  outlier"
        } else {
            ""
        };
        let _ = writeln!(s, "    {}: {:.4} mm{flag}", csv.at(k), r * 1e3);
    }
    let rows: Vec<Vec<f64>> = (0..3)
        .map(|i| (0..3).map(|j| h[(i, j)]).collect())
        .collect();
    let json = json!({
        "kind": "nine-point",
        "model": spelling(&a.model),
        "matrix": rows,
        "residuals_m": fit.residuals,
        "rms_m": fit.rms,
        "max_m": fit.max,
        "outliers": outliers,
        "lines": csv.rows.iter().map(|r| r.line).collect::<Vec<_>>(),
    });
    Ok((s, json))
}

fn tcp(file: &Path) -> Result<(String, Value), String> {
    let csv = read_with_header(file, &POSE_COLUMNS)?;
    let poses: Vec<Isometry3<f64>> = (0..csv.rows.len())
        .map(|k| pose(&csv.rows[k].values, &csv.at(k)))
        .collect::<Result<_, _>>()?;
    let r = pivot_calibration(&poses, &PivotOptions::default())
        .map_err(|e| format!("{}: {e}", csv.source))?;
    let t = r.tool_offset * 1e3;
    let p = r.pivot_point.coords * 1e3;
    let ts = r.tool_offset_std * 1e3;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "pivot calibration ({} flange poses from {}, rotation spread {:.1}°):",
        poses.len(),
        csv.source,
        r.rotation_spread.to_degrees()
    );
    let _ = writeln!(
        s,
        "  tool offset (flange frame): [{:.4}, {:.4}, {:.4}] mm (σ [{:.4}, {:.4}, {:.4}] mm)",
        t.x, t.y, t.z, ts.x, ts.y, ts.z
    );
    let _ = writeln!(
        s,
        "  pivot point (world frame): [{:.4}, {:.4}, {:.4}] mm",
        p.x, p.y, p.z
    );
    let _ = writeln!(
        s,
        "  residuals: RMS {:.4} mm, condition number {:.2}",
        r.rms * 1e3,
        r.condition_number
    );
    for (k, e) in r.residuals.iter().enumerate() {
        let _ = writeln!(s, "    {}: {:.4} mm", csv.at(k), e * 1e3);
    }
    let warnings: Vec<String> = r.warnings.iter().map(ToString::to_string).collect();
    for w in &warnings {
        let _ = writeln!(s, "  warning: {w}");
    }
    let json = json!({
        "kind": "tcp",
        "tool_offset_m": [r.tool_offset.x, r.tool_offset.y, r.tool_offset.z],
        "tool_offset_std_m": [r.tool_offset_std.x, r.tool_offset_std.y, r.tool_offset_std.z],
        "pivot_point_m": [r.pivot_point.x, r.pivot_point.y, r.pivot_point.z],
        "residuals_m": r.residuals,
        "rms_m": r.rms,
        "condition_number": r.condition_number,
        "rotation_spread_rad": r.rotation_spread,
        "warnings": warnings,
    });
    Ok((s, json))
}

fn hand_eye(a: &HandEyeArgs) -> Result<(String, Value), String> {
    let csv = read_with_header(&a.common.file, &HAND_EYE_COLUMNS)?;
    let mut robot = Vec::with_capacity(csv.rows.len());
    let mut target = Vec::with_capacity(csv.rows.len());
    for k in 0..csv.rows.len() {
        let v = &csv.rows[k].values;
        robot.push(pose(&v[..7], &csv.at(k))?);
        target.push(pose(&v[7..], &csv.at(k))?);
    }
    let setup = match a.mode {
        ModeArg::EyeInHand => Setup::EyeInHand,
        ModeArg::EyeToHand => Setup::EyeToHand,
    };
    let method = match a.method {
        MethodArg::TsaiLenz => Method::TsaiLenz,
        MethodArg::ParkMartin => Method::ParkMartin,
        MethodArg::Daniilidis => Method::Daniilidis,
        MethodArg::Horaud => Method::Horaud,
        MethodArg::Andreff => Method::Andreff,
    };
    let refine = (!a.no_refine).then(RefineOptions::default);
    let r = hand_eye::calibrate(&robot, &target, setup, method, refine.as_ref())
        .map_err(|e| format!("{}: {e}", csv.source))?;
    // Per-pose residual T⁻¹ Hᵢ X Cᵢ, with Hᵢ = Gᵢ (eye-in-hand) or Gᵢ⁻¹ (eye-to-hand).
    let t_inv = r.target.inverse();
    let residuals: Vec<(f64, f64)> = robot
        .iter()
        .zip(&target)
        .map(|(g, c)| {
            let h = match setup {
                Setup::EyeInHand => *g,
                Setup::EyeToHand => g.inverse(),
            };
            let e = t_inv * h * r.x * c;
            (e.rotation.angle(), e.translation.vector.norm())
        })
        .collect();
    let (x_name, t_name) = match setup {
        Setup::EyeInHand => ("gripper ← camera", "base ← target"),
        Setup::EyeToHand => ("base ← camera", "gripper ← target"),
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "hand–eye calibration ({}, {}{}, {} poses from {}):",
        spelling(&a.mode),
        spelling(&a.method),
        if a.no_refine { "" } else { " + refinement" },
        robot.len(),
        csv.source
    );
    let _ = writeln!(s, "  X ({x_name}): {}", pose_text(&r.x));
    let _ = writeln!(s, "  T ({t_name}): {}", pose_text(&r.target));
    let _ = writeln!(
        s,
        "  residuals: RMS {:.4}° and {:.4} mm, {} refinement iterations",
        r.rotation_rms.to_degrees(),
        r.translation_rms * 1e3,
        r.iterations
    );
    if let Some(u) = &r.uncertainty {
        let (rs, ts) = (u.rotation_std.map(f64::to_degrees), u.translation_std * 1e3);
        let _ = writeln!(
            s,
            "  σ of X: rotation [{:.4}, {:.4}, {:.4}]° (X frame), translation [{:.4}, {:.4}, {:.4}] mm",
            rs.x, rs.y, rs.z, ts.x, ts.y, ts.z
        );
    }
    for (k, (ang, dist)) in residuals.iter().enumerate() {
        let _ = writeln!(
            s,
            "    {}: {:.4}° {:.4} mm",
            csv.at(k),
            ang.to_degrees(),
            dist * 1e3
        );
    }
    let json = json!({
        "kind": "hand-eye",
        "mode": spelling(&a.mode),
        "x": pose_to_json(&r.x),
        "x_frames": x_name,
        "target": pose_to_json(&r.target),
        "target_frames": t_name,
        "rotation_rms_rad": r.rotation_rms,
        "translation_rms_m": r.translation_rms,
        "iterations": r.iterations,
        "rotation_std_rad": r.uncertainty.map(|u| u.rotation_std.as_slice().to_vec()),
        "translation_std_m": r.uncertainty.map(|u| u.translation_std.as_slice().to_vec()),
        "residuals": residuals.iter().map(|(a, d)| json!({"rotation_rad": a, "translation_m": d})).collect::<Vec<_>>(),
    });
    Ok((s, json))
}
