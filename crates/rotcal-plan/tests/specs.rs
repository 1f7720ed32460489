//! One schema per concept: the same scene and planner written as TOML, as the JSON / dict form
//! that Python passes (through serde, as `pythonize` does), and built in Rust, give identical
//! objects.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rotcal_core::spec::GeometrySpec;
use rotcal_plan::collision::{load_scene, three_workstations, Obstacle, Shape};
use rotcal_plan::planner::{AnyPlanner, PlannerKind, PlannerSpec};
use rotcal_plan::Pruning;

fn data(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

fn same_pose(a: &Isometry3<f64>, b: &Isometry3<f64>) -> bool {
    (a.to_homogeneous() - b.to_homogeneous()).abs().max() < 1e-12
}

fn same_scene(a: &[Obstacle], b: &[Obstacle]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.shape == y.shape && same_pose(&x.origin, &y.origin))
}

#[test]
fn the_shipped_scene_file_is_the_built_in_scene() {
    let from_file = load_scene(data("data/scenes/three_workstations.toml")).unwrap();
    assert!(same_scene(&from_file, &three_workstations()));
}

#[test]
fn toml_dict_and_rust_obstacles_are_identical() {
    let toml_text = r#"
        [[obstacles]]
        shape = "cylinder"
        radius = 0.08
        length = 0.6
        xyz = [0.4, -0.3, 0.3]
        rpy_deg = [0.0, 90.0, 0.0]

        [[obstacles]]
        shape = "box"
        size = [0.4, 0.6, 0.3]
        xyz = [0.75, 0.0, 0.15]
        quat_xyzw = [0.0, 0.0, 0.3826834323650898, 0.9238795325112867]
    "#;
    #[derive(serde::Deserialize)]
    struct Scene {
        obstacles: Vec<GeometrySpec>,
    }
    let from_toml: Vec<Obstacle> = toml::from_str::<Scene>(toml_text)
        .unwrap()
        .obstacles
        .into_iter()
        .map(|g| g.0)
        .collect();
    let rotation = UnitQuaternion::from_euler_angles(0.0, 90f64.to_radians(), 0.0);
    let cylinder_pose = Isometry3::from_parts(Translation3::new(0.4, -0.3, 0.3), rotation);
    let m = cylinder_pose.to_homogeneous();
    let matrix: Vec<Vec<f64>> = (0..4)
        .map(|r| (0..4).map(|c| m[(r, c)]).collect())
        .collect();
    let dict = serde_json::json!([
        {"shape": "cylinder", "radius": 0.08, "length": 0.6, "pose": matrix},
        {"shape": "box", "size": [0.4, 0.6, 0.3], "xyz": [0.75, 0.0, 0.15],
         "rpy": [0.0, 0.0, std::f64::consts::FRAC_PI_4]},
    ]);
    let from_dict: Vec<Obstacle> = serde_json::from_value::<Vec<GeometrySpec>>(dict)
        .unwrap()
        .into_iter()
        .map(|g| g.0)
        .collect();
    let from_rust = vec![
        Obstacle::new(
            Shape::Cylinder {
                radius: 0.08,
                length: 0.6,
            },
            cylinder_pose,
        ),
        Obstacle::new(
            Shape::Box {
                size: Vector3::new(0.4, 0.6, 0.3),
            },
            Isometry3::from_parts(
                Translation3::new(0.75, 0.0, 0.15),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_4),
            ),
        ),
    ];
    assert!(same_scene(&from_toml, &from_rust));
    assert!(same_scene(&from_dict, &from_rust));
}

#[test]
fn toml_dict_and_rust_planners_are_identical() {
    let from_toml: PlannerSpec = toml::from_str(
        "planner = \"improved_rrt\"\nstep = 0.3\npruning = \"forward\"\nnear_selection = false\n",
    )
    .unwrap();
    let from_dict: PlannerSpec = serde_json::from_value(serde_json::json!({
        "planner": "improved_rrt", "step": 0.3, "pruning": "forward", "near_selection": false
    }))
    .unwrap();
    let mut from_rust = PlannerSpec::new(PlannerKind::ImprovedRrt, 0.3);
    from_rust.pruning = Some(Pruning::Forward);
    from_rust.near_selection = Some(false);
    assert_eq!(from_toml, from_rust);
    assert_eq!(from_dict, from_rust);
    let built = from_rust.build().unwrap();
    assert_eq!(from_toml.build().unwrap(), built);
    let AnyPlanner::Improved(p) = built else {
        panic!("expected the improved RRT");
    };
    assert!(p.settings.near_selection.is_none());
}
