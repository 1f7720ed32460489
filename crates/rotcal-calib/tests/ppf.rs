//! Point-pair-feature voting on synthetic depth views of a part resting on any face.

use nalgebra::{Point3, Rotation3};
use rotcal_calib::pointcloud::experiments::{table2_camera, table2_part, TABLE2_TILT_DEG};
use rotcal_calib::pointcloud::normals::{estimate_normals, NormalOrientation};
use rotcal_calib::pointcloud::ppf::{PpfModel, PpfOptions};
use rotcal_calib::pointcloud::registration::TemplateOptions;
use rotcal_calib::pointcloud::scene::{
    render, resting_pose, tilted_camera_pose, SceneObject, SceneSpec,
};
use rotcal_calib::pointcloud::{PointCloud, Template};
use rotcal_core::math::pose_distance;

/// One of the three strongest clusters lands within a few voting bins of the truth (the
/// part alone, resting upright, on its side and on its end, 0.3 mm noise), and voting is
/// deterministic. (Only the small bore tells the box from its half-turn, so the flip can
/// win the vote; telling them apart is the ranking's job, see `pointcloud.rs`.)
#[test]
fn the_strongest_cluster_is_the_part() {
    let mesh = table2_part().unwrap();
    let tpl =
        Template::from_mesh(&mesh, &TemplateOptions::for_part(mesh.vertices()).unwrap()).unwrap();
    let ppf = tpl
        .ppf()
        .expect("a part-sized template has a point-pair table");
    let half_pi = std::f64::consts::FRAC_PI_2;
    for (k, (roll, pitch, yaw)) in [(0.0, 0.0, 0.7), (half_pi, 0.0, 2.1), (0.0, half_pi, -1.2)]
        .into_iter()
        .enumerate()
    {
        let pose = resting_pose(
            &mesh,
            Rotation3::from_euler_angles(roll, pitch, yaw),
            0.0,
            0.0,
        );
        let spec = SceneSpec {
            camera: table2_camera().unwrap(),
            camera_pose: tilted_camera_pose(0.5, TABLE2_TILT_DEG.to_radians()),
            table: None,
            objects: vec![SceneObject {
                mesh: mesh.clone(),
                pose,
            }],
            depth_noise: 0.3e-3,
            dropout: 0.0,
            seed: k as u64,
        };
        let view = render(&spec).unwrap();
        let cloud = estimate_normals(
            &view.cloud,
            12,
            NormalOrientation::Viewpoint(Point3::origin()),
        )
        .unwrap();
        let votes = ppf.vote(&cloud).unwrap();
        let truth = spec.camera_pose.inverse() * pose;
        let errors: Vec<(f64, f64)> = votes
            .iter()
            .take(3)
            .map(|v| {
                let (dp, dr) = pose_distance(&v.pose, &truth);
                (dp * 1e3, dr.to_degrees())
            })
            .collect();
        assert!(
            errors.iter().any(|&(mm, deg)| mm < 8.0 && deg < 10.0),
            "view {k}: (mm, deg) of the top clusters {errors:?}"
        );
        assert!(votes.windows(2).all(|w| w[0].votes >= w[1].votes));
        assert_eq!(votes, ppf.vote(&cloud).unwrap());
    }
}

/// Settings out of range, a cloud without normals and a bad diameter are errors.
#[test]
fn bad_input_is_an_error() {
    let mesh = table2_part().unwrap();
    let sample = mesh.sample(2000, 0).unwrap().cloud;
    let ok = PpfOptions::default();
    for bad in [
        PpfOptions {
            step_ratio: 0.0,
            ..ok
        },
        PpfOptions {
            step_ratio: f64::NAN,
            ..ok
        },
        PpfOptions {
            angle_bins: 1,
            ..ok
        },
        PpfOptions {
            reference_stride: 0,
            ..ok
        },
        PpfOptions {
            cluster_angle: -1.0,
            ..ok
        },
        PpfOptions {
            step_ratio: 1e-9,
            ..ok
        },
        PpfOptions {
            step_ratio: f64::INFINITY,
            ..ok
        },
        PpfOptions {
            angle_bins: 181,
            ..ok
        },
        PpfOptions {
            cluster_distance_ratio: f64::NAN,
            ..ok
        },
    ] {
        assert!(PpfModel::new(&sample, 0.1, &bad).is_err(), "{bad:?}");
    }
    for d in [0.0, f64::NAN, f64::INFINITY] {
        assert!(PpfModel::new(&sample, d, &ok).is_err());
    }
    // The largest allowed settings build a table within bounds, or refuse it by size.
    let finest = PpfOptions {
        step_ratio: rotcal_calib::pointcloud::ppf::MIN_STEP_RATIO,
        angle_bins: rotcal_calib::pointcloud::ppf::MAX_ANGLE_BINS,
        ..ok
    };
    if let Err(e) = PpfModel::new(&sample, 0.1, &finest) {
        assert!(e.to_string().contains("exceeds"), "{e}");
    }
    let bare = PointCloud::new(sample.points().to_vec()).unwrap();
    assert!(PpfModel::new(&bare, 0.1, &ok).is_err());
    let model = PpfModel::new(&sample, 0.1, &ok).unwrap();
    assert!(model.vote(&bare).is_err());
    assert!(model.vote(&PointCloud::new(vec![]).unwrap()).is_err());
}

/// Training runs in parallel; the template and its answers do not depend on the thread
/// count.
#[test]
fn training_does_not_depend_on_the_thread_count() {
    let mesh = table2_part().unwrap();
    let options = TemplateOptions::for_part(mesh.vertices()).unwrap();
    let train = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| Template::from_mesh(&mesh, &options).unwrap())
    };
    let (one, two) = (train(1), train(2));
    assert_eq!(one.to_bytes(), two.to_bytes());
    let view = render(&SceneSpec {
        camera: table2_camera().unwrap(),
        camera_pose: tilted_camera_pose(0.5, TABLE2_TILT_DEG.to_radians()),
        table: Some([0.3, 0.3]),
        objects: vec![SceneObject {
            mesh: mesh.clone(),
            pose: resting_pose(&mesh, Rotation3::from_euler_angles(0.0, 0.0, 0.4), 0.0, 0.0),
        }],
        depth_noise: 0.3e-3,
        dropout: 0.0,
        seed: 3,
    })
    .unwrap();
    let po = rotcal_calib::pointcloud::registration::PipelineOptions::for_template(&one);
    let a = rotcal_calib::pointcloud::estimate_pose(&view.cloud, &one, &po).unwrap();
    let b = rotcal_calib::pointcloud::estimate_pose(&view.cloud, &two, &po).unwrap();
    assert_eq!(a.pose, b.pose);
    assert_eq!(a.hypotheses, b.hypotheses);
}
