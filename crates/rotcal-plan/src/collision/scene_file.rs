//! Arm scene files (TOML, `data/scenes/`): a list of posed obstacles.
//!
//! ```toml
//! name = "three-workstations"
//! [[obstacles]]
//! shape = "box"                 # box {size}, sphere {radius}, capsule {radius, length},
//! size = [0.4, 0.6, 0.3]        # cylinder {radius, length}, hexagonal_prism {circumradius,
//! xyz = [0.75, 0.0, 0.15]       # height}, convex_hull {points = [[x, y, z], ...]},
//! rpy_deg = [0.0, 0.0, 0.0]     # mesh / stl {path (relative to the file), scale = [sx, sy, sz]}
//! ```
//!
//! Each entry is the flat geometry schema of `rotcal_core::spec::geometry` (the one Python
//! obstacle dicts and D-H collision entries use): lengths in metres, the placement as `xyz` with
//! `rpy` / `rpy_deg` / `quat_xyzw`, or `pose`, a 4 x 4 matrix. Unknown keys are errors.

use std::path::Path;

use rotcal_core::spec::GeometrySpec;
use serde::Deserialize;

use super::world::Obstacle;
use crate::error::{PlanError, Result};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    /// Read for the schema (unknown keys are errors); the obstacles are what is returned.
    #[serde(default, rename = "name")]
    _name: String,
    #[serde(default)]
    obstacles: Vec<GeometrySpec>,
}

/// Read a scene file into obstacles (mesh paths resolved relative to the file).
pub fn load_scene(path: impl AsRef<Path>) -> Result<Vec<Obstacle>> {
    let path = path.as_ref();
    let name = path.display().to_string();
    let text = crate::error::read_text(path)?;
    let file: SceneFile = toml::from_str(&text).map_err(|e| PlanError::File {
        source_name: name,
        message: e.to_string(),
    })?;
    let dir = path.parent().unwrap_or(Path::new("."));
    Ok(file
        .obstacles
        .into_iter()
        .map(|o| o.resolve_relative_to(dir))
        .collect())
}
