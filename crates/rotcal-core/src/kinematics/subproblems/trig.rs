//! Real roots of trigonometric polynomials of degree two,
//! `f(θ) = a0 + a1 cos θ + b1 sin θ + a2 cos 2θ + b2 sin 2θ`: the quartic behind subproblems
//! 5 and 6.
//!
//! The tangent half-angle `t = tan((θ − φ)/2)` turns `f = 0` into a real quartic in `t`. The
//! shift `φ` is chosen so that `θ = φ + π` (where `t` is infinite) is as far from a root as eight
//! samples can tell, which keeps the leading coefficient away from zero. The quartic's real
//! roots are isolated between its critical points (the real roots of its derivative, found the
//! same way down to a line), where it is monotone, and found there by Newton steps safeguarded
//! by bisection: no root between two critical points can be missed. A critical point where the
//! quartic vanishes within rounding (a tangency: a double root, or two that merged) is kept as
//! a root. Each root is then refined by Newton's method on `f` itself; at a tangency, at the
//! extremum of `f`, when `f` vanishes there within rounding.

use crate::math::{atan2, sin_cos, wrap_angle};

/// Relative size (against its rounding scale, see [`evaluate`]) below which a polynomial's value
/// at a critical point makes it a tangency candidate; the refinement on `f` then decides.
const TANGENT_VALUE: f64 = 1e-10;

/// Residual (relative to the coefficients' size) below which a refined angle is a root.
const ROOT_RESIDUAL: f64 = 1e-12;

/// Refined roots closer than this (rad) are one root.
const SAME_ROOT: f64 = 1e-9;

/// Slope (relative to the coefficients' size) below which a root counts as (nearly) double:
/// two roots within about this distance, or a tangency. Rounding then moves the root by
/// more than `ε / DOUBLE_SLOPE`, enough to matter where the caller's next steps amplify it.
const DOUBLE_SLOPE: f64 = 1e-3;

/// `f(θ) = a0 + a1 cos θ + b1 sin θ + a2 cos 2θ + b2 sin 2θ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TrigQuadratic {
    pub a0: f64,
    pub a1: f64,
    pub b1: f64,
    pub a2: f64,
    pub b2: f64,
}

/// The real roots of a [`TrigQuadratic`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum TrigRoots {
    /// Up to four distinct roots in `[−π, π)`: the first `count` entries, and whether each
    /// is (nearly) double, so determined by rounding only to about `√ε`.
    Isolated {
        roots: [f64; 4],
        count: usize,
        double: [bool; 4],
    },
    /// `f` vanishes identically (every angle is a root).
    Every,
}

impl TrigQuadratic {
    /// The value at `theta`.
    #[inline]
    pub fn value(&self, theta: f64) -> f64 {
        self.with_derivatives(theta).0
    }

    /// The value and first and second derivatives at the angle of cosine `c` and sine `s`.
    #[inline]
    fn at(&self, c: f64, s: f64) -> (f64, f64, f64) {
        let (s2, c2) = (2.0 * s * c, c * c - s * s);
        (
            self.a0 + self.a1 * c + self.b1 * s + self.a2 * c2 + self.b2 * s2,
            -self.a1 * s + self.b1 * c - 2.0 * self.a2 * s2 + 2.0 * self.b2 * c2,
            -self.a1 * c - self.b1 * s - 4.0 * self.a2 * c2 - 4.0 * self.b2 * s2,
        )
    }

    /// The value and first and second derivatives at `theta`.
    #[inline]
    fn with_derivatives(&self, theta: f64) -> (f64, f64, f64) {
        let (s, c) = sin_cos(theta);
        self.at(c, s)
    }

    /// The size of the coefficients, for relative tolerances.
    #[inline]
    fn size(&self) -> f64 {
        self.a0.abs() + self.a1.abs() + self.b1.abs() + self.a2.abs() + self.b2.abs()
    }

