//! Paden–Kahan subproblems for rotations about axes through given points.
//!
//! All axes are unit vectors; "rotate x about (u, p) by θ" means `p + Rot(u, θ)(x - p)`.

mod trig;

use nalgebra::{Matrix2, Vector2, Vector3};

use crate::math::atan2;
pub(crate) use trig::{TrigQuadratic, TrigRoots};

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
    let (sin, cos) = scaled_sin_cos(u, x, y, eps)?;
    Some(atan2(sin, cos))
}

/// [`rotation_angle`] with the angle's cosine and sine, read off the same two vectors: a
/// caller that builds the rotation needs no `sin_cos` of the angle.
#[inline]
pub(crate) fn rotation_angle_cos_sin(
    u: &Vector3<f64>,
    x: &Vector3<f64>,
    y: &Vector3<f64>,
    eps: f64,
) -> Option<(f64, f64, f64)> {
    let (sin, cos) = scaled_sin_cos(u, x, y, eps)?;
    let norm = (sin * sin + cos * cos).sqrt();
    Some((atan2(sin, cos), cos / norm, sin / norm))
}

/// The sine and cosine of [`rotation_angle`] times the product of the two perpendicular
/// components' lengths, or `None` when either component vanishes.
#[inline]
fn scaled_sin_cos(
    u: &Vector3<f64>,
    x: &Vector3<f64>,
    y: &Vector3<f64>,
    eps: f64,
) -> Option<(f64, f64)> {
    let xp = perp(u, x);
    let yp = perp(u, y);
    if xp.norm_squared() < eps * eps || yp.norm_squared() < eps * eps {
        return None;
    }
    Some((u.dot(&xp.cross(&yp)), xp.dot(&yp)))
}

/// Solutions θ of `a cos θ + b sin θ = c`: `None` if there is none (beyond `tol`), else the two
/// (possibly equal) roots.
#[inline]
pub(crate) fn cos_sin_equation(a: f64, b: f64, c: f64, tol: f64) -> Option<[f64; 2]> {
    // Not `hypot`: the coefficients are lengths of a robot's scale, and the library call is
    // slow.
    let r = (a * a + b * b).sqrt();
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

/// Solutions of two linear equations in the cosines and sines of two angles,
/// `ma (cos θ1, sin θ1) + mb (cos θ2, sin θ2) = rhs` (the core of subproblems 5 and 6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AnglePairs {
    /// `(θ1, θ2)` of each solution: the first `count` entries.
    pub pairs: [[f64; 2]; 4],
    /// Number of solutions (at most four).
    pub count: usize,
    /// The equations leave one angle free (a one-parameter family): it took the given value.
    pub free: bool,
    /// For each solution, whether it is a (nearly) double root: two solutions merge there and
    /// rounding determines it only to about `√ε`.
    pub double: [bool; 4],
}

/// Largest deviation of `|x2|² − 1` over all θ1 for which [`two_angle_linear`] takes θ1 as
/// free (a one-parameter family of solutions, e.g. a point on the first axis).
const FREE_BELOW: f64 = 1e-10;

/// A 2 x 2 block's invertibility relative to its size (1 for a rotation, 0 when singular).
#[inline]
fn conditioning(m: &Matrix2<f64>) -> f64 {
    let n2 = m.norm_squared();
    if n2 == 0.0 {
        0.0
    } else {
        2.0 * m.determinant().abs() / n2
    }
}

