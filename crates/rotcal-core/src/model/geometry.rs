//! Collision and visual geometry attached to links.

use std::path::PathBuf;

use nalgebra::{Isometry3, Vector3};
use serde::{Deserialize, Serialize};

/// A geometric primitive or mesh, in its own frame (see [`Geometry::origin`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Shape {
    /// An axis-aligned box with the given full side lengths (m).
    Box {
        /// Full side lengths along x, y, z.
        size: Vector3<f64>,
    },
    /// A cylinder along the local z axis, centred on the origin.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Full length along z (m).
        length: f64,
    },
    /// A capsule along the local z axis: a cylinder of `length` with hemispherical caps.
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Length of the cylindrical part along z (m).
        length: f64,
    },
    /// A sphere centred on the origin.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A triangle mesh file (STL, OBJ, DAE ...), resolved to a path on disk.
    Mesh {
        /// The resolved file path.
        path: PathBuf,
        /// The filename as written in the robot description.
        filename: String,
        /// Scale along x, y, z.
        scale: Vector3<f64>,
    },
}

/// A shape placed in a link frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Geometry {
    /// Optional name from the description.
    pub name: Option<String>,
    /// Pose of the shape in the link frame.
    pub origin: Isometry3<f64>,
    /// The shape itself.
    pub shape: Shape,
}

/// Collision and visual geometry of one link.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LinkGeometry {
    /// Shapes used for collision checking.
    pub collision: Vec<Geometry>,
    /// Shapes used for display.
    pub visual: Vec<Geometry>,
}
