//! Scenario files: a bounded point map, a start–goal query and the experiment settings.
//!
//! The format is TOML (files in `data/scenarios/`):
//!
//! ```toml
//! name = "paper-2d"
//! description = "free text"
//! lower = [0.0, 0.0]          # bounds; 2 values for a 2-D map, 3 for a 3-D map
//! upper = [1000.0, 1000.0]
//! start = [50.0, 50.0]
//! goal = [800.0, 800.0]
//!
//! [settings]                   # the paper's experiment parameters (§4.1)
//! step = 50.0                  # initial step S_initial
//! max_iterations = 1000
//! distance_gain = 1.0
//! environment_gain = 3.0
//! trials = 25
//!
//! [[obstacles]]                # 2-D kinds: circle, rectangle, polygon, hexagon
//! kind = "circle"
//! center = [300.0, 300.0]
//! radius = 90.0
//!
//! [[obstacles]]
//! kind = "rectangle"           # full side lengths; optional angle_deg about the centre
//! center = [550.0, 520.0]
//! size = [120.0, 220.0]
//!
//! # 3-D kinds: sphere {center = [x, y, z], radius}, box {center = [x, y, z], size = [sx, sy, sz],
//! # yaw_deg}, hexagonal_prism {center = [x, y], circumradius, z = [z_min, z_max], yaw_deg}.
//! # 2-D: polygon {vertices = [[x, y], ...]} (convex), hexagon {center, circumradius, angle_deg}.
//! ```
//!
//! Angles are in degrees in the file and radians inside.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{PlanError, Result};
use crate::map::{Map2, Map3};
use crate::obstacles::{Ball, ConvexPolygon, Obstacle2, Obstacle3, Prism};
use crate::planner::Problem;
use crate::space::Bounds;

/// The experiment parameters of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScenarioSettings {
    /// Initial step size.
    pub step: f64,
    /// Iteration limit per trial.
    pub max_iterations: usize,
    /// The improved RRT's distance gain.
    pub distance_gain: f64,
    /// The improved RRT's environment gain.
    pub environment_gain: f64,
    /// Number of benchmark trials.
    pub trials: usize,
}

/// One obstacle as written in a scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ObstacleSpec {
    /// 2-D disc.
    Circle {
        /// Centre `[x, y]`.
        center: Vec<f64>,
        /// Radius.
        radius: f64,
    },
    /// 2-D rectangle.
    Rectangle {
        /// Centre `[x, y]`.
        center: Vec<f64>,
        /// Full side lengths.
        size: Vec<f64>,
        /// Rotation about the centre (degrees).
        #[serde(default)]
        angle_deg: f64,
    },
    /// 2-D convex polygon.
    Polygon {
        /// Vertices `[[x, y], ...]`.
        vertices: Vec<[f64; 2]>,
    },
    /// 2-D regular hexagon.
    Hexagon {
        /// Centre `[x, y]`.
        center: Vec<f64>,
        /// Circumradius.
        circumradius: f64,
        /// Rotation (degrees).
        #[serde(default)]
        angle_deg: f64,
    },
    /// 3-D ball.
    Sphere {
        /// Centre `[x, y, z]`.
        center: Vec<f64>,
        /// Radius.
        radius: f64,
    },
    /// 3-D box, rotated about `z`.
    Box {
        /// Centre `[x, y, z]`.
        center: Vec<f64>,
        /// Full side lengths.
        size: Vec<f64>,
        /// Rotation about `z` (degrees).
        #[serde(default)]
        yaw_deg: f64,
    },
    /// 3-D vertical regular hexagonal prism.
    HexagonalPrism {
        /// Axis position `[x, y]`.
        center: Vec<f64>,
        /// Circumradius of the hexagon.
        circumradius: f64,
        /// `[z_min, z_max]`.
        z: [f64; 2],
        /// Rotation about `z` (degrees).
        #[serde(default)]
        yaw_deg: f64,
    },
}

/// A scenario file's content.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// Short name.
    pub name: String,
    /// Free text (what the map models).
    #[serde(default)]
    pub description: String,
    /// Lower bounds.
    pub lower: Vec<f64>,
    /// Upper bounds.
    pub upper: Vec<f64>,
    /// Start state.
    pub start: Vec<f64>,
    /// Goal state.
    pub goal: Vec<f64>,
    /// Experiment settings.
    pub settings: ScenarioSettings,
    /// Obstacles.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
}

