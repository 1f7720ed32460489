//! `plan_batch`: many problems in one world, in parallel; each result equals the sequential
//! plan with the same seed, for one thread and for several; a bad problem fails alone.

use std::sync::Arc;
use std::time::Duration;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rotcal_core::robots::rotcal6;
use rotcal_plan::collision::{
    plan_batch, three_workstations, ArmModel, ArmSpace, CollisionWorld, ModelOptions, MotionCheck,
    RobotCollisionModel,
};
use rotcal_plan::{
    ConfigurationSpace, Limits, PlanResult, Planner, PostProcess, Problem, RrtConnect,
    RrtConnectSettings,
};

fn model() -> Arc<ArmModel<6>> {
    let robot = rotcal6();
    let collision = RobotCollisionModel::capsules(&robot, 0.06, &ModelOptions::default()).unwrap();
    let world = CollisionWorld::new(&three_workstations()).unwrap();
    Arc::new(ArmModel::new(robot, collision, world, 0.02).unwrap())
}

/// Seeded collision-free start/goal pairs, and one problem whose start is in collision.
fn problems(model: &Arc<ArmModel<6>>) -> (Vec<Problem<6>>, usize) {
    let space = ArmSpace::from_model(model.clone());
    let robot = rotcal6();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut free = Vec::new();
    let mut colliding = None;
    while free.len() < 14 || colliding.is_none() {
        let q = <[f64; 6]>::try_from(robot.random_configuration(&mut rng)).unwrap();
        if space.is_valid(&q) {
            free.push(q);
        } else if colliding.is_none() {
            colliding = Some(q);
        }
    }
    let mut out: Vec<Problem<6>> = free
        .chunks_exact(2)
        .map(|p| Problem {
            start: p[0],
            goal: p[1],
        })
        .collect();
    let bad = 3;
    out.insert(
        bad,
        Problem {
            start: colliding.unwrap(),
            goal: free[0],
        },
    );
    (out, bad)
}

/// The outcome without its wall-clock times.
fn outcome(r: &PlanResult<6>) -> (bool, Vec<[f64; 6]>, f64, usize, u64) {
    (
        r.solved,
        r.path.clone(),
        r.cost,
        r.iterations,
        r.collision_checks,
    )
}

#[test]
fn a_batch_equals_the_sequential_plans_for_any_thread_count() {
    let model = model();
    let (problems, bad) = problems(&model);
    let planner = RrtConnect {
        settings: RrtConnectSettings::vamp(1.0, PostProcess::shortest()),
    };
    let limits = Limits::new(20_000, Duration::from_secs(3600));
    let seed = 40;
    let sequential: Vec<_> = problems
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let space = ArmSpace::from_model(model.clone());
            planner.solve(&space, p, &limits, seed + k as u64)
        })
        .collect();
    assert!(sequential[bad].is_err(), "the colliding start is refused");
    let solved = sequential.iter().flatten().filter(|r| r.solved).count();
    assert!(solved >= 6, "only {solved} of 7 free problems solved");
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let batch = pool.install(|| {
            plan_batch(
                &planner,
                &model,
                MotionCheck::CertifiedPath,
                &problems,
                &limits,
                seed,
            )
        });
        assert_eq!(batch.len(), problems.len());
        for (k, (b, s)) in batch.iter().zip(&sequential).enumerate() {
            match (b, s) {
                (Ok(b), Ok(s)) => {
                    assert_eq!(outcome(b), outcome(s), "problem {k}, {threads} threads")
                }
                (Err(b), Err(s)) => assert_eq!(b.to_string(), s.to_string()),
                _ => panic!("problem {k}, {threads} threads: {b:?} against {s:?}"),
            }
        }
    }
    assert!(plan_batch(
        &planner,
        &model,
        MotionCheck::CertifiedPath,
        &[],
        &limits,
        0
    )
    .is_empty());
}
