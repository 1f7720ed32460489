//! Compiles a link/joint description (as in URDF) into a [`Robot`].

use std::collections::HashMap;

use nalgebra::{Isometry3, IsometryMatrix3, Unit, Vector3};

use super::{
    FastPlacement, Frame, Inertia, Joint, JointKind, JointLimits, LinkGeometry, Mimic, Robot,
};
use crate::error::{CoreError, Result};
use crate::math::{align_z_to, rotation, to_matrix_isometry};

/// One link of a description: a name, optional inertial parameters and geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkSpec {
    /// Unique link name.
    pub name: String,
    /// Inertial parameters in the link frame.
    pub inertia: Option<Inertia>,
    /// Collision and visual geometry in the link frame.
    pub geometry: LinkGeometry,
}

impl LinkSpec {
    /// A link with no inertia and no geometry.
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            inertia: None,
            geometry: LinkGeometry::default(),
        }
    }
}

/// The type of a joint in a description.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointSpecKind {
    /// Rigid connection.
    Fixed,
    /// Rotation about the axis, with position limits.
    Revolute,
    /// Rotation about the axis without position limits.
    Continuous,
    /// Translation along the axis.
    Prismatic,
}

/// One joint of a description, URDF style: the child link frame sits at `origin` in the parent
/// link frame when the joint value is zero, and the joint moves about / along `axis` (in the
/// child frame).
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpec {
    /// Unique joint name.
    pub name: String,
    /// Joint type.
    pub kind: JointSpecKind,
    /// Parent link name.
    pub parent: String,
    /// Child link name.
    pub child: String,
    /// Pose of the child link frame in the parent link frame at zero joint value.
    pub origin: Isometry3<f64>,
    /// Joint axis in the child link frame (need not be normalised, must not be zero).
    pub axis: Vector3<f64>,
    /// Limits (position limits are ignored for continuous joints).
    pub limits: JointLimits,
    /// Viscous friction coefficient.
    pub damping: f64,
    /// Coulomb friction.
    pub friction: f64,
}

/// Collects links and joints and compiles them into a [`Robot`].
#[derive(Debug, Clone, Default)]
pub struct ModelBuilder {
    name: String,
    links: Vec<LinkSpec>,
    joints: Vec<JointSpec>,
    base: Option<Isometry3<f64>>,
    tool: Option<Isometry3<f64>>,
    tip: Option<String>,
    mimics: Vec<Mimic>,
}