    /// All real roots, each refined to rounding; see the module docs. A polynomial whose
    /// values stay within `zero` counts as identically zero.
    pub fn roots(&self, zero: f64) -> TrigRoots {
        let size = self.size();
        let none = TrigRoots::Isolated {
            roots: [0.0; 4],
            count: 0,
            double: [false; 4],
        };
        if !size.is_finite() {
            return none;
        }
        // The shift: the sample (of eight) where |f| is largest becomes t = ∞.
        let mut phi = 0.0;
        let mut best = -1.0;
        let r = std::f64::consts::FRAC_1_SQRT_2;
        let eighths = [
            (1.0, 0.0),
            (r, r),
            (0.0, 1.0),
            (-r, r),
            (-1.0, 0.0),
            (-r, -r),
            (0.0, -1.0),
            (r, -r),
        ];
        for (k, &(c, s)) in eighths.iter().enumerate() {
            let theta = k as f64 * std::f64::consts::FRAC_PI_4;
            let v = self.at(c, s).0.abs();
            if v > best {
                best = v;
                phi = theta - std::f64::consts::PI;
            }
        }
        if best <= zero {
            // Within `zero` at eight points: a trigonometric polynomial of degree two is
            // determined by five samples, so it is that small everywhere.
            return TrigRoots::Every;
        }
        // Coefficients in ψ = θ − φ.
        let (s1, c1) = sin_cos(phi);
        let (s2, c2) = sin_cos(2.0 * phi);
        let a1 = self.a1 * c1 + self.b1 * s1;
        let b1 = -self.a1 * s1 + self.b1 * c1;
        let a2 = self.a2 * c2 + self.b2 * s2;
        let b2 = -self.a2 * s2 + self.b2 * c2;
        let a0 = self.a0;
        // (1 + t²)² f = c4 t⁴ + c3 t³ + c2 t² + c1 t + c0.
        let c4 = a0 - a1 + a2;
        let quartic = [
            (a0 + a1 + a2) / c4,
            (2.0 * b1 + 4.0 * b2) / c4,
            (2.0 * a0 - 6.0 * a2) / c4,
            (2.0 * b1 - 4.0 * b2) / c4,
            1.0,
        ];
        let mut ts = [0.0; 4];
        let found = real_roots(&quartic, &mut ts);
        let mut roots = [0.0; 4];
        let mut double = [false; 4];
        let mut count = 0;
        for &t in &ts[..found] {
            let start = phi + 2.0 * atan2(t, 1.0);
            let Some(root) = self.refine(start, size) else {
                continue;
            };
            let root = wrap_angle(root);
            let flat = self.with_derivatives(root).1.abs() <= DOUBLE_SLOPE * size;
            match roots[..count]
                .iter()
                .position(|r| wrap_angle(r - root).abs() <= SAME_ROOT)
            {
                Some(same) => double[same] = true,
                None => {
                    roots[count] = root;
                    double[count] = flat;
                    count += 1;
                }
            }
        }
        TrigRoots::Isolated {
            roots,
            count,
            double,
        }
    }

    /// Newton's method on `f` from `start`; at a tangency (no root nearby but an extremum
    /// where `f` vanishes within rounding), the extremum. `None` if neither is found.
    fn refine(&self, start: f64, size: f64) -> Option<f64> {
        let tol = ROOT_RESIDUAL * size;
        let mut theta = start;
        let (mut value, mut slope, _) = self.with_derivatives(theta);
        for _ in 0..12 {
            if value == 0.0 {
                break;
            }
            let step = value / slope;
            if !step.is_finite() || step.abs() > 0.5 {
                break;
            }
            let next = theta - step;
            let (next_value, next_slope, _) = self.with_derivatives(next);
            if next_value.abs() >= value.abs() {
                break;
            }
            (theta, value, slope) = (next, next_value, next_slope);
        }
        if value.abs() <= tol {
            return Some(theta);
        }
        // A tangency: Newton's method on f' finds the extremum.
        let mut theta = start;
        for _ in 0..12 {
            let (_, d1, d2) = self.with_derivatives(theta);
            let step = d1 / d2;
            if !step.is_finite() || step.abs() > 0.5 {
                break;
            }
            theta -= step;
            if step.abs() < 1e-15 {
                break;
            }
        }
        (self.value(theta).abs() <= tol).then_some(theta)
    }
}

/// The value and derivative of `c[0] + c[1] t + … + c[n] tⁿ` at `t`, and the rounding scale
/// of the value: `Σ |c_i| max(1, |t|)^i` (the coefficients carry errors relative to the
/// largest of them, whatever the size of the terms at `t`).
#[inline]
fn evaluate(c: &[f64], t: f64) -> (f64, f64, f64) {
    let (mut p, mut dp, mut scale) = (0.0, 0.0, 0.0);
    let r = t.abs().max(1.0);
    for &ci in c.iter().rev() {
        dp = dp * t + p;
        p = p * t + ci;
        scale = scale * r + ci.abs();
    }
    (p, dp, scale)
}

