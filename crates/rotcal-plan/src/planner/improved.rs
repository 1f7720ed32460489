//! The paper's improved RRT (§2.2): a bidirectional RRT with goal bias toward a virtual goal
//! point, adaptive step size around a safety zone, cost-based near-point selection, then
//! two-way pruning and B-spline smoothing. Each improvement has a switch for ablations.
//!
//! Interpretation of the parts the paper leaves open (all documented on the settings):
//!
//! * **Trees and bias.** Tree A grows from the start, tree B from the goal; they alternate as in
//!   RRT-Connect. With probability `goal_bias` a tree steers toward its bias target instead of a
//!   uniform sample: the virtual goal while the tree has not reached it, afterwards the other
//!   tree's root. After every successful extension the other tree CONNECTs greedily toward the
//!   new node; reaching it solves the problem.
//! * **Adaptive step (§2.2.1 (2), eq. 7).** The safety zone is the set of states closer than
//!   `safety_radius` (R) to an obstacle, measured by the space's clearance. Outside it (the "safe
//!   region") the step grows to `step * (1 + growth)` (eq. 7 with `p1 = growth`), and when the
//!   parent's clearance exceeds the step the new edge lies inside a free ball and is accepted
//!   without a collision check — the paper's "new node without checking for any collision",
//!   made exact. Inside the safety zone the initial step is used and the edge is checked.
//! * **Near-point selection (distance gain, environment gain).** The paper names the gains (1
//!   and 3 in §4.1) but not the formula. Here the parent of an extension is the node among the
//!   `k` nearest (k-d tree) that minimises `distance_gain * |x - q| + environment_gain *
//!   max(0, R - clearance(x))`: a node deep inside the safety zone costs up to `3 R` extra.
//!
//! Spaces without clearance (joint space) get neither the certificate nor the environment term;
//! the planner then behaves like a goal-biased bidirectional RRT with the same post-processing.

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::rrt_connect::{join, split};
use super::tree::Tree;
use super::virtual_goal::virtual_goal;
use super::{
    check_positive, check_probability, run, Checker, Limits, PlanResult, Planner, Problem,
    SearchOutcome, SearchTree,
};
use crate::error::{PlanError, Result};
use crate::postprocess::PostProcess;
use crate::space::{distance, steer, ConfigurationSpace};

/// Cost-based choice of the node to extend (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NearSelection {
    /// Candidates taken from the k-d tree (>= 1).
    pub k: usize,
    /// Weight of the distance to the sample (the paper's distance gain, 1).
    pub distance_gain: f64,
    /// Weight of the safety-zone intrusion (the paper's environment gain, 3).
    pub environment_gain: f64,
}

/// Improved-RRT settings; every improvement can be switched off.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ImprovedRrtSettings {
    /// Initial step size `S_initial`.
    pub step: f64,
    /// Probability of steering toward the bias target.
    pub goal_bias: f64,
    /// Bias toward the virtual goal point (§2.2.1 (1)); off: toward the other tree's root.
    pub virtual_goal: bool,
    /// Radius increment of the virtual-goal sphere (the paper's `1/rho`).
    pub virtual_goal_radius_step: f64,
    /// Adaptive step with the safety zone (§2.2.1 (2)).
    pub adaptive_step: bool,
    /// Safety-zone radius `R`.
    pub safety_radius: f64,
    /// Step increment coefficient `p1` of eq. 7.
    pub growth: f64,
    /// Cost-based near-point selection; `None`: plain nearest neighbour.
    pub near_selection: Option<NearSelection>,
    /// Pruning and smoothing (§2.2.2, §2.2.3).
    pub post: PostProcess,
}

impl ImprovedRrtSettings {
    /// The paper's configuration for initial step `step`: goal bias 0.2, virtual goal (radius
    /// step `step / 2`), adaptive step with `R = step` and `p1 = 1`, near selection over 8
    /// candidates with gains 1 and 3, two-way pruning and B-spline smoothing.
    pub fn paper(step: f64) -> Self {
        Self {
            step,
            goal_bias: 0.2,
            virtual_goal: true,
            virtual_goal_radius_step: 0.5 * step,
            adaptive_step: true,
            safety_radius: step,
            growth: 1.0,
            near_selection: Some(NearSelection {
                k: 8,
                distance_gain: 1.0,
                environment_gain: 3.0,
            }),
            post: PostProcess::paper(),
        }
    }

    fn validate(&self) -> Result<()> {
        check_positive("step", self.step)?;
        check_probability("goal_bias", self.goal_bias)?;
        check_positive("virtual_goal_radius_step", self.virtual_goal_radius_step)?;
        check_positive("safety_radius", self.safety_radius)?;
        if !(self.growth >= 0.0 && self.growth.is_finite()) {
            return Err(PlanError::InvalidSetting {
                name: "growth",
                message: format!("must be >= 0, got {}", self.growth),
            });
        }
        if let Some(ns) = &self.near_selection {
            if ns.k == 0 {
                return Err(PlanError::InvalidSetting {
                    name: "near_selection.k",
                    message: "must be >= 1".into(),
                });
            }
            if !(ns.distance_gain > 0.0 && ns.environment_gain >= 0.0) {
                return Err(PlanError::InvalidSetting {
                    name: "near_selection",
                    message: format!("gains must be distance > 0, environment >= 0, got {ns:?}"),
                });
            }
        }
        Ok(())
    }
}

