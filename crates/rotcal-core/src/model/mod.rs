//! Robot models: an immutable kinematic tree of joints and link frames, with inertial
//! parameters and geometry, built from modified or standard D-H tables or from URDF files.
//!
//! Internally every movable joint frame is rotated so that the joint moves about (revolute) or
//! along (prismatic) its local z axis; link frames keep the orientation of the source
//! description and are placed relative to their parent joint frame.

mod builder;
pub mod coupling;
pub mod dh;
mod geometry;
mod inertia;
mod placement;
mod recalibrate;
pub mod state;
pub mod urdf;
mod urdf_export;

use nalgebra::{Isometry3, IsometryMatrix3};
use serde::{Deserialize, Serialize};

pub use builder::{JointSpec, JointSpecKind, LinkSpec, ModelBuilder};
pub use coupling::{JointCoupling, Mimic};
pub use geometry::{Geometry, LinkGeometry, Shape};
pub use inertia::Inertia;
pub(crate) use placement::FastPlacement;

use crate::error::{CoreError, Result};

/// How a movable joint moves its child link.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum JointKind {
    /// Rotation about the joint frame's z axis (rad).
    Revolute,
    /// Translation along the joint frame's z axis (m).
    Prismatic,
}

/// Limits of one joint. Position limits are ±∞ for continuous joints.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JointLimits {
    /// Lower position limit (rad or m).
    pub lower: f64,
    /// Upper position limit (rad or m).
    pub upper: f64,
    /// Velocity limit (rad/s or m/s); ∞ when unknown.
    pub velocity: f64,
    /// Effort limit (N·m or N); ∞ when unknown.
    pub effort: f64,
}

impl JointLimits {
    /// Limits with no bound at all.
    pub fn unbounded() -> Self {
        Self {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            effort: f64::INFINITY,
        }
    }

    /// Whether `value` lies within the position limits (inclusive, with a tolerance of 1e-12).
    pub fn contains(&self, value: f64) -> bool {
        value >= self.lower - 1e-12 && value <= self.upper + 1e-12
    }

    /// Whether both position limits are finite.
    pub fn is_bounded(&self) -> bool {
        self.lower.is_finite() && self.upper.is_finite()
    }

    /// The interval to draw random samples from: the position limits, or `[-pi, pi]` for an
    /// unbounded revolute joint and `[-1, 1]` m for an unbounded prismatic one.
    pub fn sampling_range(&self, kind: JointKind) -> (f64, f64) {
        let fallback = match kind {
            JointKind::Revolute => std::f64::consts::PI,
            JointKind::Prismatic => 1.0,
        };
        let lo = if self.lower.is_finite() {
            self.lower
        } else {
            -fallback
        };
        let hi = if self.upper.is_finite() {
            self.upper
        } else {
            fallback
        };
        (lo, hi)
    }
}

/// A movable joint of the compiled model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    /// Name from the description.
    pub name: String,
    /// How the joint moves.
    pub kind: JointKind,
    /// Parent joint (`None` when the joint hangs from the root link).
    pub parent: Option<usize>,
    /// Pose of this joint's frame at q = 0 in the parent joint frame (or the root link frame).
    /// The joint moves about / along this frame's z axis.
    pub placement: IsometryMatrix3<f64>,
    /// Position, velocity and effort limits.
    pub limits: JointLimits,
    /// The joint was declared continuous (no position limits).
    pub continuous: bool,
    /// Inertia of everything this joint moves rigidly (its child link and all links fixed to
    /// it), in this joint's frame.
    pub inertia: Inertia,
    /// Index of the link frame this joint moves (its child link).
    pub link: usize,
    /// Viscous friction coefficient from the description (N·m·s/rad), 0 when absent.
    pub damping: f64,
    /// Coulomb friction from the description (N·m), 0 when absent.
    pub friction: f64,
    /// The placement factored for fast composition (see [`placement`]).
    pub(crate) fast: FastPlacement,
    /// `base · placement` for a joint hanging from the root link (cached; unused otherwise).
    pub(crate) world_placement: IsometryMatrix3<f64>,
}

/// A link frame of the model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Link name.
    pub name: String,
    /// The joint whose motion carries this frame (`None`: fixed to the root link).
    pub parent_joint: Option<usize>,
    /// Pose of the link frame in the parent joint frame (or the root link frame).
    pub placement: IsometryMatrix3<f64>,
    /// The link's own inertial parameters in the link frame, if it has any.
    pub inertia: Option<Inertia>,
    /// Collision and visual geometry in the link frame.
    pub geometry: LinkGeometry,
}

