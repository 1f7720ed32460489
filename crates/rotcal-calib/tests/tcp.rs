//! Tool calibration: the parameterised MDH model against rotcal-core, the corrected closed
//! form for d6 on rotcal6, pivot calibration (exact, noisy, degenerate) and the improved
//! nine-point method under a tool-length error.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_calib::improved_nine_point::{simulate_tool_error, ToolErrorConfig};
use rotcal_calib::mdh::MdhArm;
use rotcal_calib::tcp::{d6_closed_form, pivot_calibration, D6Touch, PivotOptions, PivotWarning};
use rotcal_calib::CalibError;
use rotcal_core::robots::{rotcal6, rotcal6_table};
use rotcal_core::simulation::Gaussian;

#[test]
fn mdh_arm_matches_the_core_model() {
    let robot = rotcal6();
    let arm = MdhArm::from_table(&rotcal6_table()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..50 {
        let q = robot.random_configuration(&mut rng);
        let a = arm.tcp(&q).unwrap();
        let b = robot.fk(&q).unwrap();
        let (dp, dr) = rotcal_core::math::pose_distance(&a, &b);
        assert!(dp < 1e-12 && dr < 1e-12, "{dp:e} {dr:e}");
    }
    assert!(arm.tcp(&[0.0; 5]).is_err());
}

/// rotcal6 with its sixth axis `extra` metres longer than nominal.
fn long_arm(extra: f64) -> MdhArm {
    let mut arm = MdhArm::from_table(&rotcal6_table()).unwrap();
    arm.rows[5].d += extra;
    arm
}

#[test]
fn corrected_equation_35_recovers_d6_on_rotcal6() {
    let truth = long_arm(0.002); // d6 = 0.082 m
    let nominal = MdhArm::from_table(&rotcal6_table()).unwrap();
    let robot = rotcal6();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let mut touches = Vec::new();
    while touches.len() < 6 {
        let q = robot.random_configuration(&mut rng);
        if q[3].abs() < 0.3 || q[4].abs() < 0.3 {
            continue; // keep the tool axis well out of the arm plane
        }
        let tip = truth.flange_point(&q, &Point3::origin()).unwrap();
        touches.push(D6Touch { q, tip });
    }
    let est = d6_closed_form(&nominal, &touches).unwrap();
    assert!((est.d6 - 0.082).abs() < 1e-12, "d6 = {}", est.d6);
    assert!(est.residuals.iter().all(|r| r.abs() < 1e-12));

    // The printed eq. (35), with the denominator a_y c1 + a_x s1, misses d6 on the same data.
    let mut worst: f64 = 0.0;
    for t in &touches {
        let f = nominal.flange(&t.q).unwrap();
        let a = f.rotation * Vector3::z();
        let (s1, c1) = t.q[0].sin_cos();
        let printed = (t.tip.y * c1 - t.tip.x * s1) / (a.y * c1 + a.x * s1);
        worst = worst.max((printed - 0.082).abs());
    }
    assert!(worst > 1e-3, "the printed form happens to agree ({worst})");
}

#[test]
fn closed_form_d6_refuses_what_it_cannot_see() {
    let arm = long_arm(0.0);
    // q4 = 0 keeps the tool axis in the arm plane: the denominator vanishes.
    let touches: Vec<_> = [0.2, -0.4, 0.7]
        .iter()
        .map(|&q1| {
            let q = vec![q1, 0.3, -0.2, 0.0, 0.5, 1.0];
            let tip = arm.flange_point(&q, &Point3::origin()).unwrap();
            D6Touch { q, tip }
        })
        .collect();
    assert!(matches!(
        d6_closed_form(&arm, &touches),
        Err(CalibError::Degenerate { .. })
    ));
    assert!(matches!(
        d6_closed_form(&arm, &[]),
        Err(CalibError::TooFew { .. })
    ));
    let mut other = arm.clone();
    other.rows[2].alpha = 0.1;
    let e = d6_closed_form(&other, &touches).unwrap_err();
    assert!(e.to_string().contains("alpha2"), "{e}");
}

fn pivot_poses(
    tool: Vector3<f64>,
    point: Point3<f64>,
    n: usize,
    max_angle: f64,
    seed: u64,
) -> Vec<Isometry3<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let axis = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
            .normalize();
            let r = UnitQuaternion::from_scaled_axis(axis * rng.random_range(0.3..1.0) * max_angle)
                * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
            // Flange position so that the tool tip sits on the point.
            Isometry3::from_parts(Translation3::from(point.coords - r * tool), r)
        })
        .collect()
}

#[test]
fn pivot_calibration_is_exact_on_exact_data() {
    let tool = Vector3::new(0.012, -0.021, 0.153);
    let point = Point3::new(0.52, 0.11, 0.21);
    let poses = pivot_poses(tool, point, 10, 0.6, 1);
    let r = pivot_calibration(&poses, &PivotOptions::default()).unwrap();
    assert!((r.tool_offset - tool).norm() < 1e-12);
    assert!((r.pivot_point - point).norm() < 1e-12);
    assert!(r.rms < 1e-12 && r.tool_offset_std.max() < 1e-10);
    assert!(r.condition_number >= 1.0 && r.condition_number < 100.0);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}

