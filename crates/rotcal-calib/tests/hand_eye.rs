//! Hand–eye calibration on synthetic data with known X: exact recovery, seeded noise trials,
//! a refinement whose rotation residual never grows, covariance against Monte Carlo, and
//! degenerate input.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_calib::hand_eye::{
    calibrate, motions, refine, solve_closed_form, Method, RefineOptions, Setup,
};
use rotcal_calib::CalibError;
use rotcal_core::math::pose_distance;
use rotcal_core::simulation::Gaussian;

const METHODS: [Method; 5] = Method::ALL;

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
    // The refinement too, exact and noisy (3n − 6 = 3 rotation degrees of freedom).
    let r = calibrate(
        &g,
        &c,
        setup,
        Method::TsaiLenz,
        Some(&RefineOptions::default()),
    )
    .unwrap();
    let (dp, dr) = pose_distance(&r.x, &x);
    assert!(dp < 1e-9 && dr < 1e-9, "refined: {dp:e} {dr:e}");
    let mut gauss = Gaussian::new(3);
    let noisy: Vec<_> = c
        .iter()
        .map(|p| perturb(p, &mut gauss, 1e-3, 5e-4))
        .collect();
    let r = calibrate(
        &g,
        &noisy,
        setup,
        Method::TsaiLenz,
        Some(&RefineOptions::default()),
    )
    .unwrap();
    let u = r.uncertainty.unwrap();
    assert_eq!((u.rotation_dof, u.dof), (3, 6));
    assert!(u.rotation_sigma.is_finite() && u.translation_sigma.is_finite());
    let start = calibrate(&g, &noisy, setup, Method::TsaiLenz, None).unwrap();
    assert!(r.rotation_rms <= start.rotation_rms * (1.0 + 1e-9));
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
        let mut mean = [[0.0; 2]; METHODS.len() + 1];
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
            mean[METHODS.len()][0] += dp / trials as f64;
            mean[METHODS.len()][1] += dr / trials as f64;
        }
        eprintln!("{setup:?}: mean errors (m, rad) tsai/park/dani/horaud/andreff/refined {mean:?}");
        let refined = mean[METHODS.len()];
        for (k, [dp, dr]) in mean.iter().enumerate() {
            // Andreff keeps the translation of its linear solve (as OpenCV): no bound on it.
            let andreff = METHODS.get(k) == Some(&Method::Andreff);
            assert!(
                (andreff || *dp < trans_bound) && *dr < rot_bound,
                "{setup:?} method {k}: {dp} m, {dr} rad"
            );
            if k < METHODS.len() {
                assert!(
                    refined[0] <= *dp && refined[1] <= dr * 1.02,
                    "{setup:?}: refined {refined:?} vs closed form {k} {:?}",
                    mean[k]
                );
            }
        }
    }
}

/// Robot and camera poses both perturbed (σ_r per axis about the pose's origin, σ_t per
/// axis).
fn noisy_scene(
    setup: Setup,
    n: usize,
    seed: u64,
    g: &mut Gaussian,
    sr: f64,
    st: f64,
) -> (Vec<Isometry3<f64>>, Vec<Isometry3<f64>>) {
    let (robot, cam) = scene(setup, n, seed);
    let rotate_right = |p: &Isometry3<f64>, g: &mut Gaussian| {
        let noise = iso(
            [0.0; 3],
            [g.sample() * sr, g.sample() * sr, g.sample() * sr],
        );
        Isometry3::from_parts(
            Translation3::from(
                p.translation.vector + Vector3::new(g.sample(), g.sample(), g.sample()) * st,
            ),
            p.rotation * noise.rotation,
        )
    };
    let robot = robot.iter().map(|p| rotate_right(p, g)).collect();
    let cam = cam.iter().map(|p| rotate_right(p, g)).collect();
    (robot, cam)
}

#[test]
fn refinement_never_raises_the_rotation_residual() {
    // A seeded sweep: both setups, 4-20 poses, 0.05-0.5° and 0.2-1 mm on robot and camera
    // poses, every closed form as the start.
    let mut g = Gaussian::new(15);
    let mut count = 0;
    for setup in [Setup::EyeInHand, Setup::EyeToHand] {
        for (k, n) in [4, 8, 15, 20].into_iter().enumerate() {
            for (sr_deg, st) in [(0.05, 0.2e-3), (0.1, 0.5e-3), (0.3, 1e-3), (0.5, 0.5e-3)] {
                let seed = 500 + 10 * k as u64 + (100.0 * sr_deg) as u64;
                let sr = f64::to_radians(sr_deg);
                let (robot, cam) = noisy_scene(setup, n, seed, &mut g, sr, st);
                for method in METHODS {
                    let start = calibrate(&robot, &cam, setup, method, None).unwrap();
                    let refined =
                        calibrate(&robot, &cam, setup, method, Some(&RefineOptions::default()))
                            .unwrap();
                    assert!(
                        refined.rotation_rms <= start.rotation_rms * (1.0 + 1e-9),
                        "{setup:?} {n} poses {sr_deg}° {method:?}: rotation residual {} > {}",
                        refined.rotation_rms,
                        start.rotation_rms
                    );
                    assert!(refined.uncertainty.is_some() && start.uncertainty.is_none());
                    count += 1;
                }
            }
        }
    }
    assert_eq!(count, 2 * 4 * 4 * METHODS.len());
}