/// An immutable robot model: a tree of movable joints, every link as a frame, a base pose
/// (world ← root link), a tip frame and a tool transform (tip ← TCP).
///
/// Joint vectors have [`Robot::dof`] entries, one per coordinate, in the order of
/// [`Robot::joints`] (depth-first over the description). Without mimic joints the coordinates
/// are the joints; with mimic joints ([`coupling`]) they are the independent joints
/// ([`Robot::coordinate_joints`]) and every mimic joint follows its leader, so `q`, `v`, `a`
/// and `tau` are in reduced coordinates everywhere. Kinematic queries about "the TCP" use the
/// chain of joints from the root to the tip frame; joints off that chain (e.g. gripper
/// fingers) keep their values.
///
/// A robot serializes (serde) exactly, caches left out: see [`state`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "state::RobotState", into = "state::RobotState")]
pub struct Robot {
    name: String,
    joints: Vec<Joint>,
    frames: Vec<Frame>,
    root_inertia: Inertia,
    base: Isometry3<f64>,
    tool: Isometry3<f64>,
    tip: usize,
    chain: Vec<usize>,
    /// `base` as a rotation-matrix isometry (cached for the hot path).
    pub(crate) base_m: IsometryMatrix3<f64>,
    /// Pose of the TCP in the frame of the last chain joint: tip placement · tool (cached).
    pub(crate) tcp_placement: IsometryMatrix3<f64>,
    /// `tcp_placement` factored for fast composition.
    pub(crate) tcp_fast: FastPlacement,
    /// What the dynamics algorithms read: body inertias, inertia scale, fingerprint (cached).
    pub(crate) dynamics: crate::dynamics::model::DynamicsModel,
    /// The mimic joints' coupling (`None`: every joint is a coordinate).
    coupling: Option<JointCoupling>,
    /// Per coordinate: its joint (cached).
    coordinates: Vec<usize>,
    /// Per coordinate: its effective limits (cached; see [`Robot::coordinate_limits`]).
    coordinate_limits: Vec<JointLimits>,
    /// The coordinates that move the TCP chain, root to tip (cached).
    chain_coordinates: Vec<usize>,
}

impl Robot {
    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of coordinates (length of a joint vector): the movable joints, less the mimic
    /// joints.
    #[inline(always)]
    pub fn dof(&self) -> usize {
        self.coordinates.len()
    }

    /// Every movable joint of the tree, mimic joints included, depth-first from the root
    /// (parents before children). Without mimic joints this is the joint-vector order; with
    /// them, coordinate `k` is joint [`Robot::coordinate_joints`]`[k]`.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The mimic joints' coupling, if the robot has mimic joints that follow their leader.
    #[inline(always)]
    pub fn coupling(&self) -> Option<&JointCoupling> {
        self.coupling.as_ref()
    }

    /// Per coordinate, the index in [`Robot::joints`] of the joint that carries it (`0..dof`
    /// without mimic joints).
    pub fn coordinate_joints(&self) -> &[usize] {
        &self.coordinates
    }

    /// The joint of coordinate `k`.
    pub fn coordinate_joint(&self, k: usize) -> &Joint {
        &self.joints[self.coordinates[k]]
    }

    /// Per coordinate, its limits: the joint's own, intersected (position and velocity) with
    /// those of the mimic joints that follow it, mapped back through their multiplier and
    /// offset. The effort limit is the coordinate joint's.
    pub fn coordinate_limits(&self) -> &[JointLimits] {
        &self.coordinate_limits
    }

    /// The coordinates that move the TCP chain, root to tip ([`Robot::chain`] without mimic
    /// joints).
    #[inline(always)]
    pub fn chain_coordinates(&self) -> &[usize] {
        &self.chain_coordinates
    }

    /// Every link frame of the model.
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// Joint names in joint-vector order (one per coordinate: mimic joints left out).
    pub fn joint_names(&self) -> Vec<&str> {
        self.coordinates
            .iter()
            .map(|&j| self.joints[j].name.as_str())
            .collect()
    }

    /// Index in the joint vector of the joint called `name` (a mimic joint has none: an
    /// error naming its leader).
    pub fn joint_index(&self, name: &str) -> Result<usize> {
        let unknown = || CoreError::UnknownName {
            kind: "joint",
            name: name.to_string(),
        };
        let j = self
            .joints
            .iter()
            .position(|j| j.name == name)
            .ok_or_else(unknown)?;
        match &self.coupling {
            None => Ok(j),
            Some(c) if c.is_mimic(j) => Err(CoreError::InvalidArgument(format!(
                "joint '{name}' is a mimic joint of '{}': it has no coordinate of its own",
                self.joints[c.independent_joints()[c.coordinate(j)]].name
            ))),
            Some(c) => Ok(c.coordinate(j)),
        }
    }

