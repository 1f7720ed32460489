//! The panic guard of every Python entry point: a Rust panic (always a bug) reaches Python as a
//! [`RotcalInternalError`], a `RotcalError`, instead of pyo3's `PanicException`, which derives
//! from `BaseException` and so escapes `except Exception` (issue 17).
//!
//! Every `#[pyfunction]` and every method of a `#[pymethods]` block runs its body through
//! [`guarded`]; `python/tests/test_panic_guard.py` checks that each one does.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};

use pyo3::prelude::*;

use crate::RotcalInternalError;

/// Set by [`_inject_panic`]: the next guarded call panics inside its guard.
static PANIC_INJECTED: AtomicBool = AtomicBool::new(false);

/// Runs the body of an entry point, turning a panic into a [`RotcalInternalError`] that
/// carries the panic message (the default panic hook has already printed it with its source
/// location to stderr).
pub fn guarded<T>(body: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(|| {
        if PANIC_INJECTED.load(Ordering::Relaxed) && PANIC_INJECTED.swap(false, Ordering::Relaxed) {
            panic!("panic injected by rotcal._rotcal._inject_panic");
        }
        body()
    })) {
        Ok(result) => result,
        Err(payload) => {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "(no message)".to_string());
            Err(RotcalInternalError::new_err(format!(
                "internal error (a bug in rotcal; please report it): {message}"
            )))
        }
    }
}

/// Test hook: makes the next guarded call on any thread panic inside its guard, so a test can
/// check that every entry point turns a panic into a `RotcalInternalError`. Returns whether a
/// panic was already pending (one not yet consumed because the last call failed before its
/// body, in argument conversion).
#[pyfunction]
pub fn _inject_panic() -> bool {
    PANIC_INJECTED.swap(true, Ordering::Relaxed)
}

/// Test hook: clears a pending injected panic; returns whether one was pending.
#[pyfunction]
pub fn _clear_injected_panic() -> bool {
    PANIC_INJECTED.swap(false, Ordering::Relaxed)
}
