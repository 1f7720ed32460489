//! Mimic joints (URDF `<mimic>`): joints whose value follows another joint's,
//! `q_joint = multiplier · q_leader + offset`, and the reduced coordinates they give a robot.
//!
//! A robot with mimic joints has one coordinate per independent joint ([`crate::Robot::dof`]);
//! every joint vector (`q`, `v`, `a`, `tau`) of the public API is in these coordinates. The
//! [`JointCoupling`] owned by the robot maps them onto the joints of the tree: positions
//! `q_full = G q + c` and, `G` being constant, velocities and accelerations `G v`, `G a`;
//! generalized forces come back as `Gᵀ τ_full` and the mass matrix as `Gᵀ M G`. A mimic of a
//! mimic resolves to the root leader (multipliers multiplied, offsets carried through).
//!
//! Rules, each an error naming the joints when broken: the leader is a movable joint of the
//! model, the multiplier and offset are finite, following the leaders ends at an independent
//! joint that comes before the mimic joint in the tree (no loops), a mimic joint on the TCP
//! chain follows a joint of the chain, and the position limits of a coordinate's joints
//! overlap. A robot without mimic joints has no coupling and pays nothing for the feature.

use nalgebra::{DMatrix, Matrix6xX};
use serde::{Deserialize, Serialize};

use super::{Joint, JointLimits};
use crate::error::{CoreError, Result};

/// One mimic relation as declared: joint `joint` follows `leader` as
/// `q_joint = multiplier · q_leader + offset`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mimic {
    /// The following (mimic) joint.
    pub joint: String,
    /// The joint it follows, itself possibly a mimic joint.
    pub leader: String,
    /// Factor on the leader's value (URDF default 1).
    pub multiplier: f64,
    /// Added to the scaled value, rad or m (URDF default 0).
    pub offset: f64,
}

/// How a robot's coordinates drive the joints of its tree when some joints are mimic joints:
/// joint `i` takes `multiplier(i) · q[coordinate(i)] + offset(i)` (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct JointCoupling {
    mimics: Vec<Mimic>,
    coordinate: Vec<usize>,
    multiplier: Vec<f64>,
    offset: Vec<f64>,
    /// Per coordinate: the independent joint that carries it.
    independent: Vec<usize>,
    /// Per joint: whether it is a mimic joint.
    follows: Vec<bool>,
}

impl JointCoupling {
    /// The coupling of `joints` under `mimics` (`None` without mimics), checked (see the
    /// module docs; the chain and limit rules are checked by [`JointCoupling::check_chain`]
    /// and [`JointCoupling::coordinate_limits`]).
    pub(crate) fn new(joints: &[Joint], mimics: Vec<Mimic>) -> Result<Option<Self>> {
        if mimics.is_empty() {
            return Ok(None);
        }
        let n = joints.len();
        let index = |name: &str| joints.iter().position(|j| j.name == name);
        let mut direct: Vec<Option<(usize, f64, f64)>> = vec![None; n];
        for m in &mimics {
            let bad = |msg: String| {
                CoreError::InvalidModel(format!(
                    "mimic joint '{}' (follows '{}'): {msg}",
                    m.joint, m.leader
                ))
            };
            if !(m.multiplier.is_finite() && m.offset.is_finite()) {
                return Err(bad(format!(
                    "multiplier {} and offset {} must be finite",
                    m.multiplier, m.offset
                )));
            }
            let j = index(&m.joint)
                .ok_or_else(|| bad("there is no movable joint of that name".into()))?;
            let l = index(&m.leader).ok_or_else(|| {
                bad(format!(
                    "the leader '{}' is not a movable joint of the model",
                    m.leader
                ))
            })?;
            if j == l {
                return Err(bad("a joint cannot follow itself".into()));
            }
            if direct[j].is_some() {
                return Err(bad("the joint has two <mimic> declarations".into()));
            }
            direct[j] = Some((l, m.multiplier, m.offset));
        }
        // Resolve every mimic joint to its root leader.
        let mut root = vec![(0usize, 1.0, 0.0); n];
        for j in 0..n {
            let (mut leader, mut mult, mut off) = (j, 1.0, 0.0);
            let mut path = vec![j];
            while let Some((next, m, o)) = direct[leader] {
                // q_j = mult · q_leader + off, q_leader = m · q_next + o.
                off += mult * o;
                mult *= m;
                leader = next;
                if path.contains(&leader) {
                    let names: Vec<&str> = path.iter().map(|&k| joints[k].name.as_str()).collect();
                    return Err(CoreError::InvalidModel(format!(
                        "mimic joints form a loop: {} -> {}",
                        names.join(" -> "),
                        joints[leader].name
                    )));
                }
                path.push(leader);
            }
            if leader > j {
                return Err(CoreError::InvalidModel(format!(
                    "mimic joint '{}' follows '{}', which comes after it in the tree \
                     (depth-first from the root); a mimic joint must follow a joint above or \
                     before it",
                    joints[j].name, joints[leader].name
                )));
            }
            root[j] = (leader, mult, off);
        }
        let independent: Vec<usize> = (0..n).filter(|&j| direct[j].is_none()).collect();
        let mut coord_of = vec![usize::MAX; n];
        for (k, &j) in independent.iter().enumerate() {
            coord_of[j] = k;
        }
        Ok(Some(Self {
            mimics,
            coordinate: root.iter().map(|r| coord_of[r.0]).collect(),
            multiplier: root.iter().map(|r| r.1).collect(),
            offset: root.iter().map(|r| r.2).collect(),
            independent,
            follows: direct.iter().map(Option::is_some).collect(),
        }))
    }

