//! The complete, continuous kinematic model of any serial chain of a [`Robot`] (D-H or URDF):
//! the local product-of-exponentials form. The TCP pose is
//!
//! `T(q) = B · P₁ · M₁(q₁) · P₂ · M₂(q₂) ··· Pₙ · Mₙ(qₙ) · F · t`
//!
//! with B the base (world ← root link), Pᵢ the placement of joint i in its parent joint frame
//! at q = 0, Mᵢ its motion (rotation about / translation along the local z axis), F the fixed
//! tip placement and t the tool. Each of B, P₁…Pₙ and t takes a six-component right increment
//! `(ρ, φ)`: `X ← X · (Translation(ρ) · Rotation(exp φ))`, `ρ` and `φ` in the frame X. Every
//! placement error (a tilt between parallel axes included) is representable and the
//! parameterisation has no singular geometry, unlike D-H. The increments are redundant
//! (6(n + 2) of them against 4R + 2P + 6 independent ones); the column analysis keeps an
//! identifiable subset ("the standard reduction"). Joint 1's increments merge with the base,
//! the rotation about and the translation along each joint axis merge with the neighbouring
//! increments; the rotation about a joint's own axis in its increment is that joint's offset.
//!
//! The identified model is a real [`Robot`]: [`Chain::to_robot`] writes the placements, base
//! and tool back, so its forward kinematics reproduces the fit. [`screws`] gives each joint's
//! screw axis in the world frame at q = 0 (the global POE form).

use nalgebra::{Isometry3, IsometryMatrix3, Rotation3, Translation3, Vector3, Vector6};
use rotcal_core::math::{rotation_log, to_isometry, to_matrix_isometry};
use rotcal_core::{JointKind, Robot};

use crate::error::{CalibError, Result};

/// Component names of an increment: translation x, y, z, then rotation rx, ry, rz.
const COMPONENT: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

/// One parameter of the complete model ([`Chain`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum ModelParameter {
    /// Base increment component 0..6 (x, y, z, rx, ry, rz), in the root-link frame.
    Base(usize),
    /// Increment component 0..6 of the placement of robot joint `joint`, in that joint's frame
    /// at q = 0 (its `rz` is the joint offset of a revolute joint).
    Joint {
        /// Robot joint index.
        joint: usize,
        /// Component 0..6.
        component: usize,
    },
    /// Tool increment component 0..6, in the TCP frame.
    Tool(usize),
    /// Gravity compliance of robot joint i (rad/(N·m), m/N for a prismatic joint).
    Compliance(usize),
}

impl ModelParameter {
    /// The name with the robot's joint names: `base x`, `joint_a2 rz`, `tool z`,
    /// `joint_a2 compliance`.
    pub fn label(&self, robot: &Robot) -> String {
        let name = |j: usize| {
            robot
                .joints()
                .get(j)
                .map_or_else(|| format!("joint{j}"), |x| x.name.clone())
        };
        match *self {
            ModelParameter::Base(c) => format!("base {}", COMPONENT[c]),
            ModelParameter::Joint { joint, component } => {
                format!("{} {}", name(joint), COMPONENT[component])
            }
            ModelParameter::Tool(c) => format!("tool {}", COMPONENT[c]),
            ModelParameter::Compliance(j) => format!("{} compliance", name(j)),
        }
    }
}

impl std::fmt::Display for ModelParameter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            ModelParameter::Base(c) => write!(f, "base {}", COMPONENT[c]),
            ModelParameter::Joint { joint, component } => {
                write!(f, "joint{joint} {}", COMPONENT[component])
            }
            ModelParameter::Tool(c) => write!(f, "tool {}", COMPONENT[c]),
            ModelParameter::Compliance(j) => write!(f, "joint{j} compliance"),
        }
    }
}

/// The right increment `Translation(ρ) · Rotation(exp φ)` of `x = (ρ, φ)`.
pub(crate) fn increment(x: &Vector6<f64>) -> IsometryMatrix3<f64> {
    IsometryMatrix3::from_parts(
        Translation3::new(x[0], x[1], x[2]),
        Rotation3::from_scaled_axis(Vector3::new(x[3], x[4], x[5])),
    )
}

