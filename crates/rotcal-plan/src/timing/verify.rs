//! The dense check of a time parameterization: the exact motion (constant path acceleration
//! between grid samples, the spline's own `q'`, `q''` in between) evaluated at
//! [`VERIFY_RATE`], each velocity, acceleration and torque (by `rnea`) compared with its
//! limit; grid intervals with an excess are split in two for the next solve.

use super::{KinematicLimits, Result, TimedTrajectory, TorqueModel};

/// Rate (Hz) at which the dense check evaluates the exact motion.
pub const VERIFY_RATE: f64 = 1000.0;

/// Relative excess over a limit the dense check tolerates (0.1 %).
pub const VERIFY_TOLERANCE: f64 = 1e-3;

/// Refinement rounds before the dense check gives up (each halves the flagged intervals, so
/// an excess that scales with the interval squared falls by 4^12 over them).
pub(crate) const MAX_ROUNDS: usize = 12;

/// Most evaluation points per grid interval.
pub(crate) const MAX_POINTS: usize = 64;

/// The worst excess found by the dense check.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Excess {
    what: &'static str,
    joint: usize,
    /// Value over limit.
    ratio: f64,
    time: f64,
}

impl std::fmt::Display for Excess {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the {} of joint {} at {:.3} % of its limit at t = {:.4} s",
            self.what,
            self.joint,
            100.0 * self.ratio,
            self.time
        )
    }
}

/// What the dense check found.
pub(crate) struct Check {
    /// Grid intervals holding an excess, increasing.
    pub intervals: Vec<usize>,
    /// The worst excess, `None` when every limit holds to [`VERIFY_TOLERANCE`].
    pub worst: Option<Excess>,
}

/// Evaluates `trajectory` against the limits at [`VERIFY_RATE`] inside every grid interval
/// (uniformly in time, at least at its ends and at most [`MAX_POINTS`] per interval, so that
/// very slow motions stay cheap to check).
pub(crate) fn check(
    trajectory: &TimedTrajectory,
    limits: &KinematicLimits,
    mut torque: Option<&mut TorqueModel<'_>>,
) -> Result<Check> {
    let dof = trajectory.dof();
    let times = trajectory.times();
    let (mut q, mut v, mut a) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
    let mut intervals: Vec<usize> = Vec::new();
    let mut worst: Option<Excess> = None;
    for k in 0..times.len() - 1 {
        let span = times[k + 1] - times[k];
        let points = ((span * VERIFY_RATE).ceil() as usize).clamp(1, MAX_POINTS);
        let mut flagged = false;
        for j in 0..=points {
            let t = times[k] + span * j as f64 / points as f64;
            trajectory.sample_in(k, t, &mut q, &mut v, &mut a);
            let mut flag = |what: &'static str, values: &[f64], bounds: &[f64]| {
                for (joint, (x, bound)) in values.iter().zip(bounds).enumerate() {
                    let ratio = x.abs() / bound;
                    if ratio > 1.0 + VERIFY_TOLERANCE {
                        flagged = true;
                        if worst.is_none_or(|w| ratio > w.ratio) {
                            worst = Some(Excess {
                                what,
                                joint,
                                ratio,
                                time: t,
                            });
                        }
                    }
                }
            };
            flag("velocity", &v, limits.velocity());
            flag("acceleration", &a, limits.acceleration());
            if let Some(model) = torque.as_deref_mut() {
                let tau = model
                    .robot
                    .rnea(&q, &v, &a, model.dynamics, &mut model.data)?;
                flag("torque", tau, model.torque);
            }
        }
        if flagged {
            intervals.push(k);
        }
    }
    Ok(Check { intervals, worst })
}

/// The grid `s` with the midpoint of every interval in `intervals` (increasing) added.
pub(crate) fn split(s: &[f64], intervals: &[usize]) -> Vec<f64> {
    let mut grid = Vec::with_capacity(s.len() + intervals.len());
    let mut flagged = intervals.iter().peekable();
    for k in 0..s.len() - 1 {
        grid.push(s[k]);
        if flagged.peek() == Some(&&k) {
            grid.push(0.5 * (s[k] + s[k + 1]));
            flagged.next();
        }
    }
    grid.push(s[s.len() - 1]);
    grid
}
