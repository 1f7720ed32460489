//! Nine-point calibration: exact recovery of known maps, the residual statistics of noisy fits,
//! robust fitting and every degenerate input.

use nalgebra::{Matrix3, Point2};
use rotcal_calib::nine_point::{fit_map, fit_robust, relative_threshold, MapModel, Robust};
use rotcal_calib::CalibError;
use rotcal_core::simulation::Gaussian;

/// A mirrored, rotated, scaled map like a real downward camera: 0.2 mm per pixel, 30°,
/// pixel x mirrored, plus a slight shear for the affine case.
fn true_affine(shear: f64) -> Matrix3<f64> {
    let (s, c) = 30f64.to_radians().sin_cos();
    let k = 2e-4;
    Matrix3::new(
        -k * c,
        -k * s + shear,
        0.55,
        -k * s,
        k * c,
        -0.21,
        0.0,
        0.0,
        1.0,
    )
}

fn grid(n: usize) -> Vec<Point2<f64>> {
    let mut v = Vec::new();
    for i in 0..n {
        for j in 0..n {
            v.push(Point2::new(
                400.0 + 600.0 * i as f64 + 3.0 * j as f64,
                350.0 + 650.0 * j as f64,
            ));
        }
    }
    v
}

fn apply(h: &Matrix3<f64>, p: &Point2<f64>) -> Point2<f64> {
    let v = h * nalgebra::Vector3::new(p.x, p.y, 1.0);
    Point2::new(v.x / v.z, v.y / v.z)
}

fn rel_err(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn exact_maps_are_recovered() {
    let px = grid(3);
    for (model, h) in [
        (MapModel::Affine, true_affine(1e-5)),
        (MapModel::Similarity, true_affine(0.0)),
        (
            MapModel::Homography,
            Matrix3::new(
                -1.9e-4, -1.1e-4, 0.55, -1.0e-4, 1.8e-4, -0.21, 2e-5, -1e-5, 1.0,
            ),
        ),
    ] {
        let robot: Vec<_> = px.iter().map(|p| apply(&h, p)).collect();
        let fit = fit_map(&px, &robot, model).unwrap();
        // Scale-free comparison for the affine part; mapped points in metres.
        let e = rel_err(fit.map.matrix(), &h);
        assert!(e < 1e-9, "{model:?}: relative matrix error {e:e}");
        assert!(fit.max < 1e-12, "{model:?}: max residual {}", fit.max);
        assert!(
            fit.map.is_reflection(),
            "{model:?}: the pixel x axis is mirrored"
        );
        let inv = fit.map.inverse().unwrap();
        for (p, r) in px.iter().zip(&robot) {
            assert!((inv.apply(r) - p).norm() < 1e-7, "{model:?}: inverse");
        }
    }
}

#[test]
fn three_points_solve_the_papers_equations_exactly() {
    let h = true_affine(3e-5);
    let px = vec![
        Point2::new(100.0, 200.0),
        Point2::new(1800.0, 260.0),
        Point2::new(900.0, 1700.0),
    ];
    let robot: Vec<_> = px.iter().map(|p| apply(&h, p)).collect();
    let fit = fit_map(&px, &robot, MapModel::Affine).unwrap();
    let (lin, t) = fit.map.affine_parts().unwrap();
    assert!((lin[(0, 1)] - h[(0, 1)]).abs() < 1e-15 && (t.y - h[(1, 2)]).abs() < 1e-12);
}

#[test]
fn noisy_residuals_match_least_squares_theory() {
    // With 2N observations and p parameters, E[sum of squared residuals] = (2N - p) σ².
    let px = grid(3);
    let n = px.len() as f64;
    let sigma = 5e-5;
    let mut g = Gaussian::new(11);
    for (model, h, p) in [
        (MapModel::Affine, true_affine(1e-5), 6.0),
        (MapModel::Similarity, true_affine(0.0), 4.0),
    ] {
        let trials = 400;
        let mut mean_sse = 0.0;
        for _ in 0..trials {
            let robot: Vec<_> = px
                .iter()
                .map(|q| {
                    let r = apply(&h, q);
                    Point2::new(r.x + sigma * g.sample(), r.y + sigma * g.sample())
                })
                .collect();
            let fit = fit_map(&px, &robot, model).unwrap();
            mean_sse += fit.rms * fit.rms * n / trials as f64;
        }
        let expected = (2.0 * n - p) * sigma * sigma;
        let ratio = mean_sse / expected;
        assert!((ratio - 1.0).abs() < 0.1, "{model:?}: SSE ratio {ratio}");
    }
}

#[test]
fn robust_fits_name_the_outliers() {
    let px = grid(4);
    let h = true_affine(1e-5);
    let mut g = Gaussian::new(3);
    let mut robot: Vec<_> = px
        .iter()
        .map(|q| {
            let r = apply(&h, q);
            Point2::new(r.x + 2e-5 * g.sample(), r.y + 2e-5 * g.sample())
        })
        .collect();
    robot[3].x += 5e-3;
    robot[11].y -= 3e-3;
    for robust in [
        Robust::Ransac {
            threshold: 2e-4,
            iterations: 200,
            seed: 9,
        },
        Robust::Huber {
            delta: 1e-4,
            outlier_threshold: 5e-4,
            max_iterations: 50,
        },
    ] {
        let r = fit_robust(&px, &robot, MapModel::Affine, &robust).unwrap();
        assert_eq!(r.outliers, vec![3, 11], "{robust:?}");
        assert!(r.fit.rms < 1e-4, "{robust:?}: inlier rms {}", r.fit.rms);
        // The map itself is close to the truth on every pixel.
        for p in &px {
            assert!(
                (r.fit.map.apply(p) - apply(&h, p)).norm() < 1e-4,
                "{robust:?}"
            );
        }
    }
    // The plain fit is pulled by the outliers.
    let plain = fit_map(&px, &robot, MapModel::Affine).unwrap();
    assert!(plain.max > 1e-3);
}

#[test]
fn ransac_is_reproducible_from_its_seed() {
    let px = grid(4);
    let h = true_affine(0.0);
    let mut robot: Vec<_> = px.iter().map(|q| apply(&h, q)).collect();
    robot[0].x += 1e-2;
    let robust = Robust::Ransac {
        threshold: 1e-5,
        iterations: 30,
        seed: 4,
    };
    let a = fit_robust(&px, &robot, MapModel::Similarity, &robust).unwrap();
    let b = fit_robust(&px, &robot, MapModel::Similarity, &robust).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.outliers, vec![0]);
}