/// The increment `(ρ, φ)` that takes `from` to `to` (`to = from · increment(x)`).
pub(crate) fn increment_between(
    from: &IsometryMatrix3<f64>,
    to: &IsometryMatrix3<f64>,
) -> Vector6<f64> {
    let d = from.inverse() * to;
    let r = rotation_log(&d.rotation);
    let t = d.translation.vector;
    Vector6::new(t.x, t.y, t.z, r.x, r.y, r.z)
}

/// The pose-Jacobian column (world-frame TCP displacement, world-frame rotation) of increment
/// component `c` applied to the frame `a` (world pose), for the TCP at `p`.
fn increment_column(a: &IsometryMatrix3<f64>, c: usize, p: &Vector3<f64>) -> Vector6<f64> {
    let axis = a.rotation.matrix().column(c % 3).into_owned();
    let mut col = Vector6::zeros();
    if c < 3 {
        col.fixed_rows_mut::<3>(0).copy_from(&axis);
    } else {
        let lever = p - a.translation.vector;
        col.fixed_rows_mut::<3>(0).copy_from(&axis.cross(&lever));
        col.fixed_rows_mut::<3>(3).copy_from(&axis);
    }
    col
}

/// A robot's root-to-TCP chain with its placements, base, tool and joint compliances as
/// numbers (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Robot joint index of each chain joint, root to tip.
    pub(crate) joints: Vec<usize>,
    kinds: Vec<JointKind>,
    /// Placement of each chain joint in the previous one's frame (the first: in the root link).
    pub(crate) placements: Vec<IsometryMatrix3<f64>>,
    /// World ← root link.
    pub(crate) base: IsometryMatrix3<f64>,
    /// Last chain joint frame ← tip frame (fixed).
    tip: IsometryMatrix3<f64>,
    /// Tip ← TCP.
    pub(crate) tool: IsometryMatrix3<f64>,
    /// Compliance of every robot joint (joint-vector order).
    pub(crate) compliance: Vec<f64>,
    dof: usize,
}

/// World frames of one evaluation of a [`Chain`].
#[derive(Debug, Clone, Default)]
pub(crate) struct ChainFrames {
    /// Per chain joint: its frame before its motion (where its increment acts).
    pub pre: Vec<IsometryMatrix3<f64>>,
    /// Per chain joint: its frame after its motion (its axis: origin and z).
    pub post: Vec<IsometryMatrix3<f64>>,
    /// The TCP.
    pub tcp: IsometryMatrix3<f64>,
}

impl Chain {
    /// The chain of `robot` from its root to its TCP.
    pub fn new(robot: &Robot) -> Result<Self> {
        if !robot.mimics().is_empty() {
            let names: Vec<&str> = robot.mimics().iter().map(|m| m.joint.as_str()).collect();
            return Err(CalibError::InvalidArgument(format!(
                "robot '{}': kinematic identification does not support mimic joints ({}); \
                 load the URDF with mimic joints as independent joints",
                robot.name(),
                names.join(", ")
            )));
        }
        let chain = robot.chain().to_vec();
        if chain.is_empty() {
            return Err(CalibError::InvalidArgument(format!(
                "robot '{}': no movable joint between the root and the tip",
                robot.name()
            )));
        }
        let joints = robot.joints();
        // The tip frame hangs from the last chain joint (the chain's definition).
        let tip = robot.frames()[robot.tip()].placement;
        Ok(Self {
            kinds: chain.iter().map(|&j| joints[j].kind).collect(),
            placements: chain.iter().map(|&j| joints[j].placement).collect(),
            joints: chain,
            base: to_matrix_isometry(robot.base()),
            tip,
            tool: to_matrix_isometry(robot.tool()),
            compliance: vec![0.0; robot.dof()],
            dof: robot.dof(),
        })
    }

