//! The planner interface (OMPL style): a [`Problem`], [`Limits`], an explicit seed, and a
//! [`PlanResult`]; the RRT family and the paper's improved RRT.
//!
//! Every planner validates the problem first (non-finite, out-of-bounds or colliding start or
//! goal is an error), grows its tree(s) until solved or out of iterations or time (then it
//! returns `solved = false`, not an error), and post-processes the raw path with its
//! [`PostProcess`] settings. `collision_checks` counts state checks, motion checks (an exact
//! segment test or one discretised motion each) and clearance queries, including those of
//! post-processing.

mod improved;
mod rrt;
mod rrt_connect;
mod rrt_star;
mod spec;
mod tree;
pub mod virtual_goal;

pub use improved::{ImprovedRrt, ImprovedRrtSettings, NearSelection};
pub use rrt::{Rrt, RrtSettings};
pub use rrt_connect::{DynamicDomain, RrtConnect, RrtConnectSettings};
pub use rrt_star::{RrtStar, RrtStarSettings};
pub use spec::{AnyPlanner, PlannerKind, PlannerSpec, MAX_SHORTCUTS};

use std::cell::Cell;
use std::time::{Duration, Instant};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{PlanError, Result};
use crate::postprocess::PostProcess;
use crate::space::{check_state, path_length, ConfigurationSpace};

/// A start–goal query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Problem<const N: usize> {
    /// Start state.
    pub start: [f64; N],
    /// Goal state (reached exactly: the last path state equals it).
    pub goal: [f64; N],
}

/// Termination limits of one `solve` call.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// Maximum number of iterations (one sample/extension each).
    pub max_iterations: usize,
    /// Wall-clock limit.
    pub max_time: Duration,
}

impl Limits {
    /// `max_iterations` iterations and at most `max_time`.
    pub fn new(max_iterations: usize, max_time: Duration) -> Self {
        Self {
            max_iterations,
            max_time,
        }
    }
}

/// The outcome of one `solve` call.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanResult<const N: usize> {
    /// Whether a path was found.
    pub solved: bool,
    /// Post-processed path from start to goal (empty when not solved).
    pub path: Vec<[f64; N]>,
    /// Euclidean length of `path` (`+inf` when not solved).
    pub cost: f64,
    /// Length of the raw tree path before post-processing (`+inf` when not solved).
    pub raw_cost: f64,
    /// Number of raw-path states before post-processing (0 when not solved).
    pub raw_path_states: usize,
    /// Length after pruning and shortcutting, before smoothing (`+inf` when not solved).
    pub pruned_cost: f64,
    /// Wall-clock time of post-processing (included in `time`).
    pub post_time: Duration,
    /// Nodes in the tree(s), roots included.
    pub tree_nodes: usize,
    /// The tree(s) the search grew (for plots and logs).
    pub tree: SearchTree<N>,
    /// Iterations performed.
    pub iterations: usize,
    /// Collision queries made (see the module docs).
    pub collision_checks: u64,
    /// Wall-clock time of the whole call, post-processing included.
    pub time: Duration,
}

/// The search tree(s) of a [`PlanResult`]: every node's state and its parent (`None` for a
/// root; the bidirectional planners have two roots, start and goal).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SearchTree<const N: usize> {
    /// Node states.
    pub states: Vec<[f64; N]>,
    /// Parent index of each node.
    pub parents: Vec<Option<usize>>,
}

impl<const N: usize> SearchTree<N> {
    /// The edges (parent state, child state).
    pub fn edges(&self) -> impl Iterator<Item = (&[f64; N], &[f64; N])> + '_ {
        self.parents
            .iter()
            .enumerate()
            .filter_map(|(i, p)| p.map(|p| (&self.states[p], &self.states[i])))
    }

    /// Moves the nodes of `trees` into one forest.
    pub(crate) fn from_trees(trees: impl IntoIterator<Item = tree::Tree<N>>) -> Self {
        let mut out = Self::default();
        for t in trees {
            let offset = out.states.len();
            out.parents.extend(
                t.parent
                    .iter()
                    .map(|&p| (p != tree::ROOT).then_some(p + offset)),
            );
            out.states.extend(t.states);
        }
        out
    }
}

/// A sampling-based planner.
pub trait Planner<const N: usize> {
    /// A short name ("RRT", "RRT*", ...).
    fn name(&self) -> &'static str;

    /// Plan from `problem.start` to `problem.goal` in `space`.
    fn solve<S: ConfigurationSpace<N>>(
        &self,
        space: &S,
        problem: &Problem<N>,
        limits: &Limits,
        seed: u64,
    ) -> Result<PlanResult<N>>;
}

/// A space wrapper that counts collision queries.
pub(crate) struct Checker<'a, const N: usize, S> {
    space: &'a S,
    checks: Cell<u64>,
}

