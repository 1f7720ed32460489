//! Kinematic identification on rotcal6: the identifiability report and recovery of random
//! D-H errors from simulated laser-tracker measurements.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_calib::identification::{
    identifiability, identify, IdentificationOptions, Measurement, Parameter,
};
use rotcal_calib::mdh::MdhArm;
use rotcal_calib::CalibError;
use rotcal_core::robots::{rotcal6, rotcal6_table};
use rotcal_core::simulation::Gaussian;

/// rotcal6 with a 100 mm tool, as the nominal model.
fn nominal() -> MdhArm {
    let mut arm = MdhArm::from_table(&rotcal6_table()).unwrap();
    arm.tool = Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.1), UnitQuaternion::identity());
    arm
}

fn configurations(n: usize, seed: u64) -> Vec<Vec<f64>> {
    let robot = rotcal6();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| robot.random_configuration(&mut rng))
        .collect()
}

#[test]
fn identifiability_names_the_merged_parameters() {
    let arm = nominal();
    let qs = configurations(50, 1);
    let refs: Vec<&[f64]> = qs.iter().map(|q| q.as_slice()).collect();
    let rep = identifiability(&arm, &refs, 1e-6).unwrap();
    let merged = |p: Parameter| {
        rep.fixed
            .iter()
            .find(|f| f.parameter == p)
            .map(|f| f.merges_with.clone())
            .unwrap_or_else(|| panic!("{p} is not fixed: {:?}", rep.fixed))
    };
    // Derived from the geometry (module docs): d6 slides the TCP along z6 like the tool z
    // offset; d1 and theta1 move / turn the arm like the base (z0 = z1); d3 moves along the
    // same line as d2 (axes 2 and 3 parallel).
    assert_eq!(merged(Parameter::D(5)), vec![Parameter::Tool(2)]);
    assert_eq!(merged(Parameter::D(0)), vec![Parameter::BaseTranslation(2)]);
    assert_eq!(
        merged(Parameter::Theta(0)),
        vec![Parameter::BaseRotation(2)]
    );
    assert_eq!(merged(Parameter::D(2)), vec![Parameter::D(1)]);
    assert_eq!(merged(Parameter::A(0)), vec![Parameter::BaseTranslation(0)]);
    assert_eq!(
        merged(Parameter::Alpha(0)),
        vec![Parameter::BaseRotation(0)]
    );
    // The TCP sits on axis 6 (tool offset along z6): theta6 does not move it, and with
    // p − o5 = L z6 = L y5, a5 (along x5) acts like theta5 (z5 × L y5 = −L x5) and alpha5
    // (x5 × L y5 = L z5) like d5.
    assert!(merged(Parameter::Theta(5)).is_empty());
    assert_eq!(merged(Parameter::A(5)), vec![Parameter::Theta(4)]);
    assert_eq!(merged(Parameter::Alpha(5)), vec![Parameter::D(4)]);
    // 33 parameters, nine dependencies.
    assert_eq!(rep.rank, 24, "{:?}", rep.fixed);
    assert_eq!(rep.estimated.len() + rep.fixed.len(), 33);
    assert!(
        rep.condition_number > 1.0 && rep.condition_number < 1e4,
        "{}",
        rep.condition_number
    );
}

#[test]
fn random_dh_errors_are_recovered() {
    let nominal = nominal();
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut truth = nominal.clone();
    for r in truth.rows.iter_mut() {
        r.a += rng.random_range(-5e-4..5e-4);
        r.d += rng.random_range(-5e-4..5e-4);
        r.alpha += rng.random_range(-1e-3..1e-3);
        r.theta_offset += rng.random_range(-1e-3..1e-3);
    }
    truth.base = Isometry3::from_parts(
        Translation3::new(3e-3, -2e-3, 1e-3),
        UnitQuaternion::from_scaled_axis(Vector3::new(2e-3, -1e-3, 4e-3)),
    );
    truth.tool.translation.vector += Vector3::new(3e-4, -2e-4, 1.5e-3);

    let sigma = 20e-6; // tracker noise per coordinate
    let mut g = Gaussian::new(5);
    let measurements: Vec<_> = configurations(50, 2)
        .into_iter()
        .map(|q| {
            let p = truth.tcp(&q).unwrap().translation.vector;
            let noise = Vector3::new(g.sample(), g.sample(), g.sample()) * sigma;
            Measurement {
                position: Point3::from(p + noise),
                q,
            }
        })
        .collect();
    let r = identify(&nominal, &measurements, &IdentificationOptions::default()).unwrap();
    assert!(
        r.rms_before > 1e-3,
        "the errors must matter: {}",
        r.rms_before
    );
    // Residual RMS of a least-squares fit: σ √((3M − P) / 3M).
    let p = r.identifiability.estimated.len() as f64;
    let expected = sigma * ((150.0 - p) / 150.0).sqrt();
    assert!(
        (r.rms_after / expected - 1.0).abs() < 0.25,
        "rms {} vs {}",
        r.rms_after,
        expected
    );

    // Prediction on fresh configurations: the fitted model's error is the noise propagated
    // through P parameters, about σ √(P / 3M) ≈ 8 µm — well below σ.
    let fresh = configurations(200, 3);
    let err: f64 = fresh
        .iter()
        .map(|q| {
            let a = r.arm.tcp(q).unwrap().translation.vector;
            let b = truth.tcp(q).unwrap().translation.vector;
            (a - b).norm_squared() / 3.0
        })
        .sum::<f64>()
        / fresh.len() as f64;
    let err = err.sqrt();
    let bound = 1.5 * sigma * (p / 150.0).sqrt();
    assert!(err < bound, "prediction error {err:e} vs bound {bound:e}");
    // Identifiable parameters that merge with nothing come back individually (a2, alpha3).
    for (k, est) in [(2usize, r.arm.rows[2].a), (3, r.arm.rows[3].alpha)] {
        let true_v = if k == 2 {
            truth.rows[2].a
        } else {
            truth.rows[3].alpha
        };
        let idx = r
            .identifiability
            .estimated
            .iter()
            .position(|p| {
                *p == if k == 2 {
                    Parameter::A(2)
                } else {
                    Parameter::Alpha(3)
                }
            })
            .unwrap();
        assert!(
            (est - true_v).abs() < 4.0 * r.std[idx],
            "row {k}: {est} vs {true_v}"
        );
    }
}

