//! Report section: kinematic identification (issue 20). rotcal6 with every joint placement
//! perturbed in all six degrees of freedom (a tilt between the parallel axes 2 and 3
//! included), measured by a simulated laser tracker: the modified-D-H model against the
//! complete (local product-of-exponentials) model on fresh validation poses, the σ of each
//! identified parameter, and observability-optimal (O1) poses against random ones.

use std::fmt::Write as _;

use nalgebra::{
    Isometry3, IsometryMatrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_calib::identification::{
    identify, identify_robot, select_poses, IdentificationOptions, Measurement, MeasurementNoise,
    Observation, PoseSelectionOptions, RobotIdentification, RobotIdentificationOptions,
};
use rotcal_calib::mdh::MdhArm;
use rotcal_core::robots::{rotcal6, rotcal6_table};
use rotcal_core::simulation::Gaussian;
use rotcal_core::Robot;
use serde_json::json;

use super::{ReproduceOptions, Section};

/// Tracker noise per coordinate, m.
const SIGMA: f64 = 10e-6;

/// A random right increment of up to `t` m and `r` rad per component.
fn increment(rng: &mut ChaCha8Rng, t: f64, r: f64) -> IsometryMatrix3<f64> {
    let mut u = || rng.random_range(-1.0..1.0);
    IsometryMatrix3::from_parts(
        Translation3::new(t * u(), t * u(), t * u()),
        Rotation3::from_scaled_axis(Vector3::new(r * u(), r * u(), r * u())),
    )
}

/// The nominal arm in a tracker frame with an off-axis tool.
fn nominal() -> Result<Robot, String> {
    let e = |e: rotcal_core::CoreError| e.to_string();
    rotcal6()
        .with_tool(Isometry3::from_parts(
            Translation3::new(0.03, -0.02, 0.1),
            UnitQuaternion::identity(),
        ))
        .map_err(e)?
        .with_base(Isometry3::from_parts(
            Translation3::new(1.8, -0.6, 0.2),
            UnitQuaternion::from_euler_angles(0.0, 0.0, 0.5),
        ))
        .map_err(e)
}

/// The arm as built: every placement off by up to 0.5 mm / 0.5 mrad per component, the base
/// by 3 mm / 3 mrad, the tool by 0.5 mm / 1 mrad.
fn truth(nominal: &Robot, seed: u64) -> Result<Robot, String> {
    let e = |e: rotcal_core::CoreError| e.to_string();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let placements: Vec<_> = (0..nominal.dof())
        .map(|j| {
            (
                j,
                nominal.joints()[j].placement * increment(&mut rng, 5e-4, 5e-4),
            )
        })
        .collect();
    let base = nominal.base() * rotcal_core::math::to_isometry(&increment(&mut rng, 3e-3, 3e-3));
    let tool = nominal.tool() * rotcal_core::math::to_isometry(&increment(&mut rng, 5e-4, 1e-3));
    nominal
        .with_joint_placements(&placements)
        .map_err(e)?
        .with_base(base)
        .map_err(e)?
        .with_tool(tool)
        .map_err(e)
}

fn configurations(robot: &Robot, n: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (lo, hi) = robot.position_limits();
    (0..n)
        .map(|_| {
            (0..robot.dof())
                .map(|j| {
                    0.5 * (lo[j] + hi[j]) + 0.45 * (hi[j] - lo[j]) * rng.random_range(-1.0..1.0)
                })
                .collect()
        })
        .collect()
}

fn tracker(truth: &Robot, qs: &[Vec<f64>], seed: u64) -> Result<Vec<Observation>, String> {
    let mut g = Gaussian::new(seed);
    qs.iter()
        .map(|q| {
            let p = truth.fk(q).map_err(|e| e.to_string())?.translation.vector;
            let n = Vector3::new(g.sample(), g.sample(), g.sample()) * SIGMA;
            Ok(Observation::position(q.clone(), Point3::from(p + n)))
        })
        .collect()
}

/// The TCP position of `robot` at `q`.
fn tcp(robot: &Robot, q: &[f64]) -> Result<Vector3<f64>, String> {
    robot
        .fk(q)
        .map(|t| t.translation.vector)
        .map_err(|e| e.to_string())
}

/// RMS and maximum TCP position error (m) of `predict` against `truth` over `qs`.
fn errors(
    predict: impl Fn(&[f64]) -> Result<Vector3<f64>, String>,
    truth: &Robot,
    qs: &[Vec<f64>],
) -> Result<(f64, f64), String> {
    let (mut sum, mut max) = (0.0, 0.0f64);
    for q in qs {
        let d = (predict(q)? - truth.fk(q).map_err(|e| e.to_string())?.translation.vector).norm();
        sum += d * d;
        max = max.max(d);
    }
    Ok(((sum / qs.len() as f64).sqrt(), max))
}

/// One trial: validation RMS/max of the nominal, D-H and complete models, the complete fit.
fn trial(
    nominal: &Robot,
    seed: u64,
    measurements: usize,
) -> Result<([(f64, f64); 3], RobotIdentification), String> {
    let truth = truth(nominal, seed)?;
    let qs = configurations(nominal, measurements, seed + 1);
    let obs = tracker(&truth, &qs, seed + 2)?;
    let fresh = configurations(nominal, 200, seed + 3);
    let options = RobotIdentificationOptions {
        noise: Some(MeasurementNoise {
            position: SIGMA,
            orientation: 1e-5,
        }),
        ..Default::default()
    };
    let complete = identify_robot(nominal, &obs, &options).map_err(|e| e.to_string())?;
    let mut arm = MdhArm::from_table(&rotcal6_table()).map_err(|e| e.to_string())?;
    arm.base = *nominal.base();
    arm.tool = *nominal.tool();
    let dh_meas: Vec<Measurement> = obs
        .iter()
        .map(|o| match &o.measured {
            rotcal_calib::identification::Measured::Position(p) => Measurement {
                q: o.q.clone(),
                position: *p,
            },
            _ => Measurement {
                q: o.q.clone(),
                position: Point3::origin(),
            },
        })
        .collect();
    let dh =
        identify(&arm, &dh_meas, &IdentificationOptions::default()).map_err(|e| e.to_string())?;
    let before = errors(|q| tcp(nominal, q), &truth, &fresh)?;
    let after_dh = errors(
        |q| {
            dh.arm
                .tcp(q)
                .map(|t| t.translation.vector)
                .map_err(|e| e.to_string())
        },
        &truth,
        &fresh,
    )?;
    let after = errors(|q| tcp(&complete.robot, q), &truth, &fresh)?;
    Ok(([before, after_dh, after], complete))
}

/// O1-selected against random 20-pose sets: mean validation RMS over `trials` seeds.
fn pose_selection(nominal: &Robot, trials: u64, seed: u64) -> Result<(f64, f64), String> {
    let candidates = configurations(nominal, 400, seed);
    let fresh = configurations(nominal, 150, seed + 1);
    let (mut o1, mut random) = (0.0, 0.0);
    for t in 0..trials {
        let truth = truth(nominal, seed + 100 + t)?;
        let sel = select_poses(
            nominal,
            &candidates,
            &PoseSelectionOptions {
                count: 20,
                seed: t,
                ..Default::default()
            },
            |_| true,
        )
        .map_err(|e| e.to_string())?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed + 200 + t);
        let mut idx: Vec<usize> = (0..candidates.len()).collect();
        rand::seq::SliceRandom::shuffle(idx.as_mut_slice(), &mut rng);
        for (set, acc) in [(&sel.indices, &mut o1), (&idx[..20].to_vec(), &mut random)] {
            let qs: Vec<Vec<f64>> = set.iter().map(|&i| candidates[i].clone()).collect();
            let obs = tracker(&truth, &qs, seed + 300 + t)?;
            let r = identify_robot(nominal, &obs, &RobotIdentificationOptions::default())
                .map_err(|e| e.to_string())?;
            *acc += errors(|q| tcp(&r.robot, q), &truth, &fresh)?.0 / trials as f64;
        }
    }
    Ok((o1, random))
}

