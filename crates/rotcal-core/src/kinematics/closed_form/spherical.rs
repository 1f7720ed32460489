//! Spherical-wrist arms: the first three joints place the wrist centre (one of four
//! positionings), the last three orient the tool about it.

use nalgebra::{IsometryMatrix3, Point3, Vector3};

use super::super::subproblems::{
    cos_sin_equation, intersect_cones, perp, rotate_to_distance, rotation_angle,
    rotation_angle_cos_sin,
};
use super::{Branch, ClosedFormIk, IkSolution, Positioning, Singularity};
use crate::math::{rotate_cos_sin, rotation_about, sin_cos, wrap_angle};

/// Joints 1–3 of one positioning branch.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Arm {
    pub q: [f64; 3],
    pub first: u8,
    pub second: u8,
    pub first_singular: bool,
    pub second_singular: bool,
}

/// Number of distinct roots of a two-root subproblem (one when they coincide).
#[inline]
pub(super) fn distinct(roots: &[f64; 2]) -> usize {
    if wrap_angle(roots[0] - roots[1]).abs() < 1e-7 {
        1
    } else {
        2
    }
}

impl ClosedFormIk {
    /// All solutions of a spherical-wrist arm for `g = T · M⁻¹`.
    pub(super) fn solve_spherical(
        &self,
        p: Positioning,
        g: &IsometryMatrix3<f64>,
        seed: Option<&[f64; 6]>,
        prune: bool,
        out: &mut [IkSolution; 8],
    ) -> usize {
        let w = (g * Point3::from(self.centre)).coords;
        let mut arms = [Arm::default(); 4];
        let count = match p {
            Positioning::Parallel23 => self.arms_parallel23(&w, seed, prune, &mut arms),
            Positioning::Intersecting12 => self.arms_intersecting12(&w, seed, prune, &mut arms),
            Positioning::Parallel12 => self.arms_parallel12(&w, seed, prune, &mut arms),
            Positioning::Intersecting23 => self.arms_intersecting23(&w, seed, prune, &mut arms),
            Positioning::General => self.arms_general(&w, seed, prune, &mut arms),
        };
        let [u1, u2, u3, .., u6] = &self.screws.axis;
        // The wrist's rotation R4 R5 R6 = (R1 R2 R3)ᵀ R is needed only on axis 6 and on the
        // last joint's reference vector: two vectors instead of the matrix.
        let tool = [g.rotation * u6, g.rotation * self.reference_perp];
        let mut n = 0;
        // Axes 2 ∥ 3 turn as one: R2 R3 is a single rotation about axis 2.
        let s3 = u3.dot(u2).signum();
        for arm in &arms[..count] {
            let [q1, q2, q3] = arm.q;
            let r123 = if p == Positioning::Parallel23 {
                rotation_about(u1, q1) * rotation_about(u2, q2 + s3 * q3)
            } else {
                rotation_about(u1, q1) * rotation_about(u2, q2) * rotation_about(u3, q3)
            };
            let wrist = tool.map(|v| r123.inverse() * v);
            n = self.orient_wrist(arm, &wrist, seed, out, n);
        }
        n
    }

