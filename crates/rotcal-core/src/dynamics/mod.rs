//! Rigid-body dynamics of the whole joint tree (every joint of [`Robot::joints`], also those
//! off the TCP chain such as gripper fingers).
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
//!
//! All of them follow the model/data split of the kinematics: the [`Robot`] is immutable and
//! the [`DynamicsData`] made from it ([`Robot::dynamics_data`]) holds every buffer and the
//! run-time settings — gravity, friction on/off, a payload and an external wrench at the TCP.
//! After the data is made, no call allocates. Results are returned as borrows of the data's
//! buffers; copy them out before the next call if you need to keep them.
//!
//! Conventions: spatial vectors linear part first (as in Pinocchio and the Jacobian rows),
//! gravity in the world frame (default `[0, 0, -9.81]` m/s²), joint torques in N·m (N for
//! prismatic joints).
//!
//! Implementation: RNEA, CRBA and ABA share one first pass in world-frame spatial coordinates
//! (`world.rs`; quantities in world axes about the world origin, as Pinocchio's ABA does) and
//! run on padded SIMD lanes (`packed.rs`). On x86-64 CPUs with AVX2 and FMA, detected at run
//! time, they use AVX2/FMA instructions and round once per multiply-add, so their last bits can
//! differ from other CPUs'; elsewhere the same code runs on plain arrays. Moments about the
//! world origin grow with the distance of the robot from it, and so does their rounding: a
//! robot placed metres away keeps about as many correct digits as Pinocchio's world-frame ABA.

mod aba;
mod coriolis;
mod crba;
mod forward;
mod friction;
mod packed;
mod rnea;
pub(crate) mod spatial;
mod world;

use nalgebra::{DMatrix, IsometryMatrix3, Matrix6, Vector3, Vector6};

use crate::error::{CoreError, Result};
use crate::model::{Inertia, JointKind, Robot};
use spatial::{Force, Motion, RigidInertia};
use world::WorldWorkspace;

/// Standard gravity in the world frame, m/s².
pub const STANDARD_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// Preallocated workspace and settings for the dynamics algorithms of one robot (the "data" of
/// the model/data split).
///
/// Settings, all off / default after [`DynamicsData::new`]:
/// - gravity ([`DynamicsData::set_gravity`]), world frame, default [`STANDARD_GRAVITY`];
/// - friction ([`DynamicsData::set_friction`]): viscous `Joint::damping · q̇` plus Coulomb
///   `Joint::friction · sign(q̇)` (with `sign(0) = 0`), added to the torque that
///   [`Robot::rnea`] returns and opposing motion in forward dynamics;
/// - payload ([`DynamicsData::set_payload`]): a rigid body fixed to the TCP, changeable at
///   run time; it is part of the model for every algorithm, `M`, `G` and `C` included;
/// - external wrench at the TCP ([`DynamicsData::set_tcp_wrench`]), applied by the environment
///   to the robot, in world-aligned axes about the TCP point; the joints feel `-Jᵀ w`.
///
/// Friction and the external wrench are *not* part of [`Robot::gravity_torque`],
/// [`Robot::nonlinear_effects`], [`Robot::coriolis_matrix`] or [`Robot::mass_matrix`], which
/// describe the rigid-body model `M q̈ + C q̇ + G` alone. They are part of [`Robot::rnea`],
/// [`Robot::forward_dynamics`] and [`Robot::aba`], so that `rnea(q, q̇, fd(q, q̇, τ)) = τ`
/// holds with any setting.
///
/// A data object belongs to the robot it was made from; using it with another robot of the
/// same size gives that robot the first robot's inertias.
#[derive(Debug, Clone)]
pub struct DynamicsData {
    gravity: Vector3<f64>,
    friction: bool,
    payload: Option<Inertia>,
    tcp_wrench: Option<Vector6<f64>>,
    /// The joint carrying the TCP (last chain joint), if any.
    tip: Option<usize>,
    /// Pose of the TCP in the tip joint frame.
    tcp_placement: IsometryMatrix3<f64>,
    /// The tip joint's own body, without payload.
    tip_body: RigidInertia,
    /// Largest body mass + rotational inertia trace: scale for singularity tests.
    inertia_scale: f64,
    /// Per joint: body inertia in the joint frame (payload included).
    bodies: Vec<RigidInertia>,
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
    tau: Vec<f64>,
    qdd: Vec<f64>,
    mass: DMatrix<f64>,
    chol: DMatrix<f64>,
    coriolis: DMatrix<f64>,
}

