//! Fixed-step integrators for second-order systems `q̈ = f(q, q̇)`: classical Runge–Kutta
//! (RK4) and semi-implicit (symplectic) Euler.

use crate::error::{CoreError, Result};
use crate::spec::Named;

/// The default step: 1 ms (1 kHz).
pub const DEFAULT_STEP: f64 = 1e-3;

/// A fixed-step integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Classical fourth-order Runge–Kutta: four acceleration evaluations per step.
    #[default]
    Rk4,
    /// Semi-implicit Euler: `q̇ += h q̈(q, q̇)`, then `q += h q̇`. One evaluation per step,
    /// first order, symplectic (bounded energy error on conservative systems).
    SemiImplicitEuler,
}

impl Named for Integrator {
    const WHAT: &'static str = "integrator";
    const NAMES: &'static [(&'static str, Self)] =
        &[("rk4", Self::Rk4), ("euler", Self::SemiImplicitEuler)];
}

/// Advances `(q, q̇)` by fixed steps of a chosen [`Integrator`], with preallocated buffers
/// (no allocation per step).
///
/// ```
/// use rotcal_core::simulation::{Integrator, Stepper};
/// // A unit harmonic oscillator q̈ = -q over one period.
/// let mut stepper = Stepper::new(Integrator::Rk4, 1, 1e-3).unwrap();
/// let (mut q, mut v) = ([1.0], [0.0]);
/// for _ in 0..6283 {
///     stepper.step(&mut q, &mut v, |q, _v, a| { a[0] = -q[0]; Ok(()) }).unwrap();
/// }
/// assert!((q[0] - (6283e-3f64).cos()).abs() < 1e-9);
/// ```
#[derive(Debug, Clone)]
pub struct Stepper {
    method: Integrator,
    step: f64,
    time: f64,
    /// Stage accelerations (RK4 uses all four, Euler the first).
    acc: [Vec<f64>; 4],
    /// Stage velocities k₂..k₄ of the position equation.
    vel: [Vec<f64>; 3],
    q_stage: Vec<f64>,
}

impl Stepper {
    /// A stepper for `dof` coordinates with step `step` seconds (finite, > 0).
    pub fn new(method: Integrator, dof: usize, step: f64) -> Result<Self> {
        if !(step.is_finite() && step > 0.0) {
            return Err(CoreError::InvalidArgument(format!(
                "integration step must be finite and positive, got {step}"
            )));
        }
        let z = || vec![0.0; dof];
        Ok(Self {
            method,
            step,
            time: 0.0,
            acc: [z(), z(), z(), z()],
            vel: [z(), z(), z()],
            q_stage: z(),
        })
    }

    /// The integration method.
    pub fn method(&self) -> Integrator {
        self.method
    }

    /// The step in seconds.
    pub fn step_size(&self) -> f64 {
        self.step
    }

    /// The simulated time (s): the start time plus the steps taken so far.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Sets the simulated time (s), e.g. to start at a trajectory's first sample.
    pub fn set_time(&mut self, time: f64) {
        self.time = time;
    }

    /// Advances `q` and `v` by one step and the time by the step size. `accel(q, v, out)`
    /// writes the accelerations at `(q, v)` into `out`; its errors are passed on. Fails when
    /// `q` and `v` do not have the stepper's size, or with [`CoreError::SimulationDiverged`]
    /// when the new state is not finite, in which case `q` and `v` hold the non-finite
    /// values.
    pub fn step<F>(&mut self, q: &mut [f64], v: &mut [f64], mut accel: F) -> Result<()>
    where
        F: FnMut(&[f64], &[f64], &mut [f64]) -> Result<()>,
    {
        let n = self.q_stage.len();
        for (what, len) in [("position state", q.len()), ("velocity state", v.len())] {
            if len != n {
                return Err(CoreError::WrongLength {
                    what,
                    expected: n,
                    got: len,
                });
            }
        }
        let h = self.step;
        match self.method {
            Integrator::SemiImplicitEuler => {
                accel(q, v, &mut self.acc[0])?;
                for i in 0..n {
                    v[i] += h * self.acc[0][i];
                    q[i] += h * v[i];
                }
            }
            Integrator::Rk4 => {
                // Every buffer cut to `n`, so the loops below carry no bounds checks.
                let [a1, a2, a3, a4] = &mut self.acc;
                let [v2, v3, v4] = &mut self.vel;
                let (a1, a2, a3, a4) = (&mut a1[..n], &mut a2[..n], &mut a3[..n], &mut a4[..n]);
                let (v2, v3, v4) = (&mut v2[..n], &mut v3[..n], &mut v4[..n]);
                let (q, v, qs) = (&mut q[..n], &mut v[..n], &mut self.q_stage[..n]);
                accel(q, v, a1)?;
                for i in 0..n {
                    v2[i] = v[i] + 0.5 * h * a1[i];
                    qs[i] = q[i] + 0.5 * h * v[i];
                }
                accel(qs, v2, a2)?;
                for i in 0..n {
                    v3[i] = v[i] + 0.5 * h * a2[i];
                    qs[i] = q[i] + 0.5 * h * v2[i];
                }
                accel(qs, v3, a3)?;
                for i in 0..n {
                    v4[i] = v[i] + h * a3[i];
                    qs[i] = q[i] + h * v3[i];
                }
                accel(qs, v4, a4)?;
                for i in 0..n {
                    q[i] += h / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
                    v[i] += h / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
                }
            }
        }
        if let Some(i) = q.iter().chain(v.iter()).position(|x| !x.is_finite()) {
            return Err(CoreError::SimulationDiverged {
                time: self.time,
                reason: format!("state entry {i} is not finite after the step"),
            });
        }
        self.time += h;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn oscillator(method: Integrator, h: f64) -> f64 {
        let mut s = Stepper::new(method, 1, h).unwrap();
        let (mut q, mut v) = ([1.0], [0.0]);
        let steps = (1.0 / h).round() as usize;
        for _ in 0..steps {
            s.step(&mut q, &mut v, |q, _, a| {
                a[0] = -q[0];
                Ok(())
            })
            .unwrap();
        }
        (q[0] - 1.0f64.cos()).abs()
    }

    #[test]
    fn convergence_orders() {
        // Halving the step divides the error by about 16 (RK4) and 2 (Euler).
        let r = oscillator(Integrator::Rk4, 0.02) / oscillator(Integrator::Rk4, 0.01);
        assert!((12.0..20.0).contains(&r), "RK4 ratio {r}");
        let e = oscillator(Integrator::SemiImplicitEuler, 0.02)
            / oscillator(Integrator::SemiImplicitEuler, 0.01);
        assert!((1.6..2.4).contains(&e), "Euler ratio {e}");
    }

    #[test]
    fn rejects_bad_step_and_divergence() {
        assert!(Stepper::new(Integrator::Rk4, 1, 0.0).is_err());
        assert!(Stepper::new(Integrator::Rk4, 1, f64::NAN).is_err());
        let mut s = Stepper::new(Integrator::Rk4, 1, 1e-3).unwrap();
        let (mut q, mut v) = ([1.0], [0.0]);
        let err = s.step(&mut q, &mut v, |_, _, a| {
            a[0] = f64::INFINITY;
            Ok(())
        });
        assert!(matches!(err, Err(CoreError::SimulationDiverged { .. })));
        assert!(s.step(&mut [0.0, 1.0], &mut v, |_, _, _| Ok(())).is_err());
    }
}
