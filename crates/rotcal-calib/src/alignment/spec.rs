//! A custom alignment cell as written in a TOML file (or any serde source):
//!
//! ```toml
//! robot = "rotcal6"                 # the built-in arm, or a D-H TOML file (relative to this file)
//! global_camera_pose = { xyz = [-0.35, 0.0, 1.45], rpy = [0.0, 2.6, 0.0] }   # optional
//! global_camera_pose_calibrated = { ... }                                      # optional
//! hand_eye = { ... }                # flange <- local camera, optional
//! hand_eye_calibrated = { ... }     # e.g. the result of a hand-eye calibration, optional
//! global_camera_file = "global.yaml"   # OpenCV / ROS intrinsics, optional
//! local_camera_file = "local.yaml"     # optional
//!
//! [options]                         # any CellOptions field
//! pixel_noise = 0.3
//!
//! [[stations]]
//! hole = { xyz = [0.55, 0.0, 0.20] }   # world <- hole, z out of the hole
//! diameter = 10.01e-3
//! ```
//!
//! Poses are [`PoseSpec`]s (`xyz`, `rpy`, `rpy_deg`, `quat_xyzw` or `matrix`).

use std::path::{Path, PathBuf};

use rotcal_core::model::dh::DhTable;
use rotcal_core::robots::rotcal6_table;
use rotcal_core::spec::PoseSpec;
use serde::Deserialize;

use super::cell::{AlignmentCell, CellOptions, CellSetup, Station};
use crate::camera::Camera;
use crate::error::{CalibError, Result};

/// One station of a cell file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StationSpec {
    /// World ← hole (z out of the hole).
    pub hole: PoseSpec,
    /// Hole diameter, m.
    pub diameter: f64,
}

/// A cell file (see the module docs).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellSpec {
    /// `"rotcal6"` (default) or the path of a modified-D-H TOML file.
    #[serde(default)]
    pub robot: Option<String>,
    /// The stations.
    pub stations: Vec<StationSpec>,
    /// World ← global camera, true.
    #[serde(default)]
    pub global_camera_pose: Option<PoseSpec>,
    /// World ← global camera as calibrated.
    #[serde(default)]
    pub global_camera_pose_calibrated: Option<PoseSpec>,
    /// Flange ← local camera, true.
    #[serde(default)]
    pub hand_eye: Option<PoseSpec>,
    /// Flange ← local camera as calibrated.
    #[serde(default)]
    pub hand_eye_calibrated: Option<PoseSpec>,
    /// Global camera intrinsics file (OpenCV FileStorage or ROS camera_info).
    #[serde(default)]
    pub global_camera_file: Option<PathBuf>,
    /// Local camera intrinsics file.
    #[serde(default)]
    pub local_camera_file: Option<PathBuf>,
    /// Cell settings.
    #[serde(default)]
    pub options: CellOptions,
}

impl CellSpec {
    /// Parses TOML text; `source` names it in errors.
    pub fn from_toml_str(text: &str, source: &str) -> Result<Self> {
        toml::from_str(text).map_err(|e| {
            CalibError::InvalidArgument(format!("{source}: {}", e.to_string().trim_end()))
        })
    }

    /// Builds the cell; relative paths are resolved against `dir`.
    pub fn build(&self, dir: &Path) -> Result<AlignmentCell> {
        let table = match self.robot.as_deref() {
            None | Some("rotcal6") => rotcal6_table(),
            Some(path) => DhTable::from_toml_file(dir.join(path))?,
        };
        let pose = |p: &Option<PoseSpec>, what: &str| -> Result<_> {
            p.as_ref()
                .map(|p| p.to_isometry(what))
                .transpose()
                .map_err(|e| CalibError::InvalidArgument(e.to_string()))
        };
        let camera = |f: &Option<PathBuf>, default: Camera| -> Result<Camera> {
            match f {
                Some(f) => Camera::read(&dir.join(f), None),
                None => Ok(default),
            }
        };
        let setup = CellSetup {
            global_camera: camera(&self.global_camera_file, Camera::paper_global())?,
            local_camera: camera(&self.local_camera_file, Camera::paper_local())?,
            global_pose: pose(&self.global_camera_pose, "global_camera_pose")?,
            global_pose_calibrated: pose(
                &self.global_camera_pose_calibrated,
                "global_camera_pose_calibrated",
            )?,
            hand_eye: pose(&self.hand_eye, "hand_eye")?,
            hand_eye_calibrated: pose(&self.hand_eye_calibrated, "hand_eye_calibrated")?,
        };
        let stations = self
            .stations
            .iter()
            .enumerate()
            .map(|(k, s)| {
                Ok(Station {
                    hole: s
                        .hole
                        .to_isometry(&format!("station {k} hole"))
                        .map_err(|e| CalibError::InvalidArgument(e.to_string()))?,
                    diameter: s.diameter,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        AlignmentCell::with_setup(&table, stations, &setup, &self.options)
    }
}

impl AlignmentCell {
    /// Reads a cell file (see [`CellSpec`]).
    pub fn from_toml_file(path: &Path) -> Result<Self> {
        let text =
            rotcal_core::files::read_text_file(path, rotcal_core::files::MAX_TEXT_FILE_BYTES)
                .map_err(|e| CalibError::Core(rotcal_core::CoreError::from_read(path, e)))?;
        let spec = CellSpec::from_toml_str(&text, &path.display().to_string())?;
        spec.build(path.parent().unwrap_or(Path::new(".")))
    }
}
