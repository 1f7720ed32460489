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
//!
//! The `cli` feature (on by default) adds the command-line tool's modules, `cli`, `reproduce`
//! and `mcap_log`, and their dependencies (clap, plotters, indicatif, mcap). A library user
//! turns it off with `default-features = false` and builds only the three crates.
// No `unwrap` / `expect` outside tests (issue 17): a panic across the FFI or in the CLI is a
// crash; the few invariants that remain carry an `allow` with their reason.
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
#![warn(missing_docs)]
#![forbid(unsafe_code)]

#[cfg(feature = "cli")]
pub mod cli;
#[cfg(feature = "cli")]
pub mod mcap_log;
#[cfg(feature = "cli")]
pub mod reproduce;

pub use rotcal_calib as calib;
pub use rotcal_core as core;
pub use rotcal_plan as plan;

/// The README's Rust tour, compiled and run as a doctest so that it stays correct.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeTour;
