//! The spec layer: one serde schema per concept, shared by every front end.
//!
//! TOML files (D-H tables, scene files), Python dicts (through `pythonize` in the bindings),
//! the CLI and Rust callers all parse into these types, so a shape, a placement or a D-H row is
//! described, validated and documented once:
//!
//! | concept | type | where it is written |
//! |---|---|---|
//! | a placement | [`PoseSpec`] | D-H `base` / `tool`, scene and collision entries, Python dicts |
//! | a posed shape | [`GeometrySpec`] (flat table, see [`geometry`]) of a [`Geometry`](crate::model::Geometry) | D-H collision entries, scene files, Python obstacle dicts |
//! | a D-H row | [`DhRowSpec`] | D-H TOML `[[joints]]`, Python `Robot.from_dh` dicts |
//! | an inertial | [`InertialSpec`] | D-H TOML, Python D-H dicts |
//! | a setting's name (solver, frame, integrator) | [`Named`], one table per enum beside it | Python string arguments |
//!
//! Every schema rejects unknown keys, non-finite numbers and non-physical sizes with an error
//! that names the field. Planner choices have their spec in `rotcal-plan` (`PlannerSpec`).

pub mod dh_row;
pub mod geometry;
mod names;
mod pose;

pub use dh_row::{DhRowSpec, InertialSpec};
pub use geometry::GeometrySpec;
pub use names::{Named, UnknownName};
pub use pose::PoseSpec;

/// A specification that does not describe a valid object: `what` names the object ("joint 2
/// ('shoulder')", "obstacle 3 pose"; empty when the caller names it), `message` the problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{message}", if what.is_empty() { String::new() } else { format!("{what}: ") })]
pub struct SpecError {
    /// The object the spec describes.
    pub what: String,
    /// What is wrong with it.
    pub message: String,
}

impl SpecError {
    /// An error about `what`.
    pub fn new(what: &str, message: impl Into<String>) -> Self {
        Self {
            what: what.to_string(),
            message: message.into(),
        }
    }
}
