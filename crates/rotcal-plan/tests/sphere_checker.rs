//! The sphere fast path against the parry path on the shipped MotionBenchMaker problems
//! (skipped without ../shared).
mod common;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rotcal_plan::collision::{ArmSpace, CollisionWorld};
use rotcal_plan::motionbench::{load_robot, MbmScenario, SCENARIOS};
use rotcal_plan::space::interpolate;
use rotcal_plan::ConfigurationSpace;

/// Verdicts of both paths on random configurations and on states along the start-goal line
/// (which pass close to obstacles). Both paths are exact (closed-form distances here, parry's
/// exact point queries there), so the verdicts must be identical: the documented tolerance is
/// floating-point rounding (~1e-15 m) at exact contact, which random states do not hit.
fn agree<const N: usize>(robot_name: &str, per_problem: usize) {
    let Some(dir) = common::mbm_dir() else { return };
    let robot = load_robot(&dir, robot_name).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut free, mut hit) = (0, 0);
    for sc in SCENARIOS {
        let file = MbmScenario::from_file(dir.join(robot_name).join(format!("{sc}.json"))).unwrap();
        for p in file.problems.iter().take(3) {
            let world = CollisionWorld::new(&p.obstacles().unwrap()).unwrap();
            let fast =
                ArmSpace::<N>::new(robot.robot.clone(), robot.model.clone(), world, 0.02).unwrap();
            let world = CollisionWorld::new(&p.obstacles().unwrap()).unwrap();
            let mut slow =
                ArmSpace::<N>::new(robot.robot.clone(), robot.model.clone(), world, 0.02).unwrap();
            assert!(fast.sphere_checker_active(), "{sc}: fast path not used");
            assert!(!slow.set_sphere_checker(false));
            let q = |v: &[f64]| <[f64; N]>::try_from(v).unwrap();
            let (s, g) = (q(&p.start), q(&p.goal));
            let mut states: Vec<[f64; N]> = (0..=60)
                .map(|k| interpolate(&s, &g, k as f64 / 60.0))
                .collect();
            states.extend((0..per_problem).map(|_| {
                <[f64; N]>::try_from(robot.robot.random_configuration(&mut rng)).unwrap()
            }));
            for x in &states {
                let (a, b) = (fast.is_valid(x), slow.is_valid(x));
                assert_eq!(
                    a, b,
                    "{robot_name} {sc} problem {}: verdicts differ at {x:?}",
                    p.id
                );
                if a {
                    free += 1;
                } else {
                    hit += 1;
                }
            }
        }
    }
    // Both verdicts occur often enough for the comparison to mean something.
    assert!(
        free > 200 && hit > 200,
        "{robot_name}: {free} free, {hit} in collision"
    );
}

#[test]
fn ur5_sphere_checker_agrees_with_parry() {
    agree::<6>("ur5", 300);
}

#[test]
fn panda_sphere_checker_agrees_with_parry() {
    agree::<7>("panda", 300);
}
