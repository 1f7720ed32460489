//! Point-cloud pose estimation bench: the full pipeline (voxel, statistical filter, normals,
//! bilateral filter, RANSAC plane removal, FPFH, SAC-IA, point-to-plane ICP) on a synthetic
//! 256 x 200 depth scene (about 50,000 points) with 0.3 mm depth noise.
//!
//! Run: `cargo bench --bench pointcloud`. Figures are recorded in BENCHMARKS.md.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Rotation3;
use rotcal::calib::pointcloud::experiments::{table2_camera, table2_part, TABLE2_TILT_DEG};
use rotcal::calib::pointcloud::registration::{PipelineOptions, TemplateOptions};
use rotcal::calib::pointcloud::scene::{
    render, resting_pose, tilted_camera_pose, SceneObject, SceneSpec,
};
use rotcal::calib::pointcloud::{estimate_pose, Template, TriangleMesh};
use rotcal::core::math::pose_distance;

fn bench_pipeline(c: &mut Criterion) {
    let tilt = TABLE2_TILT_DEG.to_radians();
    let camera = table2_camera().unwrap();
    let mesh = table2_part().unwrap();
    let template =
        Template::from_mesh(&mesh, &TemplateOptions::for_camera(camera, 0.5, tilt)).unwrap();
    let pose = resting_pose(
        &mesh,
        Rotation3::from_euler_angles(0.0, 0.0, 0.8),
        0.01,
        -0.005,
    );
    let spec = SceneSpec {
        camera,
        camera_pose: tilted_camera_pose(0.5, tilt),
        table: Some([0.5, 0.5]),
        objects: vec![SceneObject { mesh, pose }],
        depth_noise: 0.3e-3,
        dropout: 0.0,
        seed: 1,
    };
    let scene = render(&spec).unwrap();
    let truth = spec.camera_pose.inverse() * pose;
    let options = PipelineOptions::default();
    let reg = estimate_pose(&scene.cloud, &template, &options).unwrap();
    let (dp, dr) = pose_distance(&reg.pose, &truth);
    eprintln!(
        "scene points {}, position error {:.4} mm, rotation error {:.4} deg",
        scene.cloud.len(),
        dp * 1e3,
        dr.to_degrees()
    );
    let mut group = c.benchmark_group("pointcloud");
    group.sample_size(10);
    group.bench_function("full pipeline, 50k-point scene", |b| {
        b.iter(|| black_box(estimate_pose(black_box(&scene.cloud), &template, &options).unwrap()))
    });
    group.finish();
}

/// A part-sized template (whole view sphere, point-pair table) of a real-size part: its
/// training, and the default pipeline (point-pair voting, SAC-IA if it fails) on a cluttered
/// scene.
fn bench_part_sized(c: &mut Criterion) {
    let tilt = TABLE2_TILT_DEG.to_radians();
    let mesh = table2_part().unwrap();
    let options = TemplateOptions::for_part(mesh.vertices()).unwrap();
    let template = Template::from_mesh(&mesh, &options).unwrap();
    let side = Rotation3::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.8);
    let bracket = TriangleMesh::l_bracket(0.07, 0.05, 0.04, 0.006).unwrap();
    let spec = SceneSpec {
        camera: table2_camera().unwrap(),
        camera_pose: tilted_camera_pose(0.5, tilt),
        table: Some([0.5, 0.5]),
        objects: vec![
            SceneObject {
                pose: resting_pose(&mesh, side, 0.01, -0.005),
                mesh,
            },
            SceneObject {
                pose: resting_pose(&bracket, Rotation3::identity(), -0.09, 0.04),
                mesh: bracket,
            },
        ],
        depth_noise: 0.3e-3,
        dropout: 0.0,
        seed: 2,
    };
    let scene = render(&spec).unwrap();
    let pipeline = PipelineOptions::for_template(&template);
    let mut group = c.benchmark_group("pointcloud");
    group.sample_size(10);
    group.bench_function("part-sized template training", |b| {
        b.iter(|| {
            black_box(Template::from_mesh(black_box(&spec.objects[0].mesh), &options).unwrap())
        })
    });
    group.bench_function("part-sized pipeline, cluttered scene", |b| {
        b.iter(|| black_box(estimate_pose(black_box(&scene.cloud), &template, &pipeline).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, bench_pipeline, bench_part_sized);
criterion_main!(benches);
