//! Collision and visual geometry attached to links.

use std::path::PathBuf;

use nalgebra::{Isometry3, Point3, Vector3};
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
    /// A regular hexagonal prism along the local z axis, centred on the origin.
    HexagonalPrism {
        /// Circumradius of the hexagon (m).
        circumradius: f64,
        /// Full height along z (m).
        height: f64,
    },
    /// The convex hull of points (at least four, not coplanar).
    ConvexHull {
        /// The points in the shape frame (m).
        points: Vec<Point3<f64>>,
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

impl Shape {
    /// Checks the shape's parameters: finite positive sizes (a capsule's cylinder length may be
    /// zero, a ball), at least four finite hull points, a finite non-zero mesh scale.
    pub fn validate(&self) -> Result<(), String> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be > 0, got {v}"))
            }
        };
        match self {
            Self::Box { size } => {
                for v in size.iter() {
                    positive("box side", *v)?;
                }
                Ok(())
            }
            Self::Sphere { radius } => positive("sphere radius", *radius),
            Self::Capsule { radius, length } => {
                positive("capsule radius", *radius)?;
                if length.is_finite() && *length >= 0.0 {
                    Ok(())
                } else {
                    Err(format!("capsule length must be >= 0, got {length}"))
                }
            }
            Self::Cylinder { radius, length } => {
                positive("cylinder radius", *radius)?;
                positive("cylinder length", *length)
            }
            Self::HexagonalPrism {
                circumradius,
                height,
            } => {
                positive("prism circumradius", *circumradius)?;
                positive("prism height", *height)
            }
            Self::ConvexHull { points } => {
                if points.len() < 4 {
                    return Err(format!(
                        "a convex hull needs at least 4 points, got {}",
                        points.len()
                    ));
                }
                match points.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
                    Some(i) => Err(format!("convex hull point {i} is not finite")),
                    None => Ok(()),
                }
            }
            Self::Mesh {
                filename, scale, ..
            } => {
                if filename.is_empty() {
                    return Err("a mesh needs a file path".into());
                }
                match scale.iter().position(|v| !(v.is_finite() && *v != 0.0)) {
                    Some(i) => Err(format!(
                        "mesh scale must be finite and non-zero, got {} at index {i}",
                        scale[i]
                    )),
                    None => Ok(()),
                }
            }
        }
    }
}

/// A shape placed in a frame (a link frame, or the world for obstacles).
///
/// Its serde form is exact (the robot state of `model::state`); in files and dicts users write
/// [`crate::spec::GeometrySpec`], one flat table of `shape`, the shape's parameters and the
/// placement: the same schema for D-H collision entries, scene files and Python obstacle dicts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Geometry {
    /// Optional name from the description.
    pub name: Option<String>,
    /// Pose of the shape in its parent frame.
    pub origin: Isometry3<f64>,
    /// The shape itself.
    pub shape: Shape,
}

impl Geometry {
    /// An unnamed shape at `origin`.
    pub fn new(shape: Shape, origin: Isometry3<f64>) -> Self {
        Self {
            name: None,
            origin,
            shape,
        }
    }
}

/// Collision and visual geometry of one link.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LinkGeometry {
    /// Shapes used for collision checking.
    pub collision: Vec<Geometry>,
    /// Shapes used for display.
    pub visual: Vec<Geometry>,
}