/// Solves `ma x1 + mb x2 = rhs` with `x1 = (cos θ1, sin θ1)`, `x2 = (cos θ2, sin θ2)`: the
/// better-conditioned block is eliminated, `x2 = mb⁻¹ (rhs − ma x1)`, and `|x2| = 1` is a
/// trigonometric polynomial of degree two in θ1 (up to four real roots). Two solutions that
/// (nearly) share θ1 make a double root of it, determined only to about `√ε`; if there is
/// one, the other elimination is tried as well (the solutions may differ well in θ2) and
/// the one with more solutions, then fewer double roots, kept. When the polynomial vanishes
/// identically the kept angle is free and takes `free_first` (or `free_second`). Needs one
/// block invertible; `None` if neither is (no isolated solutions to report).
pub(crate) fn two_angle_linear(
    ma: &Matrix2<f64>,
    mb: &Matrix2<f64>,
    rhs: &Vector2<f64>,
    free_first: f64,
    free_second: f64,
) -> Option<AnglePairs> {
    let (ka, kb) = (conditioning(ma), conditioning(mb));
    if ka.max(kb) < 1e-12 {
        return None;
    }
    let swap = ka > kb;
    let first = eliminate(ma, mb, rhs, swap, free_first, free_second)?;
    let doubles = |s: &AnglePairs| s.double[..s.count].iter().filter(|&&d| d).count();
    if doubles(&first) == 0 || ka.min(kb) < 1e-6 {
        return Some(first);
    }
    match eliminate(ma, mb, rhs, !swap, free_first, free_second) {
        Some(other)
            if other.count > first.count
                || (other.count == first.count && doubles(&other) < doubles(&first)) =>
        {
            Some(other)
        }
        _ => Some(first),
    }
}

/// [`two_angle_linear`] eliminating the second angle, or with `swap` the first.
fn eliminate(
    ma: &Matrix2<f64>,
    mb: &Matrix2<f64>,
    rhs: &Vector2<f64>,
    swap: bool,
    free_first: f64,
    free_second: f64,
) -> Option<AnglePairs> {
    let (keep, elim, free) = if swap {
        (mb, ma, free_second)
    } else {
        (ma, mb, free_first)
    };
    let inv = elim.try_inverse()?;
    let p = inv * rhs;
    let q = inv * keep;
    // |p − q x|² − 1 with x = (cos θ, sin θ).
    let s = q.transpose() * q;
    let lin = q.transpose() * p * -2.0;
    let f = TrigQuadratic {
        a0: p.norm_squared() - 1.0 + 0.5 * (s[(0, 0)] + s[(1, 1)]),
        a1: lin.x,
        b1: lin.y,
        a2: 0.5 * (s[(0, 0)] - s[(1, 1)]),
        b2: s[(0, 1)],
    };
    let mut out = AnglePairs {
        pairs: [[0.0; 2]; 4],
        count: 0,
        free: false,
        double: [false; 4],
    };
    // |x2|² − 1 within this everywhere: every θ1 solves the equations to rounding.
    let (roots, count) = match f.roots(FREE_BELOW) {
        TrigRoots::Isolated {
            roots,
            count,
            double,
        } => {
            out.double = double;
            (roots, count)
        }
        TrigRoots::Every => {
            out.free = true;
            ([free, 0.0, 0.0, 0.0], 1)
        }
    };
    for &theta in &roots[..count] {
        let (sn, cs) = crate::math::sin_cos(theta);
        let x = p - q * Vector2::new(cs, sn);
        let other = atan2(x.y, x.x);
        out.pairs[out.count] = if swap { [other, theta] } else { [theta, other] };
        out.count += 1;
    }
    Some(out)
}

/// The coefficients of `h · Rot(k, θ) p = constant + a cos θ + b sin θ`: `(constant, a, b)`.
#[inline]
fn projected_rotation(h: &Vector3<f64>, k: &Vector3<f64>, p: &Vector3<f64>) -> (f64, f64, f64) {
    let along = k * k.dot(p);
    (h.dot(&along), h.dot(&(p - along)), h.dot(&k.cross(p)))
}

/// Subproblem 6 (after IK-Geo): angles θ1, θ2 with
/// `h1 · Rot(k1, θ1) p1 + h2 · Rot(k2, θ2) p2 = d1` and
/// `h3 · Rot(k3, θ1) p3 + h4 · Rot(k4, θ2) p4 = d2` (unit axes `k`): up to four solutions,
/// from a quartic; see [`two_angle_linear`] for the free and degenerate cases.
#[allow(clippy::too_many_arguments)]
pub(crate) fn two_projections(
    h: [&Vector3<f64>; 4],
    k: [&Vector3<f64>; 4],
    p: [&Vector3<f64>; 4],
    d1: f64,
    d2: f64,
    free: [f64; 2],
) -> Option<AnglePairs> {
    let c: [(f64, f64, f64); 4] = std::array::from_fn(|i| projected_rotation(h[i], k[i], p[i]));
    let ma = Matrix2::new(c[0].1, c[0].2, c[2].1, c[2].2);
    let mb = Matrix2::new(c[1].1, c[1].2, c[3].1, c[3].2);
    let rhs = Vector2::new(d1 - c[0].0 - c[1].0, d2 - c[2].0 - c[3].0);
    two_angle_linear(&ma, &mb, &rhs, free[0], free[1])
}

