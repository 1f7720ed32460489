//! Newton steps on the exact screws, for chains that fit their family only within the
//! structural tolerance: the closed form is then exact for the idealised chain and off by
//! about the deviation for the real one.

use nalgebra::{IsometryMatrix3, Matrix6, Translation3, Vector6};

use super::ClosedFormIk;
use crate::math::{rotation_about, rotation_log};

/// Newton iterations per solution (quadratic convergence from a start within ~1e-7).
const STEPS: usize = 3;

impl ClosedFormIk {
    /// The product of the six joint motions at `q` (solving order).
    fn product(&self, q: &[f64; 6]) -> IsometryMatrix3<f64> {
        let mut g = IsometryMatrix3::identity();
        for ((u, p), &qk) in self.screws.axis.iter().zip(&self.screws.point).zip(q) {
            let r = rotation_about(u, qk);
            let motion = IsometryMatrix3::from_parts(Translation3::from(p - r * p), r);
            g *= motion;
        }
        g
    }

    /// Refines `q` (solving order) so that the product of the joint motions equals `g`, by
    /// Newton steps with the space Jacobian; stops early once converged and leaves `q`
    /// unchanged if the Jacobian is singular.
    pub(super) fn polish(&self, g: &IsometryMatrix3<f64>, q: &mut [f64; 6]) {
        for _ in 0..STEPS {
            let current = self.product(q);
            let delta = g * current.inverse();
            let w = rotation_log(&delta.rotation);
            let v = delta.translation.vector;
            if w.norm() < 1e-15 && v.norm() < 1e-15 * self.screws.scale {
                return;
            }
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
            // Twist of `delta` to first order: rotation w, translation v = t − w × 0.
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