impl ModelBuilder {
    /// An empty description called `name`.
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            ..Self::default()
        }
    }

    /// Adds a link.
    pub fn link(&mut self, link: LinkSpec) -> &mut Self {
        self.links.push(link);
        self
    }

    /// Adds a joint.
    pub fn joint(&mut self, joint: JointSpec) -> &mut Self {
        self.joints.push(joint);
        self
    }

    /// Sets the base pose (world ← root link); identity by default.
    pub fn base(&mut self, base: Isometry3<f64>) -> &mut Self {
        self.base = Some(base);
        self
    }

    /// Sets the tool transform (tip ← TCP); identity by default.
    pub fn tool(&mut self, tool: Isometry3<f64>) -> &mut Self {
        self.tool = Some(tool);
        self
    }

    /// Makes joint `mimic.joint` follow `mimic.leader` (see [`super::coupling`]): the robot
    /// then has one coordinate fewer. Checked by [`ModelBuilder::build`].
    pub fn mimic(&mut self, mimic: Mimic) -> &mut Self {
        self.mimics.push(mimic);
        self
    }

    /// Names the tip frame; by default the deepest leaf (see [`ModelBuilder::build`]).
    pub fn tip(&mut self, name: impl Into<String>) -> &mut Self {
        self.tip = Some(name.into());
        self
    }

    /// Compiles the description.
    ///
    /// Checks: unique names, every joint's links exist, a single root, no link with two
    /// parents, no cycles, non-zero finite axes, `lower <= upper`. Movable joints are ordered
    /// depth-first, children in the order their joints were added. The default tip is the leaf
    /// link with the most movable joints above it; among equally deep leaves a name like
    /// `tool0`, `tcp`, `flange` or `ee_link` wins, else their deepest common ancestor. Mimic
    /// relations are checked as [`super::coupling`] says; a mimic naming a fixed joint (as
    /// follower or leader) is an error naming it.
    pub fn build(&self) -> Result<Robot> {
        let mut index: HashMap<&str, usize> = HashMap::new();
        for (i, l) in self.links.iter().enumerate() {
            if index.insert(l.name.as_str(), i).is_some() {
                return Err(CoreError::InvalidModel(format!(
                    "duplicate link name '{}'",
                    l.name
                )));
            }
        }
        if self.links.is_empty() {
            return Err(CoreError::InvalidModel(
                "the description has no links".into(),
            ));
        }
        let mut joint_names = HashMap::new();
        let mut parent_of: Vec<Option<usize>> = vec![None; self.links.len()];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); self.links.len()];
        for (ji, j) in self.joints.iter().enumerate() {
            if joint_names.insert(j.name.as_str(), ji).is_some() {
                return Err(CoreError::InvalidModel(format!(
                    "duplicate joint name '{}'",
                    j.name
                )));
            }
            let link = |name: &str| {
                index.get(name).copied().ok_or_else(|| {
                    CoreError::InvalidModel(format!(
                        "joint '{}' refers to unknown link '{name}'",
                        j.name
                    ))
                })
            };
            let (p, c) = (link(&j.parent)?, link(&j.child)?);
            if parent_of[c].is_some() || p == c {
                return Err(CoreError::KinematicLoop {
                    link: j.child.clone(),
                });
            }
            parent_of[c] = Some(ji);
            children[p].push(ji);
            check_joint(j)?;
        }
        let roots: Vec<usize> = (0..self.links.len())
            .filter(|&l| parent_of[l].is_none())
            .collect();
        let root = match roots.as_slice() {
            [r] => *r,
            [] => {
                return Err(CoreError::KinematicLoop {
                    link: self.links[0].name.clone(),
                })
            }
            many => {
                let names: Vec<&str> = many.iter().map(|&l| self.links[l].name.as_str()).collect();
                return Err(CoreError::InvalidModel(format!(
                    "the description has {} root links ({}); it must be one tree",
                    many.len(),
                    names.join(", ")
                )));
            }
        };

        // Depth-first traversal from the root; movable joints are numbered when first reached.
        let mut joints: Vec<Joint> = Vec::new();
        let mut frames: Vec<Frame> = Vec::new();
        let mut frame_parent: Vec<Option<usize>> = Vec::new();
        let mut root_inertia = Inertia::zero();
        struct Visit {
            link: usize,
            parent_joint: Option<usize>,
            placement: IsometryMatrix3<f64>,
            parent_frame: Option<usize>,
            via: Option<usize>,
        }
        let mut stack = vec![Visit {
            link: root,
            parent_joint: None,
            placement: IsometryMatrix3::identity(),
            parent_frame: None,
            via: None,
        }];
        while let Some(mut v) = stack.pop() {
            if let Some(ji) = v.via {
                let spec = &self.joints[ji];
                if let Some(kind) = movable_kind(spec.kind) {
                    let align = align_z_to(&Unit::new_normalize(spec.axis));
                    let mut joint =
                        new_joint(spec, kind, v.parent_joint, v.placement * rotation(align));
                    joint.link = frames.len();
                    joints.push(joint);
                    v.parent_joint = Some(joints.len() - 1);
                    v.placement = rotation(align.inverse());
                }
            }
            let spec = &self.links[v.link];
            if let Some(inertia) = &spec.inertia {
                let in_joint = inertia.transformed(&v.placement);
                match v.parent_joint {
                    Some(pj) => joints[pj].inertia = joints[pj].inertia.combined(&in_joint),
                    None => root_inertia = root_inertia.combined(&in_joint),
                }
            }
            let this = frames.len();
            frames.push(Frame {
                name: spec.name.clone(),
                parent_joint: v.parent_joint,
                placement: v.placement,
                inertia: spec.inertia,
                geometry: spec.geometry.clone(),
            });
            frame_parent.push(v.parent_frame);
            // Reverse, so that the first-declared child is visited first.
            for &ji in children[v.link].iter().rev() {
                let j = &self.joints[ji];
                stack.push(Visit {
                    link: index[j.child.as_str()],
                    parent_joint: v.parent_joint,
                    placement: v.placement * to_matrix_isometry(&j.origin),
                    parent_frame: Some(this),
                    via: Some(ji),
                });
            }
        }
        if frames.len() != self.links.len() {
            let unreached = self
                .links
                .iter()
                .find(|l| !frames.iter().any(|f| f.name == l.name))
                .map(|l| l.name.clone())
                .unwrap_or_default();
            return Err(CoreError::KinematicLoop { link: unreached });
        }

        let tip = match &self.tip {
            Some(name) => frames.iter().position(|f| &f.name == name).ok_or_else(|| {
                CoreError::UnknownName {
                    kind: "frame",
                    name: name.clone(),
                }
            })?,
            None => default_tip(&frames, &frame_parent, &joints),
        };
        let base = self.base.unwrap_or_else(Isometry3::identity);
        let tool = self.tool.unwrap_or_else(Isometry3::identity);
        crate::math::check_pose("base pose", &base)?;
        crate::math::check_pose("tool transform", &tool)?;
        for m in &self.mimics {
            for (role, name) in [("mimic joint", &m.joint), ("leader", &m.leader)] {
                let fixed = joint_names
                    .get(name.as_str())
                    .is_some_and(|&ji| self.joints[ji].kind == JointSpecKind::Fixed);
                if fixed {
                    return Err(CoreError::InvalidModel(format!(
                        "mimic joint '{}' (follows '{}'): the {role} '{name}' is a fixed joint",
                        m.joint, m.leader
                    )));
                }
            }
        }
        Robot::assemble(
            self.name.clone(),
            joints,
            frames,
            root_inertia,
            base,
            tool,
            tip,
            self.mimics.clone(),
        )
    }
}