/// Solutions of [`three_rotations`]: `(θ1, θ2, θ3)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AngleTriples {
    /// The first `count` entries.
    pub triples: [[f64; 3]; 4],
    /// Number of solutions (at most four).
    pub count: usize,
    /// θ1 (or θ3) is free and took the given value.
    pub free: bool,
    /// For each solution, whether it is a (nearly) double root (see [`AnglePairs::double`]).
    pub double: [bool; 4],
    /// For each solution, whether θ2 is free (both sides on axis `k2`) and took the given value.
    pub second_free: [bool; 4],
}

/// The circle `a + Rot(k, θ) p` as `centre + u cos θ + v sin θ`; with `o` the origin, its
/// height `k2 · (·)` and squared distance from the origin are affine in `(cos θ, sin θ)`:
/// returns `([height constant, a, b], [distance² constant, a, b])`.
#[inline]
fn circle_height_distance(
    a: &Vector3<f64>,
    k: &Vector3<f64>,
    p: &Vector3<f64>,
    k2: &Vector3<f64>,
) -> ([f64; 3], [f64; 3]) {
    let centre = a + k * k.dot(p);
    let u = p - k * k.dot(p);
    let v = k.cross(p);
    (
        [k2.dot(&centre), k2.dot(&u), k2.dot(&v)],
        [
            centre.norm_squared() + u.norm_squared(),
            2.0 * centre.dot(&u),
            2.0 * centre.dot(&v),
        ],
    )
}

