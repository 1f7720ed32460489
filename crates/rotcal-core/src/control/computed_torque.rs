//! Computed-torque control: `τ = M(q) (q̈_d + K_d ė + K_p e + K_i ∫e) + C(q, q̇) q̇ + G(q)` on
//! the controller's own dynamics model, which may differ from the real robot. `K_i = 0` (the
//! default) is the classical law; a non-zero `K_i` is the PID outer loop of the paper's
//! Figure 3, which removes steady errors a wrong model leaves.

use super::{
    check_gains, check_inputs, check_torque_limits, error_spectral_radius, Controller,
    JointReference,
};
use crate::dynamics::{DynamicsData, DynamicsOptions};
use crate::error::{CoreError, Result};
use crate::model::Robot;

/// Computed-torque (inverse-dynamics) control on a model of the robot, with an optional
/// integral term ([`ComputedTorque::with_integral_gain`]).
///
/// The model is the controller's belief: give it a robot with wrong link masses or set a wrong
/// payload in [`ComputedTorque::options_mut`] to study a mismatched model. The torque is one
/// call of [`Robot::rnea`] with the commanded acceleration, so whatever the model's settings
/// hold (payload, friction compensation, a known TCP wrench) is compensated. Output is clamped to
/// `±torque_limit`.
#[derive(Debug, Clone)]
pub struct ComputedTorque {
    model: Robot,
    options: DynamicsOptions,
    data: DynamicsData,
    kp: Vec<f64>,
    kd: Vec<f64>,
    ki: Vec<f64>,
    torque_limit: Vec<f64>,
    integral: Vec<f64>,
    acc: Vec<f64>,
}

impl ComputedTorque {
    /// A controller on `model` with per-joint gains (non-negative; `K_p = ω²`, `K_d = 2ζω`
    /// give each joint's error the dynamics of a second-order system) and torque limits.
    pub fn new(model: Robot, kp: Vec<f64>, kd: Vec<f64>, torque_limit: Vec<f64>) -> Result<Self> {
        let n = model.dof();
        check_gains("proportional gains", &kp, n)?;
        check_gains("derivative gains", &kd, n)?;
        check_torque_limits(&torque_limit, n)?;
        if n == 0 {
            return Err(CoreError::InvalidModel("the model has no joints".into()));
        }
        let data = model.dynamics_data();
        Ok(Self {
            model,
            options: DynamicsOptions::default(),
            data,
            kp,
            kd,
            ki: vec![0.0; n],
            torque_limit,
            integral: vec![0.0; n],
            acc: vec![0.0; n],
        })
    }

    /// Adds the integral term `K_i ∫e` to the commanded acceleration (gains non-negative,
    /// e.g. `K_p = 3ω², K_d = 3ω, K_i = ω³` for a triple pole at `−ω`). The integral is not
    /// advanced while the output saturates in the direction of the error (anti-windup).
    pub fn with_integral_gain(mut self, ki: Vec<f64>) -> Result<Self> {
        check_gains("integral gains", &ki, self.model.dof())?;
        self.ki = ki;
        Ok(self)
    }

    /// The controller's model.
    pub fn model(&self) -> &Robot {
        &self.model
    }

    /// The model's dynamics settings (payload, friction, gravity the controller assumes).
    pub fn options_mut(&mut self) -> &mut DynamicsOptions {
        &mut self.options
    }
}

impl Controller for ComputedTorque {
    fn name(&self) -> &str {
        "CTC"
    }

    /// Stable when the sampled error dynamics of every joint ([`error_spectral_radius`])
    /// do not grow.
    fn stable_at(&self, dt: f64) -> Option<bool> {
        Some(
            (0..self.kp.len()).all(|i| {
                error_spectral_radius(self.kp[i], self.kd[i], self.ki[i], dt) <= 1.0 + 1e-9
            }),
        )
    }

    fn dof(&self) -> usize {
        self.model.dof()
    }

    fn reset(&mut self) {
        self.integral.fill(0.0);
    }

    fn torque(
        &mut self,
        q: &[f64],
        v: &[f64],
        reference: &JointReference<'_>,
        dt: f64,
        tau: &mut [f64],
    ) -> Result<()> {
        check_inputs(q, v, reference, self.dof(), tau)?;
        for i in 0..self.acc.len() {
            let e = reference.q[i] - q[i];
            self.acc[i] = reference.a[i]
                + self.kd[i] * (reference.v[i] - v[i])
                + self.kp[i] * e
                + self.ki[i] * (self.integral[i] + e * dt);
        }
        let t = self
            .model
            .rnea(q, v, &self.acc, &self.options, &mut self.data)?;
        for (i, (out, &t)) in tau.iter_mut().zip(t).enumerate() {
            let limit = self.torque_limit[i];
            let e = reference.q[i] - q[i];
            if !(t.abs() > limit && t * e > 0.0) {
                self.integral[i] += e * dt;
            }
            *out = t.clamp(-limit, limit);
        }
        Ok(())
    }
}
