//! Spherical-wrist arms whose axes 2 and 3 are skew: the wrist centre by subproblem 5 (after
//! IK-Geo's `IK_spherical`), up to four arm solutions from a quartic.

use nalgebra::Vector3;

use super::super::subproblems::three_rotations;
use super::spherical::Arm;
use super::ClosedFormIk;

impl ClosedFormIk {
    /// Joints 1–3 placing the wrist centre at `w`: `M1⁻¹(w) = M2 M3 (c)`, which with the origin
    /// at the point of axis 2 reads `(p1 − o) + Rot(−u1, q1)(w − p1) = Rot(u2, q2)((p3 − o) +
    /// Rot(u3, q3)(c − p3))`: subproblem 5.
    pub(super) fn arms_general(
        &self,
        w: &Vector3<f64>,
        seed: Option<&[f64; 6]>,
        prune: bool,
        arms: &mut [Arm; 4],
    ) -> usize {
        let [u1, u2, u3, ..] = &self.screws.axis;
        let [p1, o, p3, ..] = &self.screws.point;
        let free = [
            seed.map_or(0.0, |s| s[0]),
            seed.map_or(0.0, |s| s[1]),
            seed.map_or(0.0, |s| s[2]),
        ];
        let Some(sols) = three_rotations(
            &(p1 - o),
            &(w - p1),
            &(p3 - o),
            &(self.centre - p3),
            &-u1,
            u2,
            u3,
            free,
        ) else {
            return 0;
        };
        let mut n = 0;
        for (i, q) in sols.triples[..sols.count].iter().enumerate() {
            if (0..3).any(|k| !self.admissible(k, q[k], prune)) {
                continue;
            }
            arms[n] = Arm {
                q: *q,
                first: i as u8,
                second: 0,
                first_singular: sols.free || sols.double[i],
                second_singular: sols.second_free[i],
            };
            n += 1;
        }
        n
    }
}
