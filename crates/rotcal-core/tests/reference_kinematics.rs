//! Link poses and Jacobians of real URDFs against values from Pinocchio
//! (`../shared/robots/reference/*.json`).

mod common;

use common::{floats, reference_robot, to_robot_order};
use rotcal_core::JacobianFrame;

fn check_robot(name: &str) {
    let Some((robot, reference)) = reference_robot(name) else {
        return;
    };
    let names: Vec<&str> = reference["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert_eq!(names.len(), robot.dof(), "{name}: joint count");
    let mut worst_pose: f64 = 0.0;
    let mut worst_jac: f64 = 0.0;
    for sample in reference["samples"].as_array().unwrap() {
        let q = to_robot_order(&robot, &reference, &floats(&sample["q"]));
        let poses = robot.link_poses(&q).unwrap();
        for (link, expected) in sample["link_poses"].as_object().unwrap() {
            let f = robot
                .frame_index(link)
                .unwrap_or_else(|_| panic!("{name}: no frame {link}"));
            let m = poses[f].to_homogeneous();
            let e = floats(expected);
            for r in 0..4 {
                for c in 0..4 {
                    worst_pose = worst_pose.max((m[(r, c)] - e[4 * r + c]).abs());
                }
            }
        }
        let jac = robot.jacobian(&q, JacobianFrame::World).unwrap();
        let expected = sample["jacobian"].as_array().unwrap();
        for (r, row) in expected.iter().enumerate() {
            let row = to_robot_order(&robot, &reference, &floats(row));
            for (c, v) in row.iter().enumerate() {
                worst_jac = worst_jac.max((jac[(r, c)] - v).abs());
            }
        }
    }
    assert!(
        worst_pose < 1e-9,
        "{name}: worst link pose error {worst_pose:e}"
    );
    assert!(
        worst_jac < 1e-9,
        "{name}: worst Jacobian error {worst_jac:e}"
    );
}

#[test]
fn kr16_matches_reference() {
    check_robot("kr16_2");
}

#[test]
fn ur5_matches_reference() {
    check_robot("ur5");
}

#[test]
fn panda_matches_reference() {
    check_robot("panda");
}
