//! The run-time settings of the dynamics algorithms: gravity, joint friction, a payload and an
//! external wrench at the TCP. They are an argument of every call, not state of the
//! [`super::DynamicsData`], so one data object serves calls with different settings and one
//! settings value serves any robot.

use nalgebra::{Vector3, Vector6};

use super::STANDARD_GRAVITY;
use crate::error::{check_finite, CoreError, Result};
use crate::model::{Inertia, Robot};

/// Settings of a dynamics call. [`DynamicsOptions::default`]: standard gravity, no friction,
/// no payload, no external wrench.
///
/// - gravity ([`DynamicsOptions::set_gravity`]), world frame, default [`STANDARD_GRAVITY`];
/// - friction ([`DynamicsOptions::set_friction`]): viscous `Joint::damping · q̇` plus Coulomb
///   `Joint::friction · sign(q̇)` (with `sign(0) = 0`), added to the torque that
///   [`Robot::rnea`] returns and opposing motion in forward dynamics;
/// - payload ([`DynamicsOptions::set_payload`]): a rigid body fixed to the TCP; it is part of
///   the model for every algorithm, `M`, `G` and `C` included;
/// - external wrench at the TCP ([`DynamicsOptions::set_tcp_wrench`]), applied by the
///   environment to the robot, in world-aligned axes about the TCP point; the joints feel
///   `-Jᵀ w`.
///
/// Friction and the external wrench are *not* part of [`Robot::gravity_torque`],
/// [`Robot::nonlinear_effects`], [`Robot::coriolis_matrix`] or [`Robot::mass_matrix`], which
/// describe the rigid-body model `M q̈ + C q̇ + G` alone. They are part of [`Robot::rnea`],
/// [`Robot::forward_dynamics`] and [`Robot::aba`], so that `rnea(q, q̇, fd(q, q̇, τ)) = τ`
/// holds with any setting.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicsOptions {
    gravity: Vector3<f64>,
    friction: bool,
    payload: Option<Inertia>,
    tcp_wrench: Option<Vector6<f64>>,
}

impl Default for DynamicsOptions {
    fn default() -> Self {
        Self {
            gravity: Vector3::from(STANDARD_GRAVITY),
            friction: false,
            payload: None,
            tcp_wrench: None,
        }
    }
}

impl DynamicsOptions {
    /// Gravity in the world frame (m/s²).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Sets gravity in the world frame (m/s²); `Vector3::zeros()` switches it off.
    pub fn set_gravity(&mut self, gravity: Vector3<f64>) -> Result<()> {
        check_finite("gravity", gravity.as_slice())?;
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
        if let Some(p) = &payload {
            p.validate()?;
        }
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
            check_finite("TCP wrench", w.as_slice())?;
        }
        self.tcp_wrench = wrench;
        Ok(())
    }

    /// Checks that `robot` can take these settings: a payload or a wrench needs a TCP that
    /// some joint moves.
    pub(crate) fn check_for(&self, robot: &Robot) -> Result<()> {
        if robot.chain().is_empty() {
            if self.payload.is_some() {
                return Err(CoreError::InvalidArgument(
                    "the TCP is not moved by any joint; it cannot carry a payload".into(),
                ));
            }
            if self.tcp_wrench.is_some() {
                return Err(CoreError::InvalidArgument(
                    "the TCP is not moved by any joint; it cannot take a wrench".into(),
                ));
            }
        }
        Ok(())
    }
}
