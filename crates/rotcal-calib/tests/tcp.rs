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
    // covariance σ² (AᵀA)⁻¹ is exact; the σ estimated from the residuals (3n − 6 degrees of
    // freedom) must match the spread of the estimates over many trials.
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
        // The raw σ̂ √((AᵀA)⁻¹)ₖₖ, without the Student-t coverage factor.
        reported += r.tool_offset_std / (r.coverage_factor * trials as f64);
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

/// Flange poses measured with robot noise: `σ_t` per axis on the position, `σ_r` per axis on
/// the orientation (about the flange origin).
fn noisy(poses: &[Isometry3<f64>], g: &mut Gaussian, sr: f64, st: f64) -> Vec<Isometry3<f64>> {
    poses
        .iter()
        .map(|p| {
            let d = Vector3::new(g.sample(), g.sample(), g.sample());
            let w = Vector3::new(g.sample(), g.sample(), g.sample());
            Isometry3::from_parts(
                Translation3::from(p.translation.vector + d * st),
                p.rotation * UnitQuaternion::from_scaled_axis(w * sr),
            )
        })
        .collect()
}

#[test]
fn pivot_sigma_covers_three_sigma_over_a_thousand_trials() {
    // 1,000 seeded trials: a quarter of them the weak case of issue 15 (4 poses, 15° tilts,
    // 6 degrees of freedom), the rest 4-12 poses with tilts up to 15-60°; robot noise 50 µm
    // per axis and 0.006° per axis (12 µm at the 120 mm tool). Every component of the tool
    // offset and of the pivot point must fall within ±3σ in about 99.73 % of the cases.
    let tool = Vector3::new(0.004, -0.006, 0.12);
    let point = Point3::new(0.5, 0.05, 0.3);
    let (sr, st) = (1e-4, 5e-5);
    let mut g = Gaussian::new(31);
    let mut rng = ChaCha8Rng::seed_from_u64(32);
    let (mut inside, mut total) = (0usize, 0usize);
    let (mut weak_inside, mut weak_raw_inside, mut weak_total) = (0usize, 0usize, 0usize);
    for trial in 0..1000u64 {
        let weak = trial % 4 == 0;
        let (n, max_angle) = if weak {
            (4, 15f64.to_radians())
        } else {
            (
                rng.random_range(4..=12),
                rng.random_range(15.0..60.0f64).to_radians(),
            )
        };
        let poses = noisy(
            &pivot_poses(tool, point, n, max_angle, 1000 + trial),
            &mut g,
            sr,
            st,
        );
        let r = pivot_calibration(&poses, &PivotOptions::default()).unwrap();
        assert_eq!(r.dof, 3 * n - 6);
        let errors = [
            (r.tool_offset - tool, r.tool_offset_std),
            (r.pivot_point - point, r.pivot_point_std),
        ];
        for (e, s) in errors {
            for k in 0..3 {
                let ok = e[k].abs() <= 3.0 * s[k];
                inside += ok as usize;
                total += 1;
                if weak {
                    weak_inside += ok as usize;
                    weak_raw_inside += (e[k].abs() <= 3.0 * s[k] / r.coverage_factor) as usize;
                    weak_total += 1;
                }
            }
        }
        if weak {
            assert!(r
                .warnings
                .iter()
                .any(|w| matches!(w, PivotWarning::FewPoses { poses: 4 })));
        }
    }
    let coverage = inside as f64 / total as f64;
    let weak = weak_inside as f64 / weak_total as f64;
    let weak_raw = weak_raw_inside as f64 / weak_total as f64;
    eprintln!(
        "3σ coverage {coverage:.4}; 4 poses at 15°: {weak:.4} (without the t factor {weak_raw:.4})"
    );
    assert!((0.994..=0.9995).contains(&coverage), "coverage {coverage}");
    assert!(weak >= 0.99, "4-pose coverage {weak}");
    // Without the factor the 6-dof σ̂ is too small about one time in forty (Student t).
    assert!(weak_raw < weak, "{weak_raw} vs {weak}");
}