#[test]
fn reported_covariance_matches_the_errors() {
    // Normalised estimation error squared: e_rᵀ C_r⁻¹ e_r averages 3 (rotation) and likewise
    // for the translation when the covariance is right. 200 trials per setup, 15 poses,
    // 0.2° and 0.5 mm on robot and camera poses; the noise levels are estimated per trial.
    let (sr, st) = (0.2f64.to_radians(), 0.5e-3);
    let mut g = Gaussian::new(16);
    for setup in [Setup::EyeInHand, Setup::EyeToHand] {
        let (x, _) = truth(setup);
        let trials = 200;
        let (mut nees_r, mut nees_t) = (0.0, 0.0);
        let mut noise_r = 0.0;
        for trial in 0..trials {
            let (robot, cam) = noisy_scene(setup, 15, 2000 + trial, &mut g, sr, st);
            let r = calibrate(
                &robot,
                &cam,
                setup,
                Method::TsaiLenz,
                Some(&RefineOptions::default()),
            )
            .unwrap();
            let u = r.uncertainty.unwrap();
            assert_eq!((u.dof, u.rotation_dof), (6 * 15 - 12, 3 * 15 - 6));
            let phi = (x.rotation.inverse() * r.x.rotation).scaled_axis();
            let dt = r.x.translation.vector - x.translation.vector;
            let cr = u.covariance.fixed_view::<3, 3>(0, 0).into_owned();
            let ct = u.covariance.fixed_view::<3, 3>(3, 3).into_owned();
            nees_r += phi.dot(&(cr.try_inverse().unwrap() * phi)) / (3.0 * trials as f64);
            nees_t += dt.dot(&(ct.try_inverse().unwrap() * dt)) / (3.0 * trials as f64);
            noise_r += u.noise.rotation / trials as f64;
            assert!(u.rotation_sigma > 0.0 && u.translation_sigma > 0.0);
        }
        eprintln!(
            "{setup:?}: NEES/3 rotation {nees_r:.3}, translation {nees_t:.3}, σ_r {:.4}°",
            noise_r.to_degrees()
        );
        assert!(
            (0.7..1.4).contains(&nees_r),
            "{setup:?}: rotation NEES/3 {nees_r}"
        );
        assert!(
            (0.7..1.4).contains(&nees_t),
            "{setup:?}: translation NEES/3 {nees_t}"
        );
        assert!(
            (noise_r / sr - 1.0).abs() < 0.1,
            "σ_r estimated {noise_r} vs {sr}"
        );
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
    for method in METHODS {
        assert!(matches!(
            solve_closed_form(&m[..2], method),
            Err(CalibError::TooFew { .. })
        ));
    }
    // Parallel rotation axes are refused before any closed form runs.
    let parallel: Vec<_> = m
        .iter()
        .map(|mo| rotcal_calib::hand_eye::Motion {
            a: iso([0.1, 0.0, 0.0], [0.0, 0.0, 0.3]) * mo.a.translation,
            b: mo.b,
        })
        .collect();
    for method in METHODS {
        let e = solve_closed_form(&parallel, method).unwrap_err();
        assert!(e.to_string().contains("parallel"), "{method:?}: {e}");
    }
    // The refinement refuses a non-finite start and non-positive noise levels.
    let mut bad_x = x;
    bad_x.translation.vector.z = f64::NAN;
    assert!(refine(&g, &c, setup, &bad_x, &RefineOptions::default()).is_err());
    let zero = RefineOptions {
        rotation_sigma: 0.0,
        ..RefineOptions::default()
    };
    let e = refine(&g, &c, setup, &x, &zero).unwrap_err();
    assert!(e.to_string().contains("positive"), "{e}");
}

#[test]
fn many_poses_use_linearly_many_motions_and_stay_accurate() {
    use rotcal_calib::hand_eye::{ALL_PAIRS_POSES, MOTION_STRIDES};
    let setup = Setup::EyeInHand;
    let (x, _) = truth(setup);
    // At the bound every pair; above it, at most MOTION_STRIDES per pose (all pairs of 3,000
    // poses would be 4.5 million motions).
    let (g, c) = scene(setup, ALL_PAIRS_POSES, 4);
    let n = ALL_PAIRS_POSES;
    assert_eq!(motions(&g, &c, setup).unwrap().len(), n * (n - 1) / 2);
    let n = 3000;
    let (g, c) = scene(setup, n, 5);
    let m = motions(&g, &c, setup).unwrap();
    assert!(m.len() <= MOTION_STRIDES * n && m.len() > n, "{}", m.len());
    let mut gauss = Gaussian::new(6);
    let noisy: Vec<_> = c
        .iter()
        .map(|p| perturb(p, &mut gauss, 1e-3, 5e-4))
        .collect();
    for method in METHODS {
        let exact = calibrate(&g, &c, setup, method, None).unwrap();
        let (dp, dr) = pose_distance(&exact.x, &x);
        assert!(dp < 1e-9 && dr < 1e-9, "{method:?}: {dp:e} {dr:e}");
        // 3,000 noisy poses average the noise down: well under the per-pose 0.5 mm / 1 mrad.
        let est = calibrate(&g, &noisy, setup, method, None).unwrap();
        let (dp, dr) = pose_distance(&est.x, &x);
        assert!(dp < 5e-4 && dr < 1e-3, "{method:?}: {dp:e} {dr:e}");
    }
}
