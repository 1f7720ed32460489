//! Arm scene files (TOML, `data/scenes/`): a list of posed obstacles.
//!
//! ```toml
//! name = "three-workstations"
//! [[obstacles]]
//! shape = "box"                 # box {size}, sphere {radius}, capsule {radius, length},
//! size = [0.4, 0.6, 0.3]        # cylinder {radius, length}, hexagonal_prism {circumradius,
//! xyz = [0.75, 0.0, 0.15]       # height}, convex_hull {points = [[x, y, z], ...]},
//! rpy_deg = [0.0, 0.0, 0.0]     # stl {path (relative to the file), scale = [sx, sy, sz]}
//! ```
//!
//! Lengths in metres; `xyz` and `rpy_deg` (roll-pitch-yaw, degrees, fixed axes x-y-z as in
//! URDF) default to zero.

use std::path::Path;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use super::world::{Obstacle, ObstacleShape};
use crate::error::{PlanError, Result};

/// One obstacle entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case")]
enum ShapeSpec {
    Box {
        size: [f64; 3],
    },
    Sphere {
        radius: f64,
    },
    Capsule {
        radius: f64,
        length: f64,
    },
    Cylinder {
        radius: f64,
        length: f64,
    },
    HexagonalPrism {
        circumradius: f64,
        height: f64,
    },
    ConvexHull {
        points: Vec<[f64; 3]>,
    },
    Stl {
        path: String,
        #[serde(default = "unit_scale")]
        scale: [f64; 3],
    },
}

fn unit_scale() -> [f64; 3] {
    [1.0; 3]
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Entry {
    #[serde(flatten)]
    shape: ShapeSpec,
    #[serde(default)]
    xyz: [f64; 3],
    #[serde(default)]
    rpy_deg: [f64; 3],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct SceneFile {
    #[serde(default)]
    name: String,
    #[serde(default)]
    obstacles: Vec<Entry>,
}

/// Read a scene file into obstacles (STL paths resolved relative to the file).
pub fn load_scene(path: impl AsRef<Path>) -> Result<Vec<Obstacle>> {
    let path = path.as_ref();
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| PlanError::File {
        source_name: name.clone(),
        message: e.to_string(),
    })?;
    let file: SceneFile = toml::from_str(&text).map_err(|e| PlanError::File {
        source_name: name,
        message: e.to_string(),
    })?;
    let dir = path.parent().unwrap_or(Path::new("."));
    Ok(file
        .obstacles
        .into_iter()
        .map(|e| {
            let [r, p, y] = e.rpy_deg.map(f64::to_radians);
            let pose = Isometry3::from_parts(
                Translation3::new(e.xyz[0], e.xyz[1], e.xyz[2]),
                UnitQuaternion::from_euler_angles(r, p, y),
            );
            let shape = match e.shape {
                ShapeSpec::Box { size } => ObstacleShape::Box {
                    size: Vector3::from(size),
                },
                ShapeSpec::Sphere { radius } => ObstacleShape::Sphere { radius },
                ShapeSpec::Capsule { radius, length } => ObstacleShape::Capsule { radius, length },
                ShapeSpec::Cylinder { radius, length } => {
                    ObstacleShape::Cylinder { radius, length }
                }
                ShapeSpec::HexagonalPrism {
                    circumradius,
                    height,
                } => ObstacleShape::HexagonalPrism {
                    circumradius,
                    height,
                },
                ShapeSpec::ConvexHull { points } => ObstacleShape::ConvexHull {
                    points: points.into_iter().map(Point3::from).collect(),
                },
                ShapeSpec::Stl { path, scale } => ObstacleShape::StlMesh {
                    path: dir.join(path),
                    scale: Vector3::from(scale),
                },
            };
            Obstacle { shape, pose }
        })
        .collect())
}
