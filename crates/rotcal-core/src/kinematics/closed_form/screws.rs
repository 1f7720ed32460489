//! The zero-configuration screw axes of a six-joint chain and the structural tests that decide
//! which closed-form family it belongs to.

use nalgebra::Vector3;

use super::super::subproblems::perp;

/// Relative tolerance of the structural tests: axes count as parallel when the sine of their
/// angle is below it, and lines as meeting when they pass within `STRUCTURE_TOL · scale`.
/// Real URDFs round π/2 to 9–12 digits, which leaves 1e-12–1e-9 of noise; the solutions of a
/// robot that fits only within the tolerance are polished on the exact model.
pub(super) const STRUCTURE_TOL: f64 = 1e-7;

/// Unit axis and one point of each joint's line at the zero configuration (world frame), in
/// solving order. Joint `k` moves a point `x` to `point[k] + Rot(axis[k], q_k)(x − point[k])`,
/// and the chain's motion is the product of the six in order (product of exponentials).
#[derive(Debug, Clone, Copy)]
pub(super) struct Screws {
    pub axis: [Vector3<f64>; 6],
    pub point: [Vector3<f64>; 6],
    /// Length scale of the chain (largest distance from the first axis point), for relative
    /// distance tolerances.
    pub scale: f64,
}

impl Screws {
    /// The same chain walked from the tip: the product of the six motions inverted is the
    /// product of the reversed motions with negated axes and the same angles.
    pub fn reversed(&self) -> Self {
        Self {
            axis: std::array::from_fn(|k| -self.axis[5 - k]),
            point: std::array::from_fn(|k| self.point[5 - k]),
            scale: self.scale,
        }
    }

    /// The sine of the angle between axes `i` and `j` (0-based).
    pub fn sine(&self, i: usize, j: usize) -> f64 {
        self.axis[i].cross(&self.axis[j]).norm()
    }

    /// Whether axes `i` and `j` are parallel (or anti-parallel) within the tolerance.
    pub fn parallel(&self, i: usize, j: usize) -> bool {
        self.sine(i, j) < STRUCTURE_TOL
    }

    /// Distance of point `x` from the line of axis `k`.
    pub fn distance_to_axis(&self, k: usize, x: &Vector3<f64>) -> f64 {
        perp(&self.axis[k], &(x - self.point[k])).norm()
    }

    /// The point where non-parallel axes `i` and `j` meet, or the distance by which they miss.
    pub fn meeting_point(&self, i: usize, j: usize) -> std::result::Result<Vector3<f64>, f64> {
        let c = closest_point(&self.point[i], &self.axis[i], &self.point[j], &self.axis[j]);
        let miss = self.distance_to_axis(j, &c);
        if miss < STRUCTURE_TOL * self.scale {
            Ok(c)
        } else {
            Err(miss)
        }
    }

    /// Whether axes `i` and `j` coincide (parallel and on one line).
    pub fn coincide(&self, i: usize, j: usize) -> bool {
        self.parallel(i, j) && self.distance_to_axis(j, &self.point[i]) < STRUCTURE_TOL * self.scale
    }

    /// The largest deviation (relative) from exact structure among the given tests, used to
    /// decide whether solutions need polishing on the exact model.
    pub fn deviation_parallel(&self, pairs: &[(usize, usize)]) -> f64 {
        pairs
            .iter()
            .map(|&(i, j)| self.sine(i, j))
            .fold(0.0, f64::max)
    }

    /// Relative distance of point `x` from the axes `axes`.
    pub fn deviation_point(&self, x: &Vector3<f64>, axes: &[usize]) -> f64 {
        axes.iter()
            .map(|&k| self.distance_to_axis(k, x) / self.scale)
            .fold(0.0, f64::max)
    }
}

/// The point of line (p1, u1) closest to line (p2, u2) (lines not parallel).
pub(super) fn closest_point(
    p1: &Vector3<f64>,
    u1: &Vector3<f64>,
    p2: &Vector3<f64>,
    u2: &Vector3<f64>,
) -> Vector3<f64> {
    let r = p1 - p2;
    let b = u1.dot(u2);
    let d = u1.dot(&r);
    let e = u2.dot(&r);
    let denom = 1.0 - b * b;
    let s = (b * e - d) / denom;
    p1 + u1 * s
}
