//! Arms with three parallel axes (2, 3, 4) and meeting axes 5 and 6: the Universal Robots
//! family, with shoulder and wrist offsets.
//!
//! With `c` the point where axes 5 and 6 meet, `T·M⁻¹` moves `c` as joints 1–4 do, and joints
//! 2–4 keep the component along their common axis: joint 1 follows from one equation
//! (subproblem 4). The component of the tool's axis 6 along axis 2 then depends on joint 5 alone
//! (subproblem 4 again), the sum θ of joints 2–4 and joint 6 by single rotations, and joints 2
//! and 3 place axis 4 like a planar two-link arm (subproblems 3 and 1); joint 4 is θ minus the
//! other two. Up to 2 × 2 × 2 solutions.

use nalgebra::{IsometryMatrix3, Point3, Vector3};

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
        let [u1, u2, .., u5, u6] = &self.screws.axis;
        let p1 = &self.screws.point[0];
        // Joints 3 and 4 turn about axes parallel to axis 2, possibly anti-parallel.
        let [s3, s4] = self.parallel_signs(1);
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
                let r6 = (r1 * r234 * r5).inverse() * g.rotation;
                let q6 = self.last_joint(&r6);
                let planar = self.parallel_triple(1, &y1, theta, c, 1e-10, prune);
                for (i3, &[q2, q3, q4]) in planar.q[..planar.count].iter().enumerate() {
                    out[n] = IkSolution {
                        q: [q1, q2, q3, q4, q5, q6],
                        branch: Branch {
                            shoulder: i1 as u8,
                            elbow: i3 as u8,
                            wrist: i5 as u8,
                        },
                        singularity: Singularity {
                            shoulder: singular1,
                            elbow: planar.singular,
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

/// Up to two solutions of three consecutive parallel joints (see
/// [`ClosedFormIk::parallel_triple`]).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Planar {
    /// The three angles of each solution, in joint order.
    pub q: [[f64; 3]; 2],
    pub count: usize,
    /// The two elbow solutions coincide (stretched or folded).
    pub singular: bool,
}

impl ClosedFormIk {
    /// Whether solving axes `first + 1` and `first + 2` point along axis `first` (+1) or
    /// against it (−1).
    #[inline]
    pub(super) fn parallel_signs(&self, first: usize) -> [f64; 2] {
        let a = &self.screws.axis;
        [
            a[first + 1].dot(&a[first]).signum(),
            a[first + 2].dot(&a[first]).signum(),
        ]
    }

    /// Joints `first`, `first + 1`, `first + 2` (solving order, parallel axes) that carry the
    /// point `x` (zero configuration) to `target` with the sum of their signed angles equal to
    /// `theta`: the middle joint from the distance of the third axis' point to the first axis
    /// (subproblem 3, reachable within the relative `slack`), the first by one rotation
    /// (subproblem 1), the third from the sum.
    pub(super) fn parallel_triple(
        &self,
        first: usize,
        target: &Vector3<f64>,
        theta: f64,
        x: &Vector3<f64>,
        slack: f64,
        prune: bool,
    ) -> Planar {
        let (a, b, c) = (first, first + 1, first + 2);
        let axis = &self.screws.axis;
        let point = &self.screws.point;
        let [sb, sc] = self.parallel_signs(first);
        let mut out = Planar::default();
        // Where the first two joints must put the point of the third axis.
        let y = target - rotation_about(&axis[a], theta) * (x - point[c]);
        let Some(qbs) = rotate_to_distance(
            &axis[b],
            &point[b],
            &point[c],
            &point[a],
            (y - point[a]).norm(),
            slack,
        ) else {
            return out;
        };
        let count = distinct(&qbs);
        out.singular = count == 1;
        for &qb in &qbs[..count] {
            if !self.admissible(b, qb, prune) {
                continue;
            }
            let moved = rotation_about(&axis[b], qb) * (point[c] - point[b]) + point[b];
            let Some(qa) = rotation_angle(
                &axis[a],
                &(moved - point[a]),
                &(y - point[a]),
                1e-12 * self.screws.scale,
            ) else {
                continue;
            };
            out.q[out.count] = [qa, qb, sc * (theta - qa - sb * qb)];
            out.count += 1;
        }
        out
    }
}
