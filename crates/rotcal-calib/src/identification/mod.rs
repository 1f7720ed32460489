//! Kinematic parameter identification, with an honest report of what the data determine.
//!
//! | module | what it holds |
//! |---|---|
//! | [`dh`] | the modified-D-H arm from TCP positions ([`identify`], [`identifiability`]); incomplete for tilted parallel axes, kept for D-H users |
//! | [`model`] | the complete, continuous model of any serial [`rotcal_core::Robot`] (local product of exponentials), its parameters and screws |
//! | [`measurement`] | positions, full poses and distances (ball-bar), with weights |
//! | [`poe`] | [`identify_robot`]: base, joint placements and offsets, tool, optional gravity compliance; σ, residuals, converged flag |
//! | [`compliance`] | gravity torques for the joint-compliance model `dq = C · τ_g(q)` |
//! | [`checks`] | warnings by name (joint coverage, condition number, residual above the noise) and the units check |
//! | [`observability`] | observability index O1 and optimal pose selection |
//!
//! Both models share the column analysis (Gram–Schmidt on the column-scaled Jacobian: a
//! parameter whose column adds less than `rank_tolerance` of new direction is fixed and
//! reported with the parameters it merges with) and the Levenberg–Marquardt loop with its
//! stopping rule ([`StopReason`]).

pub mod checks;
pub mod columns;
pub mod compliance;
pub mod dh;
pub mod measurement;
pub mod model;
pub mod observability;
pub mod poe;
mod solver;

pub use checks::IdentificationWarning;
pub use dh::{
    identifiability, identify, FixedParameter, Identifiability, IdentificationOptions,
    IdentificationResult, Measurement, Parameter,
};
pub use measurement::{Measured, Observation};
pub use model::{screws, Chain, ModelParameter};
pub use observability::{observability_index, select_poses, PoseSelection, PoseSelectionOptions};
pub use poe::{
    identify_robot, model_identifiability, FixedModelParameter, GroupStats, MeasurementNoise,
    ModelIdentifiability, ResidualStats, RobotIdentification, RobotIdentificationOptions,
};
pub use solver::{StopReason, MAX_ITERATIONS};