/// The root in `(a, b)` of a polynomial monotone there with `p(a)`, `p(b)` of opposite signs:
/// Newton steps, each replaced by a bisection when it would leave the bracket.
fn bracketed_root(c: &[f64], a: f64, b: f64, pa: f64) -> f64 {
    // p(lo) < 0 < p(hi).
    let (mut lo, mut hi) = if pa < 0.0 { (a, b) } else { (b, a) };
    let mut x = 0.5 * (a + b);
    for _ in 0..100 {
        let (p, dp, scale) = evaluate(c, x);
        // At the rounding floor of the value, Newton's steps are noise.
        if p.abs() <= 4.0 * f64::EPSILON * scale {
            return x;
        }
        if p < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - p / dp;
        let next = if newton.is_finite() && (newton - lo) * (newton - hi) < 0.0 {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= 4.0 * f64::EPSILON * x.abs().max(f64::MIN_POSITIVE) {
            return next;
        }
        x = next;
    }
    x
}

/// The real roots, ascending, of `c[0] + c[1] t + c[2] t²` (`c[2] ≠ 0`) by the formula that
/// avoids cancellation; a negative discriminant within rounding ([`TANGENT_VALUE`] of the
/// value's scale at the vertex) gives the vertex, once.
fn quadratic_roots(c: &[f64], out: &mut [f64; 4]) -> usize {
    let (c0, c1, c2) = (c[0], c[1], c[2]);
    let disc = c1 * c1 - 4.0 * c2 * c0;
    if !disc.is_finite() {
        return 0;
    }
    if disc < 0.0 {
        let vertex = -c1 / (2.0 * c2);
        let (p, _, scale) = evaluate(c, vertex);
        if p.abs() <= TANGENT_VALUE * scale {
            out[0] = vertex;
            return 1;
        }
        return 0;
    }
    let q = -0.5 * (c1 + disc.sqrt().copysign(c1));
    if q == 0.0 {
        out[0] = 0.0;
        return 1;
    }
    let (r1, r2) = (q / c2, c0 / q);
    out[0] = r1.min(r2);
    out[1] = r1.max(r2);
    2
}

/// The real roots, ascending, of `c[0] + c[1] t + … + c[n] tⁿ` (`1 ≤ n ≤ 4`, `c[n] ≠ 0`) into
/// `out`; returns their count. Roots are isolated between the critical points (the derivative's
/// real roots, by the same method); a critical point where the polynomial vanishes within
/// [`TANGENT_VALUE`] while it keeps its sign on both sides counts once, as a tangency.
fn real_roots(c: &[f64], out: &mut [f64; 4]) -> usize {
    let n = c.len() - 1;
    let lead = c[n];
    if n == 1 {
        out[0] = -c[0] / lead;
        return usize::from(out[0].is_finite());
    }
    if n == 2 {
        return quadratic_roots(c, out);
    }
    // Cauchy's bound on the roots.
    let bound = 1.0
        + c[..n]
            .iter()
            .map(|ci| (ci / lead).abs())
            .fold(0.0, f64::max);
    if !bound.is_finite() {
        return 0;
    }
    let mut derivative = [0.0; 4];
    for (i, d) in derivative.iter_mut().enumerate().take(n) {
        *d = (i + 1) as f64 * c[i + 1];
    }
    let mut critical = [0.0; 4];
    let m = real_roots(&derivative[..n], &mut critical);
    // Interval ends: −bound, the critical points inside (−bound, bound), bound.
    let mut ends = [0.0; 6];
    let mut k = 0;
    ends[k] = -bound;
    k += 1;
    for &x in &critical[..m] {
        if x > -bound && x < bound {
            ends[k] = x;
            k += 1;
        }
    }
    ends[k] = bound;
    k += 1;
    let values: [(f64, f64); 6] = std::array::from_fn(|i| {
        if i < k {
            let (p, _, size) = evaluate(c, ends[i]);
            (p, size)
        } else {
            (0.0, 0.0)
        }
    });
    let sign_change = |i: usize| values[i].0 * values[i + 1].0 < 0.0;
    let mut count = 0;
    for i in 0..k - 1 {
        // A tangency at the critical point that starts this interval.
        if i > 0 {
            let (p, size) = values[i];
            if (p == 0.0 || p.abs() <= TANGENT_VALUE * size)
                && !sign_change(i - 1)
                && !sign_change(i)
                && count < 4
            {
                out[count] = ends[i];
                count += 1;
            }
        }
        if sign_change(i) && count < 4 {
            out[count] = bracketed_root(c, ends[i], ends[i + 1], values[i].0);
            count += 1;
        }
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The trigonometric polynomial with the given roots (up to four) and a factor: a product
    /// of `sin((θ − r)/2)`-pairs written out by sampling and a least-squares fit would hide
    /// errors, so it is built from `(cos θ − cos r)`-like factors: for roots r, s the product
    /// `sin((θ−r)/2) sin((θ−s)/2)` equals `(cos((r−s)/2) − cos(θ − (r+s)/2)) / 2`.
    fn from_roots(r: [f64; 4], gain: f64) -> TrigQuadratic {
        let pair = |a: f64, b: f64| {
            let m = 0.5 * (a + b);
            // (cos d − cos(θ − m)) / 2, d = (a − b)/2: constant, cos, sin parts.
            (0.5 * (0.5 * (a - b)).cos(), -0.5 * m.cos(), -0.5 * m.sin())
        };
        let (k0, kc, ks) = pair(r[0], r[1]);
        let (l0, lc, ls) = pair(r[2], r[3]);
        // (k0 + kc c + ks s)(l0 + lc c + ls s), with c² = (1 + cos 2θ)/2, s² = (1 − cos 2θ)/2,
        // cs = sin 2θ / 2.
        TrigQuadratic {
            a0: gain * (k0 * l0 + 0.5 * (kc * lc + ks * ls)),
            a1: gain * (k0 * lc + kc * l0),
            b1: gain * (k0 * ls + ks * l0),
            a2: gain * 0.5 * (kc * lc - ks * ls),
            b2: gain * 0.5 * (kc * ls + ks * lc),
        }
    }

    fn isolated(f: &TrigQuadratic) -> Vec<f64> {
        match f.roots(0.0) {
            TrigRoots::Isolated { roots, count, .. } => roots[..count].to_vec(),
            TrigRoots::Every => panic!("not identically zero: {f:?}"),
        }
    }

    #[test]
    fn four_random_roots_are_found() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..20_000 {
            let r: [f64; 4] = std::array::from_fn(|_| rng.random_range(-3.1..3.1));
            let f = from_roots(r, rng.random_range(0.01..100.0));
            let found = isolated(&f);
            for root in &found {
                assert!(f.value(*root).abs() <= 1e-11 * f.size(), "{f:?} {root}");
            }
            // Roots closer than the refinement's resolution may come back as one.
            for want in r {
                let d = found
                    .iter()
                    .map(|x| wrap_angle(x - want).abs())
                    .fold(f64::INFINITY, f64::min);
                assert!(d < 1e-6, "root {want} missing from {found:?} ({r:?})");
            }
        }
    }

    #[test]
    fn double_and_nearly_double_roots() {
        for gap in [0.0, 1e-12, 1e-9, 1e-7, 1e-5, 1e-3] {
            for base in [-2.0, 0.3, 3.0] {
                let r = [base, base + gap, -1.0, 1.9];
                let f = from_roots(r, 3.0);
                let found = isolated(&f);
                for want in r {
                    let d = found
                        .iter()
                        .map(|x| wrap_angle(x - want).abs())
                        .fold(f64::INFINITY, f64::min);
                    assert!(d < 1e-6, "gap {gap:e}: {want} missing from {found:?}");
                }
                if gap >= 1e-7 {
                    assert_eq!(found.len(), 4, "gap {gap:e}: {found:?}");
                }
            }
        }
    }

    #[test]
    fn polynomial_roots_by_isolation() {
        // (t − 1)(t + 2)(t − 0.5)(t − 3) = t⁴ − 2.5 t³ − 4 t² + 8.5 t − 3.
        let mut out = [0.0; 4];
        let n = real_roots(&[-3.0, 8.5, -4.0, -2.5, 1.0], &mut out);
        assert_eq!(n, 4);
        for (got, want) in out.iter().zip([-2.0, 0.5, 1.0, 3.0]) {
            assert!((got - want).abs() < 1e-14, "{out:?}");
        }
        // (t − 1)² (t² + 1): one tangency; (t² + 1)(t² + 4): none.
        let n = real_roots(&[1.0, -2.0, 2.0, -2.0, 1.0], &mut out);
        assert_eq!(n, 1);
        assert!((out[0] - 1.0).abs() < 1e-7);
        assert_eq!(real_roots(&[4.0, 0.0, 5.0, 0.0, 1.0], &mut out), 0);
    }

    #[test]
    fn fewer_roots_and_degenerate_polynomials() {
        // cos θ − 0.5: two roots; 2 + cos θ: none; cos 2θ: four; zero: every angle.
        let f = TrigQuadratic {
            a0: -0.5,
            a1: 1.0,
            b1: 0.0,
            a2: 0.0,
            b2: 0.0,
        };
        let mut got = isolated(&f);
        got.sort_by(f64::total_cmp);
        assert_eq!(got.len(), 2);
        assert!((got[1] - std::f64::consts::FRAC_PI_3).abs() < 1e-14);
        let none = TrigQuadratic { a0: 2.0, ..f };
        assert!(isolated(&none).is_empty());
        let four = TrigQuadratic {
            a0: 0.0,
            a1: 0.0,
            b1: 0.0,
            a2: 1.0,
            b2: 0.0,
        };
        assert_eq!(isolated(&four).len(), 4);
        let zero = TrigQuadratic { a2: 0.0, ..four };
        assert_eq!(zero.roots(0.0), TrigRoots::Every);
        assert_eq!(four.roots(1.5), TrigRoots::Every);
        let nan = TrigQuadratic {
            a0: f64::NAN,
            ..four
        };
        assert!(isolated(&nan).is_empty());
    }
}
