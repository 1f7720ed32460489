//! # rotcal-calib
//!
//! Measurement for rotcal: cameras, calibration solvers, point-cloud pose estimation and
//! multi-station alignment.
//!
//! | module | what it holds |
//! |---|---|
//! | [`camera`] | pinhole camera with OpenCV's distortion models (4–14 coefficients); project, unproject, depth image → points; OpenCV FileStorage and ROS `camera_info` files; the paper's camera presets |
//! | [`nine_point`] | nine-point calibration (§3.1.1) for N points: similarity, affine and homography pixel → robot maps, residuals, inverse, RANSAC / Huber |
//! | [`mdh`] | a revolute modified-D-H arm with its parameters as numbers (to change and differentiate them) |
//! | [`tcp`] | tool length: the corrected closed form for d6 (eq. 35) and least-squares pivot calibration |
//! | [`improved_nine_point`] | the improved nine-point method (§3.1.2): refit with the calibrated tool; simulation of a tool-length error on an arm |
//! | [`hand_eye`] | hand–eye `AX = XB` (eye-in-hand, eye-to-hand): Tsai–Lenz, Park–Martin, Daniilidis, Horaud, Andreff; staged Gauss–Newton refinement on SE(3) with covariance |
//! | [`identification`] | kinematic identification: the complete local-POE model of any serial robot (positions, poses, distances; base, placements, tool, gravity compliance) and the modified-D-H model; identifiability report, warnings by name, O1 pose selection |
//! | [`procrustes`] | the Kabsch rotation fit shared by the point-cloud rigid fit and Park–Martin hand–eye |
//! | [`pointcloud`] | point-cloud template matching (§3.2): filters, normals, RANSAC plane, FPFH, SAC-IA, ICP, mesh templates, synthetic scenes, the Tables 2–4 experiments |
//! | [`alignment`] | multi-station shaft-to-hole alignment in simulation (§4.3): coarse global + iterative local camera steps, Tables 8–9 |
//! | [`stats`] | Student-t coverage factors for standard deviations estimated from few residuals |
//! | [`error`] | the crate's error type [`CalibError`] |
//!
//! Conventions: SI units, poses as [`nalgebra::Isometry3`]; every random algorithm takes a
//! seed. Bad or degenerate input returns a [`CalibError`] that names the problem.
// No `unwrap` / `expect` outside tests (issue 17): a panic across the FFI or in the CLI is a
// crash; the few invariants that remain carry an `allow` with their reason.
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod alignment;
pub mod camera;
pub mod error;
pub mod hand_eye;
pub mod identification;
pub mod improved_nine_point;
pub mod mdh;
pub mod nine_point;
pub mod pointcloud;
pub mod procrustes;
pub mod stats;
pub mod tcp;

pub use error::{CalibError, Result};
