//! Forward dynamics through the mass matrix: `q̈ = M⁻¹ (τ − C q̇ − G)` (paper eq. 25) by a
//! Cholesky factorisation of `M`.

use super::rnea::overflow_check;
use super::{DynamicsData, DynamicsOptions};
use crate::error::{check_vector, CoreError, Result};
use crate::math::{cholesky_in_place, cholesky_solve_in_place};
use crate::model::Robot;

/// Relative size (to the largest diagonal entry of `M`) below which a Cholesky pivot counts
/// as zero.
const PIVOT_TOLERANCE: f64 = 1e-12;

impl Robot {
    /// Forward dynamics by Cholesky: the joint accelerations under torques `tau` at `(q, v)`,
    /// with the gravity, friction, payload and TCP wrench of `options`. Fails with
    /// [`CoreError::InvalidModel`] when `M(q)` is not positive definite (a joint that moves no
    /// mass or inertia). See [`Robot::aba`] for the O(n) alternative. Does not allocate.
    pub fn forward_dynamics<'d>(
        &self,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        options: &DynamicsOptions,
        data: &'d mut DynamicsData,
    ) -> Result<&'d [f64]> {
        self.check_q(q)?;
        check_vector("joint velocity", v, self.dof())?;
        check_vector("joint torque", tau, self.dof())?;
        self.check_dynamics(options, data)?;
        self.forward_dynamics_unchecked(q, v, tau, options, data)
    }

    /// [`Robot::forward_dynamics`] without the input checks (validated by the caller).
    pub(crate) fn forward_dynamics_unchecked<'d>(
        &self,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        options: &DynamicsOptions,
        data: &'d mut DynamicsData,
    ) -> Result<&'d [f64]> {
        self.rnea_unchecked(q, Some(v), None, true, options, data);
        self.crba_unchecked(q, options, data);
        for ((out, t), b) in data.qdd.iter_mut().zip(tau).zip(&data.tau) {
            *out = t - b;
        }
        data.chol.copy_from(&data.mass);
        if let Err(k) = cholesky_in_place(&mut data.chol, PIVOT_TOLERANCE) {
            return Err(CoreError::InvalidModel(format!(
                "mass matrix is not positive definite (Cholesky pivot {k}, joint '{}'): \
                 a joint moves no mass or inertia about its axis",
                self.joints()[k].name
            )));
        }
        cholesky_solve_in_place(&data.chol, &mut data.qdd);
        overflow_check("forward dynamics", &data.qdd)
    }
}
