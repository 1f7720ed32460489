//! Newton steps on the exact screws, for chains that fit their family only within the
//! structural tolerance: the closed form is then exact for the idealised chain and off by
//! about the deviation for the real one.

use nalgebra::{IsometryMatrix3, Matrix6, Translation3, Vector6};

use super::ClosedFormIk;
use crate::math::{rotation_about, rotation_log};

/// Structural deviation up to which one Newton step suffices: the closed form is then off by
/// about the deviation, and a step squares that (1e-9 → ~1e-18, below rounding). Chains that
/// deviate more (up to the detection tolerance, 1e-7) get a second step.
const ONE_STEP_UP_TO: f64 = 1e-9;

/// Further Newton steps allowed after the planned ones while the last step was larger than
/// [`CONVERGED_STEP`]: near a singularity the closed form of a noisy chain is off by much more
/// than the deviation (roots that nearly coincide move by its square root) and one step does
/// not square the error yet.
const EXTRA_STEPS: u8 = 4;

/// A Newton step (largest joint change, rad) below which the next would be below rounding.
const CONVERGED_STEP: f64 = 1e-8;

/// Newton steps per solution for a chain whose structural deviation is `noise`: none for an
/// exact chain (the closed form is exact), else one or two (see [`ONE_STEP_UP_TO`]).
pub(super) fn polish_steps(noise: f64, exact_up_to: f64) -> u8 {
    if noise <= exact_up_to {
        0
    } else if noise <= ONE_STEP_UP_TO {
        1
    } else {
        2
    }
}

/// Newton steps of [`ClosedFormIk::polish_singular`]: beside a double root they converge only
/// linearly (each about halves the error).
const SINGULAR_STEPS: u8 = 16;

/// Largest joint change of one step of [`ClosedFormIk::polish_singular`]: the closed form is
/// then off by about `√ε`, so a larger step is a jump along a nearly singular direction.
const DOUBLE_ROOT_STEP: f64 = 1e-4;

impl ClosedFormIk {
    /// Refines `q` (solving order) so that the product of the joint motions equals `g`, by
    /// `polish_steps` Newton steps with the space Jacobian, and up to [`EXTRA_STEPS`] more
    /// while the last step was not yet below [`CONVERGED_STEP`]; leaves `q` unchanged if the
    /// Jacobian is singular.
    pub(super) fn polish(&self, g: &IsometryMatrix3<f64>, q: &mut [f64; 6]) {
        if self.polish_steps == 0 {
            return;
        }
        let mut last_step = f64::INFINITY;
        for i in 0..self.polish_steps + EXTRA_STEPS {
            if i >= self.polish_steps && last_step <= CONVERGED_STEP {
                return;
            }
            let Some((_, jac, rhs)) = self.linearise(g, q) else {
                return;
            };
            let Some(step) = jac.lu().solve(&rhs) else {
                return;
            };
            for (qk, dk) in q.iter_mut().zip(step.iter()) {
                *qk += dk;
            }
            last_step = step.amax();
        }
    }

    /// Refines a solution on or beside a singularity (a double root, a tangent subproblem),
    /// which rounding leaves off by about `√ε` (its pose by as much), and returns its pose
    /// residual (rotation in rad plus translation over the chain's scale). The Jacobian is
    /// nearly singular there, so each step is the least-norm one of the truncated
    /// pseudo-inverse, at most [`DOUBLE_ROOT_STEP`], halved up to three times until it lowers
    /// the residual.
    pub(super) fn polish_singular(&self, g: &IsometryMatrix3<f64>, q: &mut [f64; 6]) -> f64 {
        let Some(mut current) = self.linearise(g, q) else {
            return 0.0;
        };
        for _ in 0..SINGULAR_STEPS {
            let (residual, jac, rhs) = current;
            let svd = jac.svd(true, true);
            let cutoff = 1e-10 * svd.singular_values.max();
            let Ok(step) = svd.solve(&rhs, cutoff) else {
                return residual;
            };
            if step.amax() > DOUBLE_ROOT_STEP {
                return residual;
            }
            // Next to a double root Newton's step overshoots (the residual is quadratic along
            // the nearly singular direction): halve it until the residual drops.
            let mut accepted = None;
            for halving in 0..4 {
                let scale = 0.5f64.powi(halving);
                let trial: [f64; 6] = std::array::from_fn(|k| q[k] + scale * step[k]);
                match self.linearise(g, &trial) {
                    None => {
                        // Below rounding.
                        *q = trial;
                        return 0.0;
                    }
                    Some(next) if next.0 < residual => {
                        accepted = Some((trial, next));
                        break;
                    }
                    Some(_) => {}
                }
            }
            let Some((trial, next)) = accepted else {
                return residual;
            };
            *q = trial;
            current = next;
        }
        current.0
    }

    /// The pose residual of `q` (rotation in rad plus translation relative to the chain's
    /// scale), the space Jacobian and the residual twist it must match to first order, formed
    /// in one pass over the screws with the product of the joint motions; `None` if the
    /// residual is below rounding.
    fn linearise(
        &self,
        g: &IsometryMatrix3<f64>,
        q: &[f64; 6],
    ) -> Option<(f64, Matrix6<f64>, Vector6<f64>)> {
        let mut jac = Matrix6::zeros();
        let mut prefix = IsometryMatrix3::identity();
        for (k, ((u, p), &qk)) in self
            .screws
            .axis
            .iter()
            .zip(&self.screws.point)
            .zip(q.iter())
            .enumerate()
        {
            let axis = prefix.rotation * u;
            let through = prefix * nalgebra::Point3::from(*p);
            let lin = -axis.cross(&through.coords);
            jac.fixed_view_mut::<3, 1>(0, k).copy_from(&axis);
            jac.fixed_view_mut::<3, 1>(3, k).copy_from(&lin);
            let r = rotation_about(u, qk);
            prefix *= IsometryMatrix3::from_parts(Translation3::from(p - r * p), r);
        }
        // `prefix` is now the product of all six motions; the twist of the remaining
        // `delta` to first order: rotation w, translation v = t − w × 0.
        let delta = g * prefix.inverse();
        let w = rotation_log(&delta.rotation);
        let v = delta.translation.vector;
        if w.norm() < 1e-15 && v.norm() < 1e-15 * self.screws.scale {
            return None;
        }
        let rhs = Vector6::new(w.x, w.y, w.z, v.x, v.y, v.z);
        Some((w.norm() + v.norm() / self.screws.scale, jac, rhs))
    }
}