#[test]
fn degenerate_input_is_an_error() {
    let h = true_affine(0.0);
    let map = |px: &[Point2<f64>]| px.iter().map(|p| apply(&h, p)).collect::<Vec<_>>();
    let px = grid(3);
    let robot = map(&px);

    let two = &px[..2];
    assert!(matches!(
        fit_map(two, &map(two), MapModel::Affine),
        Err(CalibError::TooFew {
            needed: 3,
            got: 2,
            ..
        })
    ));
    assert!(matches!(
        fit_map(&px[..3], &robot[..3], MapModel::Homography),
        Err(CalibError::TooFew { needed: 4, .. })
    ));
    assert!(matches!(
        fit_map(&px, &robot[..8], MapModel::Affine),
        Err(CalibError::WrongLength { .. })
    ));
    let line: Vec<_> = (0..5)
        .map(|i| Point2::new(10.0 * i as f64, 3.0 + 5.0 * i as f64))
        .collect();
    let e = fit_map(&line, &map(&line), MapModel::Affine).unwrap_err();
    assert!(e.to_string().contains("collinear"), "{e}");
    let mut dup = px.clone();
    dup[4] = dup[1];
    let e = fit_map(&dup, &map(&dup), MapModel::Similarity).unwrap_err();
    assert!(e.to_string().contains("coincide"), "{e}");
    let mut nan = robot.clone();
    nan[6].y = f64::NAN;
    assert!(matches!(
        fit_map(&px, &nan, MapModel::Affine),
        Err(CalibError::NonFinite { index: 6, .. })
    ));
    // Four points, three of them on a line: no unique homography.
    let quad = vec![
        Point2::new(0.0, 0.0),
        Point2::new(100.0, 0.0),
        Point2::new(200.0, 0.0),
        Point2::new(50.0, 300.0),
    ];
    assert!(matches!(
        fit_map(&quad, &map(&quad), MapModel::Homography),
        Err(CalibError::Degenerate { .. })
    ));
    // Robot points on a line while the pixels are not: the map would be singular.
    let flat: Vec<_> = px
        .iter()
        .map(|p| Point2::new(p.x * 1e-4, 2.0 * p.x * 1e-4))
        .collect();
    assert!(fit_map(&px, &flat, MapModel::Affine).is_err());
}

#[test]
fn ransac_stops_early_on_clean_data_and_adapts_to_outliers() {
    let px = grid(4);
    let h = true_affine(1e-5);
    let mut g = Gaussian::new(5);
    let clean: Vec<_> = px
        .iter()
        .map(|q| {
            let r = apply(&h, q);
            Point2::new(r.x + 2e-5 * g.sample(), r.y + 2e-5 * g.sample())
        })
        .collect();
    let ransac = |robot: &[Point2<f64>]| Robust::Ransac {
        threshold: relative_threshold(robot, 5e-3),
        iterations: 500,
        seed: 1,
    };
    let r = fit_robust(&px, &clean, MapModel::Affine, &ransac(&clean)).unwrap();
    assert!(r.outliers.is_empty());
    // Every point agrees with the first good sample: the bound is one sample.
    assert!(r.iterations <= 3, "{} samples on clean data", r.iterations);

    // A quarter outliers: the (1 − w³) bound at 99.9 % is 13 samples once found.
    let mut dirty = clean.clone();
    for (i, d) in [(2, 6e-3), (7, -8e-3), (9, 5e-3), (14, 1e-2)] {
        dirty[i].x += d;
        dirty[i].y -= 0.5 * d;
    }
    let r = fit_robust(&px, &dirty, MapModel::Affine, &ransac(&dirty)).unwrap();
    assert_eq!(r.outliers, vec![2, 7, 9, 14]);
    assert!(r.iterations < 60, "{} samples", r.iterations);

    // The same points in millimetres: the relative threshold keeps the same inliers.
    let mm: Vec<_> = dirty
        .iter()
        .map(|p| Point2::new(1e3 * p.x, 1e3 * p.y))
        .collect();
    let r_mm = fit_robust(&px, &mm, MapModel::Affine, &ransac(&mm)).unwrap();
    assert_eq!(r_mm.inliers, r.inliers);
    for p in &px {
        assert!(
            (r_mm.fit.map.apply(p) - 1e3 * r.fit.map.apply(p).coords)
                .coords
                .norm()
                < 1e-6
        );
    }
}
