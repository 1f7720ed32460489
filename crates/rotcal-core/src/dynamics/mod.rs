//! Rigid-body dynamics of the whole joint tree (every joint of [`Robot::joints`], also those
//! off the TCP chain such as gripper fingers).
//!
//! With mimic joints ([`crate::model::coupling`]) every input and output is in the robot's
//! reduced coordinates: the algorithms run on the tree at `q_full = G q + c`, `G v`, `G a`
//! and return `Gᵀ τ`, `Gᵀ M G` and `Gᵀ C G` (`reduced.rs`); forward dynamics solves the
//! reduced `M` by Cholesky, and [`Robot::aba`] refuses such a robot (use
//! [`Robot::forward_dynamics`]). A robot without mimic joints runs the kernels directly.
//!
//! | algorithm | method | file |
//! |---|---|---|
//! | inverse dynamics, recursive Newton–Euler | [`Robot::rnea`] | `rnea.rs` |
//! | gravity torque `G(q)` | [`Robot::gravity_torque`] | `rnea.rs` |
//! | `C(q, q̇) q̇ + G(q)` | [`Robot::nonlinear_effects`] | `rnea.rs` |
//! | Coriolis matrix `C(q, q̇)` (`Ṁ − 2C` skew) | [`Robot::coriolis_matrix`] | `coriolis.rs` |
//! | mass matrix, composite rigid body | [`Robot::mass_matrix`] | `crba.rs` |
//! | forward dynamics by Cholesky of `M` | [`Robot::forward_dynamics`] | `forward.rs` |
//! | forward dynamics, articulated body | [`Robot::aba`] | `aba.rs` |
//! | kinetic and potential energy | [`Robot::mechanical_energy`] | `energy.rs` |
//!
//! All of them follow the model/data split of the kinematics: the [`Robot`] is immutable (its
//! dynamics part, body inertias and fingerprint, is derived once in `model.rs`), the
//! [`DynamicsData`] made from it ([`Robot::dynamics_data`]) holds every buffer, and the
//! run-time settings — gravity, friction on/off, a payload and an external wrench at the TCP —
//! are a [`DynamicsOptions`] argument of every call. After the data is made, no call
//! allocates. The batch forms over many samples (slices in, slices out, in parallel with one
//! data per worker) are in `batch.rs`. Results are returned as borrows of the data's
//! buffers; copy them out before the next call if you need to keep them.
//!
//! Conventions: spatial vectors linear part first (as in Pinocchio and the Jacobian rows),
//! gravity in the world frame (default `[0, 0, -9.81]` m/s²), joint torques in N·m (N for
//! prismatic joints).
//!
//! Implementation: RNEA, CRBA and ABA share one first pass in world-frame spatial coordinates
//! (`world.rs`; quantities in world axes about the world origin, as Pinocchio's ABA does) and
//! run on padded SIMD lanes (`packed.rs`), written once over a layout of samples
//! (`layout.rs`): one sample per call, or four side by side for the batch forms (`four.rs`),
//! which give every sample the one-sample bits. On x86-64 CPUs with AVX2 and FMA, detected at run
//! time, they use AVX2/FMA instructions and round once per multiply-add, so their last bits can
//! differ from other CPUs'; elsewhere the same code runs on plain arrays. Moments about the
//! world origin grow with the distance of the robot from it, and so does their rounding: a
//! robot placed metres away keeps about as many correct digits as Pinocchio's world-frame ABA.

mod aba;
mod coriolis;
mod crba;
mod energy;
mod forward;
pub(crate) mod four;
mod friction;
pub(crate) mod layout;
pub(crate) mod model;
mod options;
mod packed;
mod reduced;
pub(crate) mod rnea;
pub(crate) mod spatial;
pub(crate) mod world;

use nalgebra::{DMatrix, IsometryMatrix3, Matrix6, Vector3, Vector6};

use crate::error::{CoreError, Result};
use crate::model::{JointKind, Robot};
pub use energy::MechanicalEnergy;
pub use options::DynamicsOptions;
use spatial::{Force, Motion, RigidInertia};
use world::WorldWorkspace;

/// Standard gravity in the world frame, m/s².
pub const STANDARD_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// Preallocated workspace for the dynamics algorithms of one robot (the "data" of the
/// model/data split): buffers only. The settings (gravity, friction, payload, TCP wrench) are
/// a [`DynamicsOptions`] argument of every call.
///
/// A data object belongs to the robot it was made from: it remembers the model's fingerprint
/// (a hash of its tree, placements, inertias, friction, base and TCP) and another model
/// refuses it with an error, even one of the same size.
#[derive(Debug, Clone)]
pub struct DynamicsData {
    /// Fingerprint of the model the data was made for.
    fingerprint: u64,
    /// Per joint: world-frame spatial velocity (Coriolis matrix).
    v: Vec<Motion>,
    /// Buffers of the world-frame packed algorithms (RNEA, CRBA, ABA).
    world_ws: WorldWorkspace,
    /// Coriolis buffers (`world` also for RNEA, CRBA and ABA), world frame: joint pose, motion subspace, its time derivative,
    /// inertia and the `B(I, v)` matrix, summed over subtrees in the backward pass.
    world: Vec<IsometryMatrix3<f64>>,
    world_s: Vec<Vector6<f64>>,
    world_ds: Vec<Vector6<f64>>,
    world_i: Vec<Matrix6<f64>>,
    world_b: Vec<Matrix6<f64>>,
    pub(crate) tau: Vec<f64>,
    pub(crate) qdd: Vec<f64>,
    pub(crate) mass: DMatrix<f64>,
    chol: DMatrix<f64>,
    coriolis: DMatrix<f64>,
    /// Reduced-coordinate buffers (empty without mimic joints).
    reduced: reduced::ReducedBuffers,
}

