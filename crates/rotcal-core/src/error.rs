//! The crate's single error type.

use thiserror::Error;

/// Everything that can go wrong in `rotcal-core`. Every variant names the problem so that a
/// user (or a Python caller, through `rotcal.RotcalError`) can act on it.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum CoreError {
    /// A vector or matrix has the wrong number of elements.
    #[error("{what}: expected {expected} values, got {got}")]
    WrongLength {
        /// What was being checked, e.g. "joint vector".
        what: &'static str,
        /// The expected length.
        expected: usize,
        /// The length that was given.
        got: usize,
    },
    /// An input contains NaN or an infinity.
    #[error("non-finite {what} at index {index}")]
    NonFinite {
        /// What was being checked, e.g. "joint value".
        what: &'static str,
        /// The offending index.
        index: usize,
    },
    /// The robot description is inconsistent (bad limits, zero axis, duplicate names, ...).
    #[error("invalid robot model: {0}")]
    InvalidModel(String),
    /// A URDF file could not be read or uses something rotcal does not support.
    #[error("URDF {source_name}: {message}")]
    Urdf {
        /// The file (or `"<string>"`) the URDF came from.
        source_name: String,
        /// What is wrong.
        message: String,
    },
    /// A mesh referenced by the robot description cannot be found.
    #[error("missing mesh '{filename}' of link '{link}' (looked in: {searched})")]
    MissingMesh {
        /// The link whose geometry references the mesh.
        link: String,
        /// The filename as written in the description.
        filename: String,
        /// The candidate paths that were tried.
        searched: String,
    },
    /// The description is not a tree: a link has two parents or a cycle exists.
    #[error("kinematic loop or second parent at link '{link}': rotcal models trees only")]
    KinematicLoop {
        /// A link on the loop.
        link: String,
    },
    /// A frame or joint name that the model does not have.
    #[error("unknown {kind} '{name}'")]
    UnknownName {
        /// "frame" or "joint".
        kind: &'static str,
        /// The name that was asked for.
        name: String,
    },
    /// The robot is outside the class the analytic IK solver handles.
    #[error("analytic IK needs an ortho-parallel arm with a spherical wrist: {0}")]
    NotAnalyticClass(String),
    /// A Cartesian path could not be mapped to joint space.
    #[error("Cartesian path sample {index} of {count}: {reason}")]
    CartesianPath {
        /// Index of the first failing sample.
        index: usize,
        /// Number of samples in the path.
        count: usize,
        /// Why it failed (unreachable, branch jump, ...).
        reason: String,
    },
    /// A model or data file could not be read or parsed.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: String,
        /// What is wrong, with a line number where one is known.
        message: String,
    },
    /// An input file does not exist.
    #[error("{path}: cannot read: no such file")]
    FileNotFound {
        /// The path that was given.
        path: String,
    },
    /// An argument is out of its valid range.
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// One sample of a batch call failed (see [`crate::batch`]): the first failing sample.
    #[error("batch sample {index}: {source}")]
    BatchSample {
        /// Index of the first failing sample (row of the batch).
        index: usize,
        /// Why it failed.
        source: Box<CoreError>,
    },
    /// A simulation was stopped because its state stopped being finite or valid.
    #[error("simulation diverged at t = {time:.4} s: {reason}")]
    SimulationDiverged {
        /// Simulated time (s) at which it stopped.
        time: f64,
        /// What went wrong.
        reason: String,
    },
}

/// Shorthand for results of this crate.
pub type Result<T, E = CoreError> = std::result::Result<T, E>;

/// Checks that `values` has `expected` entries, all finite.
pub(crate) fn check_vector(what: &'static str, values: &[f64], expected: usize) -> Result<()> {
    if values.len() != expected {
        return Err(CoreError::WrongLength {
            what,
            expected,
            got: values.len(),
        });
    }
    check_finite(what, values)
}

/// Checks that every entry of `values` is finite.
pub(crate) fn check_finite(what: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(CoreError::NonFinite { what, index }),
        None => Ok(()),
    }
}