/// Subproblem 5 (after IK-Geo): angles with
/// `p0 + Rot(k1, θ1) p1 = Rot(k2, θ2) (p2 + Rot(k3, θ3) p3)` (unit axes through the origin):
/// the circles of the two sides must meet the same circle about `k2` (equal height along `k2`
/// and equal distance from the origin), two linear equations in the cosines and sines of θ1
/// and θ3 (a quartic, up to four solutions); θ2 then by subproblem 1. `free` gives the values
/// of (θ1, θ2, θ3) where they are undetermined; `None` when neither side's circle constrains
/// its angle (both degenerate).
#[allow(clippy::too_many_arguments)]
pub(crate) fn three_rotations(
    p0: &Vector3<f64>,
    p1: &Vector3<f64>,
    p2: &Vector3<f64>,
    p3: &Vector3<f64>,
    k1: &Vector3<f64>,
    k2: &Vector3<f64>,
    k3: &Vector3<f64>,
    free: [f64; 3],
) -> Option<AngleTriples> {
    let (h1, r1) = circle_height_distance(p0, k1, p1, k2);
    let (h3, r3) = circle_height_distance(p2, k3, p3, k2);
    // The distance row in units of length, like the height row.
    let scale = (p0.norm() + p1.norm() + p2.norm() + p3.norm()).max(f64::MIN_POSITIVE);
    let inv = 1.0 / scale;
    let ma = Matrix2::new(h1[1], h1[2], r1[1] * inv, r1[2] * inv);
    let mb = Matrix2::new(-h3[1], -h3[2], -r3[1] * inv, -r3[2] * inv);
    let rhs = Vector2::new(h3[0] - h1[0], (r3[0] - r1[0]) * inv);
    let pairs = two_angle_linear(&ma, &mb, &rhs, free[0], free[2])?;
    let mut out = AngleTriples {
        triples: [[0.0; 3]; 4],
        count: pairs.count,
        free: pairs.free,
        double: pairs.double,
        second_free: [false; 4],
    };
    for (i, [t1, t3]) in pairs.pairs[..pairs.count].iter().copied().enumerate() {
        let left = p0 + crate::math::rotation_about(k1, t1) * p1;
        let right = p2 + crate::math::rotation_about(k3, t3) * p3;
        let t2 = match rotation_angle(k2, &right, &left, 1e-12 * scale) {
            Some(t) => t,
            None => {
                out.second_free[i] = true;
                free[1]
            }
        };
        out.triples[i] = [t1, t2, t3];
    }
    Some(out)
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

    fn random_unit(rng: &mut rand_chacha::ChaCha8Rng) -> Vector3<f64> {
        use rand::Rng;
        loop {
            let v = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let n = v.norm();
            if (0.2..1.0).contains(&n) {
                return v / n;
            }
        }
    }

    fn random_vector(rng: &mut rand_chacha::ChaCha8Rng) -> Vector3<f64> {
        use rand::Rng;
        random_unit(rng) * rng.random_range(0.05..1.0)
    }

    fn nearest(found: &[[f64; 3]], want: &[f64; 3]) -> f64 {
        found
            .iter()
            .map(|f| {
                (0..3)
                    .map(|i| crate::math::wrap_angle(f[i] - want[i]).abs())
                    .fold(0.0, f64::max)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Random instances built from a known solution: every returned solution satisfies the
    /// equation to 1e-9 and the generating angles are among them.
    #[test]
    fn subproblem_five_random_instances() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let mut counts = [0usize; 5];
        for _ in 0..20_000 {
            let [k1, k2, k3] = [0; 3].map(|_| random_unit(&mut rng));
            let [p1, p2, p3] = [0; 3].map(|_| random_vector(&mut rng));
            let t: [f64; 3] = std::array::from_fn(|_| {
                rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)
            });
            let p0 = rot(&k2, t[1]) * (p2 + rot(&k3, t[2]) * p3) - rot(&k1, t[0]) * p1;
            let sols = three_rotations(&p0, &p1, &p2, &p3, &k1, &k2, &k3, [0.0; 3]).unwrap();
            assert!(!sols.free);
            counts[sols.count] += 1;
            for [a, b, c] in &sols.triples[..sols.count] {
                let lhs = p0 + rot(&k1, *a) * p1;
                let rhs = rot(&k2, *b) * (p2 + rot(&k3, *c) * p3);
                assert!((lhs - rhs).norm() < 1e-9, "{:e}", (lhs - rhs).norm());
            }
            let d = nearest(&sols.triples[..sols.count], &t);
            assert!(d < 1e-6, "{t:?} missing ({d:e}) from {:?}", sols);
        }
        assert!(counts[4] > 0, "no instance with four solutions: {counts:?}");
    }

    #[test]
    fn subproblem_six_random_instances() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(22);
        let mut counts = [0usize; 5];
        for _ in 0..20_000 {
            let h: [Vector3<f64>; 4] = std::array::from_fn(|_| random_unit(&mut rng));
            let k: [Vector3<f64>; 4] = std::array::from_fn(|_| random_unit(&mut rng));
            let p: [Vector3<f64>; 4] = std::array::from_fn(|_| random_vector(&mut rng));
            let t: [f64; 2] = std::array::from_fn(|_| {
                rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)
            });
            let lhs = |t1: f64, t2: f64| {
                (
                    h[0].dot(&(rot(&k[0], t1) * p[0])) + h[1].dot(&(rot(&k[1], t2) * p[1])),
                    h[2].dot(&(rot(&k[2], t1) * p[2])) + h[3].dot(&(rot(&k[3], t2) * p[3])),
                )
            };
            let (d1, d2) = lhs(t[0], t[1]);
            fn r(v: &[Vector3<f64>; 4]) -> [&Vector3<f64>; 4] {
                [&v[0], &v[1], &v[2], &v[3]]
            }
            let sols = two_projections(r(&h), r(&k), r(&p), d1, d2, [0.0; 2]).unwrap();
            counts[sols.count] += 1;
            for [a, b] in &sols.pairs[..sols.count] {
                let (e1, e2) = lhs(*a, *b);
                assert!((e1 - d1).abs() < 1e-9 && (e2 - d2).abs() < 1e-9);
            }
            let found: Vec<[f64; 3]> = sols.pairs[..sols.count]
                .iter()
                .map(|[a, b]| [*a, *b, 0.0])
                .collect();
            let d = nearest(&found, &[t[0], t[1], 0.0]);
            assert!(d < 1e-6, "{t:?} missing ({d:e}) from {:?}", sols);
        }
        assert!(counts[4] > 0, "no instance with four solutions: {counts:?}");
    }
}