impl DynamicsData {
    /// A workspace for `robot`.
    pub fn new(robot: &Robot) -> Self {
        let n = robot.joints().len();
        Self {
            fingerprint: robot.dynamics.fingerprint,
            v: vec![Motion::zero(); n],
            world_ws: WorldWorkspace::new(n),
            world: vec![IsometryMatrix3::identity(); n],
            world_s: vec![Vector6::zeros(); n],
            world_ds: vec![Vector6::zeros(); n],
            world_i: vec![Matrix6::zeros(); n],
            world_b: vec![Matrix6::zeros(); n],
            tau: vec![0.0; n],
            qdd: vec![0.0; n],
            mass: DMatrix::zeros(n, n),
            chol: DMatrix::zeros(n, n),
            coriolis: DMatrix::zeros(n, n),
            reduced: reduced::ReducedBuffers::new(robot),
        }
    }

    /// Whether this data was made for `robot` (or a model identical to it).
    pub fn is_for(&self, robot: &Robot) -> bool {
        self.fingerprint == robot.dynamics.fingerprint && self.tau.len() == robot.joints().len()
    }
}

impl Robot {
    /// A workspace for this robot's dynamics algorithms (see [`DynamicsData`]).
    pub fn dynamics_data(&self) -> DynamicsData {
        DynamicsData::new(self)
    }

    /// Checks that `data` was made for this model and that `options` suit it.
    pub(crate) fn check_dynamics(
        &self,
        options: &DynamicsOptions,
        data: &DynamicsData,
    ) -> Result<()> {
        if !data.is_for(self) {
            return Err(CoreError::InvalidArgument(format!(
                "dynamics data was made for another robot (this is '{}', {} joints); make one \
                 with Robot::dynamics_data",
                self.name(),
                self.dof()
            )));
        }
        options.check_for(self)
    }

    /// The body inertia of joint `i` in its joint frame, with the payload of `options` added
    /// to the tip joint's.
    #[inline(always)]
    pub(crate) fn body(&self, i: usize, payload: Option<(usize, RigidInertia)>) -> RigidInertia {
        let body = self.dynamics.bodies[i];
        match payload {
            Some((tip, p)) if tip == i => {
                let mut loaded = body;
                loaded += p;
                loaded
            }
            _ => body,
        }
    }

    /// The payload of `options` as a rigid body in the tip joint's frame, with that joint.
    #[inline(always)]
    pub(crate) fn payload_body(&self, options: &DynamicsOptions) -> Option<(usize, RigidInertia)> {
        let p = options.payload()?;
        let tip = *self.chain().last()?;
        Some((
            tip,
            RigidInertia::from_inertia(&p.transformed(&self.tcp_placement)),
        ))
    }

    /// World pose of joint `i` at position `qi`, its motion subspace (world-frame spatial
    /// coordinates) and its parent's spatial velocity, from the parent's entries of
    /// `data.world` and `data.v` (so joints must be visited root first).
    #[inline(always)]
    pub(crate) fn world_joint(
        &self,
        i: usize,
        qi: f64,
        data: &DynamicsData,
    ) -> (IsometryMatrix3<f64>, Motion, Motion) {
        let j = &self.joints()[i];
        let (parent_pose, parent_v) = match j.parent {
            Some(p) => (Some(&data.world[p]), data.v[p]),
            None => (None, Motion::zero()),
        };
        let pose = crate::kinematics::joint_pose(parent_pose, j, qi);
        let z = pose.rotation.matrix().column(2).into_owned();
        let s = match j.kind {
            JointKind::Revolute => Motion {
                lin: pose.translation.vector.cross(&z),
                ang: z,
            },
            JointKind::Prismatic => Motion {
                lin: z,
                ang: Vector3::zeros(),
            },
        };
        (pose, s, parent_v)
    }

    /// The external TCP wrench as a force on the tip joint's body, in world axes about the
    /// world origin, with the tip joint at the world pose `tip_pose(tip)`.
    pub(crate) fn tip_wrench_world(
        &self,
        options: &DynamicsOptions,
        tip_pose: impl FnOnce(usize) -> IsometryMatrix3<f64>,
    ) -> Option<(usize, Force)> {
        let (tip, w) = (*self.chain().last()?, options.tcp_wrench()?);
        let tcp = tip_pose(tip) * nalgebra::Point3::from(self.tcp_placement.translation.vector);
        let lin = w.fixed_rows::<3>(0).into_owned();
        let ang = w.fixed_rows::<3>(3).into_owned() + tcp.coords.cross(&lin);
        Some((tip, Force { lin, ang }))
    }
}
