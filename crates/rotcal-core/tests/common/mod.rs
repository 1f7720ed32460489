//! Shared helpers of the integration tests: locating `../shared` and loading reference files.
#![allow(dead_code)]

pub mod ik;

use std::path::PathBuf;

use rotcal_core::model::urdf::{load_urdf_file, MimicPolicy, MissingMeshPolicy, UrdfOptions};
use rotcal_core::Robot;

/// The shared data folder, if present: `$ROTCAL_SHARED_DIR` when set (e.g. for a git
/// worktree that does not sit next to it), else `<repo>/../shared`.
pub fn shared_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("ROTCAL_SHARED_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    dir.join("robots").is_dir().then_some(dir)
}

/// A reference robot from `../shared/robots`: (robot, reference JSON). `None` (with a message)
/// when the shared folder is absent.
pub fn reference_robot(name: &str) -> Option<(Robot, serde_json::Value)> {
    let Some(shared) = shared_dir() else {
        eprintln!("skipping: ../shared/robots is absent");
        return None;
    };
    let robots = shared.join("robots");
    let urdf = match name {
        "kr16_2" => robots.join("kuka_kr16_support/urdf/kr16_2.urdf"),
        "ur5" => robots.join("example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"),
        "panda" => robots.join("example-robot-data/robots/panda_description/urdf/panda.urdf"),
        other => panic!("unknown reference robot {other}"),
    };
    let reference: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(robots.join(format!("reference/{name}.json"))).unwrap(),
    )
    .unwrap();
    let tip = reference["jacobian_frame"].as_str().unwrap().to_string();
    let options = UrdfOptions {
        package_dirs: vec![robots.clone(), robots.join("example-robot-data/robots")],
        missing_meshes: MissingMeshPolicy::Skip,
        tip: Some(tip),
        // The reference values are Pinocchio's default model: mimic joints independent.
        mimic: MimicPolicy::Independent,
        ..UrdfOptions::default()
    };
    let robot = load_urdf_file(&urdf, &options).unwrap().robot;
    Some((robot, reference))
}

/// A JSON array of numbers as a vector.
pub fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Reorders a reference vector (in the reference's joint order) into the robot's joint order.
pub fn to_robot_order(robot: &Robot, reference: &serde_json::Value, values: &[f64]) -> Vec<f64> {
    let names: Vec<&str> = reference["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    robot
        .joint_names()
        .iter()
        .map(|n| values[names.iter().position(|m| m == n).unwrap()])
        .collect()
}
