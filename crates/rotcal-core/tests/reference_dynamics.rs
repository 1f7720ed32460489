//! Inverse dynamics, mass matrix, gravity torque and forward dynamics (Cholesky and ABA) of
//! real URDFs against Pinocchio (`../shared/robots/reference/*.json`).
//!
//! Tolerance, per entry: `|x - ref| <= 1e-9 * max(1, |ref|)`.

mod common;

use common::{floats, reference_robot, to_robot_order};
use rotcal_core::Robot;

const TOL: f64 = 1e-9;

/// Worst `|x - ref| / max(1, |ref|)` over the entries.
fn worst(x: &[f64], expected: &[f64]) -> f64 {
    assert_eq!(x.len(), expected.len());
    x.iter()
        .zip(expected)
        .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
        .fold(0.0, f64::max)
}

/// Reorders a reference matrix (rows and columns in the reference's joint order).
fn matrix_in_robot_order(
    robot: &Robot,
    reference: &serde_json::Value,
    m: &serde_json::Value,
) -> Vec<f64> {
    let rows: Vec<Vec<f64>> = m.as_array().unwrap().iter().map(floats).collect();
    let n = rows.len();
    let names: Vec<&str> = reference["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    let perm: Vec<usize> = robot
        .joint_names()
        .iter()
        .map(|n| names.iter().position(|m| m == n).unwrap())
        .collect();
    let mut out = vec![0.0; n * n];
    for r in 0..n {
        for c in 0..n {
            out[r * n + c] = rows[perm[r]][perm[c]];
        }
    }
    out
}

fn check_robot(name: &str) {
    let Some((robot, reference)) = reference_robot(name) else {
        return;
    };
    let n = robot.dof();
    let mut data = robot.dynamics_data();
    let opts = rotcal_core::DynamicsOptions::default();
    let samples = reference["samples"].as_array().unwrap();
    assert!(!samples.is_empty());
    let (mut w_tau, mut w_m, mut w_g, mut w_chol, mut w_aba) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for sample in samples {
        let get = |key: &str| to_robot_order(&robot, &reference, &floats(&sample[key]));
        let (q, v, a) = (get("q"), get("v"), get("a"));
        let tau = robot.rnea(&q, &v, &a, &opts, &mut data).unwrap().to_vec();
        w_tau = w_tau.max(worst(&tau, &get("tau")));
        let m = robot.mass_matrix(&q, &opts, &mut data).unwrap();
        let m_rows: Vec<f64> = (0..n * n).map(|k| m[(k / n, k % n)]).collect();
        w_m = w_m.max(worst(
            &m_rows,
            &matrix_in_robot_order(&robot, &reference, &sample["M"]),
        ));
        let g = robot.gravity_torque(&q, &opts, &mut data).unwrap().to_vec();
        w_g = w_g.max(worst(&g, &get("g")));
        let (tau_fd, qdd) = (get("tau_fd"), get("qdd"));
        let chol = robot
            .forward_dynamics(&q, &v, &tau_fd, &opts, &mut data)
            .unwrap()
            .to_vec();
        w_chol = w_chol.max(worst(&chol, &qdd));
        let aba = robot
            .aba(&q, &v, &tau_fd, &opts, &mut data)
            .unwrap()
            .to_vec();
        w_aba = w_aba.max(worst(&aba, &qdd));
    }
    eprintln!(
        "{name}: worst relative error tau {w_tau:.2e}, M {w_m:.2e}, g {w_g:.2e}, \
         FD Cholesky {w_chol:.2e}, ABA {w_aba:.2e}"
    );
    assert!(w_tau <= TOL, "{name}: RNEA error {w_tau:e}");
    assert!(w_m <= TOL, "{name}: mass matrix error {w_m:e}");
    assert!(w_g <= TOL, "{name}: gravity torque error {w_g:e}");
    assert!(
        w_chol <= TOL,
        "{name}: Cholesky forward dynamics error {w_chol:e}"
    );
    assert!(w_aba <= TOL, "{name}: ABA error {w_aba:e}");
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
