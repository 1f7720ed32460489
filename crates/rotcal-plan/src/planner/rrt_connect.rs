//! RRT-Connect (Kuffner & LaValle 2000): two trees, EXTEND one toward a sample, CONNECT the
//! other greedily toward the new node, swap.

use serde::{Deserialize, Serialize};

use super::tree::Tree;
use super::{
    check_positive, run, Checker, Limits, PlanResult, Planner, Problem, SearchOutcome, SearchTree,
};
use crate::error::Result;
use crate::postprocess::PostProcess;
use crate::space::{steer, ConfigurationSpace};

/// RRT-Connect settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RrtConnectSettings {
    /// Extension step.
    pub step: f64,
    /// Post-processing of the raw path.
    pub post: PostProcess,
}

impl RrtConnectSettings {
    /// Step `step`, no post-processing.
    pub fn new(step: f64) -> Self {
        Self {
            step,
            post: PostProcess::NONE,
        }
    }
}

/// The RRT-Connect planner.
#[derive(Debug, Clone, PartialEq)]
pub struct RrtConnect {
    /// Settings.
    pub settings: RrtConnectSettings,
}

/// Greedy CONNECT of `tree` toward `target` with fixed steps; returns the last node added (or
/// the nearest node when the first step is blocked) and whether `target` was reached.
pub(crate) fn connect<const N: usize, S: ConfigurationSpace<N>>(
    checker: &Checker<N, S>,
    tree: &mut Tree<N>,
    target: &[f64; N],
    step: f64,
) -> (usize, bool) {
    let mut cur = tree.nearest(target);
    loop {
        let new = steer(&tree.states[cur], target, step);
        if !checker.motion(&tree.states[cur], &new) {
            return (cur, false);
        }
        cur = tree.add(new, cur);
        if new == *target {
            return (cur, true);
        }
    }
}

/// Join the two trees' root paths at a common state: `a` ends at the meeting node, `b` too.
pub(crate) fn join<const N: usize>(
    a: &Tree<N>,
    a_node: usize,
    b: &Tree<N>,
    b_node: usize,
    a_is_start: bool,
) -> Vec<[f64; N]> {
    let mut pa = a.path_to(a_node);
    let mut pb = b.path_to(b_node);
    if !a_is_start {
        std::mem::swap(&mut pa, &mut pb);
    }
    // pa: start .. meet, pb: goal .. meet.
    pb.pop();
    pa.extend(pb.into_iter().rev());
    pa
}

impl<const N: usize> Planner<N> for RrtConnect {
    fn name(&self) -> &'static str {
        "RRT-Connect"
    }

    fn solve<S: ConfigurationSpace<N>>(
        &self,
        space: &S,
        problem: &Problem<N>,
        limits: &Limits,
        seed: u64,
    ) -> Result<PlanResult<N>> {
        let st = self.settings;
        check_positive("step", st.step)?;
        run(
            space,
            problem,
            limits,
            seed,
            &st.post,
            |checker, rng, deadline| {
                let bounds = *checker.space().bounds();
                let mut trees = [Tree::new(problem.start), Tree::new(problem.goal)];
                let mut a = 0; // index of the tree that extends
                let mut iterations = 0;
                let mut path = None;
                while iterations < limits.max_iterations && !deadline.expired() {
                    iterations += 1;
                    let sample = bounds.sample(rng);
                    let (ta, tb) = split(&mut trees, a);
                    let near = ta.nearest(&sample);
                    let new = steer(&ta.states[near], &sample, st.step);
                    if checker.motion(&ta.states[near], &new) {
                        let id = ta.add(new, near);
                        let (bid, reached) = connect(checker, tb, &new, st.step);
                        if reached {
                            path = Some(join(ta, id, tb, bid, a == 0));
                            break;
                        }
                    }
                    a = 1 - a;
                }
                SearchOutcome {
                    path,
                    tree: SearchTree::from_trees(trees),
                    iterations,
                }
            },
        )
    }
}

/// Mutable access to element `a` of a pair and the other one.
pub(crate) fn split<T>(trees: &mut [T; 2], a: usize) -> (&mut T, &mut T) {
    let (x, y) = trees.split_at_mut(1);
    if a == 0 {
        (&mut x[0], &mut y[0])
    } else {
        (&mut y[0], &mut x[0])
    }
}