fn arr<const N: usize>(v: &[f64], what: &'static str) -> Result<[f64; N]> {
    v.try_into().map_err(|_| PlanError::WrongLength {
        what,
        expected: N,
        got: v.len(),
    })
}

impl ObstacleSpec {
    /// The 2-D map obstacle; errors on 3-D kinds, wrong lengths or degenerate geometry.
    pub fn to_2d(&self) -> Result<Obstacle2> {
        Ok(match self {
            Self::Circle { center, radius } => {
                Obstacle2::Circle(Ball::new(arr(center, "circle centre")?, *radius)?)
            }
            Self::Rectangle {
                center,
                size,
                angle_deg,
            } => Obstacle2::Polygon(ConvexPolygon::rectangle(
                arr(center, "rectangle centre")?,
                arr(size, "rectangle size")?,
                angle_deg.to_radians(),
            )?),
            Self::Polygon { vertices } => Obstacle2::Polygon(ConvexPolygon::new(vertices.clone())?),
            Self::Hexagon {
                center,
                circumradius,
                angle_deg,
            } => Obstacle2::Polygon(ConvexPolygon::regular(
                arr(center, "hexagon centre")?,
                *circumradius,
                6,
                angle_deg.to_radians(),
            )?),
            other => {
                return Err(PlanError::InvalidGeometry(format!(
                    "3-D obstacle in a 2-D map: {other:?}"
                )))
            }
        })
    }

    /// The 3-D map obstacle; errors on 2-D kinds, wrong lengths or degenerate geometry.
    pub fn to_3d(&self) -> Result<Obstacle3> {
        Ok(match self {
            Self::Sphere { center, radius } => {
                Obstacle3::Sphere(Ball::new(arr(center, "sphere centre")?, *radius)?)
            }
            Self::Box {
                center,
                size,
                yaw_deg,
            } => Obstacle3::Prism(Prism::cuboid(
                arr(center, "box centre")?,
                arr(size, "box size")?,
                yaw_deg.to_radians(),
            )?),
            Self::HexagonalPrism {
                center,
                circumradius,
                z,
                yaw_deg,
            } => Obstacle3::Prism(Prism::hexagonal(
                arr(center, "prism axis")?,
                *circumradius,
                z[0],
                z[1],
                yaw_deg.to_radians(),
            )?),
            other => {
                return Err(PlanError::InvalidGeometry(format!(
                    "2-D obstacle in a 3-D map: {other:?}"
                )))
            }
        })
    }
}

impl Scenario {
    /// Parse a scenario from TOML text; `source_name` names it in errors.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self> {
        toml::from_str(text).map_err(|e| PlanError::File {
            source_name: source_name.into(),
            message: e.to_string(),
        })
    }

    /// Read a scenario file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = crate::error::read_text(path)?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// The map's dimension (length of `lower`).
    pub fn dimension(&self) -> usize {
        self.lower.len()
    }

    fn parts<const N: usize>(&self) -> Result<(Bounds<N>, Problem<N>)> {
        let bounds = Bounds::new(
            arr(&self.lower, "lower bounds")?,
            arr(&self.upper, "upper bounds")?,
        )?;
        let problem = Problem {
            start: arr(&self.start, "start")?,
            goal: arr(&self.goal, "goal")?,
        };
        Ok((bounds, problem))
    }

    /// The 2-D map and query; errors unless every part is two-dimensional.
    pub fn map2(&self) -> Result<(Map2, Problem<2>)> {
        let (bounds, problem) = self.parts::<2>()?;
        let obstacles = self
            .obstacles
            .iter()
            .map(ObstacleSpec::to_2d)
            .collect::<Result<_>>()?;
        Ok((Map2::new(bounds, obstacles)?, problem))
    }

    /// The 3-D map and query; errors unless every part is three-dimensional.
    pub fn map3(&self) -> Result<(Map3, Problem<3>)> {
        let (bounds, problem) = self.parts::<3>()?;
        let obstacles = self
            .obstacles
            .iter()
            .map(ObstacleSpec::to_3d)
            .collect::<Result<_>>()?;
        Ok((Map3::new(bounds, obstacles)?, problem))
    }
}