    /// Joints 4–6 from the wrist's rotation `rw = R4 R5 R6` (up to two solutions), given as
    /// `[rw u6, rw e]` with `e` the last joint's reference vector, appended to `out` from index
    /// `n`; returns the new count.
    fn orient_wrist(
        &self,
        arm: &Arm,
        &[t, rw_e]: &[Vector3<f64>; 2],
        seed: Option<&[f64; 6]>,
        out: &mut [IkSolution; 8],
        mut n: usize,
    ) -> usize {
        let [.., u4, u5, u6] = &self.screws.axis;
        // Singular when axis 6 is aligned with axis 4 (t = R4 R5 u6 parallel to u4).
        let t_par = u4 * u4.dot(&t);
        let t_perp = t - t_par;
        let wrist_singular = t_perp.norm() < 1e-10;
        // z = R4ᵀ t = R5 u6: t turned about axis 4 by θ = −q4 onto the cone of u6 about axis 5,
        // u5 · Rot(u4, θ) t = u5 · u6 (subproblem 4). Its coefficients scale with t's distance
        // from axis 4, so the roots stay accurate close to the wrist singularity (an
        // intersection of the two cones by a square root would lose half the digits there).
        // Each root with its cosine and sine, and z = Rot(u4, θ) t by Rodrigues' formula.
        let mut zs = [(0.0, (1.0, 0.0), t); 2];
        let mut count = 1;
        let t_cross = u4.cross(&t_perp);
        if !wrist_singular {
            let Some(thetas) = cos_sin_equation(
                u5.dot(&t_perp),
                u5.dot(&t_cross),
                u5.dot(u6) - u5.dot(&t_par),
                1e-9,
            ) else {
                return n;
            };
            zs = thetas.map(|theta| {
                let (sin, cos) = sin_cos(theta);
                (theta, (cos, sin), t_par + t_perp * cos + t_cross * sin)
            });
            if (zs[0].2 - zs[1].2).norm() >= 1e-12 {
                count = 2;
            }
        }
        for (wi, &(theta, (cos4, sin4), z)) in zs.iter().take(count).enumerate() {
            if wi == 1 && self.euler_wrist {
                // R4(q4 + π) R5(−q5) R6(q6 + π) = R4 R5 R6 when u6 = ±u4 and u5 ⊥ u4: turning
                // by π about u4 reverses u5 and commutes with R6.
                let [.., q4, q5, q6] = out[n - 1].q;
                let pi = std::f64::consts::PI;
                out[n] = IkSolution {
                    q: [arm.q[0], arm.q[1], arm.q[2], q4 + pi, -q5, q6 + pi],
                    branch: Branch {
                        wrist: 1,
                        ..out[n - 1].branch
                    },
                    ..out[n - 1]
                };
                n += 1;
                continue;
            }
            // R4ᵀ as (cos, sin) of the angle −q4, and R4ᵀ t = R5 u6.
            let (q4, (cos4, sin4), z) = if wrist_singular {
                let q4 = seed.map_or(0.0, |s| s[3]);
                let (sin, cos) = sin_cos(q4);
                (q4, (cos, -sin), rotate_cos_sin(u4, cos, -sin, &t))
            } else {
                (-theta, (cos4, sin4), z)
            };
            let (q5, cos5, sin5) =
                rotation_angle_cos_sin(u5, u6, &z, 1e-12).unwrap_or((0.0, 1.0, 0.0));
            // R6 e = R5ᵀ R4ᵀ rw e.
            let image = rotate_cos_sin(u5, cos5, -sin5, &rotate_cos_sin(u4, cos4, sin4, &rw_e));
            let q6 = self.last_joint_from_image(&image);
            out[n] = IkSolution {
                q: [arm.q[0], arm.q[1], arm.q[2], q4, q5, q6],
                branch: Branch {
                    shoulder: arm.first,
                    elbow: arm.second,
                    wrist: wi as u8,
                },
                singularity: Singularity {
                    shoulder: arm.first_singular,
                    elbow: arm.second_singular,
                    wrist: wrist_singular,
                },
            };
            n += 1;
        }
        n
    }

