//! Hand–eye calibration on synthetic data with known X: exact recovery, seeded noise trials
//! and degenerate input.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_calib::hand_eye::{
    calibrate, motions, refine, solve_closed_form, Method, RefineOptions, Setup,
};
use rotcal_calib::CalibError;
use rotcal_core::math::pose_distance;
use rotcal_core::simulation::Gaussian;

const METHODS: [Method; 3] = [Method::TsaiLenz, Method::ParkMartin, Method::Daniilidis];

fn iso(t: [f64; 3], axis_angle: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(t[0], t[1], t[2]),
        UnitQuaternion::from_scaled_axis(Vector3::from(axis_angle)),
    )
}

/// A camera 80 mm off the flange, tilted; the target 0.6 m in front of the base.
fn truth(setup: Setup) -> (Isometry3<f64>, Isometry3<f64>) {
    match setup {
        Setup::EyeInHand => (
            iso([0.03, -0.05, 0.08], [0.2, -0.3, 1.4]),
            iso([0.6, 0.1, 0.05], [0.1, 3.0, 0.2]),
        ),
        Setup::EyeToHand => (
            iso([1.2, 0.3, 1.1], [2.2, 0.4, -0.3]),
            iso([0.0, 0.02, 0.12], [0.3, 0.1, -0.5]),
        ),
    }
}

/// `n` robot poses with rotations up to ±40° about random axes, and the target poses the
/// camera sees exactly: `C = X⁻¹ H⁻¹ T` with `H = G` or `G⁻¹`.
fn scene(setup: Setup, n: usize, seed: u64) -> (Vec<Isometry3<f64>>, Vec<Isometry3<f64>>) {
    let (x, t) = truth(setup);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut g = Vec::new();
    let mut c = Vec::new();
    for _ in 0..n {
        let axis = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        )
        .normalize();
        let r = UnitQuaternion::from_scaled_axis(axis * rng.random_range(-0.7..0.7))
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        let p = Vector3::new(
            0.5 + rng.random_range(-0.2..0.2),
            rng.random_range(-0.2..0.2),
            0.45 + rng.random_range(-0.1..0.1),
        );
        let gi = Isometry3::from_parts(Translation3::from(p), r);
        let h = match setup {
            Setup::EyeInHand => gi,
            Setup::EyeToHand => gi.inverse(),
        };
        c.push(x.inverse() * h.inverse() * t);
        g.push(gi);
    }
    (g, c)
}

#[test]
fn noise_free_data_recover_x_exactly() {
    for setup in [Setup::EyeInHand, Setup::EyeToHand] {
        let (x, _) = truth(setup);
        let (g, c) = scene(setup, 10, 1);
        for method in METHODS {
            for refine in [None, Some(&RefineOptions::default())] {
                let r = calibrate(&g, &c, setup, method, refine).unwrap();
                let (dp, dr) = pose_distance(&r.x, &x);
                assert!(
                    dp < 1e-9 && dr < 1e-9,
                    "{setup:?} {method:?} {refine:?}: {dp:e} m {dr:e} rad"
                );
                assert!(r.translation_rms < 1e-9 && r.rotation_rms < 1e-9);
            }
        }
    }
}

#[test]
fn three_poses_suffice() {
    let setup = Setup::EyeInHand;
    let (x, _) = truth(setup);
    let (g, c) = scene(setup, 3, 2);
    let m = motions(&g, &c, setup).unwrap();
    assert_eq!(m.len(), 3);
    for method in METHODS {
        let est = solve_closed_form(&m, method).unwrap();
        let (dp, dr) = pose_distance(&est, &x);
        assert!(dp < 1e-9 && dr < 1e-9, "{method:?}: {dp:e} {dr:e}");
    }
}

/// Perturbs a pose on the right by Gaussian rotation (per axis, rad) and translation (m).
fn perturb(p: &Isometry3<f64>, g: &mut Gaussian, sr: f64, st: f64) -> Isometry3<f64> {
    let n = iso(
        [g.sample() * st, g.sample() * st, g.sample() * st],
        [g.sample() * sr, g.sample() * sr, g.sample() * sr],
    );
    p * n
}

