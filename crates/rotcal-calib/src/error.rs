//! The crate's single error type.

use thiserror::Error;

/// Everything that can go wrong in `rotcal-calib`. Every variant names the problem.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum CalibError {
    /// Fewer measurements than the method needs.
    #[error("{what} needs at least {needed} {unit}, got {got}")]
    TooFew {
        /// The method, e.g. "affine nine-point calibration".
        what: &'static str,
        /// What is counted, e.g. "points" or "poses".
        unit: &'static str,
        /// The minimum.
        needed: usize,
        /// What was given.
        got: usize,
    },
    /// Two inputs that must have the same length do not.
    #[error("{what}: expected {expected} values, got {got}")]
    WrongLength {
        /// What was being checked.
        what: &'static str,
        /// The expected length.
        expected: usize,
        /// The length that was given.
        got: usize,
    },
    /// An input contains NaN or an infinity.
    #[error("non-finite {what} at index {index}")]
    NonFinite {
        /// What was being checked, e.g. "pixel coordinate".
        what: &'static str,
        /// The offending index (of the point, pose or value).
        index: usize,
    },
    /// The data do not determine the unknowns: collinear or duplicate points, parallel
    /// rotation axes, poses that are too similar, a singular map.
    #[error("{what}: degenerate input: {reason}")]
    Degenerate {
        /// The method.
        what: &'static str,
        /// Why the data are degenerate.
        reason: String,
    },
    /// An iterative method stopped without meeting its tolerance.
    #[error("{what} did not converge in {iterations} iterations ({detail})")]
    NoConvergence {
        /// The method.
        what: &'static str,
        /// Iterations spent.
        iterations: usize,
        /// Where it stopped.
        detail: String,
    },
    /// An argument is out of its valid range or the model does not fit the method.
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// An error from the robot model (rotcal-core).
    #[error(transparent)]
    Core(#[from] rotcal_core::CoreError),
}

/// Shorthand for results of this crate.
pub type Result<T, E = CalibError> = std::result::Result<T, E>;

/// Checks that every value is finite; `index` in the error is `position / stride` (the point
/// or pose the value belongs to).
pub(crate) fn check_finite(what: &'static str, values: &[f64], stride: usize) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(CalibError::NonFinite {
            what,
            index: i / stride.max(1),
        }),
        None => Ok(()),
    }
}

/// Checks that a pose list has finite entries.
pub(crate) fn check_poses(what: &'static str, poses: &[nalgebra::Isometry3<f64>]) -> Result<()> {
    for (i, p) in poses.iter().enumerate() {
        let t = p.translation.vector;
        let q = p.rotation.coords;
        if t.iter().chain(q.iter()).any(|v| !v.is_finite()) {
            return Err(CalibError::NonFinite { what, index: i });
        }
    }
    Ok(())
}
