//! Report figure: point-cloud registration before and after (paper §3.2): one synthetic depth
//! scene of a bored block with two distractors, the template as trained, and the template at
//! the pose the pipeline (`rotcal_calib::pointcloud::estimate_pose`) found; the clouds also go
//! into the MCAP log.

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::{Isometry3, Point3, Rotation3, Translation3, Vector3};
use plotters::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_calib::camera::{Camera, Distortion, Intrinsics};
use rotcal_calib::pointcloud::experiments::table2_part;
use rotcal_calib::pointcloud::registration::{PipelineOptions, TemplateOptions};
use rotcal_calib::pointcloud::scene::{
    render, resting_pose, tilted_camera_pose, SceneObject, SceneSpec,
};
use rotcal_calib::pointcloud::{estimate_pose, Template, TriangleMesh};
use rotcal_core::math::pose_distance;
use serde_json::json;

use super::{ReproduceOptions, Section};
use crate::mcap_log::{pose_json, McapLog};

/// Camera distance (m) and tilt (°) of the scene, as in Table 2.
const DISTANCE: f64 = 0.5;
const TILT_DEG: f64 = 35.0;
/// Where the scene's table frame sits in the robot world of the log: on the middle
/// workstation of `data/scenes/three_workstations.toml` (top at z = 0.3 m, 0.75 m out).
const TABLE_IN_WORLD: [f64; 3] = [0.75, 0.0, 0.3];
/// Frame id of the depth camera in the log.
const CAMERA_FRAME: &str = "depth_camera";

/// What one registration run gives.
struct Run {
    /// World (table frame) ← camera.
    camera_pose: Isometry3<f64>,
    /// The measured cloud, camera frame.
    scene: Vec<Point3<f64>>,
    /// Dense template samples, template frame.
    template: Vec<Point3<f64>>,
    /// Camera ← part, true and estimated.
    truth: Isometry3<f64>,
    estimate: Isometry3<f64>,
    fitness: f64,
    rmse: f64,
}

fn register(seed: u64) -> Result<Run, String> {
    let e = |e: rotcal_calib::CalibError| e.to_string();
    let camera = Camera::new(
        Intrinsics {
            fx: 500.0,
            fy: 500.0,
            cx: 159.5,
            cy: 119.5,
        },
        Distortion::default(),
        320,
        240,
    )
    .map_err(e)?;
    let tilt = TILT_DEG.to_radians();
    let part = table2_part().map_err(e)?;
    let template = Template::from_mesh(&part, &TemplateOptions::for_camera(camera, DISTANCE, tilt))
        .map_err(e)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let yaw = rng.random_range(0.0..std::f64::consts::TAU);
    let truth_world = resting_pose(
        &part,
        Rotation3::from_axis_angle(&Vector3::z_axis(), yaw),
        rng.random_range(-0.01..0.01),
        rng.random_range(-0.01..0.01),
    );
    let bracket = TriangleMesh::l_bracket(0.05, 0.04, 0.03, 0.006).map_err(e)?;
    let post = TriangleMesh::cylinder(0.015, 0.05, 20).map_err(e)?;
    let camera_pose = tilted_camera_pose(DISTANCE, tilt);
    let spec = SceneSpec {
        camera,
        camera_pose,
        table: Some([0.2, 0.2]),
        objects: vec![
            SceneObject {
                mesh: part.clone(),
                pose: truth_world,
            },
            SceneObject {
                pose: resting_pose(
                    &bracket,
                    Rotation3::from_axis_angle(&Vector3::z_axis(), 0.6),
                    0.095,
                    -0.02,
                ),
                mesh: bracket,
            },
            SceneObject {
                pose: resting_pose(&post, Rotation3::identity(), -0.09, 0.03),
                mesh: post,
            },
        ],
        depth_noise: 0.3e-3,
        dropout: 0.0,
        seed,
    };
    let cloud = render(&spec).map_err(e)?.cloud;
    let reg = estimate_pose(&cloud, &template, &PipelineOptions::default()).map_err(e)?;
    let samples = part.sample(3000, seed).map_err(e)?;
    Ok(Run {
        camera_pose,
        scene: cloud.points().to_vec(),
        template: samples.cloud.points().to_vec(),
        truth: camera_pose.inverse() * truth_world,
        estimate: reg.pose,
        fitness: reg.fitness,
        rmse: reg.inlier_rmse,
    })
}

