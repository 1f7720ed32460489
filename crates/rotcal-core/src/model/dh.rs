//! Denavit–Hartenberg descriptions: modified (Craig) and standard tables, in code or as a
//! TOML file.
//!
//! Modified D-H (Craig), row *i* links frame *i-1* to frame *i*:
//! `T = RotX(alpha_{i-1}) · TransX(a_{i-1}) · RotZ(theta_i) · TransZ(d_i)`.
//! Standard D-H, row *i*: `T = RotZ(theta_i) · TransZ(d_i) · TransX(a_i) · RotX(alpha_i)`.
//! In both, a revolute joint variable q gives `theta_i = theta_offset + q` and a prismatic one
//! `d_i = d + q`. Link frames are called `link_0` (the base) to `link_n`; a standard table adds
//! one intermediate frame per joint (`<joint name>_rotor`) because its joint axis does not pass
//! through the child frame's origin.
//!
//! # File format (TOML)
//!
//! ```toml
//! name = "my_arm"
//! convention = "modified"          # or "standard"
//! tool = { xyz = [0.0, 0.0, 0.1], rpy_deg = [0.0, 0.0, 0.0] }   # optional, tip ← TCP
//! base = { xyz = [0.0, 0.0, 0.0], rpy_deg = [0.0, 0.0, 0.0] }   # optional, world ← link_0
//!
//! [[joints]]
//! name = "joint_1"
//! type = "revolute"                # or "prismatic"
//! a = 0.0                          # m (a_{i-1} for modified, a_i for standard)
//! alpha_deg = 0.0                  # degrees (or `alpha` in radians)
//! d = 0.4                          # m
//! theta_offset_deg = 0.0           # degrees (or `theta_offset` in radians)
//! lower_deg = -90.0                # position limits: `lower`/`upper` in SI units, or *_deg
//! upper_deg = 90.0
//! velocity = 3.5                   # rad/s or m/s (optional)
//! effort = 250.0                   # N·m or N (optional)
//! inertial = { mass = 15.0, com = [0.04, 0.0, -0.08], inertia = [0.15, 0.18, 0.15, 0.0, 0.0, 0.0] }
//! collision = [{ shape = "capsule", radius = 0.1, length = 0.15, xyz = [0.05, 0.0, 0.0], rpy_deg = [0.0, 90.0, 0.0] }]
//! ```
//!
//! `inertia` lists `[ixx, iyy, izz, ixy, ixz, iyz]` about the centre of mass in link-frame
//! axes; `com` is in the link frame. A `[[links]]`-free file is complete: the base link gets
//! no inertia. Each `[[joints]]` table is a [`DhRowSpec`], `base` and `tool` are
//! [`PoseSpec`]s and collision entries are posed shapes in the flat form of
//! [`crate::spec::geometry`] (the schema scene files and Python dicts use too).

use std::path::Path;

use nalgebra::{Isometry3, Vector3};
use serde::Deserialize;

use super::{
    Geometry, Inertia, JointKind, JointLimits, JointSpec, JointSpecKind, LinkGeometry, LinkSpec,
    ModelBuilder, Robot,
};
use crate::error::{CoreError, Result};
use crate::math::{rot_x, rot_z};
use crate::spec::{DhRowSpec, GeometrySpec, InertialSpec, PoseSpec, SpecError};

/// Which D-H convention a table uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DhConvention {
    /// Craig's modified convention (as in the paper's Table 1).
    Modified,
    /// The classic (distal) convention.
    Standard,
}

/// One row of a D-H table (SI units, radians).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DhRow {
    /// Joint name.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Link length a (m).
    pub a: f64,
    /// Link twist alpha (rad).
    pub alpha: f64,
    /// Link offset d (m).
    pub d: f64,
    /// Constant added to the joint variable for theta (rad).
    pub theta_offset: f64,
    /// Joint limits.
    pub limits: JointLimits,
    /// Inertial parameters of link i in frame i.
    pub inertia: Option<Inertia>,
    /// Collision geometry of link i in frame i.
    pub collision: Vec<Geometry>,
    /// Viscous friction.
    pub damping: f64,
    /// Coulomb friction.
    pub friction: f64,
}

impl DhRow {
    /// A revolute row without inertia or geometry.
    pub fn revolute(
        name: impl Into<String>,
        a: f64,
        alpha: f64,
        d: f64,
        theta_offset: f64,
        limits: JointLimits,
    ) -> Self {
        Self {
            name: name.into(),
            kind: JointKind::Revolute,
            a,
            alpha,
            d,
            theta_offset,
            limits,
            inertia: None,
            collision: Vec::new(),
            damping: 0.0,
            friction: 0.0,
        }
    }
}

/// A complete D-H description.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DhTable {
    /// Robot name.
    pub name: String,
    /// Convention of the rows.
    pub convention: DhConvention,
    /// The rows, base to tip.
    pub rows: Vec<DhRow>,
    /// Base pose (world ← link_0).
    pub base: Isometry3<f64>,
    /// Tool transform (link_n ← TCP).
    pub tool: Isometry3<f64>,
    /// Inertia of the base link (does not move; kept for completeness).
    pub base_inertia: Option<Inertia>,
    /// Collision geometry of the base link.
    pub base_collision: Vec<Geometry>,
}

