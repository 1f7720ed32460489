//! Basic RRT (LaValle 1998) with goal bias.

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::tree::Tree;
use super::{
    check_positive, check_probability, run, Limits, PlanResult, Planner, Problem, SearchOutcome,
    SearchTree,
};
use crate::error::Result;
use crate::postprocess::PostProcess;
use crate::space::{distance, steer, ConfigurationSpace};

/// RRT settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RrtSettings {
    /// Extension step (the paper's `S_initial`).
    pub step: f64,
    /// Probability of steering toward the goal instead of a uniform sample.
    pub goal_bias: f64,
    /// Post-processing of the raw path.
    pub post: PostProcess,
}

impl RrtSettings {
    /// Step `step`, goal bias 0.05 (OMPL's default), no post-processing.
    pub fn new(step: f64) -> Self {
        Self {
            step,
            goal_bias: 0.05,
            post: PostProcess::NONE,
        }
    }
}

/// The RRT planner. The goal is connected as soon as a new node lies within one step of it and
/// the connecting motion is free.
#[derive(Debug, Clone, PartialEq)]
pub struct Rrt {
    /// Settings.
    pub settings: RrtSettings,
}

impl<const N: usize> Planner<N> for Rrt {
    fn name(&self) -> &'static str {
        "RRT"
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
        check_probability("goal_bias", st.goal_bias)?;
        run(
            space,
            problem,
            limits,
            seed,
            &st.post,
            |checker, rng, deadline| {
                let mut tree = Tree::new(problem.start);
                let bounds = *checker.space().bounds();
                let mut iterations = 0;
                let mut path = None;
                if checker.motion(&problem.start, &problem.goal)
                    && distance(&problem.start, &problem.goal) <= st.step
                {
                    path = Some(vec![problem.start, problem.goal]);
                }
                while path.is_none() && iterations < limits.max_iterations && !deadline.expired() {
                    iterations += 1;
                    let target = if rng.random::<f64>() < st.goal_bias {
                        problem.goal
                    } else {
                        bounds.sample(rng)
                    };
                    let near = tree.nearest(&target);
                    let new = steer(&tree.states[near], &target, st.step);
                    if !checker.motion(&tree.states[near], &new) {
                        continue;
                    }
                    let id = tree.add(new, near);
                    if distance(&new, &problem.goal) <= st.step
                        && checker.motion(&new, &problem.goal)
                    {
                        let goal_id = if new == problem.goal {
                            id
                        } else {
                            tree.add(problem.goal, id)
                        };
                        path = Some(tree.path_to(goal_id));
                    }
                }
                SearchOutcome {
                    path,
                    tree: SearchTree::from_trees([tree]),
                    iterations,
                }
            },
        )
    }
}
