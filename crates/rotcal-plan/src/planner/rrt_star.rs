//! RRT* (Karaman & Frazzoli 2011): choose-parent and rewire within a shrinking radius.

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::tree::Tree;
use super::{
    check_positive, check_probability, run, Limits, PlanResult, Planner, Problem, SearchOutcome,
    SearchTree,
};
use crate::error::Result;
use crate::postprocess::PostProcess;
use crate::space::{distance, steer, Bounds, ConfigurationSpace};

/// RRT* settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RrtStarSettings {
    /// Extension step.
    pub step: f64,
    /// Probability of steering toward the goal.
    pub goal_bias: f64,
    /// Factor on OMPL's `gamma_RRT*` (> 1 for asymptotic optimality); 1.1 as in OMPL.
    pub rewire_factor: f64,
    /// Cap on the rewiring radius, in steps (OMPL caps at one step; 2 rewires more).
    pub max_radius_steps: f64,
    /// Stop at the first solution instead of using all iterations to improve it.
    pub stop_at_first_solution: bool,
    /// Post-processing of the raw path.
    pub post: PostProcess,
}

impl RrtStarSettings {
    /// Step `step`, goal bias 0.05, rewire factor 1.1, radius cap of 2 steps, anytime mode.
    pub fn new(step: f64) -> Self {
        Self {
            step,
            goal_bias: 0.05,
            rewire_factor: 1.1,
            max_radius_steps: 2.0,
            stop_at_first_solution: false,
            post: PostProcess::NONE,
        }
    }
}

/// The RRT* planner. The rewiring radius is `min(gamma (ln n / n)^(1/N), max_radius_steps *
/// step)` with `gamma = rewire_factor * 2 (1 + 1/N)^(1/N) (V / zeta_N)^(1/N)`, `V` the bounds
/// volume (an upper bound of the free volume) and `zeta_N` the unit-ball volume.
#[derive(Debug, Clone, PartialEq)]
pub struct RrtStar {
    /// Settings.
    pub settings: RrtStarSettings,
}

fn unit_ball_volume(n: usize) -> f64 {
    // zeta_n = pi^(n/2) / Gamma(n/2 + 1), by the recurrence zeta_n = 2 pi / n * zeta_{n-2}.
    let (mut v, start) = if n.is_multiple_of(2) {
        (1.0, 2)
    } else {
        (2.0, 3)
    };
    let mut k = start;
    while k <= n {
        v *= 2.0 * std::f64::consts::PI / k as f64;
        k += 2;
    }
    v
}

fn gamma<const N: usize>(bounds: &Bounds<N>, factor: f64) -> f64 {
    let d = N as f64;
    let volume: f64 = (0..N).map(|i| bounds.upper[i] - bounds.lower[i]).product();
    factor * 2.0 * (1.0 + 1.0 / d).powf(1.0 / d) * (volume / unit_ball_volume(N)).powf(1.0 / d)
}

impl<const N: usize> Planner<N> for RrtStar {
    fn name(&self) -> &'static str {
        "RRT*"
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
        check_positive("rewire_factor", st.rewire_factor)?;
        check_positive("max_radius_steps", st.max_radius_steps)?;
        check_probability("goal_bias", st.goal_bias)?;
        run(
            space,
            problem,
            limits,
            seed,
            &st.post,
            |checker, rng, deadline| {
                let bounds = *checker.space().bounds();
                let g = gamma(&bounds, st.rewire_factor);
                let mut tree = Tree::new(problem.start);
                let mut best: Option<(usize, f64)> = None; // (node that connects to the goal, total cost)
                let mut near = Vec::new();
                let mut iterations = 0;
                let goal = problem.goal;
                let consider_goal = |tree: &Tree<N>, id: usize, best: &mut Option<(usize, f64)>| {
                    let d = distance(&tree.states[id], &goal);
                    let total = tree.cost[id] + d;
                    if d <= st.step
                        && best.is_none_or(|(_, c)| total < c)
                        && checker.motion(&tree.states[id], &goal)
                    {
                        *best = Some((id, total));
                    }
                };
                consider_goal(&tree, 0, &mut best);
                while iterations < limits.max_iterations && !deadline.expired() {
                    if st.stop_at_first_solution && best.is_some() {
                        break;
                    }
                    iterations += 1;
                    let target = if rng.random::<f64>() < st.goal_bias {
                        goal
                    } else {
                        bounds.sample(rng)
                    };
                    let nearest = tree.nearest(&target);
                    let new = steer(&tree.states[nearest], &target, st.step);
                    if !checker.motion(&tree.states[nearest], &new) {
                        continue;
                    }
                    let n = tree.len() as f64 + 1.0;
                    let radius =
                        (g * (n.ln() / n).powf(1.0 / N as f64)).min(st.max_radius_steps * st.step);
                    tree.index().within(&new, radius, &mut near);
                    // Choose the parent of least cost among the free neighbours.
                    let mut parent = nearest;
                    let mut parent_cost =
                        tree.cost[nearest] + distance(&tree.states[nearest], &new);
                    let mut free = Vec::with_capacity(near.len());
                    for &(j, d2) in &near {
                        let c = tree.cost[j] + d2.sqrt();
                        if j == nearest {
                            free.push(j);
                        } else if c < parent_cost {
                            if checker.motion(&tree.states[j], &new) {
                                parent = j;
                                parent_cost = c;
                                free.push(j);
                            }
                        } else {
                            free.push(j); // motion checked lazily below, only if rewiring pays
                        }
                    }
                    let id = tree.add(new, parent);
                    // Rewire neighbours through the new node.
                    for &(j, d2) in &near {
                        if j == parent || !free.contains(&j) {
                            continue;
                        }
                        let c = tree.cost[id] + d2.sqrt();
                        if c + 1e-12 < tree.cost[j] && checker.motion(&new, &tree.states[j]) {
                            tree.rewire(j, id);
                        }
                    }
                    consider_goal(&tree, id, &mut best);
                    // Rewiring may have lowered the cost of the current best goal parent.
                    if let Some((b, _)) = best {
                        best = Some((b, tree.cost[b] + distance(&tree.states[b], &goal)));
                    }
                }
                let path = best.map(|(b, _)| {
                    let mut p = tree.path_to(b);
                    if p.last() != Some(&goal) {
                        p.push(goal);
                    }
                    p
                });
                SearchOutcome {
                    path,
                    tree: SearchTree::from_trees([tree]),
                    iterations,
                }
            },
        )
    }
}
