//! Forward dynamics through the mass matrix: `q̈ = M⁻¹ (τ − C q̇ − G)` (paper eq. 25) by a
//! Cholesky factorisation of `M` (the solve itself, shared with the reduced coordinates of
//! mimic joints, is in `reduced.rs`).

use super::{DynamicsData, DynamicsOptions};
use crate::error::{check_vector, Result};
use crate::model::Robot;

impl Robot {
    /// Forward dynamics by Cholesky: the joint accelerations under torques `tau` at `(q, v)`,
    /// with the gravity, friction, payload and TCP wrench of `options`. Fails with
    /// [`crate::CoreError::InvalidModel`] when `M(q)` is not positive definite (a joint that moves no
    /// mass or inertia). See [`Robot::aba`] for the O(n) alternative. With mimic joints it
    /// solves the reduced `Gᵀ M G`. Does not allocate.
    pub fn forward_dynamics<'d>(
        &self,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        options: &DynamicsOptions,
        data: &'d mut DynamicsData,
    ) -> Result<&'d [f64]> {
        self.check_forward_inputs(q, v, tau, options, data)?;
        self.forward_dynamics_unchecked(q, v, tau, options, data)
    }

    /// Checks the inputs of forward dynamics ([`Robot::forward_dynamics`], [`Robot::aba`]):
    /// `q`, and `v` and `tau` of `dof` finite values, and `options` and `data` for this robot.
    pub(super) fn check_forward_inputs(
        &self,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        options: &DynamicsOptions,
        data: &DynamicsData,
    ) -> Result<()> {
        self.check_q(q)?;
        check_vector("joint velocity", v, self.dof())?;
        check_vector("joint torque", tau, self.dof())?;
        self.check_dynamics(options, data)
    }
}
