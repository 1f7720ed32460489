//! Arms with three parallel axes (2, 3, 4) and meeting axes 5 and 6: the Universal Robots
//! family, with shoulder and wrist offsets.
//!
//! With `c` the point where axes 5 and 6 meet, `T·M⁻¹` moves `c` as joints 1–4 do, and joints
//! 2–4 keep the component along their common axis: joint 1 follows from one equation
//! (subproblem 4). The component of the tool's axis 6 along axis 2 then depends on joint 5 alone
//! (subproblem 4 again), the sum θ of joints 2–4 and joint 6 by single rotations, and joints 2
//! and 3 place axis 4 like a planar two-link arm (subproblems 3 and 1); joint 4 is θ minus the
//! other two. Up to 2 × 2 × 2 solutions.

use nalgebra::{IsometryMatrix3, Point3, Rotation3, Vector3};

use super::super::subproblems::{cos_sin_equation, perp, rotation_angle_cos_sin};
use super::screws::Screws;
use super::spherical::distinct;
use super::{Branch, ClosedFormIk, IkSolution, Singularity};
use crate::math::{atan2, rotation_about, rotation_about_cos_sin};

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
            // R1ᵀ R e, for joint 6 (see `last_joint_from_image`).
            let e1 = r1.inverse() * (g.rotation * self.reference_perp);
            for (i5, &q5) in q5s.iter().take(count5).enumerate() {
                if !self.admissible(4, q5, prune) {
                    continue;
                }
                let r5 = rotation_about(u5, q5);
                let v5 = r5 * u6;
                // θ = q2 + s3 q3 + s4 q4 turns R5 u6 onto k about axis 2; free when both lie
                // along axis 2 (axis 6 parallel to axes 2–4: the wrist singularity).
                let (theta, r234, wrist_singular) = match rotation_angle_cos_sin(u2, &v5, &k, 1e-10)
                {
                    Some((t, cos, sin)) => (t, rotation_about_cos_sin(u2, cos, sin), false),
                    None => {
                        let t = seed.map_or(0.0, |s| s[1] + s3 * s[2] + s4 * s[3]);
                        (t, rotation_about(u2, t), true)
                    }
                };
                // R6 e = (R1 R234 R5)ᵀ R e.
                let q6 = self.last_joint_from_image(&(r5.inverse() * (r234.inverse() * e1)));
                let planar = self.parallel_triple(1, &y1, (theta, &r234), c, 1e-10, prune);
                for (&[q2, q3, q4], &i3) in planar.q[..planar.count].iter().zip(&planar.root) {
                    out[n] = IkSolution {
                        q: [q1, q2, q3, q4, q5, q6],
                        branch: Branch {
                            shoulder: i1 as u8,
                            elbow: i3,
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
    /// The root (elbow branch, 0 or 1) of each solution: a root pruned by the limits leaves
    /// the other's index unchanged.
    pub root: [u8; 2],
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
    /// `theta` (given with its rotation about axis `first`): the first two place the third
    /// axis' point as a planar two-link arm ([`ClosedFormIk::planar_two_link`]), the third
    /// takes the rest of the sum.
    pub(super) fn parallel_triple(
        &self,
        first: usize,
        target: &Vector3<f64>,
        (theta, r_theta): (f64, &Rotation3<f64>),
        x: &Vector3<f64>,
        slack: f64,
        prune: bool,
    ) -> Planar {
        let c = first + 2;
        let point = &self.screws.point[c];
        // Where the first two joints must put the point of the third axis.
        let y = target - r_theta * (x - point);
        let mut out = self.planar_two_link(&y, slack, prune);
        let [sb, sc] = self.parallel_signs(first);
        for q in &mut out.q[..out.count] {
            q[2] = sc * (theta - q[0] - sb * q[1]);
        }
        out
    }

    /// The two parallel joints of the family's planar arm ([`PlanarLinks`]: joints 2, 3 or
    /// 1, 2 in solving order) that carry the links' point to `target`, in the plane
    /// perpendicular to the axes: the second joint from the law of cosines (subproblem 3,
    /// reachable within the relative `slack`), the first by one rotation (subproblem 1). Each
    /// solution's third angle is left zero.
    pub(super) fn planar_two_link(&self, target: &Vector3<f64>, slack: f64, prune: bool) -> Planar {
        let mut out = Planar::default();
        let Some(links) = &self.planar else {
            return out;
        };
        let (a, b) = (links.first, links.first + 1);
        let (n1, n2, sb) = (links.n1, links.n2, links.sb);
        let reach = target - self.screws.point[a];
        let (dx, dy) = (reach.dot(&links.e1), reach.dot(&links.e2));
        let cos_psi = (dx * dx + dy * dy - n1 * n1 - n2 * n2) / (2.0 * n1 * n2);
        if !cos_psi.is_finite() || cos_psi.abs() > 1.0 + slack {
            return out;
        }
        let cos_psi = cos_psi.clamp(-1.0, 1.0);
        let psi = cos_psi.acos();
        let sin_psi = ((1.0 - cos_psi) * (1.0 + cos_psi)).sqrt();
        // Stretched (ψ = 0) or folded (ψ = π): the two roots coincide.
        let count = if psi.min(std::f64::consts::PI - psi) < 0.5e-7 {
            1
        } else {
            2
        };
        out.singular = count == 1;
        let eps = 1e-12 * self.screws.scale;
        // Roots in the order of the elbow branches (joint b turns by sb times the planar
        // angle).
        for (root, sign) in [-sb, sb].into_iter().take(count).enumerate() {
            let qb = sb * (sign * psi - links.beta);
            if !self.admissible(b, qb, prune) {
                continue;
            }
            let (mx, my) = (n1 + n2 * cos_psi, n2 * sign * sin_psi);
            if mx * mx + my * my < eps * eps || dx * dx + dy * dy < eps * eps {
                continue;
            }
            let qa = atan2(mx * dy - my * dx, mx * dx + my * dy);
            out.q[out.count] = [qa, qb, 0.0];
            out.root[out.count] = root as u8;
            out.count += 1;
        }
        out
    }
}

/// The planar two-link arm of two consecutive parallel joints (`first`, `first + 1`, solving
/// order) carrying a fixed point `x`, read off the zero configuration once: the plane's basis
/// has the first link (axis `first` to axis `first + 1`) as its first vector, so the reached
/// point needs no trigonometry: with ψ the angle between the links, it is
/// `L1 (1 + (|L2| / |L1|) (cos ψ, sin ψ))`.
#[derive(Debug, Clone, Copy)]
pub(super) struct PlanarLinks {
    first: usize,
    e1: Vector3<f64>,
    e2: Vector3<f64>,
    /// Lengths of the two links in the plane.
    n1: f64,
    n2: f64,
    /// The angle of the second link from the first at the zero configuration.
    beta: f64,
    /// Whether the second axis points along the first (+1) or against it (−1).
    sb: f64,
}

impl PlanarLinks {
    /// The links of joints `first`, `first + 1` of `screws` carrying `x`.
    pub(super) fn new(screws: &Screws, first: usize, x: &Vector3<f64>) -> Self {
        let (a, b) = (first, first + 1);
        let u = &screws.axis[a];
        let link1 = perp(u, &(screws.point[b] - screws.point[a]));
        let n1 = link1.norm();
        let e1 = link1 / n1;
        let e2 = u.cross(&e1);
        let link2 = x - screws.point[b];
        let (l2x, l2y) = (link2.dot(&e1), link2.dot(&e2));
        Self {
            first,
            e1,
            e2,
            n1,
            n2: l2x.hypot(l2y),
            beta: atan2(l2y, l2x),
            sb: screws.axis[b].dot(u).signum(),
        }
    }
}
