//! Closed-form IK test helpers: D-H robots, round trips over random configurations, and
//! pose / generating-configuration checks.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rotcal_core::kinematics::{ClosedFormIk, IkOptions, JacobianFrame};
use rotcal_core::math::{pose_distance, wrap_angle};
use rotcal_core::model::dh::DhTable;
use rotcal_core::Robot;

/// Solves `samples` random reachable poses; every solution must reproduce the target to 1e-9
/// and the generating configuration must be among them (away from singularities).
pub fn round_trip(robot: &Robot, samples: usize) -> ClosedFormIk {
    round_trip_with(robot, samples, false)
}

/// [`round_trip`] held to 1e-6 rad for every sample, singular or not, except where double
/// precision cannot tell: the smallest singular value of the Jacobian below 1e-8 (a pose
/// rounded to 1e-15 then leaves the joints free by more than 1e-6 rad along its direction,
/// e.g. two branches within 1e-7 of merging), at most once per 10,000 samples.
pub fn round_trip_strict(robot: &Robot, samples: usize) -> ClosedFormIk {
    round_trip_with(robot, samples, true)
}

fn round_trip_with(robot: &Robot, samples: usize, strict: bool) -> ClosedFormIk {
    let ik = ClosedFormIk::new(robot).unwrap();
    let tol = if strict { 1e-6 } else { 1e-7 };
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut worst_p: f64 = 0.0;
    let mut worst_r: f64 = 0.0;
    let mut missing = 0;
    let mut near_singular = 0;
    let mut total_solutions = 0;
    let mut full = robot.neutral();
    for _ in 0..samples {
        let q = robot.random_configuration(&mut rng);
        let target = robot.fk(&q).unwrap();
        let sols = ik.solve(&target, &IkOptions::default()).unwrap();
        total_solutions += sols.len();
        for s in &sols {
            for (k, &j) in ik.chain().iter().enumerate() {
                full[j] = s.q[k];
            }
            assert!(
                robot.within_limits(&full),
                "solution outside limits: {:?}",
                s.q
            );
            let (dp, dr) = pose_distance(&robot.fk(&full).unwrap(), &target);
            worst_p = worst_p.max(dp);
            worst_r = worst_r.max(dr);
        }
        let generating = sols.iter().any(|s| {
            ik.chain()
                .iter()
                .enumerate()
                .all(|(k, &j)| wrap_angle(s.q[k] - q[j]).abs() < tol)
        });
        if !generating && strict {
            let j = robot.jacobian(&q, JacobianFrame::World).unwrap();
            let chain: Vec<usize> = ik.chain().to_vec();
            let sigma = nalgebra::Matrix6::from_fn(|r, c| j[(r, chain[c])])
                .singular_values()
                .min();
            if sigma < 1e-8 {
                near_singular += 1;
            } else {
                missing += 1;
                eprintln!("{}: missing {q:?} among {:?}", robot.name(), sols);
            }
        } else if !generating {
            // Allowed only close to a singularity, where the solution is not isolated.
            let w = robot.manipulability(&q).unwrap();
            if w < 1e-6 || sols.iter().any(|s| s.singularity.any()) {
                near_singular += 1;
            } else {
                missing += 1;
                eprintln!("{}: missing {q:?} among {:?}", robot.name(), sols);
            }
        }
    }
    assert!(
        worst_p < 1e-9,
        "{}: worst position error {worst_p:e}",
        robot.name()
    );
    assert!(
        worst_r < 1e-9,
        "{}: worst rotation error {worst_r:e}",
        robot.name()
    );
    assert_eq!(
        missing,
        0,
        "{}: generating configuration missing {missing} times",
        robot.name()
    );
    let allowed = if strict {
        samples / 10_000
    } else {
        samples / 1000
    };
    assert!(
        near_singular <= allowed,
        "{}: {near_singular} near-singular samples",
        robot.name()
    );
    assert!(
        total_solutions >= samples,
        "{}: too few solutions",
        robot.name()
    );
    ik
}

/// A robot from standard D-H rows `(a, alpha_deg, d)`, joint limits ±`limit_deg`.
pub fn standard_dh(name: &str, rows: &[(f64, f64, f64)], limit_deg: f64) -> Robot {
    let mut text = format!("name = \"{name}\"\nconvention = \"standard\"\n");
    for (i, (a, alpha, d)) in rows.iter().enumerate() {
        text += &format!(
            "[[joints]]\nname = \"j{}\"\na = {a:?}\nalpha_deg = {alpha:?}\nd = {d:?}\nlower_deg = {}\nupper_deg = {limit_deg:?}\n",
            i + 1,
            -limit_deg
        );
    }
    DhTable::from_toml_str(&text, name)
        .unwrap()
        .to_robot()
        .unwrap()
}

/// Checks that every solution reproduces `q`'s pose and, when `expect_generating`, that `q`
/// itself is among them within `tol` rad.
pub fn check_pose_and_generating(robot: &Robot, q: &[f64], expect_generating: Option<f64>) {
    let ik = ClosedFormIk::new(robot).unwrap();
    let target = robot.fk(q).unwrap();
    let options = IkOptions {
        seed: Some(&[q[0], q[1], q[2], q[3], q[4], q[5]]),
        ..IkOptions::default()
    };
    let sols = ik.solve(&target, &options).unwrap();
    assert!(!sols.is_empty(), "{}: no solution for {q:?}", robot.name());
    for s in &sols {
        let (dp, dr) = pose_distance(&robot.fk(&s.q).unwrap(), &target);
        assert!(
            dp < 1e-9 && dr < 1e-9,
            "{}: {q:?}: {dp:e} {dr:e}",
            robot.name()
        );
    }
    if let Some(tol) = expect_generating {
        let best = sols
            .iter()
            .map(|s| {
                (0..6)
                    .map(|k| wrap_angle(s.q[k] - q[k]).abs())
                    .fold(0.0, f64::max)
            })
            .fold(f64::INFINITY, f64::min);
        assert!(
            best < tol,
            "{}: {q:?}: nearest solution {best:e} away",
            robot.name()
        );
    }
}
