//! Cartesian (linear + SLERP) paths mapped to joint space.

mod common;

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rotcal_core::kinematics::cartesian::{
    interpolate_pose, joint_path, linear_path, linear_path_with_resolution, CartesianOptions,
};
use rotcal_core::math::pose_distance;
use rotcal_core::{robots, CoreError};

#[test]
fn interpolation_is_linear_and_slerp() {
    let a = Isometry3::from_parts(
        Vector3::new(0.1, 0.2, 0.3).into(),
        UnitQuaternion::identity(),
    );
    let b = Isometry3::from_parts(
        Vector3::new(0.5, -0.2, 0.7).into(),
        UnitQuaternion::from_euler_angles(0.0, 0.0, 1.0),
    );
    let m = interpolate_pose(&a, &b, 0.25);
    assert!((m.translation.vector - Vector3::new(0.2, 0.1, 0.4)).norm() < 1e-15);
    assert!((m.rotation.euler_angles().2 - 0.25).abs() < 1e-12);
    let path = linear_path(&a, &b, 11).unwrap();
    assert_eq!(path.len(), 11);
    assert_eq!(path[0], a);
    let (dp, dr) = pose_distance(&path[10], &b);
    assert!(dp < 1e-15 && dr < 1e-12);
    assert!(linear_path(&a, &b, 1).is_err());
    let fine = linear_path_with_resolution(&a, &b, 0.01, 0.01).unwrap();
    for w in fine.windows(2) {
        let (dp, dr) = pose_distance(&w[0], &w[1]);
        assert!(dp <= 0.01 + 1e-12 && dr <= 0.01 + 1e-12);
    }
}

#[test]
fn straight_line_on_rotcal6_stays_on_its_branch() {
    let robot = robots::rotcal6();
    let q0 = [0.1, 0.2, -0.2, 0.3, 0.6, 0.1];
    let start = robot.fk(&q0).unwrap();
    let goal = Isometry3::from_parts(
        (start.translation.vector + Vector3::new(-0.10, 0.15, -0.05)).into(),
        start.rotation * UnitQuaternion::from_euler_angles(0.2, -0.1, 0.3),
    );
    let poses = linear_path_with_resolution(&start, &goal, 0.005, 0.01).unwrap();
    let qs = joint_path(&robot, &poses, &q0, &CartesianOptions::default()).unwrap();
    assert_eq!(qs.len(), poses.len());
    for (q, pose) in qs.iter().zip(&poses) {
        let (dp, dr) = pose_distance(&robot.fk(q).unwrap(), pose);
        assert!(dp < 1e-9 && dr < 1e-9);
    }
    for (a, b) in q0.iter().zip(&qs[0]) {
        assert!(
            (a - b).abs() < 1e-9,
            "first sample must be the start configuration"
        );
    }
}

#[test]
fn unreachable_sample_is_named() {
    let robot = robots::rotcal6();
    let q0 = [0.0, 0.2, -0.2, 0.0, 0.6, 0.0];
    let start = robot.fk(&q0).unwrap();
    let goal = Isometry3::from_parts(
        (start.translation.vector + Vector3::new(2.0, 0.0, 0.0)).into(),
        start.rotation,
    );
    let poses = linear_path(&start, &goal, 50).unwrap();
    match joint_path(&robot, &poses, &q0, &CartesianOptions::default()) {
        Err(CoreError::CartesianPath {
            index,
            count,
            reason,
        }) => {
            assert!(index > 0 && index < 50 && count == 50, "{index}");
            assert!(reason.contains("unreachable"), "{reason}");
        }
        other => panic!("expected a path error, got {other:?}"),
    }
}

#[test]
fn numeric_fallback_for_ur5() {
    let Some((robot, _)) = common::reference_robot("ur5") else {
        return;
    };
    let q0 = [0.3, -1.2, 1.4, -1.5, -1.4, 0.2];
    let start = robot.fk(&q0).unwrap();
    let goal = Isometry3::from_parts(
        (start.translation.vector + Vector3::new(0.05, 0.1, -0.05)).into(),
        start.rotation,
    );
    let poses = linear_path(&start, &goal, 40).unwrap();
    let qs = joint_path(&robot, &poses, &q0, &CartesianOptions::default()).unwrap();
    for (q, pose) in qs.iter().zip(&poses) {
        let (dp, dr) = pose_distance(&robot.fk(q).unwrap(), pose);
        assert!(dp < 1e-9 && dr < 1e-9);
    }
}