    /// The mimic relations as declared (a mimic of a mimic names its direct leader).
    pub fn mimics(&self) -> &[Mimic] {
        &self.mimics
    }

    /// Number of joints of the tree (mimic joints included).
    pub fn joint_count(&self) -> usize {
        self.coordinate.len()
    }

    /// Number of coordinates (independent joints).
    pub fn dof(&self) -> usize {
        self.independent.len()
    }

    /// Per coordinate, the index (in [`crate::Robot::joints`]) of its independent joint.
    pub fn independent_joints(&self) -> &[usize] {
        &self.independent
    }

    /// The coordinate that drives joint `joint`.
    #[inline(always)]
    pub fn coordinate(&self, joint: usize) -> usize {
        self.coordinate[joint]
    }

    /// The factor from joint `joint`'s coordinate to its value (1 for an independent joint).
    #[inline(always)]
    pub fn multiplier(&self, joint: usize) -> f64 {
        self.multiplier[joint]
    }

    /// The offset of joint `joint`'s value (0 for an independent joint).
    #[inline(always)]
    pub fn offset(&self, joint: usize) -> f64 {
        self.offset[joint]
    }

    /// Whether joint `joint` is a mimic joint.
    pub fn is_mimic(&self, joint: usize) -> bool {
        self.follows[joint]
    }

    /// The position of joint `joint` at coordinates `q`.
    #[inline(always)]
    pub(crate) fn position(&self, joint: usize, q: &[f64]) -> f64 {
        self.multiplier[joint] * q[self.coordinate[joint]] + self.offset[joint]
    }

    /// The joint positions `G q + c` of coordinates `q` into `out` (one per joint).
    pub fn expand_positions(&self, q: &[f64], out: &mut [f64]) {
        for (j, o) in out.iter_mut().enumerate() {
            *o = self.position(j, q);
        }
    }

    /// The joint velocities (or accelerations) `G v` of coordinate rates `v` into `out`.
    pub fn expand_rates(&self, v: &[f64], out: &mut [f64]) {
        for (j, o) in out.iter_mut().enumerate() {
            *o = self.multiplier[j] * v[self.coordinate[j]];
        }
    }

    /// The generalized forces `Gᵀ τ` of joint torques `tau` into `out` (one per coordinate).
    pub fn reduce_forces(&self, tau: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for (j, t) in tau.iter().enumerate() {
            out[self.coordinate[j]] += self.multiplier[j] * t;
        }
    }

    /// `Gᵀ A G` of a joint-space matrix `full` into `out` (coordinates x coordinates).
    pub fn reduce_matrix(&self, full: &DMatrix<f64>, out: &mut DMatrix<f64>) {
        out.as_mut_slice().fill(0.0);
        let n = self.coordinate.len();
        for c in 0..n {
            let (kc, mc) = (self.coordinate[c], self.multiplier[c]);
            for r in 0..n {
                out[(self.coordinate[r], kc)] += self.multiplier[r] * mc * full[(r, c)];
            }
        }
    }

