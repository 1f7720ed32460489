//! # rotcal-py
//!
//! The native module `rotcal._rotcal` of the `rotcal` Python package: pyo3 + numpy bindings
//! only (convert, call, convert back). The Python package in `python/rotcal` re-exports it.
//!
//! | module | what it binds |
//! |---|---|
//! | [`alignment`] | the simulated multi-station shaft-to-hole cell (§4.3): one alignment, repeated-run statistics |
//! | [`calib`] | camera model, nine-point, pivot (TCP) and hand–eye calibration |
//! | [`control`] | PID and computed-torque controllers, joint trajectories, closed-loop simulation, Table-7 summaries |
//! | [`convert`] | numpy <-> nalgebra conversions: poses `(4, 4)`, joint vectors `(n,)`, batches `(N, n)`, points `(N, 3)` |
//! | [`dynamics`] | inverse dynamics, mass matrix, gravity, Coriolis, forward dynamics (Cholesky or ABA) |
//! | [`identification`] | kinematic parameter identification of modified-D-H arms, identifiability report |
//! | [`plan`] | scenario files, point maps, the RRT family and the improved RRT, the Table 5/6 benchmark, the arm collision world, time-optimal time parameterization |
//! | [`pointcloud`] | point-cloud filters, normals, RANSAC plane, meshes, templates, pose estimation, synthetic depth scenes |
//! | [`robot`] | `rotcal_core::Robot`: model loading, forward kinematics, Jacobians, closed-form and numeric IK, Cartesian paths; the built-in robots |
//!
//! Every `rotcal_core::CoreError` and every rejected argument becomes a [`RotcalError`]
//! (a `ValueError` subclass) carrying the Rust message.
#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod alignment;
pub mod calib;
pub mod control;
pub mod convert;
pub mod dynamics;
pub mod identification;
pub mod plan;
pub mod pointcloud;
pub mod robot;
pub mod scan_files;
pub mod spec;

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    rotcal,
    RotcalError,
    PyValueError,
    "Raised for bad input or a failed rotcal computation; the message names the problem."
);

/// Turns a `rotcal_core::CoreError` into a [`RotcalError`] with the Rust message.
pub fn core_err(e: rotcal_core::CoreError) -> PyErr {
    RotcalError::new_err(e.to_string())
}

/// Maps a core result's error to a [`RotcalError`].
pub fn error_check<T>(r: rotcal_core::Result<T>) -> PyResult<T> {
    r.map_err(core_err)
}

/// The native module `rotcal._rotcal`.
#[pymodule]
fn _rotcal(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("RotcalError", m.py().get_type::<RotcalError>())?;
    robot::register(m)?;
    dynamics::register(m)?;
    calib::register(m)?;
    plan::register(m)?;
    control::register(m)?;
    identification::register(m)?;
    pointcloud::register(m)?;
    alignment::register(m)
}