#[test]
fn pivot_spread_counts_tool_tilt_not_spin() {
    let tool = Vector3::new(0.0, 0.0, 0.15);
    let point = Point3::new(0.5, 0.0, 0.3);
    // Large spins about the tool axis (z of the flange), small tilts: the whole rotations
    // spread by more than 90°, the tool axis by about 12°.
    let poses_with = |tilt: f64| -> Vec<Isometry3<f64>> {
        (0..8)
            .map(|k| {
                let a = k as f64 * std::f64::consts::FRAC_PI_4;
                let tilt_axis = Vector3::new(a.cos(), a.sin(), 0.0);
                let r = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
                    * UnitQuaternion::from_scaled_axis(tilt_axis * tilt * (1.0 + 0.1 * k as f64))
                    * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.4 * k as f64);
                Isometry3::from_parts(Translation3::from(point.coords - r * tool), r)
            })
            .collect()
    };
    let r = pivot_calibration(&poses_with(4f64.to_radians()), &PivotOptions::default()).unwrap();
    assert!((r.tool_offset - tool).norm() < 1e-10);
    assert!(
        r.rotation_spread < 20f64.to_radians() && r.rotation_spread > 5f64.to_radians(),
        "{}",
        r.rotation_spread.to_degrees()
    );
    assert!(r.is_weak());
    assert!(r
        .warnings
        .iter()
        .any(|w| matches!(w, PivotWarning::SmallRotationSpread { .. })));
    let text = r.warnings[0].to_string();
    assert!(text.contains("tilt"), "{text}");
    // Under 5° of tilt the spins do not rescue it: an error naming the tilt.
    let e =
        pivot_calibration(&poses_with(0.8f64.to_radians()), &PivotOptions::default()).unwrap_err();
    assert!(e.to_string().contains("tool-axis tilt"), "{e}");
    // Eight poses with a good tilt: no warning at all.
    let good = pivot_poses(tool, point, 8, 0.8, 40);
    let r = pivot_calibration(&good, &PivotOptions::default()).unwrap();
    assert!(!r.is_weak(), "{:?}", r.warnings);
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

#[test]
fn a_large_pivot_set_is_solved_and_its_spread_found_without_all_pairs() {
    // 30,000 poses (the 109 s case): the spreads come from O(N) sweeps above
    // EXACT_SPREAD_POSES. The tilt of the tool axis spans up to 2 x 0.6 rad about the pivot.
    let tool = Vector3::new(0.0, 0.0, 0.12);
    let point = Point3::new(0.5, 0.0, 0.3);
    let poses = pivot_poses(tool, point, 30_000, 0.6, 9);
    assert!(poses.len() > rotcal_calib::tcp::EXACT_SPREAD_POSES);
    let r = pivot_calibration(&poses, &PivotOptions::default()).unwrap();
    assert!((r.tool_offset - tool).norm() < 1e-10);
    // No pair is more than 1.2 rad apart; the sweep finds at least half of the spread
    // present in the first EXACT_SPREAD_POSES poses (exact there) and usually all of it.
    let head = pivot_calibration(
        &poses[..rotcal_calib::tcp::EXACT_SPREAD_POSES],
        &PivotOptions::default(),
    )
    .unwrap();
    assert!(r.rotation_spread <= 1.2 + 1e-9, "{}", r.rotation_spread);
    assert!(
        r.rotation_spread >= 0.95 * head.rotation_spread,
        "{} vs {}",
        r.rotation_spread,
        head.rotation_spread
    );
}

#[test]
fn pivot_residuals_far_above_the_stated_noise_are_flagged() {
    let tool = Vector3::new(0.0, 0.0, 0.12);
    let point = Point3::new(0.5, 0.0, 0.3);
    let mut poses = pivot_poses(tool, point, 10, 0.8, 21);
    let large = |r: &rotcal_calib::tcp::PivotResult| {
        r.warnings
            .iter()
            .any(|w| matches!(w, PivotWarning::LargeResidual { .. }))
    };
    // One point touched: no residual warning.
    let r = pivot_calibration(&poses, &PivotOptions::default()).unwrap();
    assert!(!large(&r), "{:?}", r.warnings);
    // Every other pose touches a point 3 cm away: the residual sigma (~1 cm) is far above
    // the 0.5 mm stated by default, and the warning says so.
    for p in poses.iter_mut().skip(1).step_by(2) {
        p.translation.vector += Vector3::new(0.03, -0.01, 0.02);
    }
    let r = pivot_calibration(&poses, &PivotOptions::default()).unwrap();
    assert!(large(&r) && r.is_weak(), "{:?}", r.warnings);
    assert!(r
        .warnings
        .iter()
        .any(|w| w.to_string().contains("do not all touch one point")));
    // Stated as 1 cm noise, the same residuals are within it.
    let loose = PivotOptions {
        noise: 0.01,
        ..PivotOptions::default()
    };
    assert!(!large(&pivot_calibration(&poses, &loose).unwrap()));
    // A stated noise must be finite and positive.
    for noise in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        let bad = PivotOptions {
            noise,
            ..PivotOptions::default()
        };
        assert!(matches!(
            pivot_calibration(&poses, &bad),
            Err(CalibError::InvalidArgument(_))
        ));
    }
}
