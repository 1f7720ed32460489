//! # rotcal-core
//!
//! The robot side of rotcal: models, kinematics, dynamics, control and simulation.
//!
//! | module | what it holds |
//! |---|---|
//! | [`batch`] | batch forms over `N` samples, in parallel and deterministic: RNEA, gravity, mass matrix, forward dynamics, Jacobians |
//! | [`math`] | elementary rotations, pose conversions and errors shared by all crates |
//! | [`mesh`] | the one triangle-mesh reader: STL, OBJ, Collada and PLY files for collision models and part templates |
//! | [`model`] | the immutable [`Robot`] model; modified/standard D-H tables; URDF import and export |
//! | [`kinematics`] | forward kinematics, Jacobians, analytic + numeric IK, Cartesian paths |
//! | [`dynamics`] | rigid-body dynamics: RNEA, mass matrix (CRBA), Coriolis matrix, forward dynamics (Cholesky and ABA), friction, payload |
//! | [`control`] | joint-torque controllers: PID with anti-windup, computed torque |
//! | [`simulation`] | integrators (RK4, semi-implicit Euler), joint trajectories, closed-loop simulation, Table-7 summaries |
//! | [`robots`] | built-in models, among them the default arm `rotcal6` |
//! | [`spec`] | the serde schemas of poses, posed shapes, D-H rows and inertials that every front end (TOML, Python, CLI) parses into |
//!
//! Conventions: SI units, poses as [`nalgebra::Isometry3`], joint vectors as `&[f64]`,
//! batches row-major. Algorithms never panic on user input; they return [`CoreError`].
// No `unwrap` / `expect` outside tests (issue 17): a panic across the FFI or in the CLI is a
// crash; the few invariants that remain carry an `allow` with their reason.
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
#![warn(missing_docs)]
#![deny(clippy::undocumented_unsafe_blocks)]

pub mod batch;
pub mod control;
pub mod dynamics;
pub mod error;
pub mod files;
pub mod kinematics;
pub mod math;
pub mod mesh;
pub mod model;
pub mod quad;
pub mod robots;
pub(crate) mod simd;
pub use simd::run_wide;
pub mod simulation;
pub mod spec;

pub use dynamics::{DynamicsData, DynamicsOptions, MechanicalEnergy, STANDARD_GRAVITY};
pub use error::{CoreError, Result};
pub use kinematics::{JacobianFrame, KinematicsData, KinematicsLanes};
pub use model::{Inertia, Joint, JointKind, JointLimits, Robot};
pub use quad::{Quad, QUAD};
