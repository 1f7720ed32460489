//! # rotcal
//!
//! Vision-guided six-axis robot cells: the facade over the three crates, plus the `rotcal`
//! command-line tool.
//!
//! | crate | re-exported as | what it holds |
//! |---|---|---|
//! | `rotcal-core` | [`core`] | robot models, kinematics, dynamics, control, simulation |
//! | `rotcal-plan` | [`plan`] | collision world, planners, smoothing, time parameterization |
//! | `rotcal-calib` | [`calib`] | cameras, calibration, point-cloud pose estimation, alignment |
#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod cli;
pub mod mcap_log;
pub mod reproduce;

pub use rotcal_calib as calib;
pub use rotcal_core as core;
pub use rotcal_plan as plan;
