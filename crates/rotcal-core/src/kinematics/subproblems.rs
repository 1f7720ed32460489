//! Paden–Kahan subproblems for rotations about axes through given points.
//!
//! All axes are unit vectors; "rotate x about (u, p) by θ" means `p + Rot(u, θ)(x - p)`.

use nalgebra::Vector3;

use crate::math::atan2;

/// The component of `x` perpendicular to the unit vector `u`.
#[inline]
pub(crate) fn perp(u: &Vector3<f64>, x: &Vector3<f64>) -> Vector3<f64> {
    x - u * u.dot(x)
}

/// Subproblem 1: the angle θ of the rotation about the unit axis `u` (through the origin)
/// that takes the direction of `x`'s component perpendicular to `u` onto that of `y`.
/// Returns `None` when either component vanishes (|·| < `eps`).
#[inline]
pub(crate) fn rotation_angle(
    u: &Vector3<f64>,
    x: &Vector3<f64>,
    y: &Vector3<f64>,
    eps: f64,
) -> Option<f64> {
    let xp = perp(u, x);
    let yp = perp(u, y);
    if xp.norm_squared() < eps * eps || yp.norm_squared() < eps * eps {
        return None;
    }
    Some(atan2(u.dot(&xp.cross(&yp)), xp.dot(&yp)))
}

/// Solutions θ of `a cos θ + b sin θ = c`: `None` if there is none (beyond `tol`), else the two
/// (possibly equal) roots.
#[inline]
pub(crate) fn cos_sin_equation(a: f64, b: f64, c: f64, tol: f64) -> Option<[f64; 2]> {
    let r = a.hypot(b);
    let phi = atan2(b, a);
    let ratio = c / r;
    if !ratio.is_finite() {
        return None;
    }
    if ratio.abs() > 1.0 + tol {
        return None;
    }
    let delta = ratio.clamp(-1.0, 1.0).acos();
    Some([phi + delta, phi - delta])
}

/// Subproblem 3: angles θ rotating the point `x` about (`u`, `p`) so that its distance to
/// `target` equals `delta`. `None` when unreachable beyond `tol` (relative).
pub(crate) fn rotate_to_distance(
    u: &Vector3<f64>,
    p: &Vector3<f64>,
    x: &Vector3<f64>,
    target: &Vector3<f64>,
    delta: f64,
    tol: f64,
) -> Option<[f64; 2]> {
    let xv = x - p;
    let yv = target - p;
    let xp = perp(u, &xv);
    let yp = perp(u, &yv);
    let axial = u.dot(&(xv - yv));
    let d2 = delta * delta - axial * axial;
    let (nx, ny) = (xp.norm(), yp.norm());
    let theta0 = atan2(u.dot(&xp.cross(&yp)), xp.dot(&yp));
    let c = (nx * nx + ny * ny - d2) / (2.0 * nx * ny);
    if !c.is_finite() || c.abs() > 1.0 + tol {
        return None;
    }
    let a = c.clamp(-1.0, 1.0).acos();
    Some([theta0 + a, theta0 - a])
}

/// Subproblem 2 for directions: intermediate vectors `z` with `Rot(w1, θ1) Rot(w2, θ2) p = q`,
/// i.e. `z = Rot(w2, θ2) p = Rot(w1, -θ1) q`. Returns the two candidates (equal when tangent),
/// or `None` when there is no solution beyond `tol`.
pub(crate) fn intersect_cones(
    w1: &Vector3<f64>,
    w2: &Vector3<f64>,
    p: &Vector3<f64>,
    q: &Vector3<f64>,
    tol: f64,
) -> Option<[Vector3<f64>; 2]> {
    let c12 = w1.dot(w2);
    let denom = c12 * c12 - 1.0;
    let a1 = w1.dot(q);
    let a2 = w2.dot(p);
    let alpha = (c12 * a2 - a1) / denom;
    let beta = (c12 * a1 - a2) / denom;
    let cross = w1.cross(w2);
    let g2 = (p.norm_squared() - alpha * alpha - beta * beta - 2.0 * alpha * beta * c12)
        / cross.norm_squared();
    if !g2.is_finite() || g2 < -tol {
        return None;
    }
    let gamma = g2.max(0.0).sqrt();
    let base = w1 * alpha + w2 * beta;
    Some([base + cross * gamma, base - cross * gamma])
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    fn rot(u: &Vector3<f64>, t: f64) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&Unit::new_normalize(*u), t)
    }

    #[test]
    fn subproblem_one_recovers_angle() {
        let u = Vector3::new(0.2, -0.5, 0.8).normalize();
        let x = Vector3::new(1.0, 0.3, -0.2);
        for t in [-3.0, -1.0, 0.0, 0.5, 2.9] {
            let y = rot(&u, t) * x;
            let got = rotation_angle(&u, &x, &y, 1e-12).unwrap();
            assert!((got - t).abs() < 1e-12, "{got} vs {t}");
        }
    }

    #[test]
    fn subproblem_two_contains_truth() {
        let w1 = Vector3::new(0.0, 0.0, 1.0);
        let w2 = Vector3::new(0.0, 1.0, 0.0);
        let p = Vector3::new(1.0, 0.0, 0.0);
        let (t1, t2) = (0.7, -1.1);
        let q = rot(&w1, t1) * rot(&w2, t2) * p;
        let zs = intersect_cones(&w1, &w2, &p, &q, 1e-12).unwrap();
        let z_true = rot(&w2, t2) * p;
        assert!(zs.iter().any(|z| (z - z_true).norm() < 1e-12));
    }

    #[test]
    fn subproblem_three_contains_truth() {
        let u = Vector3::new(0.0, 1.0, 0.0);
        let p = Vector3::new(0.1, 0.0, 0.2);
        let x = Vector3::new(0.5, 0.3, 0.0);
        let target = Vector3::new(-0.3, 0.1, 0.4);
        let t = 0.9;
        let moved = p + rot(&u, t) * (x - p);
        let delta = (moved - target).norm();
        let sols = rotate_to_distance(&u, &p, &x, &target, delta, 1e-12).unwrap();
        assert!(sols
            .iter()
            .any(|s| (crate::math::wrap_angle(s - t)).abs() < 1e-10));
    }
}