/// Registers the scene, writes `figure_registration.svg` and logs the clouds.
pub(crate) fn run(options: &ReproduceOptions, log: &mut McapLog) -> Result<Section, String> {
    let r = register(options.seed)?;
    let (dp, dr) = pose_distance(&r.estimate, &r.truth);
    write_figure(&options.out.join("figure_registration.svg"), &r)?;
    let table = Isometry3::from_parts(
        Translation3::from(Vector3::from(TABLE_IN_WORLD)),
        nalgebra::UnitQuaternion::identity(),
    );
    let camera_in_world = table * r.camera_pose;
    log.frame_transforms(0.0, "world", &[(CAMERA_FRAME, camera_in_world)])?;
    log.point_cloud("/pointcloud/scene", 0.0, CAMERA_FRAME, &r.scene)?;
    let registered: Vec<Point3<f64>> = r.template.iter().map(|p| r.estimate * p).collect();
    log.point_cloud("/pointcloud/template", 0.0, CAMERA_FRAME, &registered)?;

    let mut md = String::new();
    let _ = writeln!(md, "## Point-cloud registration, before and after\n");
    let _ = writeln!(
        md,
        "One synthetic depth scene (320 x 240 px, f = 500 px, {DISTANCE} m, camera tilted {TILT_DEG}°, 0.3 mm noise) of \
         the 80 x 60 x 30 mm bored block of Table 2 at a random yaw beside an L bracket and a post; the full pipeline \
         (voxel grid, plane removal, outlier removal, normals, bilateral filter, FPFH, SAC-IA, ICP) registers the \
         trained template: {} scene points, fitness {:.3}, inlier RMSE {:.3} mm, error against the truth {:.3} mm and \
         {:.3}°. Figure: `figure_registration.svg` (top and side views in the table frame; before: the template in its \
         own frame at the table origin, after: at the estimated pose). The log shows both clouds in frame \
         `{CAMERA_FRAME}` on the middle workstation.\n",
        r.scene.len(),
        r.fitness,
        r.rmse * 1e3,
        dp * 1e3,
        dr.to_degrees()
    );
    Ok(Section {
        name: "registration",
        markdown: md,
        json: json!({
            "scene_points": r.scene.len(),
            "fitness": r.fitness,
            "inlier_rmse_m": r.rmse,
            "translation_error_m": dp,
            "rotation_error_rad": dr,
            "truth": pose_json(&r.truth),
            "estimate": pose_json(&r.estimate),
        }),
    })
}

/// Four panels: top (x–y) and side (x–z) views, before and after registration, in mm in the
/// table frame; scene points above the table in grey, the template in red.
fn write_figure(path: &Path, r: &Run) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let objects: Vec<Point3<f64>> = r
        .scene
        .iter()
        .map(|p| r.camera_pose * p)
        .filter(|p| p.z > 1.5e-3)
        .collect();
    let after = r.camera_pose * r.estimate;
    let views: [(&str, Isometry3<f64>); 2] = [
        ("before: template in its own frame", Isometry3::identity()),
        ("after: template at the estimated pose", after),
    ];
    let root = SVGBackend::new(path, (1000, 760)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(
            "Point-cloud registration: scene (grey) and template (red)",
            ("sans-serif", 20),
        )
        .map_err(|e| err(&e))?;
    let panels = root.split_evenly((2, 2));
    for (k, panel) in panels.iter().enumerate() {
        let (name, pose) = &views[k / 2];
        let side = k % 2 == 1;
        let project = |p: &Point3<f64>| (p.x * 1e3, if side { p.z * 1e3 } else { p.y * 1e3 });
        let (y_range, y_label) = if side {
            (-25.0..90.0, "z / mm")
        } else {
            (-120.0..120.0, "y / mm")
        };
        let mut chart = ChartBuilder::on(panel)
            .caption(
                format!("{name} ({})", if side { "side" } else { "top" }),
                ("sans-serif", 15),
            )
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(45)
            .build_cartesian_2d(-130.0..130.0, y_range)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("x / mm")
            .y_desc(y_label)
            .draw()
            .map_err(|e| err(&e))?;
        let grey = RGBColor(150, 150, 150);
        chart
            .draw_series(
                objects
                    .iter()
                    .step_by(4)
                    .map(|p| Circle::new(project(p), 1, grey.filled())),
            )
            .map_err(|e| err(&e))?;
        let red = RGBColor(214, 39, 40);
        chart
            .draw_series(
                r.template
                    .iter()
                    .step_by(3)
                    .map(|p| Circle::new(project(&(pose * p)), 1, red.filled())),
            )
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))
}