    /// Number of joints of the robot (length of a joint vector).
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Robot joint indices along the chain.
    pub fn chain_joints(&self) -> &[usize] {
        &self.joints
    }

    /// Every parameter in elimination order: base, then per chain joint `rz, rx, ry, x, y, z`,
    /// then the tool, then (with `compliance`) one compliance per chain joint.
    pub fn parameters(&self, compliance: bool) -> Vec<ModelParameter> {
        let mut v: Vec<ModelParameter> = (0..6).map(ModelParameter::Base).collect();
        for &j in &self.joints {
            for component in [5, 3, 4, 0, 1, 2] {
                v.push(ModelParameter::Joint {
                    joint: j,
                    component,
                });
            }
        }
        v.extend((0..6).map(ModelParameter::Tool));
        if compliance {
            v.extend(self.joints.iter().map(|&j| ModelParameter::Compliance(j)));
        }
        v
    }

    /// World frames at the joint values `q` (already including any deflection).
    pub(crate) fn frames_into(&self, q: &[f64], out: &mut ChainFrames) {
        out.pre.clear();
        out.post.clear();
        let mut t = self.base;
        for ((p, kind), &j) in self.placements.iter().zip(&self.kinds).zip(&self.joints) {
            let pre = t * p;
            let post = match kind {
                JointKind::Revolute => {
                    pre * IsometryMatrix3::from_parts(
                        Translation3::identity(),
                        Rotation3::from_axis_angle(&Vector3::z_axis(), q[j]),
                    )
                }
                JointKind::Prismatic => pre * IsometryMatrix3::translation(0.0, 0.0, q[j]),
            };
            out.pre.push(pre);
            out.post.push(post);
            t = post;
        }
        out.tcp = t * self.tip * self.tool;
    }

    /// The TCP pose at `q` (no deflection added).
    pub fn tcp(&self, q: &[f64]) -> Result<Isometry3<f64>> {
        crate::error::check_finite("joint value", q, 1)?;
        if q.len() != self.dof {
            return Err(CalibError::WrongLength {
                what: "joint vector",
                expected: self.dof,
                got: q.len(),
            });
        }
        let mut f = ChainFrames::default();
        self.frames_into(q, &mut f);
        Ok(to_isometry(&f.tcp))
    }

    /// The joint values with the gravity deflection `compliance · tau_g` added.
    pub(crate) fn deflected(&self, q: &[f64], tau_g: &[f64]) -> Vec<f64> {
        q.iter()
            .zip(tau_g)
            .zip(&self.compliance)
            .map(|((q, t), c)| q + c * t)
            .collect()
    }

    /// The pose-Jacobian column of `param` at the evaluated `frames`, with `tau_g` the gravity
    /// torques of the configuration (used by compliance columns).
    pub(crate) fn column(
        &self,
        param: ModelParameter,
        frames: &ChainFrames,
        tau_g: &[f64],
    ) -> Vector6<f64> {
        let p = frames.tcp.translation.vector;
        match param {
            ModelParameter::Base(c) => increment_column(&self.base, c, &p),
            ModelParameter::Tool(c) => increment_column(&frames.tcp, c, &p),
            ModelParameter::Joint { joint, component } => {
                match self.joints.iter().position(|&j| j == joint) {
                    Some(k) => increment_column(&frames.pre[k], component, &p),
                    None => Vector6::zeros(),
                }
            }
            ModelParameter::Compliance(joint) => {
                let Some(k) = self.joints.iter().position(|&j| j == joint) else {
                    return Vector6::zeros();
                };
                let post = &frames.post[k];
                let z = post.rotation.matrix().column(2).into_owned();
                let mut col = Vector6::zeros();
                match self.kinds[k] {
                    JointKind::Revolute => {
                        col.fixed_rows_mut::<3>(0)
                            .copy_from(&z.cross(&(p - post.translation.vector)));
                        col.fixed_rows_mut::<3>(3).copy_from(&z);
                    }
                    JointKind::Prismatic => col.fixed_rows_mut::<3>(0).copy_from(&z),
                }
                col * tau_g[joint]
            }
        }
    }

