//! RRT-Connect (Kuffner & LaValle 2000): two trees, EXTEND one toward a sample, CONNECT the
//! other greedily toward the new node, swap.
//!
//! Options (all off in [`RrtConnectSettings::new`], on in [`RrtConnectSettings::vamp`], the
//! settings VAMP's `rrtc` uses): try the straight start-goal motion first; balance the trees
//! (the smaller one extends while the other has more than twice its nodes); dynamic-domain
//! sampling (Yershova et al. 2005): a node whose extension failed only accepts samples within
//! its domain radius (set to `radius` on the first failure, then shrunk by `1 - alpha` per
//! failure down to `min_radius`, grown by `1 + alpha` per success), which keeps the trees from
//! pulling again and again toward samples they cannot reach.

use serde::{Deserialize, Serialize};

use super::tree::Tree;
use super::{
    check_positive, run, Checker, Limits, PlanResult, Planner, Problem, SearchOutcome, SearchTree,
};
use crate::error::Result;
use crate::postprocess::PostProcess;
use crate::space::{distance, steer, ConfigurationSpace};

/// Dynamic-domain sampling parameters (state units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DynamicDomain {
    /// Domain radius after a node's first failed extension.
    pub radius: f64,
    /// Relative shrink per failure and growth per success.
    pub alpha: f64,
    /// Smallest domain radius.
    pub min_radius: f64,
}

impl Default for DynamicDomain {
    /// VAMP's defaults: radius 4, alpha 1e-4, minimum radius 1 (radians in joint space).
    fn default() -> Self {
        Self {
            radius: 4.0,
            alpha: 1e-4,
            min_radius: 1.0,
        }
    }
}

/// RRT-Connect settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RrtConnectSettings {
    /// Extension step.
    pub step: f64,
    /// Post-processing of the raw path.
    pub post: PostProcess,
    /// Check the straight start-goal motion before growing trees.
    #[serde(default)]
    pub try_direct: bool,
    /// Let the smaller tree extend while the other has more than twice its nodes.
    #[serde(default)]
    pub balance: bool,
    /// Dynamic-domain sampling (`None`: off).
    #[serde(default)]
    pub dynamic_domain: Option<DynamicDomain>,
}

impl RrtConnectSettings {
    /// Step `step`, no post-processing, plain RRT-Connect (no direct try, no balancing, no
    /// dynamic domain).
    pub fn new(step: f64) -> Self {
        Self {
            step,
            post: PostProcess::NONE,
            try_direct: false,
            balance: false,
            dynamic_domain: None,
        }
    }

    /// Step `step` and post-processing `post`, with VAMP's `rrtc` options: direct try, tree
    /// balancing, dynamic domain with [`DynamicDomain::default`].
    pub fn vamp(step: f64, post: PostProcess) -> Self {
        Self {
            step,
            post,
            try_direct: true,
            balance: true,
            dynamic_domain: Some(DynamicDomain::default()),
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
                // Dynamic-domain radius per node (infinite until an extension from it fails).
                let mut radii = [vec![f64::INFINITY], vec![f64::INFINITY]];
                if st.try_direct && checker.motion(&problem.start, &problem.goal) {
                    return SearchOutcome {
                        path: Some(vec![problem.start, problem.goal]),
                        tree: SearchTree::from_trees(trees),
                        iterations: 0,
                    };
                }
                let mut a = 1; // index of the tree that extends; swapped first, so start first
                let mut iterations = 0;
                let mut path = None;
                while iterations < limits.max_iterations && !deadline.expired() {
                    iterations += 1;
                    let (na, nb) = (trees[a].len() as f64, trees[1 - a].len() as f64);
                    if !st.balance || (na - nb).abs() / na < 1.0 {
                        a = 1 - a;
                    }
                    let sample = bounds.sample(rng);
                    let (ta, tb) = split(&mut trees, a);
                    let near = ta.nearest(&sample);
                    let far = distance(&ta.states[near], &sample);
                    if st.dynamic_domain.is_some() && far > radii[a][near] {
                        continue;
                    }
                    let new = steer(&ta.states[near], &sample, st.step);
                    if checker.motion(&ta.states[near], &new) {
                        let id = ta.add(new, near);
                        if st.dynamic_domain.is_some() && radii[a][near].is_finite() {
                            radii[a][near] *= 1.0 + st.dynamic_domain.map_or(0.0, |d| d.alpha);
                        }
                        let (bid, reached) = connect(checker, tb, &new, st.step);
                        if reached {
                            path = Some(join(ta, id, tb, bid, a == 0));
                            break;
                        }
                    } else if let Some(dd) = st.dynamic_domain {
                        let r = &mut radii[a][near];
                        *r = if r.is_finite() {
                            (*r * (1.0 - dd.alpha)).max(dd.min_radius)
                        } else {
                            dd.radius
                        };
                    }
                    for (t, r) in trees.iter().zip(radii.iter_mut()) {
                        r.resize(t.len(), f64::INFINITY);
                    }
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