fn new_joint(
    spec: &JointSpec,
    kind: JointKind,
    parent: Option<usize>,
    mut placement: IsometryMatrix3<f64>,
) -> Joint {
    let fast = FastPlacement::factor(&mut placement);
    let continuous = spec.kind == JointSpecKind::Continuous;
    let limits = if continuous {
        JointLimits {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            ..spec.limits
        }
    } else {
        spec.limits
    };
    Joint {
        name: spec.name.clone(),
        kind,
        parent,
        placement,
        limits,
        continuous,
        inertia: Inertia::zero(),
        link: usize::MAX,
        damping: spec.damping,
        friction: spec.friction,
        fast,
        world_placement: placement,
    }
}

fn movable_kind(kind: JointSpecKind) -> Option<JointKind> {
    match kind {
        JointSpecKind::Fixed => None,
        JointSpecKind::Revolute | JointSpecKind::Continuous => Some(JointKind::Revolute),
        JointSpecKind::Prismatic => Some(JointKind::Prismatic),
    }
}

fn check_joint(j: &JointSpec) -> Result<()> {
    let bad = |what: &str| CoreError::InvalidModel(format!("joint '{}': {what}", j.name));
    let t = j.origin.translation.vector;
    let q = j.origin.rotation.coords;
    if t.iter().chain(q.iter()).any(|v| !v.is_finite()) {
        return Err(bad("origin is not finite"));
    }
    if j.kind == JointSpecKind::Fixed {
        return Ok(());
    }
    if !j.axis.iter().all(|v| v.is_finite()) || j.axis.norm() < 1e-12 {
        return Err(bad("axis is zero or not finite"));
    }
    let l = &j.limits;
    if l.lower.is_nan() || l.upper.is_nan() || l.velocity.is_nan() || l.effort.is_nan() {
        return Err(bad("limits contain NaN"));
    }
    if j.kind != JointSpecKind::Continuous && l.lower > l.upper {
        return Err(bad(&format!(
            "lower limit {} exceeds upper limit {}",
            l.lower, l.upper
        )));
    }
    if l.velocity < 0.0 || l.effort < 0.0 {
        return Err(bad("negative velocity or effort limit"));
    }
    if !(j.damping.is_finite() && j.friction.is_finite() && j.damping >= 0.0 && j.friction >= 0.0) {
        return Err(bad("damping and friction must be finite and non-negative"));
    }
    Ok(())
}

/// The joints from the root down to `last` (inclusive), in root-to-tip order.
pub(crate) fn chain_to(joints: &[Joint], last: Option<usize>) -> Vec<usize> {
    let mut chain = Vec::new();
    let mut j = last;
    while let Some(i) = j {
        chain.push(i);
        j = joints[i].parent;
    }
    chain.reverse();
    chain
}

fn default_tip(frames: &[Frame], frame_parent: &[Option<usize>], joints: &[Joint]) -> usize {
    let has_child: Vec<bool> = {
        let mut v = vec![false; frames.len()];
        for p in frame_parent.iter().flatten() {
            v[*p] = true;
        }
        v
    };
    let depth = |f: usize| chain_to(joints, frames[f].parent_joint).len();
    let leaves: Vec<usize> = (0..frames.len()).filter(|&f| !has_child[f]).collect();
    let max_depth = leaves.iter().map(|&f| depth(f)).max().unwrap_or(0);
    let deepest: Vec<usize> = leaves
        .into_iter()
        .filter(|&f| depth(f) == max_depth)
        .collect();
    if let [only] = deepest.as_slice() {
        return *only;
    }
    for preferred in ["tool0", "tcp", "flange", "ee_link"] {
        if let Some(&f) = deepest
            .iter()
            .find(|&&f| frames[f].name.eq_ignore_ascii_case(preferred))
        {
            return f;
        }
    }
    // The deepest common ancestor of the tied leaves.
    let ancestors = |mut f: usize| {
        let mut list = vec![f];
        while let Some(p) = frame_parent[f] {
            list.push(p);
            f = p;
        }
        list
    };
    let first = ancestors(deepest[0]);
    first
        .into_iter()
        .find(|a| deepest.iter().all(|&f| ancestors(f).contains(a)))
        .unwrap_or(0)
}