#[test]
fn noisy_trials_stay_within_bounds_and_refinement_helps() {
    // 100 trials, 15 poses, target-pose noise 0.1° and 0.5 mm per axis. First-order bound:
    // a motion's rotation axis is off by about √2 σ_θ / (2 sin(θ/2)) with σ_θ = √3 · 0.1° the
    // per-pose angle noise and θ ≈ 0.6 rad a typical motion here, i.e. ≈ 0.007 rad; the 14
    // independent motions average that to ≈ 0.002 rad. Allowing a factor two: mean rotation
    // error below 0.004 rad. The translation then inherits that error times the camera-side
    // motion translations: ≈ 0.5 m eye-in-hand (camera near the target), ≈ 1.2 m eye-to-hand
    // (camera about a metre from the gripper): below 2 mm and 5 mm.
    let rot_bound = 0.004;
    let (sr, st) = (0.1f64.to_radians(), 0.5e-3);
    let options = RefineOptions {
        rotation_sigma: sr,
        translation_sigma: st,
        ..RefineOptions::default()
    };
    let mut g = Gaussian::new(77);
    for setup in [Setup::EyeInHand, Setup::EyeToHand] {
        let (x, _) = truth(setup);
        let trans_bound = match setup {
            Setup::EyeInHand => 2e-3,
            Setup::EyeToHand => 5e-3,
        };
        let trials = 100;
        let mut mean = [[0.0; 2]; 4];
        for trial in 0..trials {
            let (robot, cam) = scene(setup, 15, 100 + trial);
            let cam: Vec<_> = cam.iter().map(|c| perturb(c, &mut g, sr, st)).collect();
            let m = motions(&robot, &cam, setup).unwrap();
            let mut best_closed = None;
            for (k, method) in METHODS.iter().enumerate() {
                let est = solve_closed_form(&m, *method).unwrap();
                let (dp, dr) = pose_distance(&est, &x);
                mean[k][0] += dp / trials as f64;
                mean[k][1] += dr / trials as f64;
                if k == 0 {
                    best_closed = Some(est);
                }
            }
            let r = refine(&robot, &cam, setup, &best_closed.unwrap(), &options).unwrap();
            let (dp, dr) = pose_distance(&r.x, &x);
            mean[3][0] += dp / trials as f64;
            mean[3][1] += dr / trials as f64;
        }
        eprintln!("{setup:?}: mean errors (m, rad) tsai/park/dani/refined {mean:?}");
        for (k, [dp, dr]) in mean.iter().enumerate() {
            assert!(
                *dp < trans_bound && *dr < rot_bound,
                "{setup:?} method {k}: {dp} m, {dr} rad"
            );
        }
        for k in 0..3 {
            assert!(
                mean[3][0] <= mean[k][0] && mean[3][1] <= mean[k][1] * 1.02,
                "{setup:?}: refined {:?} vs closed form {k} {:?}",
                mean[3],
                mean[k]
            );
        }
    }
}

#[test]
fn degenerate_motions_are_errors() {
    let setup = Setup::EyeInHand;
    let (x, t) = truth(setup);
    // Rotations about parallel (vertical) axes only: the camera height is unobservable.
    let g: Vec<_> = (0..6)
        .map(|k| {
            iso(
                [0.4 + 0.05 * k as f64, 0.1 * k as f64, 0.5],
                [0.0, 0.0, 0.4 * k as f64],
            )
        })
        .collect();
    let c: Vec<_> = g.iter().map(|gi| x.inverse() * gi.inverse() * t).collect();
    let e = motions(&g, &c, setup).unwrap_err();
    assert!(e.to_string().contains("parallel"), "{e}");
    // Pure translations.
    let g: Vec<_> = (0..5)
        .map(|k| iso([0.1 * k as f64, 0.0, 0.5], [0.0; 3]))
        .collect();
    let c: Vec<_> = g.iter().map(|gi| x.inverse() * gi.inverse() * t).collect();
    assert!(matches!(
        motions(&g, &c, setup),
        Err(CalibError::Degenerate { .. })
    ));
    let (g, c) = scene(setup, 5, 3);
    assert!(matches!(
        motions(&g[..2], &c[..2], setup),
        Err(CalibError::TooFew { needed: 3, .. })
    ));
    assert!(matches!(
        motions(&g, &c[..4], setup),
        Err(CalibError::WrongLength { .. })
    ));
    let mut bad = c.clone();
    bad[1].translation.vector.y = f64::INFINITY;
    assert!(matches!(
        motions(&g, &bad, setup),
        Err(CalibError::NonFinite { index: 1, .. })
    ));
    let m = motions(&g, &c, setup).unwrap();
    assert!(matches!(
        solve_closed_form(&m[..2], Method::TsaiLenz),
        Err(CalibError::TooFew { .. })
    ));
}