/// The improved RRT planner.
#[derive(Debug, Clone, PartialEq)]
pub struct ImprovedRrt {
    /// Settings.
    pub settings: ImprovedRrtSettings,
}

/// A tree with the clearance of every node (`+inf` when unknown or not needed).
struct ClearTree<const N: usize> {
    tree: Tree<N>,
    clearance: Vec<f64>,
}

struct Extender<'c, 'a, const N: usize, S> {
    checker: &'c Checker<'a, N, S>,
    st: ImprovedRrtSettings,
    use_clearance: bool,
}

impl<const N: usize, S: ConfigurationSpace<N>> Extender<'_, '_, N, S> {
    fn clearance_of(&self, s: &[f64; N]) -> f64 {
        if self.use_clearance {
            self.checker.clearance(s).unwrap_or(f64::INFINITY)
        } else {
            f64::INFINITY
        }
    }

    /// One adaptive-step extension from node `from` toward `target`.
    fn extend(&self, t: &mut ClearTree<N>, from: usize, target: &[f64; N]) -> Option<usize> {
        let c = t.clearance[from];
        let adaptive = self.st.adaptive_step && c.is_finite();
        let step = if adaptive && c >= self.st.safety_radius {
            self.st.step * (1.0 + self.st.growth)
        } else {
            self.st.step
        };
        let new = steer(&t.tree.states[from], target, step);
        let certified = adaptive && c > distance(&t.tree.states[from], &new);
        if !certified && !self.checker.motion(&t.tree.states[from], &new) {
            return None;
        }
        let id = t.tree.add(new, from);
        t.clearance.push(self.clearance_of(&new));
        Some(id)
    }

    fn select(&self, t: &ClearTree<N>, q: &[f64; N], buf: &mut Vec<(usize, f64)>) -> usize {
        match &self.st.near_selection {
            Some(ns) if self.use_clearance => {
                t.tree.index().k_nearest(q, ns.k, buf);
                let score = |&(i, d2): &(usize, f64)| {
                    ns.distance_gain * d2.sqrt()
                        + ns.environment_gain * (self.st.safety_radius - t.clearance[i]).max(0.0)
                };
                buf.iter()
                    .min_by(|a, b| score(a).total_cmp(&score(b)))
                    .map_or(0, |e| e.0)
            }
            _ => t.tree.nearest(q),
        }
    }

    /// Greedy CONNECT toward `target`; `(last node, reached)`.
    fn connect(&self, t: &mut ClearTree<N>, target: &[f64; N]) -> (usize, bool) {
        let mut cur = t.tree.nearest(target);
        loop {
            match self.extend(t, cur, target) {
                None => return (cur, false),
                Some(id) => {
                    cur = id;
                    if t.tree.states[id] == *target {
                        return (id, true);
                    }
                }
            }
        }
    }
}

impl<const N: usize> Planner<N> for ImprovedRrt {
    fn name(&self) -> &'static str {
        "Improved RRT"
    }

    fn solve<S: ConfigurationSpace<N>>(
        &self,
        space: &S,
        problem: &Problem<N>,
        limits: &Limits,
        seed: u64,
    ) -> Result<PlanResult<N>> {
        let st = self.settings;
        st.validate()?;
        run(
            space,
            problem,
            limits,
            seed,
            &st.post,
            |checker, rng, deadline| {
                let bounds = *checker.space().bounds();
                let has_clearance = checker.space().clearance(&problem.start).is_some();
                let use_clearance =
                    has_clearance && (st.adaptive_step || st.near_selection.is_some());
                let ext = Extender {
                    checker,
                    st,
                    use_clearance,
                };
                let vg = if st.virtual_goal {
                    virtual_goal(
                        checker,
                        &problem.start,
                        &problem.goal,
                        st.virtual_goal_radius_step,
                        st.safety_radius,
                    )
                } else {
                    None
                };
                let mut trees = [Tree::new(problem.start), Tree::new(problem.goal)].map(|tree| {
                    let c = ext.clearance_of(&tree.states[0]);
                    ClearTree {
                        tree,
                        clearance: vec![c],
                    }
                });
                let roots = [problem.start, problem.goal];
                let mut reached_vg = [vg.is_none(); 2];
                let mut buf = Vec::new();
                let mut a = 0;
                let mut iterations = 0;
                let mut path = None;
                while iterations < limits.max_iterations && !deadline.expired() {
                    iterations += 1;
                    let target = if rng.random::<f64>() < st.goal_bias {
                        match vg {
                            Some(v) if !reached_vg[a] => v,
                            _ => roots[1 - a],
                        }
                    } else {
                        bounds.sample(rng)
                    };
                    let (ta, tb) = split(&mut trees, a);
                    let near = ext.select(ta, &target, &mut buf);
                    if let Some(id) = ext.extend(ta, near, &target) {
                        let new = ta.tree.states[id];
                        if Some(new) == vg {
                            reached_vg[a] = true;
                        }
                        let (bid, reached) = ext.connect(tb, &new);
                        if reached {
                            path = Some(join(&ta.tree, id, &tb.tree, bid, a == 0));
                            break;
                        }
                    }
                    a = 1 - a;
                }
                SearchOutcome {
                    path,
                    tree: SearchTree::from_trees(trees.map(|t| t.tree)),
                    iterations,
                }
            },
        )
    }
}
