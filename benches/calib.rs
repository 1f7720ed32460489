//! Calibration benches: nine-point fit and RANSAC, pivot calibration, hand-eye (closed forms and refined),
//! kinematic identification.
//!
//! Run: `cargo bench --bench calib`. Figures are recorded in BENCHMARKS.md (older logs: benches/results/calib.txt).

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Isometry3, Point2, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal::calib::hand_eye::{calibrate, Method, RefineOptions, Setup};
use rotcal::calib::nine_point::{fit_map, fit_robust, relative_threshold, MapModel, Robust};
use rotcal::calib::tcp::{pivot_calibration, PivotOptions};

fn random_rotation(rng: &mut ChaCha8Rng, max: f64) -> UnitQuaternion<f64> {
    let axis = Vector3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    )
    .normalize();
    UnitQuaternion::from_scaled_axis(axis * rng.random_range(0.3..1.0) * max)
}

fn bench_nine_point(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let px: Vec<_> = (0..9)
        .map(|k| {
            Point2::new(
                400.0 + 600.0 * (k % 3) as f64,
                350.0 + 650.0 * (k / 3) as f64,
            )
        })
        .collect();
    let robot: Vec<_> = px
        .iter()
        .map(|p| {
            Point2::new(
                0.55 - 1.7e-4 * p.x - 1e-4 * p.y + rng.random_range(-2e-5..2e-5),
                -0.2 - 1e-4 * p.x + 1.7e-4 * p.y + rng.random_range(-2e-5..2e-5),
            )
        })
        .collect();
    for model in [MapModel::Affine, MapModel::Similarity, MapModel::Homography] {
        c.bench_function(&format!("nine-point fit, 9 points, {model:?}"), |b| {
            b.iter(|| fit_map(black_box(&px), black_box(&robot), model).unwrap())
        });
    }
}

/// A 5 x 5 grid (robot XY in mm) with `outliers` points moved by 4-12 mm, as
/// `scripts/compare/nine_point_vs_opencv.py`.
fn ransac_case(outliers: usize) -> (Vec<Point2<f64>>, Vec<Point2<f64>>) {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let px: Vec<_> = (0..25)
        .map(|k| {
            Point2::new(
                200.0 + 400.0 * (k % 5) as f64 + rng.random_range(-3.0..3.0),
                150.0 + 275.0 * (k / 5) as f64 + rng.random_range(-3.0..3.0),
            )
        })
        .collect();
    let mut robot: Vec<_> = px
        .iter()
        .map(|p| {
            Point2::new(
                120.0 - 0.1 * p.x + 0.03 * p.y + rng.random_range(-0.02..0.02),
                -40.0 + 0.03 * p.x + 0.1 * p.y + rng.random_range(-0.02..0.02),
            )
        })
        .collect();
    for k in 0..outliers {
        let angle: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let d = rng.random_range(4.0..12.0);
        let i = (7 * k + 3) % 25;
        robot[i] += nalgebra::Vector2::new(angle.cos(), angle.sin()) * d;
    }
    (px, robot)
}

fn bench_nine_point_ransac(c: &mut Criterion) {
    for outliers in [0, 6] {
        let (px, robot) = ransac_case(outliers);
        let robust = Robust::Ransac {
            threshold: relative_threshold(&robot, 5e-3),
            iterations: 500,
            seed: 1,
        };
        c.bench_function(
            &format!("nine-point RANSAC affine, 25 points, {outliers} outliers"),
            |b| {
                b.iter(|| {
                    fit_robust(black_box(&px), black_box(&robot), MapModel::Affine, &robust)
                        .unwrap()
                })
            },
        );
    }
}

fn bench_pivot(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let tool = Vector3::new(0.0, 0.01, 0.12);
    let point = Point3::new(0.5, 0.1, 0.3);
    let poses: Vec<_> = (0..10)
        .map(|_| {
            let r = random_rotation(&mut rng, 0.6)
                * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
            let t = point.coords - r * tool + Vector3::new(1e-4, -1e-4, 5e-5);
            Isometry3::from_parts(Translation3::from(t), r)
        })
        .collect();
    c.bench_function("pivot calibration, 10 poses", |b| {
        b.iter(|| pivot_calibration(black_box(&poses), &PivotOptions::default()).unwrap())
    });
}

fn bench_hand_eye(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let x = Isometry3::from_parts(
        Translation3::new(0.03, -0.05, 0.08),
        UnitQuaternion::from_scaled_axis(Vector3::new(0.2, -0.3, 1.4)),
    );
    let t = Isometry3::from_parts(
        Translation3::new(0.6, 0.1, 0.05),
        UnitQuaternion::from_scaled_axis(Vector3::new(0.1, 3.0, 0.2)),
    );
    let mut g = Vec::new();
    let mut cam = Vec::new();
    for _ in 0..15 {
        let r = random_rotation(&mut rng, 0.7)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        let p = Vector3::new(
            0.5 + rng.random_range(-0.2..0.2),
            rng.random_range(-0.2..0.2),
            0.45,
        );
        let gi = Isometry3::from_parts(Translation3::from(p), r);
        // Slightly noisy observations so that the refinement has work to do.
        let n = Isometry3::from_parts(
            Translation3::new(
                rng.random_range(-5e-4..5e-4),
                0.0,
                rng.random_range(-5e-4..5e-4),
            ),
            UnitQuaternion::from_scaled_axis(Vector3::new(rng.random_range(-1e-3..1e-3), 0.0, 0.0)),
        );
        cam.push(x.inverse() * gi.inverse() * t * n);
        g.push(gi);
    }
    for method in Method::ALL {
        c.bench_function(&format!("hand-eye 15 poses, {method:?}"), |b| {
            b.iter(|| {
                calibrate(
                    black_box(&g),
                    black_box(&cam),
                    Setup::EyeInHand,
                    method,
                    None,
                )
                .unwrap()
            })
        });
    }
    let options = RefineOptions::default();
    c.bench_function("hand-eye 15 poses, TsaiLenz + refinement", |b| {
        b.iter(|| {
            calibrate(
                black_box(&g),
                black_box(&cam),
                Setup::EyeInHand,
                Method::TsaiLenz,
                Some(&options),
            )
            .unwrap()
        })
    });
}

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench_nine_point, bench_nine_point_ransac, bench_pivot, bench_hand_eye
}
criterion_main!(benches);