    /// Index of the frame (link) called `name`.
    pub fn frame_index(&self, name: &str) -> Result<usize> {
        self.frames
            .iter()
            .position(|f| f.name == name)
            .ok_or_else(|| CoreError::UnknownName {
                kind: "frame",
                name: name.to_string(),
            })
    }

    /// Mass of the links fixed to the root (they never move, so dynamics ignores them).
    pub fn root_inertia(&self) -> &Inertia {
        &self.root_inertia
    }

    /// Pose of the root link in the world.
    pub fn base(&self) -> &Isometry3<f64> {
        &self.base
    }

    /// The tool transform: pose of the TCP in the tip frame.
    pub fn tool(&self) -> &Isometry3<f64> {
        &self.tool
    }

    /// Index of the tip frame (the flange the tool is mounted on).
    pub fn tip(&self) -> usize {
        self.tip
    }

    /// Joint indices from the root to the tip, in order.
    pub fn chain(&self) -> &[usize] {
        &self.chain
    }

    /// Assembles a model and fills the cached transforms.
    #[allow(
        clippy::too_many_arguments,
        reason = "the parts of a robot, each needed once, by its two builders"
    )]
    pub(crate) fn assemble(
        name: String,
        joints: Vec<Joint>,
        frames: Vec<Frame>,
        root_inertia: Inertia,
        base: Isometry3<f64>,
        tool: Isometry3<f64>,
        tip: usize,
        mimics: Vec<Mimic>,
    ) -> Result<Self> {
        let chain = builder::chain_to(&joints, frames[tip].parent_joint);
        let coupling = JointCoupling::new(&joints, mimics)?;
        let mut robot = Self {
            name,
            joints,
            frames,
            root_inertia,
            base,
            tool,
            tip,
            chain,
            base_m: IsometryMatrix3::identity(),
            tcp_placement: IsometryMatrix3::identity(),
            tcp_fast: FastPlacement::factor(&mut IsometryMatrix3::identity()),
            dynamics: Default::default(),
            coupling,
            coordinates: Vec::new(),
            coordinate_limits: Vec::new(),
            chain_coordinates: Vec::new(),
        };
        robot.refresh()?;
        Ok(robot)
    }

    /// The mimic relations as declared (empty without mimic joints).
    pub fn mimics(&self) -> &[Mimic] {
        self.coupling.as_ref().map_or(&[], |c| c.mimics())
    }

    /// Recomputes the caches; fails when the coupling does not fit the chain or the limits.
    fn refresh(&mut self) -> Result<()> {
        let base_m = crate::math::to_matrix_isometry(&self.base);
        for j in self.joints.iter_mut().filter(|j| j.parent.is_none()) {
            j.world_placement = base_m * j.placement;
        }
        self.chain = builder::chain_to(&self.joints, self.frames[self.tip].parent_joint);
        self.base_m = crate::math::to_matrix_isometry(&self.base);
        self.tcp_placement =
            self.frames[self.tip].placement * crate::math::to_matrix_isometry(&self.tool);
        self.tcp_fast = FastPlacement::factor(&mut self.tcp_placement);
        self.refresh_coordinates()?;
        self.dynamics = crate::dynamics::model::DynamicsModel::new(
            &self.joints,
            &self.base_m,
            &self.tcp_placement,
            self.coupling.as_ref(),
        );
        Ok(())
    }

    /// The coordinate caches: joints, limits and the chain's coordinates.
    fn refresh_coordinates(&mut self) -> Result<()> {
        match &self.coupling {
            None => {
                self.coordinates = (0..self.joints.len()).collect();
                self.coordinate_limits = self.joints.iter().map(|j| j.limits).collect();
                self.chain_coordinates = self.chain.clone();
            }
            Some(c) => {
                c.check_chain(&self.joints, &self.chain)?;
                self.coordinates = c.independent_joints().to_vec();
                self.coordinate_limits = c.coordinate_limits(&self.joints)?;
                self.chain_coordinates = self
                    .chain
                    .iter()
                    .filter(|&&j| !c.is_mimic(j))
                    .map(|&j| c.coordinate(j))
                    .collect();
            }
        }
        Ok(())
    }

    /// A copy with another base pose (world ← root link).
    pub fn with_base(&self, base: Isometry3<f64>) -> Result<Self> {
        crate::math::check_pose("base pose", &base)?;
        let mut r = Self {
            base,
            ..self.clone()
        };
        r.refresh()?;
        Ok(r)
    }

    /// A copy with another tool transform (tip ← TCP).
    pub fn with_tool(&self, tool: Isometry3<f64>) -> Result<Self> {
        crate::math::check_pose("tool transform", &tool)?;
        let mut r = Self {
            tool,
            ..self.clone()
        };
        r.refresh()?;
        Ok(r)
    }

    /// A copy whose tip (the frame the tool is mounted on) is the frame called `name`.
    pub fn with_tip(&self, name: &str) -> Result<Self> {
        let tip = self.frame_index(name)?;
        let mut r = Self {
            tip,
            ..self.clone()
        };
        r.refresh()?;
        Ok(r)
    }

    /// A copy with another name.
    pub fn with_name(&self, name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            ..self.clone()
        }
    }

    /// A copy with every coordinate's position limits replaced (`lower[i] <= upper[i]`). The
    /// mimic joints a coordinate drives get the image of its range as their own limits.
    pub fn with_position_limits(&self, lower: &[f64], upper: &[f64]) -> Result<Self> {
        if lower.len() != self.dof() || upper.len() != self.dof() {
            return Err(CoreError::WrongLength {
                what: "joint limits",
                expected: self.dof(),
                got: lower.len().min(upper.len()),
            });
        }
        let mut r = self.clone();
        for i in 0..self.dof() {
            if lower[i].is_nan() || upper[i].is_nan() || lower[i] > upper[i] {
                return Err(CoreError::InvalidArgument(format!(
                    "joint {i}: limits [{}, {}] are not an interval",
                    lower[i], upper[i]
                )));
            }
        }
        for (j, joint) in r.joints.iter_mut().enumerate() {
            let (k, m, o) = match &self.coupling {
                None => (j, 1.0, 0.0),
                Some(c) => (c.coordinate(j), c.multiplier(j), c.offset(j)),
            };
            let (a, b) = (m * lower[k] + o, m * upper[k] + o);
            // A multiplier of 0 pins the joint at its offset: its own limits stay.
            if m != 0.0 {
                joint.limits.lower = a.min(b);
                joint.limits.upper = a.max(b);
            }
        }
        r.refresh_coordinates()?;
        Ok(r)
    }

    /// Position limits of the coordinates as `(lower, upper)` vectors (see
    /// [`Robot::coordinate_limits`]).
    pub fn position_limits(&self) -> (Vec<f64>, Vec<f64>) {
        (
            self.coordinate_limits.iter().map(|l| l.lower).collect(),
            self.coordinate_limits.iter().map(|l| l.upper).collect(),
        )
    }

    /// Velocity limits of the coordinates (see [`Robot::coordinate_limits`]).
    pub fn velocity_limits(&self) -> Vec<f64> {
        self.coordinate_limits.iter().map(|l| l.velocity).collect()
    }

    /// Effort limits of the coordinates (each the coordinate joint's own).
    pub fn effort_limits(&self) -> Vec<f64> {
        self.coordinate_limits.iter().map(|l| l.effort).collect()
    }

    /// Checks a joint vector: right length, finite values.
    pub fn check_q(&self, q: &[f64]) -> Result<()> {
        crate::error::check_vector("joint vector", q, self.dof())
    }

    /// Whether every coordinate is within its position limits (with mimic joints: every joint
    /// within its own).
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.len() == self.dof()
            && self
                .coordinate_limits
                .iter()
                .zip(q)
                .all(|(l, &v)| l.contains(v))
    }

    /// A configuration in the middle of every coordinate's limits (0 where unbounded).
    pub fn neutral(&self) -> Vec<f64> {
        self.coordinate_limits
            .iter()
            .map(|l| {
                if l.is_bounded() {
                    0.5 * (l.lower + l.upper)
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// A uniformly random configuration within the sampling ranges of every coordinate.
    pub fn random_configuration<R: rand::Rng>(&self, rng: &mut R) -> Vec<f64> {
        self.coordinate_limits
            .iter()
            .zip(&self.coordinates)
            .map(|(l, &j)| {
                let (lo, hi) = l.sampling_range(self.joints[j].kind);
                lo + (hi - lo) * rng.random::<f64>()
            })
            .collect()
    }
}