/// Runs the identification study.
pub(crate) fn run(options: &ReproduceOptions) -> Result<Section, String> {
    let nominal = nominal()?;
    let trials = options
        .trials
        .unwrap_or(if options.quick { 3 } else { 20 })
        .clamp(1, 50) as u64;
    let measurements = 60;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## Kinematic identification: D-H against the complete model\n"
    );
    let _ = writeln!(
        md,
        "rotcal6 in a laser tracker's frame with an off-axis 100 mm tool. The arm as built has every joint placement \
         off by up to 0.5 mm and 0.5 mrad in each of its six degrees of freedom (so axes 2 and 3 are no longer \
         parallel), the base by 3 mm / 3 mrad and the tool by 0.5 mm / 1 mrad. {measurements} random configurations \
         measured with {:.0} µm tracker noise per coordinate; errors are TCP position errors on 200 fresh \
         configurations, mean over {trials} seeded arms (µm).\n",
        SIGMA * 1e6
    );
    let mut sums = [[0.0; 2]; 3];
    let mut first = None;
    for t in 0..trials {
        let (e, fit) = trial(&nominal, options.seed * 1000 + 10 * t, measurements)?;
        for (s, (rms, max)) in sums.iter_mut().zip(e) {
            s[0] += rms / trials as f64;
            s[1] += max / trials as f64;
        }
        if first.is_none() {
            first = Some(fit);
        }
    }
    let _ = writeln!(md, "| model | validation RMS / µm | validation max / µm |");
    let _ = writeln!(md, "|---|---|---|");
    for (name, s) in [
        "nominal (before)",
        "modified D-H, identified",
        "complete model, identified",
    ]
    .iter()
    .zip(&sums)
    {
        let _ = writeln!(md, "| {name} | {:.1} | {:.1} |", s[0] * 1e6, s[1] * 1e6);
    }
    let _ = writeln!(
        md,
        "\nThe tracker noise itself is {:.1} µm RMS per point (σ√3).\n",
        SIGMA * 3f64.sqrt() * 1e6
    );
    let fit = first.ok_or("no identification trial ran")?;
    let id = &fit.identifiability;
    let _ = writeln!(
        md,
        "First arm: rank {} of {} parameters, condition number {:.0}, {} iterations ({}), whitened residual {:.2} × \
         the stated noise, warnings: {}. Identified parameters (increments of each placement in its own frame; \
         rz of a joint is its offset):\n",
        id.rank,
        id.rank + id.fixed.len(),
        id.condition_number,
        fit.iterations,
        fit.stop_reason,
        fit.noise_ratio.unwrap_or(f64::NAN),
        if fit.warnings.is_empty() { "none".to_string() } else { fit.warnings.iter().map(ToString::to_string).collect::<Vec<_>>().join("; ") }
    );
    let _ = writeln!(md, "| parameter | value | σ |");
    let _ = writeln!(md, "|---|---|---|");
    let mut params = Vec::new();
    for ((p, v), s) in id.estimated.iter().zip(&fit.values).zip(&fit.std) {
        let label = p.label(&fit.robot);
        let rotation = label.ends_with(" rx") || label.ends_with(" ry") || label.ends_with(" rz");
        let (unit, scale) = if rotation {
            ("µrad", 1e6)
        } else {
            ("µm", 1e6)
        };
        let _ = writeln!(
            md,
            "| {label} | {:.1} {unit} | {:.2} {unit} |",
            v * scale,
            s * scale
        );
        params.push(json!({"parameter": label, "value": v, "std": s}));
    }
    let selection_trials = if options.quick { 2 } else { 6 };
    let (o1, random) = pose_selection(&nominal, selection_trials, options.seed * 1000 + 7)?;
    let _ = writeln!(
        md,
        "\nPose selection: 20 configurations chosen by the observability index O1 out of 400 candidates give \
         {:.1} µm validation RMS, 20 random ones {:.1} µm (mean over {selection_trials} seeded arms).\n",
        o1 * 1e6,
        random * 1e6
    );
    Ok(Section {
        name: "identification",
        markdown: md,
        json: json!({
            "trials": trials, "measurements": measurements, "noise_m": SIGMA,
            "validation_rms_m": {"nominal": sums[0][0], "dh": sums[1][0], "complete": sums[2][0]},
            "validation_max_m": {"nominal": sums[0][1], "dh": sums[1][1], "complete": sums[2][1]},
            "first": {"rank": id.rank, "condition_number": id.condition_number, "iterations": fit.iterations,
                      "converged": fit.converged, "parameters": params},
            "pose_selection": {"o1_rms_m": o1, "random_rms_m": random, "trials": selection_trials},
        }),
    })
}
