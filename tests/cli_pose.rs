//! `rotcal pose` on scan files written by the library: a synthetic depth scene saved as a
//! millimetre PLY and the part as a model cloud with normals.

use std::process::Command;

use nalgebra::Rotation3;
use rotcal::calib::pointcloud::experiments::{table2_camera, table2_part, TABLE2_TILT_DEG};
use rotcal::calib::pointcloud::scene::{
    render, resting_pose, tilted_camera_pose, SceneObject, SceneSpec,
};
use rotcal::calib::pointcloud::{write_scan, LengthUnit, Scan, ScanFormat};
use rotcal::core::math::pose_distance;

fn rotcal() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rotcal"))
}

#[test]
fn pose_command_finds_the_part_in_a_mm_scan() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = table2_part().unwrap();
    let pose = resting_pose(&mesh, Rotation3::from_euler_angles(0.0, 0.0, 0.9), 0.0, 0.0);
    let spec = SceneSpec {
        camera: table2_camera().unwrap(),
        camera_pose: tilted_camera_pose(0.5, TABLE2_TILT_DEG.to_radians()),
        table: Some([0.5, 0.5]),
        objects: vec![SceneObject {
            mesh: mesh.clone(),
            pose,
        }],
        depth_noise: 0.3e-3,
        dropout: 0.02,
        seed: 4,
    };
    let truth = spec.camera_pose.inverse() * pose;
    let scene = Scan {
        cloud: render(&spec).unwrap().cloud,
        ..Scan::default()
    };
    let scan_path = dir.path().join("scan.ply");
    write_scan(
        &scan_path,
        &scene,
        ScanFormat::PlyBinary,
        LengthUnit::Millimetre,
    )
    .unwrap();
    let model = Scan {
        cloud: mesh.sample(20_000, 1).unwrap().cloud,
        ..Scan::default()
    };
    let model_path = dir.path().join("part.pcd");
    write_scan(
        &model_path,
        &model,
        ScanFormat::PcdBinaryCompressed,
        LengthUnit::Metre,
    )
    .unwrap();
    let out = dir.path().join("pose.json");
    let run = |unit: &str| {
        rotcal()
            .args(["pose", "--scene"])
            .arg(&scan_path)
            .arg("--model")
            .arg(&model_path)
            .args(["--unit", unit, "--model-unit", "m", "--force", "--out"])
            .arg(&out)
            .output()
            .unwrap()
    };
    let r = run("mm");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["success"], true);
    let equivalents = v["equivalent_poses"].as_array().unwrap();
    assert!(equivalents.iter().all(|p| p.as_array().unwrap().len() == 4));
    assert!(v["symmetry_axis"].is_null() || v["symmetry_axis"]["direction"].is_array());
    let m: Vec<f64> = v["pose"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
        .collect();
    let got = nalgebra::Matrix4::from_row_slice(&m);
    let got = nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::new(got[(0, 3)], got[(1, 3)], got[(2, 3)]),
        nalgebra::UnitQuaternion::from_matrix(&got.fixed_view::<3, 3>(0, 0).into_owned()),
    );
    let (dp, dr) = pose_distance(&got, &truth);
    assert!(dp < 0.5e-3 && dr.to_degrees() < 0.5, "{dp} m {dr} rad");
    // The same file read as metres: the units do not fit, and the error says so.
    let r = run("m");
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("unit"));
}