impl DhTable {
    /// The table's description as links and joints.
    pub fn to_builder(&self) -> Result<ModelBuilder> {
        if self.rows.is_empty() {
            return Err(CoreError::InvalidModel("D-H table has no rows".into()));
        }
        for (i, r) in self.rows.iter().enumerate() {
            let vals = [r.a, r.alpha, r.d, r.theta_offset];
            if vals.iter().any(|v| !v.is_finite()) {
                return Err(CoreError::InvalidModel(format!(
                    "D-H row {} ('{}') has a non-finite parameter",
                    i + 1,
                    r.name
                )));
            }
        }
        let mut b = ModelBuilder::new(self.name.clone());
        b.base(self.base).tool(self.tool);
        b.link(LinkSpec {
            name: "link_0".into(),
            inertia: self.base_inertia,
            geometry: LinkGeometry {
                collision: self.base_collision.clone(),
                visual: Vec::new(),
            },
        });
        let iso = |m: nalgebra::IsometryMatrix3<f64>| crate::math::to_isometry(&m);
        for (i, r) in self.rows.iter().enumerate() {
            let parent = format!("link_{i}");
            let child = format!("link_{}", i + 1);
            let link = LinkSpec {
                name: child.clone(),
                inertia: r.inertia,
                geometry: LinkGeometry {
                    collision: r.collision.clone(),
                    visual: Vec::new(),
                },
            };
            let kind = match r.kind {
                JointKind::Revolute => JointSpecKind::Revolute,
                JointKind::Prismatic => JointSpecKind::Prismatic,
            };
            let joint = |parent: String, child: String, origin: Isometry3<f64>| JointSpec {
                name: r.name.clone(),
                kind,
                parent,
                child,
                origin,
                axis: Vector3::z(),
                limits: r.limits,
                damping: r.damping,
                friction: r.friction,
            };
            match self.convention {
                DhConvention::Modified => {
                    let origin = crate::math::rotation(rot_x(r.alpha))
                        * crate::math::translation(r.a, 0.0, 0.0)
                        * crate::math::rotation(rot_z(r.theta_offset))
                        * crate::math::translation(0.0, 0.0, r.d);
                    b.link(link);
                    b.joint(joint(parent, child, iso(origin)));
                }
                DhConvention::Standard => {
                    let rotor = format!("{}_rotor", r.name);
                    let origin = crate::math::rotation(rot_z(r.theta_offset));
                    let rest = crate::math::translation(0.0, 0.0, r.d)
                        * crate::math::translation(r.a, 0.0, 0.0)
                        * crate::math::rotation(rot_x(r.alpha));
                    b.link(LinkSpec::new(rotor.clone()));
                    b.joint(joint(parent, rotor.clone(), iso(origin)));
                    b.link(link);
                    b.joint(JointSpec {
                        name: format!("{}_dh", r.name),
                        kind: JointSpecKind::Fixed,
                        parent: rotor,
                        child,
                        origin: iso(rest),
                        axis: Vector3::z(),
                        limits: JointLimits::unbounded(),
                        damping: 0.0,
                        friction: 0.0,
                    });
                }
            }
        }
        b.tip(format!("link_{}", self.rows.len()));
        Ok(b)
    }

    /// Compiles the table into a [`Robot`].
    pub fn to_robot(&self) -> Result<Robot> {
        self.to_builder()?.build()
    }

    /// Parses a TOML description (see the module docs). `source_name` names the origin of the
    /// text in error messages.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self> {
        let file: DhFile = toml::from_str(text).map_err(|e| CoreError::File {
            path: source_name.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        file.into_table().map_err(|e| CoreError::File {
            path: source_name.to_string(),
            message: e.to_string(),
        })
    }

    /// Reads a TOML description from a file.
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = crate::files::read_text_file(path, crate::files::MAX_TEXT_FILE_BYTES)
            .map_err(|e| CoreError::from_read(path, e))?;
        Self::from_toml_str(&text, &path.display().to_string())
    }
}

/// A D-H table file: every entry is a spec of [`crate::spec`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DhFile {
    name: String,
    convention: DhConvention,
    base: Option<PoseSpec>,
    tool: Option<PoseSpec>,
    base_inertial: Option<InertialSpec>,
    #[serde(default)]
    base_collision: Vec<GeometrySpec>,
    joints: Vec<DhRowSpec>,
}

impl DhFile {
    fn into_table(self) -> std::result::Result<DhTable, SpecError> {
        let rows = self
            .joints
            .iter()
            .enumerate()
            .map(|(i, r)| r.to_row(i))
            .collect::<std::result::Result<Vec<_>, _>>()?;
        let placement = |p: &Option<PoseSpec>, what: &str| match p {
            Some(p) => p.to_isometry(what),
            None => Ok(Isometry3::identity()),
        };
        Ok(DhTable {
            name: self.name,
            convention: self.convention,
            rows,
            base: placement(&self.base, "base")?,
            tool: placement(&self.tool, "tool")?,
            base_inertia: self
                .base_inertial
                .as_ref()
                .map(|i| i.to_inertia("base"))
                .transpose()?,
            base_collision: self.base_collision.into_iter().map(|g| g.0).collect(),
        })
    }
}
