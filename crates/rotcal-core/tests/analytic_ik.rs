//! Closed-form IK: round trips on 10,000 seeded configurations of rotcal6 and the KUKA KR16.

mod common;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rotcal_core::kinematics::{IkOptions, SphericalWristIk};
use rotcal_core::math::{pose_distance, wrap_angle};
use rotcal_core::{robots, CoreError, Robot};

/// Solves 10,000 random reachable poses; every solution must reproduce the target to 1e-9 and
/// the generating configuration must be among them (away from singularities).
fn round_trip(robot: &Robot, samples: usize) {
    let ik = SphericalWristIk::new(robot).unwrap();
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
                .all(|(k, &j)| wrap_angle(s.q[k] - q[j]).abs() < 1e-7)
        });
        if !generating {
            // Allowed only close to a singularity, where the solution is not isolated.
            let w = robot.manipulability(&q).unwrap();
            if w < 1e-4 || sols.iter().any(|s| s.singularity.any()) {
                near_singular += 1;
            } else {
                missing += 1;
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
    assert!(
        near_singular * 1000 <= samples,
        "{}: {near_singular} near-singular samples",
        robot.name()
    );
    assert!(
        total_solutions >= samples,
        "{}: too few solutions",
        robot.name()
    );
}

#[test]
fn rotcal6_round_trip() {
    round_trip(&robots::rotcal6(), 10_000);
}

#[test]
fn kr16_round_trip() {
    let Some((robot, _)) = common::reference_robot("kr16_2") else {
        return;
    };
    round_trip(&robot, 10_000);
}

#[test]
fn rotcal6_has_poses_with_eight_distinct_solutions() {
    let robot = robots::rotcal6();
    let ik = SphericalWristIk::new(&robot).unwrap();
    let options = IkOptions {
        respect_limits: false,
        ..IkOptions::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut eight = 0;
    for _ in 0..200 {
        let q = robot.random_configuration(&mut rng);
        let target = robot.fk(&q).unwrap();
        let sols = ik.solve(&target, &options).unwrap();
        assert!(sols.len() <= 8);
        if sols.len() == 8 {
            eight += 1;
            for (i, a) in sols.iter().enumerate() {
                let (dp, dr) = pose_distance(&robot.fk(&a.q).unwrap(), &target);
                assert!(dp < 1e-9 && dr < 1e-9);
                for b in &sols[i + 1..] {
                    let d: f64 =
                        a.q.iter()
                            .zip(b.q.iter())
                            .map(|(x, y)| wrap_angle(x - y).abs())
                            .sum();
                    assert!(d > 1e-6, "duplicate solutions {:?} {:?}", a.q, b.q);
                }
            }
        }
    }
    assert!(eight > 0, "no pose with eight solutions among 200");
}

#[test]
fn solutions_sorted_by_seed_distance() {
    let robot = robots::rotcal6();
    let ik = SphericalWristIk::new(&robot).unwrap();
    let q = [0.1, 0.3, 0.2, -0.6, 0.8, 1.0];
    let target = robot.fk(&q).unwrap();
    let seed = [0.12, 0.28, 0.21, -0.55, 0.82, 0.97];
    let options = IkOptions {
        seed: Some(&seed),
        respect_limits: false,
        ..IkOptions::default()
    };
    let sols = ik.solve(&target, &options).unwrap();
    for (a, b) in q.iter().zip(sols[0].q.iter()) {
        assert!((a - b).abs() < 1e-9);
    }
    let nearest = ik.solve_nearest(&target, &seed).unwrap();
    assert_eq!(nearest.q, sols[0].q);
}

#[test]
fn wrist_singularity_is_flagged_and_solved() {
    let robot = robots::rotcal6();
    let ik = SphericalWristIk::new(&robot).unwrap();
    let q = [0.2, 0.1, -0.3, 0.4, 0.0, 0.3];
    let target = robot.fk(&q).unwrap();
    let seed = [0.2, 0.1, -0.3, 0.9, 0.0, 0.0];
    let options = IkOptions {
        seed: Some(&seed),
        ..IkOptions::default()
    };
    let sols = ik.solve(&target, &options).unwrap();
    assert!(!sols.is_empty());
    assert!(sols[0].singularity.wrist);
    // Joint 4 comes from the seed; joint 6 takes up the difference.
    assert!((sols[0].q[3] - 0.9).abs() < 1e-12);
    let (dp, dr) = pose_distance(&robot.fk(&sols[0].q).unwrap(), &target);
    assert!(dp < 1e-9 && dr < 1e-9, "{dp:e} {dr:e}");
}

#[test]
fn shoulder_singularity_is_flagged_and_solved() {
    // Put the wrist centre on axis 1: choose q2, q3 such that the wrist centre's horizontal
    // distance from axis 1 vanishes. Search q3 for a fixed q2 by bisection on that distance.
    let robot = robots::rotcal6()
        .with_position_limits(&[-3.0; 6], &[3.0; 6])
        .unwrap();
    let ik = SphericalWristIk::new(&robot).unwrap();
    let wc = |q: &[f64]| {
        let t = robot.fk(q).unwrap();
        // wrist centre = TCP - d6 along the tool z axis.
        t.translation.vector - t.rotation * nalgebra::Vector3::z() * 0.080
    };
    let radial = |q3: f64| {
        let q = [0.0, -1.2, q3, 0.0, 0.5, 0.0];
        wc(&q).x
    };
    let (mut lo, mut hi) = (-3.0, 3.0);
    let mut found = None;
    for k in 0..60 {
        let a = -3.0 + 0.1 * k as f64;
        if radial(a).signum() != radial(a + 0.1).signum() {
            lo = a;
            hi = a + 0.1;
            found = Some(());
            break;
        }
    }
    assert!(found.is_some(), "no shoulder-singular configuration found");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if radial(lo).signum() == radial(mid).signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let q = [0.4, -1.2, 0.5 * (lo + hi), 0.3, 0.5, 0.2];
    let target = robot.fk(&q).unwrap();
    let seed = [0.7, -1.2, q[2], 0.3, 0.5, 0.2];
    let sols = ik
        .solve(
            &target,
            &IkOptions {
                seed: Some(&seed),
                ..IkOptions::default()
            },
        )
        .unwrap();
    assert!(!sols.is_empty());
    assert!(sols[0].singularity.shoulder);
    assert!(
        (sols[0].q[0] - 0.7).abs() < 1e-12,
        "joint 1 should come from the seed"
    );
    let (dp, dr) = pose_distance(&robot.fk(&sols[0].q).unwrap(), &target);
    assert!(dp < 1e-8 && dr < 1e-8, "{dp:e} {dr:e}");
}

#[test]
fn unreachable_pose_has_no_solution() {
    let robot = robots::rotcal6();
    let ik = SphericalWristIk::new(&robot).unwrap();
    let far = nalgebra::Isometry3::translation(3.0, 0.0, 0.5);
    assert!(ik.solve(&far, &IkOptions::default()).unwrap().is_empty());
    let err = ik.solve_nearest(&far, &[0.0; 6]).unwrap_err();
    assert!(err.to_string().contains("out of reach"), "{err}");
    let mut bad = far;
    bad.translation.vector.x = f64::NAN;
    assert!(ik.solve(&bad, &IkOptions::default()).is_err());
}

#[test]
fn all_turns_enumerates_equivalent_angles() {
    let Some((robot, _)) = common::reference_robot("kr16_2") else {
        return;
    };
    let ik = SphericalWristIk::new(&robot).unwrap();
    // KR16 joints 4 and 6 have ±350°: most angles have two equivalents within limits.
    let q = [0.3, -1.0, 0.8, 0.5, 0.7, -0.2];
    let target = robot.fk(&q).unwrap();
    let one = ik.solve(&target, &IkOptions::default()).unwrap();
    let all = ik
        .solve(
            &target,
            &IkOptions {
                all_turns: true,
                ..IkOptions::default()
            },
        )
        .unwrap();
    assert!(all.len() > one.len(), "{} vs {}", all.len(), one.len());
    for (i, a) in all.iter().enumerate() {
        assert!(robot.within_limits(&a.q));
        let (dp, dr) = pose_distance(&robot.fk(&a.q).unwrap(), &target);
        assert!(dp < 1e-9 && dr < 1e-9);
        assert!(all[i + 1..].iter().all(|b| b.q != a.q), "duplicate");
    }
}

#[test]
fn robots_outside_the_class_are_named() {
    if let Some((ur5, _)) = common::reference_robot("ur5") {
        match SphericalWristIk::new(&ur5) {
            Err(CoreError::NotAnalyticClass(m)) => assert!(m.contains("do not meet"), "{m}"),
            other => panic!("UR5 accepted: {other:?}"),
        }
    }
    if let Some((panda, _)) = common::reference_robot("panda") {
        match SphericalWristIk::new(&panda) {
            Err(CoreError::NotAnalyticClass(m)) => assert!(m.contains("7 movable joints"), "{m}"),
            other => panic!("Panda accepted: {other:?}"),
        }
    }
}
