//! # rotcal-plan
//!
//! Motion planning for rotcal: configuration spaces, the RRT family and the paper's improved RRT
//! (§2.2), path post-processing, the paper's 2-D/3-D maps and their benchmark (§4.1), the
//! collision world for the arm, and time-optimal time parameterization.
//!
//! | module | what it holds |
//! |---|---|
//! | [`space`] | [`ConfigurationSpace`] trait, [`Bounds`], metric, interpolation, motion checks |
//! | [`kdtree`] | the incremental k-d tree used for nearest-neighbour queries |
//! | [`obstacles`] | exact 2-D/3-D obstacles: discs, balls, convex polygons, vertical (hexagonal) prisms |
//! | [`map`] | point maps [`Map2`], [`Map3`]: bounds + obstacles with a box broad phase |
//! | [`scenario`] | TOML scenario files (`data/scenarios/`) |
//! | [`planner`] | [`Planner`] interface, RRT, RRT*, RRT-Connect (optionally with VAMP's direct try, tree balancing, dynamic domain), improved RRT, virtual goals |
//! | [`postprocess`] | two-way and farthest-visible pruning, shortcuts, cubic B-spline smoothing (interpolating as the paper, or corner-cutting) with repair |
//! | [`bench_runner`] | the Table 5 / Table 6 benchmark with ablations, CSV/markdown output |
//! | [`collision`] | parry collision world, sphere-model fast path, robot collision model, joint space [`collision::ArmSpace`], pose-to-pose planning |
//! | [`motionbench`] | MotionBenchMaker (UR5, Panda) loader, runner, VAMP reference comparison |
//! | [`timing`] | time-optimal time parameterization under velocity, acceleration and torque limits (Verscheure et al. 2009 SOCP, clarabel) |
//!
//! Conventions: states are `[f64; N]`; every random algorithm takes an explicit `u64` seed
//! (ChaCha8); bad input returns [`PlanError`], never a panic.
// No `unwrap` / `expect` outside tests (issue 17): a panic across the FFI or in the CLI is a
// crash; the few invariants that remain carry an `allow` with their reason.
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
#![warn(missing_docs)]
#![forbid(unsafe_code)]
// Coordinate loops over `0..N` index several fixed-size arrays at once; iterators would obscure them.
#![allow(clippy::needless_range_loop)]

pub mod bench_runner;
pub mod collision;
pub mod error;
pub mod kdtree;
pub mod map;
pub mod motionbench;
pub mod obstacles;
pub mod planner;
pub mod postprocess;
pub mod scenario;
pub mod space;
pub mod timing;

pub use error::{PlanError, Result};
pub use map::{Map2, Map3};
pub use planner::{
    DynamicDomain, ImprovedRrt, ImprovedRrtSettings, Limits, PlanResult, Planner, Problem, Rrt,
    RrtConnect, RrtConnectSettings, RrtSettings, RrtStar, RrtStarSettings, SearchTree,
};
pub use postprocess::{PostProcess, Pruning, Smoothing};
pub use space::{Bounds, ConfigurationSpace};