impl<'a, const N: usize, S: ConfigurationSpace<N>> Checker<'a, N, S> {
    pub(crate) fn new(space: &'a S) -> Self {
        Self {
            space,
            checks: Cell::new(0),
        }
    }
    pub(crate) fn space(&self) -> &S {
        self.space
    }
    pub(crate) fn valid(&self, s: &[f64; N]) -> bool {
        self.checks.set(self.checks.get() + 1);
        self.space.is_valid(s)
    }
    pub(crate) fn motion(&self, a: &[f64; N], b: &[f64; N]) -> bool {
        self.checks.set(self.checks.get() + 1);
        self.space.motion_valid(a, b)
    }
    pub(crate) fn certify(&self, a: &[f64; N], b: &[f64; N]) -> Option<bool> {
        self.checks.set(self.checks.get() + 1);
        self.space.certify_motion(a, b)
    }
    pub(crate) fn clearance(&self, s: &[f64; N]) -> Option<f64> {
        self.checks.set(self.checks.get() + 1);
        self.space.clearance(s)
    }
    pub(crate) fn checks(&self) -> u64 {
        self.checks.get()
    }
}

/// What a planner's tree search hands back to [`run`].
pub(crate) struct SearchOutcome<const N: usize> {
    pub path: Option<Vec<[f64; N]>>,
    pub tree: SearchTree<N>,
    pub iterations: usize,
}

/// A post-processed path and the lengths on the way.
struct Processed<const N: usize> {
    path: Vec<[f64; N]>,
    raw_cost: f64,
    pruned_cost: f64,
    raw_states: usize,
}

/// Prunes, shortcuts and smooths a raw path with `post`.
fn post_process<const N: usize, S: ConfigurationSpace<N>>(
    checker: &Checker<N, S>,
    post: &PostProcess,
    raw: Vec<[f64; N]>,
) -> Processed<N> {
    let raw_cost = path_length(&raw);
    let raw_states = raw.len();
    let mut motion = |a: &[f64; N], b: &[f64; N]| checker.motion(a, b);
    let shortened = post.shorten(raw, &mut motion);
    let pruned_cost = path_length(&shortened);
    let path = post.smooth(shortened, &mut motion);
    Processed {
        path,
        raw_cost,
        pruned_cost,
        raw_states,
    }
}

/// A wall-clock deadline checked once per iteration.
pub(crate) struct Deadline {
    start: Instant,
    limit: Duration,
}

impl Deadline {
    pub(crate) fn expired(&self) -> bool {
        self.start.elapsed() >= self.limit
    }
}

/// Check a step size or similar positive setting.
pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<()> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(PlanError::InvalidSetting {
            name,
            message: format!("must be a finite value > 0, got {value}"),
        })
    }
}

/// Check a probability setting.
pub(crate) fn check_probability(name: &'static str, value: f64) -> Result<()> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(PlanError::InvalidSetting {
            name,
            message: format!("must lie in [0, 1], got {value}"),
        })
    }
}

/// The common frame of every planner: validate, search, post-process, certify, report.
///
/// When the space has a certified motion check that the search did not use
/// ([`ConfigurationSpace::certify_motion`]), every segment of the post-processed path is
/// certified; if one fails, the search and post-processing run again (same seed, within the
/// same deadline) with every motion certified ([`ConfigurationSpace::certify_every_motion`]),
/// and a path that still cannot be certified is reported as not solved.
pub(crate) fn run<const N: usize, S: ConfigurationSpace<N>>(
    space: &S,
    problem: &Problem<N>,
    limits: &Limits,
    seed: u64,
    post: &PostProcess,
    search: impl Fn(&Checker<N, S>, &mut ChaCha8Rng, &Deadline) -> SearchOutcome<N>,
) -> Result<PlanResult<N>> {
    let start_time = Instant::now();
    let bounds = space.bounds();
    check_state(bounds, &problem.start, "start")?;
    check_state(bounds, &problem.goal, "goal")?;
    if !space.is_valid(&problem.start) {
        return Err(PlanError::InCollision { what: "start" });
    }
    if !space.is_valid(&problem.goal) {
        return Err(PlanError::InCollision { what: "goal" });
    }
    let checker = Checker::new(space);
    let deadline = Deadline {
        start: start_time,
        limit: limits.max_time,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut outcome = search(&checker, &mut rng, &deadline);
    let mut post_start = Instant::now();
    let mut processed = outcome
        .path
        .take()
        .map(|raw| post_process(&checker, post, raw));
    let uncertified = |path: &[[f64; N]]| {
        path.windows(2)
            .any(|w| checker.certify(&w[0], &w[1]) == Some(false))
    };
    if processed.as_ref().is_some_and(|p| uncertified(&p.path)) {
        processed = None;
        if space.certify_every_motion(true) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            outcome = search(&checker, &mut rng, &deadline);
            post_start = Instant::now();
            processed = outcome
                .path
                .take()
                .map(|raw| post_process(&checker, post, raw));
            space.certify_every_motion(false);
        }
    }
    let (solved, path, raw_cost, pruned_cost, raw_states) = match processed {
        Some(p) => (true, p.path, p.raw_cost, p.pruned_cost, p.raw_states),
        None => (false, Vec::new(), f64::INFINITY, f64::INFINITY, 0),
    };
    let post_time = post_start.elapsed();
    let cost = if solved {
        path_length(&path)
    } else {
        f64::INFINITY
    };
    Ok(PlanResult {
        solved,
        path,
        cost,
        raw_cost,
        raw_path_states: raw_states,
        pruned_cost,
        post_time,
        tree_nodes: outcome.tree.states.len(),
        tree: outcome.tree,
        iterations: outcome.iterations,
        collision_checks: checker.checks(),
        time: start_time.elapsed(),
    })
}
