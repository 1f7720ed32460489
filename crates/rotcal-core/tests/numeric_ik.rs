//! Numeric IK: success rate on random reachable targets (UR5, Panda), statuses, bad input.

mod common;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rotcal_core::kinematics::{IkStatus, NumericIk, NumericIkOptions};
use rotcal_core::math::pose_distance;
use rotcal_core::{robots, Robot};

/// Fraction of random reachable targets solved from the neutral configuration.
fn success_rate(robot: &Robot, samples: usize) -> f64 {
    let mut solver = NumericIk::new(robot);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let start = robot.neutral();
    let options = NumericIkOptions::default();
    let mut solved = 0;
    for _ in 0..samples {
        let q = robot.random_configuration(&mut rng);
        let target = robot.fk(&q).unwrap();
        let r = solver.solve(robot, &target, &start, &options).unwrap();
        if r.solved() {
            assert!(robot.within_limits(&r.q));
            let (dp, dr) = pose_distance(&robot.fk(&r.q).unwrap(), &target);
            assert!(dp <= 1e-9 && dr <= 1e-9, "{dp:e} {dr:e}");
            solved += 1;
        }
    }
    solved as f64 / samples as f64
}

#[test]
fn ur5_success_rate() {
    let Some((robot, _)) = common::reference_robot("ur5") else {
        return;
    };
    let rate = success_rate(&robot, 2000);
    assert!(rate >= 0.995, "UR5 success rate {rate}");
}

#[test]
fn panda_success_rate() {
    let Some((robot, _)) = common::reference_robot("panda") else {
        return;
    };
    let rate = success_rate(&robot, 2000);
    assert!(rate >= 0.995, "Panda success rate {rate}");
}

#[test]
fn rotcal6_success_rate() {
    let robot = robots::rotcal6();
    let rate = success_rate(&robot, 2000);
    assert!(rate >= 0.995, "rotcal6 success rate {rate}");
}

#[test]
fn unreachable_target_is_reported() {
    let robot = robots::rotcal6();
    let far = nalgebra::Isometry3::translation(5.0, 0.0, 0.0);
    let r = robot
        .ik_numeric(&far, &robot.neutral(), &NumericIkOptions::default())
        .unwrap();
    assert_eq!(r.status, IkStatus::Unreachable);
    assert!(r.position_error > 3.0);
}

#[test]
fn limits_blocking_a_solution_are_reported() {
    // Reachable with joint 1 at 2.5 rad, but rotcal6 limits joint 1 to ±90°.
    let robot = robots::rotcal6();
    let wide = robot.with_position_limits(&[-3.1; 6], &[3.1; 6]).unwrap();
    let q = [2.5, 0.2, -0.3, 0.4, 0.6, 0.1];
    let target = wide.fk(&q).unwrap();
    let options = NumericIkOptions {
        max_restarts: 5,
        ..NumericIkOptions::default()
    };
    let r = robot
        .ik_numeric(&target, &robot.neutral(), &options)
        .unwrap();
    assert_eq!(r.status, IkStatus::JointLimits, "{r:?}");
    let unlimited = robot
        .ik_numeric(
            &target,
            &robot.neutral(),
            &NumericIkOptions {
                respect_limits: false,
                ..options
            },
        )
        .unwrap();
    assert!(unlimited.solved());
}

#[test]
fn bad_input_is_an_error() {
    let robot = robots::rotcal6();
    let t = robot.fk(&robot.neutral()).unwrap();
    assert!(robot
        .ik_numeric(&t, &[0.0; 5], &NumericIkOptions::default())
        .is_err());
    assert!(robot
        .ik_numeric(
            &t,
            &[f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0],
            &NumericIkOptions::default()
        )
        .is_err());
    let bad = NumericIkOptions {
        position_tolerance: 0.0,
        ..NumericIkOptions::default()
    };
    assert!(robot.ik_numeric(&t, &robot.neutral(), &bad).is_err());
}

#[test]
fn same_seed_same_answer() {
    let Some((robot, _)) = common::reference_robot("panda") else {
        return;
    };
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let q = robot.random_configuration(&mut rng);
    let target = robot.fk(&q).unwrap();
    let o = NumericIkOptions {
        seed: 42,
        ..NumericIkOptions::default()
    };
    let a = robot.ik_numeric(&target, &robot.neutral(), &o).unwrap();
    let b = robot.ik_numeric(&target, &robot.neutral(), &o).unwrap();
    assert_eq!(a, b);
}