#[test]
fn bad_measurements_are_errors() {
    let arm = nominal();
    let q = vec![0.0; 6];
    let few = vec![
        Measurement {
            q: q.clone(),
            position: Point3::origin()
        };
        5
    ];
    assert!(matches!(
        identify(&arm, &few, &IdentificationOptions::default()),
        Err(CalibError::TooFew { .. })
    ));
    let bad = vec![Measurement {
        q: vec![0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0],
        position: Point3::origin(),
    }];
    assert!(matches!(
        identify(&arm, &bad, &IdentificationOptions::default()),
        Err(CalibError::NonFinite { .. })
    ));
    let short = vec![Measurement {
        q: vec![0.0; 5],
        position: Point3::origin(),
    }];
    assert!(matches!(
        identify(&arm, &short, &IdentificationOptions::default()),
        Err(CalibError::WrongLength { .. })
    ));
}

#[test]
fn degenerate_data_and_settings_are_reported() {
    let nominal = nominal();
    let centre = [0.1, -0.2, 0.3, 0.1, 0.4, -0.3];
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let tiny: Vec<Measurement> = (0..40)
        .map(|_| {
            let q: Vec<f64> = centre
                .iter()
                .map(|c| c + rng.random_range(-5e-4..5e-4))
                .collect();
            Measurement {
                position: Point3::from(nominal.tcp(&q).unwrap().translation.vector),
                q,
            }
        })
        .collect();
    let r = identify(&nominal, &tiny, &IdentificationOptions::default()).unwrap();
    let low = r
        .warnings
        .iter()
        .filter(|w| w.name() == "joint_coverage")
        .count();
    assert_eq!(low, 6, "{:?}", r.warnings);
    // Millimetres, rank tolerances outside (0, 1), and no iterations.
    let good: Vec<Measurement> = configurations(30, 9)
        .into_iter()
        .map(|q| Measurement {
            position: Point3::from(nominal.tcp(&q).unwrap().translation.vector * 1000.0),
            q,
        })
        .collect();
    let e = identify(&nominal, &good, &IdentificationOptions::default()).unwrap_err();
    assert!(e.to_string().contains("millimetres"), "{e}");
    let metres: Vec<Measurement> = good
        .iter()
        .map(|m| Measurement {
            position: Point3::from(m.position.coords / 1000.0),
            q: m.q.clone(),
        })
        .collect();
    for t in [0.0, 1.0, 2.0, -1.0, f64::NAN] {
        let o = IdentificationOptions {
            rank_tolerance: t,
            ..Default::default()
        };
        assert!(matches!(
            identify(&nominal, &metres, &o),
            Err(CalibError::InvalidArgument(_))
        ));
        let refs: Vec<&[f64]> = metres.iter().map(|m| m.q.as_slice()).collect();
        assert!(identifiability(&nominal, &refs, t).is_err());
    }
    let o = IdentificationOptions {
        max_iterations: 0,
        ..Default::default()
    };
    let r = identify(&nominal, &metres, &o).unwrap();
    assert!(!r.converged && r.iterations == 0 && r.arm == nominal);
    let r = identify(&nominal, &metres, &IdentificationOptions::default()).unwrap();
    // rotcal6's axes 2 and 3 are parallel: the only warning of good data, by name.
    assert!(r.converged, "{:?}", r.stop_reason);
    let names: Vec<&str> = r.warnings.iter().map(|w| w.name()).collect();
    assert_eq!(names, ["parallel_axes"], "{:?}", r.warnings);
    assert!(r.warnings[0].to_string().contains("joints 2 and 3"));
}