    /// The chain moved by `delta` on `params` (increments composed on the right).
    pub(crate) fn applied(&self, params: &[ModelParameter], delta: &[f64]) -> Self {
        let mut out = self.clone();
        let mut base = Vector6::zeros();
        let mut tool = Vector6::zeros();
        let mut joints = vec![Vector6::zeros(); self.joints.len()];
        for (par, &d) in params.iter().zip(delta) {
            match *par {
                ModelParameter::Base(c) => base[c] += d,
                ModelParameter::Tool(c) => tool[c] += d,
                ModelParameter::Joint { joint, component } => {
                    if let Some(k) = self.joints.iter().position(|&j| j == joint) {
                        joints[k][component] += d;
                    }
                }
                ModelParameter::Compliance(j) => out.compliance[j] += d,
            }
        }
        out.base = self.base * increment(&base);
        out.tool = self.tool * increment(&tool);
        for (p, x) in out.placements.iter_mut().zip(&joints) {
            *p *= increment(x);
        }
        out
    }

    /// The value of each parameter relative to `nominal` (the increment that takes the
    /// nominal frame to this chain's, component by component; compliances as they are).
    pub fn values(&self, nominal: &Chain, params: &[ModelParameter]) -> Vec<f64> {
        let base = increment_between(&nominal.base, &self.base);
        let tool = increment_between(&nominal.tool, &self.tool);
        params
            .iter()
            .map(|par| match *par {
                ModelParameter::Base(c) => base[c],
                ModelParameter::Tool(c) => tool[c],
                ModelParameter::Joint { joint, component } => self
                    .joints
                    .iter()
                    .position(|&j| j == joint)
                    .map_or(0.0, |k| {
                        increment_between(&nominal.placements[k], &self.placements[k])[component]
                    }),
                ModelParameter::Compliance(j) => self.compliance[j],
            })
            .collect()
    }

    /// `template` with this chain's placements, base and tool (names, limits, inertia and
    /// geometry kept).
    pub fn to_robot(&self, template: &Robot) -> Result<Robot> {
        let pairs: Vec<(usize, IsometryMatrix3<f64>)> = self
            .joints
            .iter()
            .zip(&self.placements)
            .map(|(&j, p)| (j, renormalised(p)))
            .collect();
        Ok(template
            .with_joint_placements(&pairs)?
            .with_base(to_isometry(&renormalised(&self.base)))?
            .with_tool(to_isometry(&renormalised(&self.tool)))?)
    }
}

/// `m` with its rotation re-orthonormalised (products of many increments drift by rounding).
fn renormalised(m: &IsometryMatrix3<f64>) -> IsometryMatrix3<f64> {
    let q = nalgebra::UnitQuaternion::from_matrix(m.rotation.matrix());
    IsometryMatrix3::from_parts(m.translation, q.to_rotation_matrix())
}

/// Each chain joint's screw axis `(ω, v)` in the world frame at q = 0 (`v = −ω × p` for a
/// revolute joint through p, `(0, ω)` for a prismatic one), root to tip: the global
/// product-of-exponentials form of `robot`.
pub fn screws(robot: &Robot) -> Result<Vec<Vector6<f64>>> {
    let chain = Chain::new(robot)?;
    let mut f = ChainFrames::default();
    chain.frames_into(&vec![0.0; chain.dof], &mut f);
    Ok(f.pre
        .iter()
        .zip(&chain.kinds)
        .map(|(a, kind)| {
            let w = a.rotation.matrix().column(2).into_owned();
            let p = a.translation.vector;
            match kind {
                JointKind::Revolute => {
                    let v = -w.cross(&p);
                    Vector6::new(w.x, w.y, w.z, v.x, v.y, v.z)
                }
                JointKind::Prismatic => Vector6::new(0.0, 0.0, 0.0, w.x, w.y, w.z),
            }
        })
        .collect())
}
