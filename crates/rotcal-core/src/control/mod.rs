//! Joint-torque controllers: per-joint PID with anti-windup and torque limits, and
//! computed-torque control on a (possibly mismatched) dynamics model (paper §2.3, Figure 3).

mod computed_torque;
mod pid;

pub use computed_torque::ComputedTorque;
pub use pid::Pid;

use crate::error::{check_vector, CoreError, Result};

/// The desired joint state at one instant: positions, velocities, accelerations.
#[derive(Debug, Clone, Copy)]
pub struct JointReference<'a> {
    /// Desired positions (rad or m).
    pub q: &'a [f64],
    /// Desired velocities.
    pub v: &'a [f64],
    /// Desired accelerations.
    pub a: &'a [f64],
}

/// A joint-torque controller, run once per control period.
pub trait Controller {
    /// A short name for reports ("CTC", "PID").
    fn name(&self) -> &str;

    /// Number of joints.
    fn dof(&self) -> usize;

    /// Clears internal state (integrators) before a new run.
    fn reset(&mut self);

    /// Whether the loop is stable at the control period `dt` (s), where the controller can
    /// tell from its gains alone: `Some(false)` when even an exact model and unbounded torques
    /// would diverge at that period. `None` (the default) when stability depends on the plant
    /// (PID on the arm's inertia).
    fn stable_at(&self, dt: f64) -> Option<bool> {
        let _ = dt;
        None
    }

    /// [`Controller::stable_at`] on a plant whose joints drive the inertias `inertia` (the
    /// diagonal of its mass matrix at the start of a run): controllers whose stability depends
    /// on the plant (PID) judge it from their gains over these inertias, each joint taken as
    /// a decoupled double integrator; `None` when they cannot tell.
    fn stable_on(&self, dt: f64, inertia: &[f64]) -> Option<bool> {
        let _ = inertia;
        self.stable_at(dt)
    }

    /// Writes the joint torques for the measured state `(q, v)`, the reference, and the
    /// control period `dt` (s) into `tau`.
    fn torque(
        &mut self,
        q: &[f64],
        v: &[f64],
        reference: &JointReference<'_>,
        dt: f64,
        tau: &mut [f64],
    ) -> Result<()>;
}

/// Spectral radius of the sampled error dynamics of one joint driven by acceleration gains
/// (computed torque with an exact model, or PID gains over the joint's inertia): the
/// commanded error acceleration `−(K_p e + K_d ė + K_i (σ + e h))` held for the period `h`
/// (the integral `σ` advancing by `e h`), the state `(σ, e, ė)` mapped by `Φ = A − B K` with
/// `A` the exact step of a double integrator plus integral.
pub(crate) fn error_spectral_radius(kp: f64, kd: f64, ki: f64, h: f64) -> f64 {
    use nalgebra::{Matrix3, Vector3};
    let a = Matrix3::new(1.0, h, 0.0, 0.0, 1.0, h, 0.0, 0.0, 1.0);
    let b = Vector3::new(0.0, 0.5 * h * h, h);
    let k = Vector3::new(ki, kp + ki * h, kd);
    let phi = a - b * k.transpose();
    phi.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// Checks gains or limits: `dof` finite, non-negative entries.
fn check_gains(what: &'static str, values: &[f64], dof: usize) -> Result<()> {
    check_vector(what, values, dof)?;
    if let Some(i) = values.iter().position(|&g| g < 0.0) {
        return Err(CoreError::InvalidArgument(format!(
            "{what}: entry {i} is negative ({})",
            values[i]
        )));
    }
    Ok(())
}

/// Checks torque limits: `dof` entries, each positive (∞ allowed, meaning no limit).
fn check_torque_limits(limits: &[f64], dof: usize) -> Result<()> {
    if limits.len() != dof {
        return Err(CoreError::WrongLength {
            what: "torque limits",
            expected: dof,
            got: limits.len(),
        });
    }
    if let Some(i) = limits.iter().position(|l| l.is_nan() || *l <= 0.0) {
        return Err(CoreError::InvalidArgument(format!(
            "torque limit {i} must be positive, got {}",
            limits[i]
        )));
    }
    Ok(())
}

/// Checks a measured state and reference against `dof`.
fn check_inputs(
    q: &[f64],
    v: &[f64],
    r: &JointReference<'_>,
    dof: usize,
    tau: &[f64],
) -> Result<()> {
    check_vector("measured joint positions", q, dof)?;
    check_vector("measured joint velocities", v, dof)?;
    check_vector("reference positions", r.q, dof)?;
    check_vector("reference velocities", r.v, dof)?;
    check_vector("reference accelerations", r.a, dof)?;
    if tau.len() != dof {
        return Err(CoreError::WrongLength {
            what: "torque output",
            expected: dof,
            got: tau.len(),
        });
    }
    Ok(())
}
