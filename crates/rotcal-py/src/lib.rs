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
//! Every error is a [`RotcalError`] carrying the Rust message: a [`RotcalFileNotFoundError`]
//! for a missing input file, a [`RotcalTypeError`] for an argument of the wrong type, a
//! [`RotcalOverflowError`] for an integer argument out of the range of its type (the
//! extractors of [`args`]), a [`RotcalInternalError`] for a Rust panic (a bug, caught by
//! [`guard`] at every entry point), a [`RotcalValueError`] for everything else (each also
//! derives from the built-in exception of its kind).
// No `unwrap` / `expect` outside tests (issue 17): a panic across the FFI or in the CLI is a
// crash; the few invariants that remain carry an `allow` with their reason.
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod alignment;
pub mod args;
pub mod calib;
pub mod control;
pub mod convert;
pub mod dynamics;
pub mod guard;
pub mod identification;
pub mod pickling;
pub mod plan;
pub mod pointcloud;
pub mod robot;
pub mod scan_files;
pub mod spec;

use pyo3::create_exception;
use pyo3::exceptions::{
    PyException, PyFileNotFoundError, PyOverflowError, PyRuntimeError, PyTypeError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

create_exception!(
    rotcal,
    RotcalError,
    PyException,
    "Base class of every error rotcal raises; the message names the problem. Each error is \
     one of the subclasses RotcalValueError, RotcalTypeError, RotcalOverflowError or \
     RotcalFileNotFoundError, \
     which also derive from the built-in exception of the same kind."
);
create_exception!(
    rotcal,
    RotcalValueError,
    PyValueError,
    "A bad value (out of range, non-finite, wrong shape, inconsistent model or data) or a \
     failed computation; a RotcalError and a ValueError."
);
create_exception!(
    rotcal,
    RotcalInternalError,
    PyRuntimeError,
    "A bug in rotcal: a Rust panic caught at the Python boundary, with its message; a \
     RotcalError and a RuntimeError. Please report it."
);
create_exception!(
    rotcal,
    RotcalTypeError,
    PyTypeError,
    "An argument of the wrong type (a string where numbers are expected, ...); a \
     RotcalError and a TypeError."
);
create_exception!(
    rotcal,
    RotcalOverflowError,
    PyOverflowError,
    "An integer argument out of the range of its type (a negative count or seed, 2**64); a \
     RotcalError and an OverflowError."
);
create_exception!(
    rotcal,
    RotcalFileNotFoundError,
    PyFileNotFoundError,
    "An input file (robot description, mesh, scene, scan, camera file) that does not exist; \
     a RotcalError and a FileNotFoundError."
);

/// Makes `RotcalError` a base of each subclass, after the built-in one: `(ValueError,
/// RotcalError)` and so on. (`create_exception!` takes one base; the layouts are compatible, so
/// Python accepts the second base.)
fn add_exceptions(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let base = py.get_type::<RotcalError>();
    m.add("RotcalError", &base)?;
    for (name, class, builtin) in [
        (
            "RotcalValueError",
            py.get_type::<RotcalValueError>(),
            py.get_type::<PyValueError>(),
        ),
        (
            "RotcalTypeError",
            py.get_type::<RotcalTypeError>(),
            py.get_type::<PyTypeError>(),
        ),
        (
            "RotcalOverflowError",
            py.get_type::<RotcalOverflowError>(),
            py.get_type::<PyOverflowError>(),
        ),
        (
            "RotcalInternalError",
            py.get_type::<RotcalInternalError>(),
            py.get_type::<PyRuntimeError>(),
        ),
        (
            "RotcalFileNotFoundError",
            py.get_type::<RotcalFileNotFoundError>(),
            py.get_type::<PyFileNotFoundError>(),
        ),
    ] {
        class.setattr("__bases__", PyTuple::new(py, [&builtin, &base])?)?;
        m.add(name, class)?;
    }
    Ok(())
}

/// Whether a core error means that a file is missing.
fn is_missing_file(e: &rotcal_core::CoreError) -> bool {
    matches!(
        e,
        rotcal_core::CoreError::FileNotFound { .. } | rotcal_core::CoreError::MissingMesh { .. }
    )
}

/// Turns a `rotcal_core::CoreError` into a [`RotcalFileNotFoundError`] for a missing file and
/// a [`RotcalValueError`] otherwise, with the Rust message.
pub fn core_err(e: rotcal_core::CoreError) -> PyErr {
    if is_missing_file(&e) {
        RotcalFileNotFoundError::new_err(e.to_string())
    } else {
        RotcalValueError::new_err(e.to_string())
    }
}

/// Turns a `rotcal_plan::PlanError` into a Python error, as [`core_err`] does.
pub fn plan_err(e: rotcal_plan::PlanError) -> PyErr {
    match e {
        rotcal_plan::PlanError::FileNotFound { .. } => {
            RotcalFileNotFoundError::new_err(e.to_string())
        }
        rotcal_plan::PlanError::Core(c) if is_missing_file(&c) => core_err(c),
        other => RotcalValueError::new_err(other.to_string()),
    }
}

/// Turns a `rotcal_calib::CalibError` into a Python error, as [`core_err`] does.
pub fn calib_err(e: rotcal_calib::CalibError) -> PyErr {
    match e {
        rotcal_calib::CalibError::Core(c) => core_err(c),
        other => RotcalValueError::new_err(other.to_string()),
    }
}

/// Maps a core result's error to a Python error ([`core_err`]).
pub fn error_check<T>(r: rotcal_core::Result<T>) -> PyResult<T> {
    r.map_err(core_err)
}

/// The native module `rotcal._rotcal`.
#[pymodule]
fn _rotcal(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    add_exceptions(m)?;
    robot::register(m)?;
    dynamics::register(m)?;
    calib::register(m)?;
    plan::register(m)?;
    control::register(m)?;
    identification::register(m)?;
    pointcloud::register(m)?;
    alignment::register(m)?;
    m.add_function(wrap_pyfunction!(guard::_inject_panic, m)?)?;
    m.add_function(wrap_pyfunction!(guard::_clear_injected_panic, m)?)?;
    pickling::register(m)
}