    /// Adds joint `joint`'s Jacobian column `col`, times its multiplier, to its coordinate's
    /// column of `out` (`J G`, one column at a time).
    #[inline(always)]
    pub(crate) fn add_column(
        &self,
        joint: usize,
        col: &nalgebra::Vector6<f64>,
        out: &mut Matrix6xX<f64>,
    ) {
        let mut c = out.column_mut(self.coordinate[joint]);
        c.axpy(self.multiplier[joint], col, 1.0);
    }

    /// The constant matrix `G` (joints x coordinates) with `q̇_full = G v`.
    pub fn matrix(&self) -> DMatrix<f64> {
        let mut g = DMatrix::zeros(self.coordinate.len(), self.dof());
        for (j, (&k, &m)) in self.coordinate.iter().zip(&self.multiplier).enumerate() {
            g[(j, k)] = m;
        }
        g
    }

    /// Checks that every mimic joint of `chain` (joint indices, root to tip) follows a joint of
    /// the chain.
    pub(crate) fn check_chain(&self, joints: &[Joint], chain: &[usize]) -> Result<()> {
        for &j in chain {
            let leader = self.independent[self.coordinate[j]];
            if self.follows[j] && !chain.contains(&leader) {
                return Err(CoreError::InvalidModel(format!(
                    "mimic joint '{}' is on the chain to the tip but follows '{}', which is not; \
                     a mimic joint of the chain must follow a joint of the chain",
                    joints[j].name, joints[leader].name
                )));
            }
        }
        Ok(())
    }

    /// The limits of every coordinate: its joint's, intersected with those of the mimic
    /// joints it drives mapped back through their multiplier and offset (positions and
    /// velocities; the effort limit stays the independent joint's). Empty position ranges are
    /// an error naming the joints.
    pub(crate) fn coordinate_limits(&self, joints: &[Joint]) -> Result<Vec<JointLimits>> {
        let mut out: Vec<JointLimits> =
            self.independent.iter().map(|&j| joints[j].limits).collect();
        for (j, joint) in joints.iter().enumerate() {
            if !self.follows[j] {
                continue;
            }
            let k = self.coordinate[j];
            let (m, o, l) = (self.multiplier[j], self.offset[j], joint.limits);
            let leader = &joints[self.independent[k]].name;
            let limits = &mut out[k];
            if m == 0.0 {
                if !l.contains(o) {
                    return Err(CoreError::InvalidModel(format!(
                        "mimic joint '{}' stays at its offset {o} (multiplier 0 on '{leader}'), \
                         outside its limits [{}, {}]",
                        joint.name, l.lower, l.upper
                    )));
                }
                continue;
            }
            let (a, b) = ((l.lower - o) / m, (l.upper - o) / m);
            let (lo, hi) = if m > 0.0 { (a, b) } else { (b, a) };
            limits.lower = limits.lower.max(lo);
            limits.upper = limits.upper.min(hi);
            limits.velocity = limits.velocity.min(l.velocity / m.abs());
            if limits.lower > limits.upper {
                return Err(CoreError::InvalidModel(format!(
                    "the limits of mimic joint '{}' ([{}, {}], following '{leader}' with \
                     multiplier {m} and offset {o}) leave '{leader}' no position within its own",
                    joint.name, l.lower, l.upper
                )));
            }
        }
        Ok(out)
    }
}

impl super::Robot {
    /// The position of every joint of [`super::Robot::joints`] (mimic joints included) at
    /// coordinates `q`: `G q + c`, `q` itself without mimic joints. What a joint-state message
    /// or a simulator that drives each joint needs.
    pub fn tree_positions(&self, q: &[f64]) -> Result<Vec<f64>> {
        self.check_q(q)?;
        Ok(match self.coupling() {
            None => q.to_vec(),
            Some(c) => {
                let mut out = vec![0.0; self.joints().len()];
                c.expand_positions(q, &mut out);
                out
            }
        })
    }

    /// The constant matrix `G` (joints x coordinates) with `q̇_joints = G v`: the identity
    /// without mimic joints.
    pub fn coupling_matrix(&self) -> DMatrix<f64> {
        match self.coupling() {
            None => DMatrix::identity(self.dof(), self.dof()),
            Some(c) => c.matrix(),
        }
    }
}
