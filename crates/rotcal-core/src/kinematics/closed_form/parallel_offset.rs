//! Arms with three parallel axes (2, 3, 4) and an offset wrist (axes 5 and 6 skew), solved by
//! subproblem 6 after IK-Geo's `IK_3_parallel`.
//!
//! Joints 2–4 keep components along their common axis `u2`: that of the tool's axis 6
//! (`u2 · R1ᵀ R u6 = u2 · R5 u6`) and that of a point `p6` of axis 6, which joints 1 and 5
//! alone move along `u2`. Two equations linear in the cosines and sines of joints 1 and 5: a
//! quartic, up to four pairs. The sum θ of joints 2–4 and joint 6 follow by single rotations,
//! and joints 2 and 3 place axis 4 like a planar two-link arm (subproblems 3 and 1). Up to
//! 4 × 2 solutions.

use nalgebra::{IsometryMatrix3, Point3};

use super::super::subproblems::{rotation_angle, two_projections};
use super::{Branch, ClosedFormIk, IkSolution, Singularity, TANGENT_SLACK};
use crate::math::rotation_about;

impl ClosedFormIk {
    /// All solutions of an arm with axes 2 ∥ 3 ∥ 4 and an offset wrist for `g = T · M⁻¹`.
    pub(super) fn solve_three_parallel_offset(
        &self,
        g: &IsometryMatrix3<f64>,
        seed: Option<&[f64; 6]>,
        prune: bool,
        out: &mut [IkSolution; 8],
    ) -> usize {
        let [u1, u2, .., u5, u6] = &self.screws.axis;
        let [p1, .., p5, p6] = &self.screws.point;
        let [s3, s4] = self.parallel_signs(1);
        let w = (g * Point3::from(*p6)).coords;
        let tool = g.rotation * u6;
        let minus_u1 = -u1;
        let minus_u6 = -u6;
        let w_rel = w - p1;
        let back = p5 - p6;
        let Some(pairs) = two_projections(
            [u2, u2, u2, u2],
            [&minus_u1, u5, &minus_u1, u5],
            [&tool, &minus_u6, &w_rel, &back],
            0.0,
            u2.dot(&(p5 - p1)),
            [seed.map_or(0.0, |s| s[0]), seed.map_or(0.0, |s| s[4])],
        ) else {
            return 0;
        };
        let mut n = 0;
        for (i15, &[q1, q5]) in pairs.pairs[..pairs.count].iter().enumerate() {
            if !self.admissible(0, q1, prune) || !self.admissible(4, q5, prune) {
                continue;
            }
            let r1 = rotation_about(u1, q1);
            let r5 = rotation_about(u5, q5);
            let k = r1.inverse() * tool;
            // θ = q2 + s3 q3 + s4 q4 turns R5 u6 onto R1ᵀ R u6 about axis 2; free when both lie
            // along axis 2 (the wrist singularity). A double root of the quartic leaves joint 5
            // off by about √ε, so the test is that much looser there.
            let along = if pairs.double[i15] { 1e-6 } else { 1e-10 };
            let (theta, wrist_singular) = match rotation_angle(u2, &(r5 * u6), &k, along) {
                Some(t) => (t, false),
                None => (seed.map_or(0.0, |s| s[1] + s3 * s[2] + s4 * s[3]), true),
            };
            let r234 = rotation_about(u2, theta);
            let r6 = (r1 * r234 * r5).inverse() * g.rotation;
            let q6 = self.last_joint(&r6);
            let y1 = r1.inverse() * w_rel + p1;
            let x = r5 * (p6 - p5) + p5;
            let planar = self.parallel_triple(1, &y1, (theta, &r234), &x, TANGENT_SLACK, prune);
            for (&[q2, q3, q4], &i3) in planar.q[..planar.count].iter().zip(&planar.root) {
                out[n] = IkSolution {
                    q: [q1, q2, q3, q4, q5, q6],
                    branch: Branch {
                        shoulder: i15 as u8,
                        elbow: i3,
                        wrist: 0,
                    },
                    singularity: Singularity {
                        shoulder: pairs.free || pairs.double[i15],
                        elbow: planar.singular,
                        wrist: wrist_singular,
                    },
                };
                n += 1;
            }
        }
        n
    }
}