    /// Axes 2 ∥ 3: joint 1 keeps the wrist centre in the plane of motion of joints 2 and 3,
    /// which then place it as a planar two-link arm.
    fn arms_parallel23(
        &self,
        w: &Vector3<f64>,
        seed: Option<&[f64; 6]>,
        prune: bool,
        arms: &mut [Arm; 4],
    ) -> usize {
        let u1 = &self.screws.axis[0];
        let p1 = &self.screws.point[0];
        let Some((q1s, count1, singular1)) = self.first_joint_from_plane(w, &self.centre, seed)
        else {
            return 0;
        };
        let mut n = 0;
        for (i1, &q1) in q1s.iter().take(count1).enumerate() {
            if !self.admissible(0, q1, prune) {
                continue;
            }
            let w1 = rotation_about(u1, q1).inverse() * (w - p1) + p1;
            let planar = self.planar_two_link(&w1, 1e-10, prune);
            for (&[q2, q3, _], &i3) in planar.q[..planar.count].iter().zip(&planar.root) {
                if !self.admissible(1, q2, prune) {
                    continue;
                }
                arms[n] = Arm {
                    q: [q1, q2, q3],
                    first: i1 as u8,
                    second: i3,
                    first_singular: singular1,
                    second_singular: planar.singular,
                };
                n += 1;
            }
        }
        n
    }

    /// Axes 1 and 2 meet at `o`: joint 3 from the wrist centre's distance to `o`, then joints
    /// 1 and 2 by two rotations about axes through `o`.
    fn arms_intersecting12(
        &self,
        w: &Vector3<f64>,
        seed: Option<&[f64; 6]>,
        prune: bool,
        arms: &mut [Arm; 4],
    ) -> usize {
        let [u1, u2, u3, ..] = &self.screws.axis;
        let p3 = &self.screws.point[2];
        let o = &self.point;
        let wo = w - o;
        let Some(q3s) = rotate_to_distance(u3, p3, &self.centre, o, wo.norm(), 1e-10) else {
            return 0;
        };
        let count3 = distinct(&q3s);
        let mut n = 0;
        for (i3, &q3) in q3s.iter().take(count3).enumerate() {
            if !self.admissible(2, q3, prune) {
                continue;
            }
            let xo = rotation_about(u3, q3) * (self.centre - p3) + p3 - o;
            let singular = perp(u1, &wo).norm() < 1e-9 * self.screws.scale;
            let push = |n: &mut usize, arms: &mut [Arm; 4], q1: f64, q2: f64, i1: usize| {
                if self.admissible(0, q1, prune) && self.admissible(1, q2, prune) {
                    arms[*n] = Arm {
                        q: [q1, q2, q3],
                        first: i1 as u8,
                        second: i3 as u8,
                        first_singular: singular,
                        second_singular: count3 == 1,
                    };
                    *n += 1;
                }
            };
            if singular {
                // The wrist centre is on axis 1: joint 1 is free.
                let q1 = seed.map_or(0.0, |s| s[0]);
                let target = rotation_about(u1, q1).inverse() * wo;
                let q2 = rotation_angle(u2, &xo, &target, 1e-12).unwrap_or(0.0);
                push(&mut n, arms, q1, q2, 0);
                continue;
            }
            let Some(zs) = intersect_cones(u1, u2, &xo, &wo, 1e-9 * xo.norm_squared()) else {
                continue;
            };
            let count = if (zs[0] - zs[1]).norm() < 1e-12 * self.screws.scale {
                1
            } else {
                2
            };
            for (i1, z) in zs.iter().take(count).enumerate() {
                let q2 =
                    rotation_angle(u2, &xo, z, 1e-12).unwrap_or_else(|| seed.map_or(0.0, |s| s[1]));
                let q1 = rotation_angle(u1, z, &wo, 1e-12).unwrap_or(0.0);
                push(&mut n, arms, q1, q2, i1);
            }
        }
        n
    }

