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

impl ClosedFormIk {
    /// Refines `q` (solving order) so that the product of the joint motions equals `g`, by
    /// `polish_steps` Newton steps with the space Jacobian; leaves `q`
    /// unchanged if the Jacobian is singular. Each step forms the product of the joint motions
    /// and the Jacobian in one pass over the screws.
    pub(super) fn polish(&self, g: &IsometryMatrix3<f64>, q: &mut [f64; 6]) {
        for _ in 0..self.polish_steps {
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
                return;
            }
            let rhs = Vector6::new(w.x, w.y, w.z, v.x, v.y, v.z);
            let Some(step) = jac.lu().solve(&rhs) else {
                return;
            };
            for (qk, dk) in q.iter_mut().zip(step.iter()) {
                *qk += dk;
            }
        }
    }
}
