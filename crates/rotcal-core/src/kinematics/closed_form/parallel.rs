//! Arms with three parallel axes (2, 3, 4) and meeting axes 5 and 6: the Universal Robots
//! family, with shoulder and wrist offsets.
//!
//! With `c` the point where axes 5 and 6 meet, `T·M⁻¹` moves `c` as joints 1–4 do, and joints
//! 2–4 keep the component along their common axis: joint 1 follows from one equation
//! (subproblem 4). The component of the tool's axis 6 along axis 2 then depends on joint 5 alone
//! (subproblem 4 again), the sum θ of joints 2–4 and joint 6 by single rotations, and joints 2
//! and 3 place axis 4 like a planar two-link arm (subproblems 3 and 1); joint 4 is θ minus the
//! other two. Up to 2 × 2 × 2 solutions.

use nalgebra::{IsometryMatrix3, Point3};

use super::super::subproblems::{cos_sin_equation, rotate_to_distance, rotation_angle};
use super::spherical::distinct;
use super::{Branch, ClosedFormIk, IkSolution, Singularity};
use crate::math::rotation_about;

impl ClosedFormIk {
    /// All solutions of a three-parallel arm for `g = T · M⁻¹`.
    pub(super) fn solve_three_parallel(
        &self,
        g: &IsometryMatrix3<f64>,
        seed: Option<&[f64; 6]>,
        prune: bool,
        out: &mut [IkSolution; 8],
    ) -> usize {
        let [u1, u2, u3, u4, u5, u6] = &self.screws.axis;
        let [p1, p2, p3, p4, ..] = &self.screws.point;
        // Joints 3 and 4 turn about axes parallel to axis 2, possibly anti-parallel.
        let s3 = u3.dot(u2).signum();
        let s4 = u4.dot(u2).signum();
        let c = &self.centre;
        let w = (g * Point3::from(*c)).coords;
        let Some((q1s, count1, singular1)) = self.first_joint_from_plane(&w, c, seed) else {
            return 0;
        };
        // Joint 5: u2 · R5 u6 = u2 · k, with k = R1ᵀ R u6.
        let u6_par = u5 * u5.dot(u6);
        let u6_perp = u6 - u6_par;
        let a5 = u2.dot(&u6_perp);
        let b5 = u2.dot(&u5.cross(&u6_perp));
        let mut n = 0;
        for (i1, &q1) in q1s.iter().take(count1).enumerate() {
            if !self.admissible(0, q1, prune) {
                continue;
            }
            let r1 = rotation_about(u1, q1);
            let k = r1.inverse() * (g.rotation * u6);
            let Some(q5s) = cos_sin_equation(a5, b5, u2.dot(&k) - u2.dot(&u6_par), 1e-10) else {
                continue;
            };
            let count5 = distinct(&q5s);
            let y1 = r1.inverse() * (w - p1) + p1;
            for (i5, &q5) in q5s.iter().take(count5).enumerate() {
                if !self.admissible(4, q5, prune) {
                    continue;
                }
                let r5 = rotation_about(u5, q5);
                let v5 = r5 * u6;
                // θ = q2 + s3 q3 + s4 q4 turns R5 u6 onto k about axis 2; free when both lie
                // along axis 2 (axis 6 parallel to axes 2–4: the wrist singularity).
                let (theta, wrist_singular) = match rotation_angle(u2, &v5, &k, 1e-10) {
                    Some(t) => (t, false),
                    None => (seed.map_or(0.0, |s| s[1] + s3 * s[2] + s4 * s[3]), true),
                };
                let r234 = rotation_about(u2, theta);
                // Where joints 2 and 3 must put the point p4 of axis 4.
                let y = y1 - r234 * (c - p4);
                let Some(q3s) = rotate_to_distance(u3, p3, p4, p2, (y - p2).norm(), 1e-10) else {
                    continue;
                };
                let count3 = distinct(&q3s);
                let r6 = (r1 * r234 * r5).inverse() * g.rotation;
                let q6 = self.last_joint(&r6);
                for (i3, &q3) in q3s.iter().take(count3).enumerate() {
                    if !self.admissible(2, q3, prune) {
                        continue;
                    }
                    let x = rotation_about(u3, q3) * (p4 - p3) + p3;
                    let Some(q2) =
                        rotation_angle(u2, &(x - p2), &(y - p2), 1e-12 * self.screws.scale)
                    else {
                        continue;
                    };
                    let q4 = s4 * (theta - q2 - s3 * q3);
                    out[n] = IkSolution {
                        q: [q1, q2, q3, q4, q5, q6],
                        branch: Branch {
                            shoulder: i1 as u8,
                            elbow: i3 as u8,
                            wrist: i5 as u8,
                        },
                        singularity: Singularity {
                            shoulder: singular1,
                            elbow: count3 == 1,
                            wrist: wrist_singular,
                        },
                    };
                    n += 1;
                }
            }
        }
        n
    }
}
