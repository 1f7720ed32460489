//! Camera model: analytic projection, round trips through the distortion, depth images and
//! the error cases.

use nalgebra::{Point2, Point3, Vector2};
use rotcal_calib::camera::{Camera, Distortion, Intrinsics};
use rotcal_calib::CalibError;

fn distorted() -> Camera {
    Camera::paper_local()
        .with_distortion(Distortion {
            k1: -0.12,
            k2: 0.05,
            p1: 8e-4,
            p2: -5e-4,
            k3: -0.01,
            ..Distortion::default()
        })
        .unwrap()
}

#[test]
fn presets_follow_lens_and_pixel_pitch() {
    let g = Camera::paper_global();
    let l = Camera::paper_local();
    assert_eq!((g.width(), g.height()), (2048, 2048));
    // f / pitch
    assert!((g.intrinsics().fx - 5e-3 / 3.45e-6).abs() < 1e-9);
    assert!((l.intrinsics().fy - 9e-3 / 3.45e-6).abs() < 1e-9);
    assert_eq!(g.intrinsics().cx, 1023.5);
    // The image edge of the 5 mm lens: half sensor width over focal length.
    let edge = g
        .project(&Point3::new(1024.0 * 3.45e-6 / 5e-3, 0.0, 1.0))
        .unwrap();
    assert!((edge.x - 2047.5).abs() < 1e-9, "{edge}");
}

#[test]
fn ideal_projection_is_the_pinhole_formula() {
    let c = Camera::paper_global();
    let p = Point3::new(0.12, -0.05, 1.3);
    let px = c.project(&p).unwrap();
    let f = 5e-3 / 3.45e-6;
    assert!((px.x - (f * 0.12 / 1.3 + 1023.5)).abs() < 1e-10);
    assert!((px.y - (f * -0.05 / 1.3 + 1023.5)).abs() < 1e-10);
    let back = c.unproject(&px, 1.3).unwrap();
    assert!((back - p).norm() < 1e-14);
}

#[test]
fn distortion_follows_brown_conrady() {
    // Hand-evaluated at one normalised point.
    let d = Distortion {
        k1: 0.1,
        k2: 0.01,
        p1: 0.001,
        p2: 0.002,
        k3: 0.001,
        ..Distortion::default()
    };
    let (x, y) = (0.3, -0.2);
    let r2: f64 = 0.13;
    let radial = 1.0 + 0.1 * r2 + 0.01 * r2 * r2 + 0.001 * r2 * r2 * r2;
    let xd = x * radial + 2.0 * 0.001 * x * y + 0.002 * (r2 + 2.0 * x * x);
    let yd = y * radial + 0.001 * (r2 + 2.0 * y * y) + 2.0 * 0.002 * x * y;
    let got = d.distort(&Vector2::new(x, y));
    assert!((got.x - xd).abs() < 1e-15 && (got.y - yd).abs() < 1e-15);
}

#[test]
fn unproject_inverts_project_with_distortion() {
    let c = distorted();
    let mut worst: f64 = 0.0;
    for i in 0..=20 {
        for j in 0..=20 {
            // Points spread over the whole field of view of the 9 mm lens.
            let x = -0.38 + 0.76 * i as f64 / 20.0;
            let y = -0.38 + 0.76 * j as f64 / 20.0;
            let z = 0.5 + 0.05 * (i + j) as f64;
            let p = Point3::new(x * z, y * z, z);
            let px = c.project(&p).unwrap();
            let back = c.unproject(&px, z).unwrap();
            worst = worst.max((back - p).norm() / z);
        }
    }
    assert!(worst < 1e-12, "worst relative round-trip error {worst:e}");
}

#[test]
fn undistortion_reports_points_outside_the_invertible_range() {
    // x_d = x (1 - r²) peaks at 2 / (3√3) ≈ 0.385: x_d = 0.5 has no preimage.
    let c = Camera::paper_global()
        .with_distortion(Distortion {
            k1: -1.0,
            ..Distortion::default()
        })
        .unwrap();
    let err = c.undistort_normalized(&Vector2::new(0.5, 0.0)).unwrap_err();
    assert!(matches!(err, CalibError::NoConvergence { .. }), "{err}");
}

#[test]
fn depth_image_of_a_plane() {
    let c = Camera::new(
        Intrinsics {
            fx: 100.0,
            fy: 110.0,
            cx: 15.5,
            cy: 11.5,
        },
        Distortion {
            k1: -0.05,
            ..Distortion::default()
        },
        32,
        24,
    )
    .unwrap();
    let (w, h) = (32, 24);
    // A plane z = 0.8 + 0.1 x (camera frame): depth per pixel from the ray.
    let mut depth = vec![0.0; w * h];
    for v in 0..h {
        for u in 0..w {
            let n = c
                .pixel_to_normalized(&Point2::new(u as f64, v as f64))
                .unwrap();
            depth[v * w + u] = 0.8 / (1.0 - 0.1 * n.x);
        }
    }
    depth[5] = 0.0;
    depth[40] = f64::NAN;
    let cloud = c.depth_to_point_cloud(&depth, w, h).unwrap();
    assert_eq!(cloud.len(), w * h - 2);
    for p in &cloud {
        assert!((p.z - (0.8 + 0.1 * p.x)).abs() < 1e-12);
        let px = c.project(p).unwrap();
        assert!((px.x - px.x.round()).abs() < 1e-9 && (px.y - px.y.round()).abs() < 1e-9);
    }
    assert!(c.depth_to_point_cloud(&depth, w, h + 1).is_err());
    assert!(matches!(
        c.depth_to_point_cloud(&depth[1..], w, h),
        Err(CalibError::WrongLength { .. })
    ));
}

#[test]
fn bad_input_is_an_error() {
    let c = Camera::paper_global();
    assert!(c.project(&Point3::new(0.0, 0.0, -1.0)).is_err());
    assert!(c.project(&Point3::new(f64::NAN, 0.0, 1.0)).is_err());
    assert!(c.unproject(&Point2::new(10.0, 10.0), 0.0).is_err());
    let bad = Intrinsics {
        fx: -1.0,
        fy: 1.0,
        cx: 0.0,
        cy: 0.0,
    };
    assert!(Camera::new(bad, Distortion::default(), 10, 10).is_err());
    assert!(Camera::from_lens(5e-3, 0.0, 10, 10).is_err());
}