    /// Axes 1 ∥ 2: joint 3 keeps the wrist centre at its height along axis 1, joint 2 from its
    /// distance to axis 1, joint 1 by one rotation.
    fn arms_parallel12(
        &self,
        w: &Vector3<f64>,
        seed: Option<&[f64; 6]>,
        prune: bool,
        arms: &mut [Arm; 4],
    ) -> usize {
        let [u1, u2, u3, ..] = &self.screws.axis;
        let [p1, p2, p3, ..] = &self.screws.point;
        let v = self.centre - p3;
        let v_par = u3 * u3.dot(&v);
        let v_perp = v - v_par;
        let a = u1.dot(&v_perp);
        let b = u1.dot(&u3.cross(&v_perp));
        let c = u1.dot(&(w - p3)) - u1.dot(&v_par);
        let Some(q3s) = super::super::subproblems::cos_sin_equation(a, b, c, 1e-10) else {
            return 0;
        };
        let count3 = distinct(&q3s);
        let delta = (w - p1).norm();
        let mut n = 0;
        for (i3, &q3) in q3s.iter().take(count3).enumerate() {
            if !self.admissible(2, q3, prune) {
                continue;
            }
            let x = rotation_about(u3, q3) * v + p3;
            let Some(q2s) = rotate_to_distance(u2, p2, &x, p1, delta, 1e-10) else {
                continue;
            };
            let count2 = distinct(&q2s);
            for (i2, &q2) in q2s.iter().take(count2).enumerate() {
                if !self.admissible(1, q2, prune) {
                    continue;
                }
                let y = rotation_about(u2, q2) * (x - p2) + p2;
                let (q1, singular) =
                    match rotation_angle(u1, &(y - p1), &(w - p1), 1e-9 * self.screws.scale) {
                        Some(q1) => (q1, false),
                        None => (seed.map_or(0.0, |s| s[0]), true),
                    };
                if !self.admissible(0, q1, prune) {
                    continue;
                }
                arms[n] = Arm {
                    q: [q1, q2, q3],
                    first: i3 as u8,
                    second: i2 as u8,
                    first_singular: singular || count3 == 1,
                    second_singular: count2 == 1,
                };
                n += 1;
            }
        }
        n
    }

    /// Axes 2 and 3 meet at `o`: joint 1 from the distance of the wrist centre to `o`, then
    /// joints 2 and 3 by two rotations about axes through `o`.
    fn arms_intersecting23(
        &self,
        w: &Vector3<f64>,
        seed: Option<&[f64; 6]>,
        prune: bool,
        arms: &mut [Arm; 4],
    ) -> usize {
        let [u1, u2, u3, ..] = &self.screws.axis;
        let p1 = &self.screws.point[0];
        let o = &self.point;
        let co = self.centre - o;
        let singular = perp(u1, &(w - p1)).norm() < 1e-9 * self.screws.scale;
        let roots = if singular {
            let s = seed.map_or(0.0, |s| s[0]);
            [s, s]
        } else {
            // rotate_to_distance turns w by θ = −q1.
            match rotate_to_distance(u1, p1, w, o, co.norm(), 1e-10) {
                Some(t) => [-t[0], -t[1]],
                None => return 0,
            }
        };
        let count1 = if singular { 1 } else { distinct(&roots) };
        let mut n = 0;
        for (i1, &q1) in roots.iter().take(count1).enumerate() {
            if !self.admissible(0, q1, prune) {
                continue;
            }
            let yo = rotation_about(u1, q1).inverse() * (w - p1) + p1 - o;
            let Some(zs) = intersect_cones(u2, u3, &co, &yo, 1e-9 * co.norm_squared()) else {
                continue;
            };
            let count = if (zs[0] - zs[1]).norm() < 1e-12 * self.screws.scale {
                1
            } else {
                2
            };
            for (i2, z) in zs.iter().take(count).enumerate() {
                let q3 =
                    rotation_angle(u3, &co, z, 1e-12).unwrap_or_else(|| seed.map_or(0.0, |s| s[2]));
                let q2 =
                    rotation_angle(u2, z, &yo, 1e-12).unwrap_or_else(|| seed.map_or(0.0, |s| s[1]));
                if !self.admissible(1, q2, prune) || !self.admissible(2, q3, prune) {
                    continue;
                }
                arms[n] = Arm {
                    q: [q1, q2, q3],
                    first: i1 as u8,
                    second: i2 as u8,
                    first_singular: singular || count1 == 1,
                    second_singular: count == 1,
                };
                n += 1;
            }
        }
        n
    }
}
