//! The crate's single error type.

use thiserror::Error;

/// Everything that can go wrong in `rotcal-plan`. Every variant names the problem.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum PlanError {
    /// A state (start, goal, obstacle parameter ...) contains NaN or an infinity.
    #[error("non-finite {what} at index {index}")]
    NonFinite {
        /// What was being checked, e.g. "start state".
        what: &'static str,
        /// The offending coordinate.
        index: usize,
    },
    /// The start or goal state lies outside the configuration-space bounds.
    #[error("{what} is outside the configuration-space bounds (coordinate {index}: {value})")]
    OutOfBounds {
        /// "start" or "goal".
        what: &'static str,
        /// The offending coordinate.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The start or goal state is in collision.
    #[error("{what} state is in collision")]
    InCollision {
        /// "start" or "goal".
        what: &'static str,
    },
    /// A planner, post-processing or space setting is out of range.
    #[error("invalid setting {name}: {message}")]
    InvalidSetting {
        /// The setting's name.
        name: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// A vector has the wrong number of elements.
    #[error("{what}: expected {expected} values, got {got}")]
    WrongLength {
        /// What was being checked.
        what: &'static str,
        /// The expected length.
        expected: usize,
        /// The length that was given.
        got: usize,
    },
    /// A geometric description is degenerate (zero radius, non-convex polygon, empty bounds ...).
    #[error("invalid geometry: {0}")]
    InvalidGeometry(String),
    /// An input file does not exist.
    #[error("{path}: cannot read: no such file")]
    FileNotFound {
        /// The path that was given.
        path: String,
    },
    /// A scenario or mesh file could not be read or parsed.
    #[error("{source_name}: {message}")]
    File {
        /// The file that failed.
        source_name: String,
        /// What is wrong.
        message: String,
    },
    /// An error from the robot model (kinematics, IK ...).
    #[error("robot model: {0}")]
    Core(#[from] rotcal_core::CoreError),
    /// No inverse-kinematics solution reaches the requested pose without collision.
    #[error("no collision-free IK solution for the {what} pose")]
    NoIkSolution {
        /// "start" or "goal".
        what: &'static str,
    },
}

/// Shorthand for `Result<T, PlanError>`.
pub type Result<T> = std::result::Result<T, PlanError>;

impl PlanError {
    /// The error of a failed read of `path`: [`PlanError::FileNotFound`] when nothing is
    /// there, [`PlanError::File`] otherwise.
    pub fn from_read(path: &std::path::Path, e: rotcal_core::files::ReadError) -> Self {
        let path = path.display().to_string();
        match e {
            rotcal_core::files::ReadError::NotFound => PlanError::FileNotFound { path },
            other => PlanError::File {
                source_name: path,
                message: format!("cannot read: {other}"),
            },
        }
    }
}

/// Reads a text input file (scene, scenario, problem set) with the workspace's size cap.
pub(crate) fn read_text(path: &std::path::Path) -> Result<String> {
    rotcal_core::files::read_text_file(path, rotcal_core::files::MAX_TEXT_FILE_BYTES)
        .map_err(|e| PlanError::from_read(path, e))
}
