//! Joint-space planning between two TCP poses.

use nalgebra::Isometry3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rotcal_core::kinematics::{ClosedFormIk, IkOptions, NumericIkOptions};

use super::arm_space::ArmSpace;
use crate::error::{PlanError, Result};
use crate::planner::{Limits, PlanResult, Planner, Problem};
use crate::space::{distance, ConfigurationSpace};

/// A planned arm motion.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmPlan<const N: usize> {
    /// The planner's result; its `path` (post-processed by the planner's settings, e.g. the
    /// improved RRT's pruning and B-spline smoothing) runs from `start_q` to `goal_q`.
    pub result: PlanResult<N>,
    /// The IK solution used for the start pose.
    pub start_q: [f64; N],
    /// The IK solution used for the goal pose.
    pub goal_q: [f64; N],
    /// Start/goal IK pairs tried (the last one solved).
    pub pairs_tried: usize,
}

/// Collision-free IK solutions of `pose`: every closed-form branch when the robot has a
/// spherical wrist (six joints), else numeric IK from the neutral pose and seven seeded random
/// starts, duplicates removed.
fn ik_candidates<const N: usize>(
    space: &ArmSpace<N>,
    pose: &Isometry3<f64>,
    what: &'static str,
    seed: u64,
) -> Result<Vec<[f64; N]>> {
    let robot = space.robot();
    let mut out: Vec<[f64; N]> = Vec::new();
    let mut push = |q: &[f64]| {
        if let Ok(q) = <[f64; N]>::try_from(q) {
            if space.bounds().contains(&q)
                && space.is_valid(&q)
                && out.iter().all(|o| distance(o, &q) > 1e-6)
            {
                out.push(q);
            }
        }
    };
    match ClosedFormIk::new(robot) {
        Ok(ik) => {
            let chain = *ik.chain();
            for sol in ik.solve(pose, &IkOptions::default())? {
                let mut q = robot.neutral();
                for (k, &j) in chain.iter().enumerate() {
                    q[j] = sol.q[k];
                }
                push(&q);
            }
        }
        Err(_) => {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut starts = vec![robot.neutral()];
            starts.extend((0..7).map(|_| robot.random_configuration(&mut rng)));
            for q0 in starts {
                let r = robot.ik_numeric(pose, &q0, &NumericIkOptions::default())?;
                if r.solved() {
                    push(&r.q);
                }
            }
        }
    }
    if out.is_empty() {
        return Err(PlanError::NoIkSolution { what });
    }
    Ok(out)
}

/// Plan from `start` to `goal` (TCP poses): all collision-free IK solutions of both poses are
/// paired, pairs are tried nearest (joint distance) first, and the first pair the planner
/// solves is returned. Errors when a pose has no collision-free IK solution; when no pair is
/// solved within `limits`, the last (unsolved) result is returned.
pub fn plan_between_poses<const N: usize, P: Planner<N>>(
    space: &ArmSpace<N>,
    planner: &P,
    start: &Isometry3<f64>,
    goal: &Isometry3<f64>,
    limits: &Limits,
    seed: u64,
) -> Result<ArmPlan<N>> {
    let starts = ik_candidates(space, start, "start", seed)?;
    let goals = ik_candidates(space, goal, "goal", seed.wrapping_add(1))?;
    let mut pairs: Vec<(f64, [f64; N], [f64; N])> = starts
        .iter()
        .flat_map(|s| goals.iter().map(move |g| (distance(s, g), *s, *g)))
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut last = None;
    for (k, (_, s, g)) in pairs.iter().enumerate() {
        let result = planner.solve(
            space,
            &Problem {
                start: *s,
                goal: *g,
            },
            limits,
            seed.wrapping_add(k as u64),
        )?;
        let solved = result.solved;
        let plan = ArmPlan {
            result,
            start_q: *s,
            goal_q: *g,
            pairs_tried: k + 1,
        };
        if solved {
            return Ok(plan);
        }
        last = Some(plan);
    }
    last.ok_or(PlanError::NoIkSolution { what: "start" })
}
