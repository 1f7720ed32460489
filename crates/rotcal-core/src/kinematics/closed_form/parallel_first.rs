//! Arms with three parallel axes (1, 2, 3) and meeting axes 5 and 6: a planar three-link
//! shoulder (EAIK's "three parallel, two intersecting" class).
//!
//! With `c` the point where axes 5 and 6 meet, `T·M⁻¹` moves `c` as joints 1–4 do, and joints
//! 1–3 keep the component along their common axis: joint 4 follows from one equation
//! (subproblem 4). The component of the tool's axis 6 along axis 1 then depends on joint 5
//! alone (subproblem 4 again), the sum θ of joints 1–3 and joint 6 by single rotations, and
//! joints 1 and 2 place axis 3 like a planar two-link arm (subproblems 3 and 1); joint 3 is θ
//! minus the other two. Up to 2 × 2 × 2 solutions.

use nalgebra::{IsometryMatrix3, Point3};

use super::super::subproblems::{cos_sin_equation, rotation_angle};
use super::spherical::distinct;
use super::{Branch, ClosedFormIk, IkSolution, Singularity, TANGENT_SLACK};
use crate::math::rotation_about;

impl ClosedFormIk {
    /// All solutions of an arm with axes 1 ∥ 2 ∥ 3 and meeting axes 5, 6 for `g = T · M⁻¹`.
    pub(super) fn solve_three_parallel_first(
        &self,
        g: &IsometryMatrix3<f64>,
        seed: Option<&[f64; 6]>,
        prune: bool,
        out: &mut [IkSolution; 8],
    ) -> usize {
        let [u1, .., u4, u5, u6] = &self.screws.axis;
        let p4 = &self.screws.point[3];
        let [s2, s3] = self.parallel_signs(0);
        let c = &self.centre;
        let w = (g * Point3::from(*c)).coords;
        // Joint 4: u1 · R4 (c − p4) = u1 · (w − p4).
        let e = c - p4;
        let e_par = u4 * u4.dot(&e);
        let e_perp = e - e_par;
        let Some(q4s) = cos_sin_equation(
            u1.dot(&e_perp),
            u1.dot(&u4.cross(&e_perp)),
            u1.dot(&(w - p4)) - u1.dot(&e_par),
            TANGENT_SLACK,
        ) else {
            return 0;
        };
        let count4 = distinct(&q4s);
        let tool = g.rotation * u6;
        let u6_par = u5 * u5.dot(u6);
        let u6_perp = u6 - u6_par;
        let mut n = 0;
        for (i4, &q4) in q4s.iter().take(count4).enumerate() {
            if !self.admissible(3, q4, prune) {
                continue;
            }
            let r4 = rotation_about(u4, q4);
            // Joint 5: (R4ᵀ u1) · R5 u6 = u1 · R u6; free when R4ᵀ u1 lies along axis 5.
            let h = r4.inverse() * u1;
            let (a5, b5) = (h.dot(&u6_perp), h.dot(&u5.cross(&u6_perp)));
            let rhs5 = u1.dot(&tool) - h.dot(&u6_par);
            let (q5s, count5, free5) = if (a5 * a5 + b5 * b5).sqrt() < 1e-10 {
                if rhs5.abs() > 1e-9 {
                    continue;
                }
                let s = seed.map_or(0.0, |s| s[4]);
                ([s, s], 1, true)
            } else {
                let Some(q5s) = cos_sin_equation(a5, b5, rhs5, TANGENT_SLACK) else {
                    continue;
                };
                (q5s, distinct(&q5s), false)
            };
            let x = r4 * e + p4;
            for (i5, &q5) in q5s.iter().take(count5).enumerate() {
                if !self.admissible(4, q5, prune) {
                    continue;
                }
                let r45 = r4 * rotation_about(u5, q5);
                // θ = q1 + s2 q2 + s3 q3 turns R4 R5 u6 onto R u6 about axis 1; free when both
                // lie along axis 1 (axis 6 parallel to axes 1–3: the wrist singularity).
                let (theta, wrist_singular) = match rotation_angle(u1, &(r45 * u6), &tool, 1e-10) {
                    Some(t) => (t, false),
                    None => (seed.map_or(0.0, |s| s[0] + s2 * s[1] + s3 * s[2]), true),
                };
                let r123 = rotation_about(u1, theta);
                let r6 = (r123 * r45).inverse() * g.rotation;
                let q6 = self.last_joint(&r6);
                let planar = self.parallel_triple(0, &w, (theta, &r123), &x, TANGENT_SLACK, prune);
                for (&[q1, q2, q3], &i2) in planar.q[..planar.count].iter().zip(&planar.root) {
                    out[n] = IkSolution {
                        q: [q1, q2, q3, q4, q5, q6],
                        branch: Branch {
                            shoulder: i4 as u8,
                            elbow: i2,
                            wrist: i5 as u8,
                        },
                        singularity: Singularity {
                            shoulder: count4 == 1,
                            elbow: planar.singular,
                            wrist: wrist_singular || free5 || count5 == 1,
                        },
                    };
                    n += 1;
                }
            }
        }
        n
    }
}
