//! Many planning problems in one world, in parallel over the problems.

use std::sync::Arc;

use rayon::prelude::*;

use super::arm_space::{ArmModel, ArmSpace, MotionCheck};
use crate::error::Result;
use crate::planner::{Limits, PlanResult, Planner, Problem};

/// Solves every problem in `model`'s world with `planner`, in parallel over the problems
/// (rayon, bounded by `RAYON_NUM_THREADS`): problem `k` gets seed `seed + k` and a fresh
/// [`ArmSpace`] on the shared model, with the motion check `motion_check`. Results come in
/// problem order, each with its own outcome (a start in collision fails that problem only).
///
/// Every result is the one a sequential `planner.solve` with the same seed gives, whatever the
/// thread count, as long as `limits` has no time limit that cuts a search short.
pub fn plan_batch<const N: usize, P: Planner<N> + Sync>(
    planner: &P,
    model: &Arc<ArmModel<N>>,
    motion_check: MotionCheck,
    problems: &[Problem<N>],
    limits: &Limits,
    seed: u64,
) -> Vec<Result<PlanResult<N>>> {
    problems
        .par_iter()
        .enumerate()
        .map(|(k, problem)| {
            let mut space = ArmSpace::from_model(model.clone());
            space.set_motion_check(motion_check);
            planner.solve(&space, problem, limits, seed.wrapping_add(k as u64))
        })
        .collect()
}