impl DynamicsData {
    /// A workspace for `robot`, with standard gravity, no friction, no payload, no wrench.
    pub fn new(robot: &Robot) -> Self {
        let n = robot.dof();
        let bodies: Vec<RigidInertia> = robot
            .joints()
            .iter()
            .map(|j| RigidInertia::from_inertia(&j.inertia))
            .collect();
        let tip = robot.chain().last().copied();
        let inertia_scale = robot
            .joints()
            .iter()
            .map(|j| j.inertia.mass + j.inertia.inertia_com.trace())
            .fold(0.0, f64::max);
        Self {
            gravity: Vector3::from(STANDARD_GRAVITY),
            friction: false,
            payload: None,
            tcp_wrench: None,
            tip,
            tcp_placement: robot.tcp_placement,
            tip_body: tip.map_or_else(RigidInertia::zero, |t| bodies[t]),
            inertia_scale,
            bodies,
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
        }
    }

    /// Gravity in the world frame (m/s²).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Sets gravity in the world frame (m/s²); `Vector3::zeros()` switches it off.
    pub fn set_gravity(&mut self, gravity: Vector3<f64>) -> Result<()> {
        crate::error::check_finite("gravity", gravity.as_slice())?;
        self.gravity = gravity;
        Ok(())
    }

    /// Whether joint friction (viscous + Coulomb) is on.
    pub fn friction(&self) -> bool {
        self.friction
    }

    /// Switches joint friction (viscous `damping · q̇` + Coulomb `friction · sign(q̇)`, from
    /// [`crate::Joint`]) on or off.
    pub fn set_friction(&mut self, on: bool) {
        self.friction = on;
    }

    /// The payload at the TCP, if any.
    pub fn payload(&self) -> Option<&Inertia> {
        self.payload.as_ref()
    }

    /// Mounts a payload (tool, workpiece) at the TCP, or removes it with `None`. Its inertial
    /// parameters are given in the TCP frame (centre of mass in TCP coordinates, inertia about
    /// the centre of mass in TCP axes) and are validated ([`Inertia::validate`]).
    pub fn set_payload(&mut self, payload: Option<Inertia>) -> Result<()> {
        let Some(tip) = self.tip else {
            return match payload {
                Some(_) => Err(CoreError::InvalidArgument(
                    "the TCP is not moved by any joint; it cannot carry a payload".into(),
                )),
                None => Ok(()),
            };
        };
        let mut body = self.tip_body;
        if let Some(p) = &payload {
            p.validate()?;
            body += RigidInertia::from_inertia(&p.transformed(&self.tcp_placement));
        }
        self.bodies[tip] = body;
        self.payload = payload;
        Ok(())
    }

    /// The external wrench at the TCP, if any: `(fx, fy, fz, mx, my, mz)`.
    pub fn tcp_wrench(&self) -> Option<&Vector6<f64>> {
        self.tcp_wrench.as_ref()
    }

    /// Sets (or clears) the wrench the environment applies to the robot at the TCP:
    /// force (N) and moment (N·m) about the TCP point, both in world-aligned axes, ordered
    /// `(fx, fy, fz, mx, my, mz)` like the rows of [`crate::JacobianFrame::World`] Jacobians.
    /// Holding it statically takes the joint torque `-Jᵀ w`.
    pub fn set_tcp_wrench(&mut self, wrench: Option<Vector6<f64>>) -> Result<()> {
        if let Some(w) = &wrench {
            if self.tip.is_none() {
                return Err(CoreError::InvalidArgument(
                    "the TCP is not moved by any joint; it cannot take a wrench".into(),
                ));
            }
            crate::error::check_finite("TCP wrench", w.as_slice())?;
        }
        self.tcp_wrench = wrench;
        Ok(())
    }
}

impl Robot {
    /// A workspace for this robot's dynamics algorithms (see [`DynamicsData`]).
    pub fn dynamics_data(&self) -> DynamicsData {
        DynamicsData::new(self)
    }

    pub(crate) fn check_dynamics_data(&self, data: &DynamicsData) -> Result<()> {
        if data.bodies.len() != self.dof() {
            return Err(CoreError::InvalidArgument(format!(
                "dynamics data was made for another robot ({} joints, this one has {})",
                data.bodies.len(),
                self.dof()
            )));
        }
        Ok(())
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
    /// world origin. Needs `data.world` to be current.
    pub(crate) fn tip_wrench_world(&self, data: &DynamicsData) -> Option<(usize, Force)> {
        let (tip, w) = (data.tip?, data.tcp_wrench?);
        let tcp = data.world[tip] * nalgebra::Point3::from(data.tcp_placement.translation.vector);
        let lin = w.fixed_rows::<3>(0).into_owned();
        let ang = w.fixed_rows::<3>(3).into_owned() + tcp.coords.cross(&lin);
        Some((tip, Force { lin, ang }))
    }
}
