//! Per-joint PID control with conditional-integration anti-windup and torque limits.

use super::{check_gains, check_inputs, check_torque_limits, Controller, JointReference};
use crate::error::{CoreError, Result};

/// Independent PID loops per joint: `τ = Kp e + Ki ∫e + Kd ė`, `e = q_d − q`, clamped to
/// `±torque_limit`.
///
/// Anti-windup: the integral is not advanced in a step where the output would saturate and
/// the error would push it further into saturation (conditional integration), and it is
/// always kept within `±integral_limit` (∞ by default).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Pid {
    kp: Vec<f64>,
    ki: Vec<f64>,
    kd: Vec<f64>,
    torque_limit: Vec<f64>,
    integral_limit: Vec<f64>,
    integral: Vec<f64>,
}

impl Pid {
    /// A PID controller with per-joint gains (non-negative, finite) and torque limits
    /// (positive; `f64::INFINITY` for none; e.g. [`crate::JointLimits::effort`]).
    pub fn new(kp: Vec<f64>, ki: Vec<f64>, kd: Vec<f64>, torque_limit: Vec<f64>) -> Result<Self> {
        let n = kp.len();
        check_gains("proportional gains", &kp, n)?;
        check_gains("integral gains", &ki, n)?;
        check_gains("derivative gains", &kd, n)?;
        check_torque_limits(&torque_limit, n)?;
        Ok(Self {
            kp,
            ki,
            kd,
            torque_limit,
            integral_limit: vec![f64::INFINITY; n],
            integral: vec![0.0; n],
        })
    }

    /// Bounds the integral of the error (rad·s or m·s) per joint.
    pub fn with_integral_limit(mut self, limit: Vec<f64>) -> Result<Self> {
        if limit.len() != self.kp.len() || limit.iter().any(|l| l.is_nan() || *l < 0.0) {
            return Err(CoreError::InvalidArgument(format!(
                "integral limits: need {} non-negative values",
                self.kp.len()
            )));
        }
        self.integral_limit = limit;
        Ok(self)
    }

    /// The current error integrals.
    pub fn integral(&self) -> &[f64] {
        &self.integral
    }
}

impl Controller for Pid {
    /// Stable when every joint's gains over its inertia, `K / m` (a decoupled double
    /// integrator), give sampled error dynamics within the unit circle
    /// ([`super::error_spectral_radius`]); `None` without a positive, finite inertia per joint.
    fn stable_on(&self, dt: f64, inertia: &[f64]) -> Option<bool> {
        if inertia.len() != self.dof() || !inertia.iter().all(|m| m.is_finite() && *m > 0.0) {
            return None;
        }
        Some((0..self.dof()).all(|i| {
            let m = inertia[i];
            super::error_spectral_radius(self.kp[i] / m, self.kd[i] / m, self.ki[i] / m, dt)
                <= 1.0 + 1e-9
        }))
    }

    fn name(&self) -> &str {
        "PID"
    }

    fn dof(&self) -> usize {
        self.kp.len()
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
        for i in 0..self.dof() {
            let e = reference.q[i] - q[i];
            let de = reference.v[i] - v[i];
            let pd = self.kp[i] * e + self.kd[i] * de;
            let limit = self.torque_limit[i];
            let candidate =
                (self.integral[i] + e * dt).clamp(-self.integral_limit[i], self.integral_limit[i]);
            let u = pd + self.ki[i] * candidate;
            let winding_up = u.abs() > limit && u * e > 0.0;
            if !winding_up {
                self.integral[i] = candidate;
            }
            tau[i] = (pd + self.ki[i] * self.integral[i]).clamp(-limit, limit);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturates_and_does_not_wind_up() {
        let mut pid = Pid::new(vec![100.0], vec![50.0], vec![1.0], vec![10.0]).unwrap();
        let r = JointReference {
            q: &[1.0],
            v: &[0.0],
            a: &[0.0],
        };
        let mut tau = [0.0];
        for _ in 0..1000 {
            pid.torque(&[0.0], &[0.0], &r, 1e-3, &mut tau).unwrap();
        }
        assert_eq!(tau[0], 10.0);
        // Saturated the whole time: nothing was integrated.
        assert_eq!(pid.integral()[0], 0.0);
        // Below saturation the integral grows.
        for _ in 0..10 {
            pid.torque(&[0.95], &[0.0], &r, 1e-3, &mut tau).unwrap();
        }
        assert!(pid.integral()[0] > 0.0 && tau[0] < 10.0);
        pid.reset();
        assert_eq!(pid.integral()[0], 0.0);
    }

    #[test]
    fn rejects_bad_gains_and_inputs() {
        assert!(Pid::new(vec![-1.0], vec![0.0], vec![0.0], vec![1.0]).is_err());
        assert!(Pid::new(vec![1.0], vec![0.0], vec![0.0], vec![0.0]).is_err());
        assert!(Pid::new(vec![1.0, 2.0], vec![0.0], vec![0.0], vec![1.0]).is_err());
        let mut pid = Pid::new(vec![1.0], vec![0.0], vec![0.0], vec![1.0]).unwrap();
        let r = JointReference {
            q: &[f64::NAN],
            v: &[0.0],
            a: &[0.0],
        };
        assert!(pid.torque(&[0.0], &[0.0], &r, 1e-3, &mut [0.0]).is_err());
    }
}