#[test]
fn pivot_standard_deviations_match_monte_carlo() {
    // Noise on the flange positions only: the model is linear in the unknowns, so the
    // covariance σ² (AᵀA)⁻¹ is exact; the reported σ (estimated from the residuals) must match
    // the spread of the estimates over many trials.
    let tool = Vector3::new(0.0, 0.0, 0.12);
    let point = Point3::new(0.5, 0.0, 0.3);
    let base = pivot_poses(tool, point, 10, 0.7, 2);
    let sigma = 1e-4;
    let mut g = Gaussian::new(3);
    let trials = 400;
    let (mut sum, mut sum2) = (Vector3::zeros(), Vector3::zeros());
    let mut reported = Vector3::zeros();
    for _ in 0..trials {
        let noisy: Vec<_> = base
            .iter()
            .map(|p| {
                let mut p = *p;
                p.translation.vector += Vector3::new(g.sample(), g.sample(), g.sample()) * sigma;
                p
            })
            .collect();
        let r = pivot_calibration(&noisy, &PivotOptions::default()).unwrap();
        let e = r.tool_offset - tool;
        sum += e;
        sum2 += e.component_mul(&e);
        reported += r.tool_offset_std / trials as f64;
    }
    let mean = sum / trials as f64;
    let empirical = (sum2 / trials as f64 - mean.component_mul(&mean)).map(f64::sqrt);
    for k in 0..3 {
        let ratio = reported[k] / empirical[k];
        assert!(
            (0.85..1.15).contains(&ratio),
            "axis {k}: reported/empirical {ratio}"
        );
        assert!(mean[k].abs() < 4.0 * empirical[k] / (trials as f64).sqrt());
    }
}

#[test]
fn pivot_calibration_rejects_degenerate_poses() {
    let tool = Vector3::new(0.0, 0.0, 0.1);
    let point = Point3::new(0.5, 0.0, 0.3);
    let poses = pivot_poses(tool, point, 6, 0.6, 4);
    assert!(matches!(
        pivot_calibration(&poses[..3], &PivotOptions::default()),
        Err(CalibError::TooFew { needed: 4, .. })
    ));
    // Nearly identical orientations.
    let similar = pivot_poses(tool, point, 6, 0.02, 5);
    let e = pivot_calibration(&similar, &PivotOptions::default()).unwrap_err();
    assert!(e.to_string().contains("too similar"), "{e}");
    // A spread between the two thresholds: a fit with a warning.
    let modest = pivot_poses(tool, point, 8, 0.2, 6);
    let r = pivot_calibration(&modest, &PivotOptions::default()).unwrap();
    assert!(r
        .warnings
        .iter()
        .any(|w| matches!(w, PivotWarning::SmallRotationSpread { .. })));
    // All rotations about one axis: the offset along it cannot be seen.
    let axis = Vector3::new(0.3, 0.2, 0.9).normalize();
    let one_axis: Vec<_> = (0..6)
        .map(|k| {
            let r = UnitQuaternion::from_scaled_axis(axis * 0.3 * k as f64);
            Isometry3::from_parts(Translation3::from(point.coords - r * tool), r)
        })
        .collect();
    let e = pivot_calibration(&one_axis, &PivotOptions::default()).unwrap_err();
    assert!(e.to_string().contains("one axis"), "{e}");
    let mut nan = poses.clone();
    nan[2].translation.vector.x = f64::NAN;
    assert!(matches!(
        pivot_calibration(&nan, &PivotOptions::default()),
        Err(CalibError::NonFinite { index: 2, .. })
    ));
}

#[test]
fn improved_nine_point_recovers_a_tool_length_error() {
    let robot = rotcal6();
    let config = ToolErrorConfig::default();
    let r = simulate_tool_error(&robot, &config).unwrap();
    // The 2 mm error at 20° tilt shifts each reported point by 2 sin 20° = 0.68 mm in a
    // direction that turns from touch to touch: the plain map keeps a good part of it.
    let shift = 2e-3 * config.tilt.sin();
    assert!(r.plain_error.rms > 0.3 * shift, "plain {:?}", r.plain_error);
    // Noise floor: 0.1 px at 0.41 mm/px and 0.001° joint noise give about 0.04 mm per point;
    // the improved map must be close to it and far better than the plain one.
    assert!(
        r.improved_error.rms < 0.08e-3,
        "improved {:?}",
        r.improved_error
    );
    assert!(r.improved_error.rms < 0.2 * r.plain_error.rms);
    let true_tool = config.nominal_tool + config.tool_error;
    assert!(
        (r.pivot.tool_offset - true_tool).norm() < 0.1e-3,
        "{:?}",
        r.pivot.tool_offset
    );
    eprintln!(
        "plain {:.4} mm rms, improved {:.4} mm rms, tool {:?}",
        r.plain_error.rms * 1e3,
        r.improved_error.rms * 1e3,
        r.pivot.tool_offset
    );
}
