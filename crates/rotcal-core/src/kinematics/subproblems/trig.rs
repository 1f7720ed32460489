//! Real roots of trigonometric polynomials of degree two,
//! `f(θ) = a0 + a1 cos θ + b1 sin θ + a2 cos 2θ + b2 sin 2θ`: the quartic behind subproblems
//! 5 and 6.
//!
//! The tangent half-angle `t = tan((θ − φ)/2)` turns `f = 0` into a real quartic in `t`. The
//! shift `φ` is chosen so that `θ = φ + π` (where `t` is infinite) is as far from a root as eight
//! samples can tell, which keeps the leading coefficient away from zero. The quartic's roots
//! are the eigenvalues of its companion matrix (real Schur form); each nearly real one is then
//! refined by Newton's method on `f` itself. A pair of roots that has merged into a complex
//! pair with a tiny imaginary part (a tangency, within rounding) is kept once, at the
//! extremum of `f`, when `f` vanishes there within rounding.

use nalgebra::{Matrix4, Schur};

use crate::math::{atan2, sin_cos, wrap_angle};

/// Imaginary parts (relative to `1 + |t|`) below which a companion eigenvalue is taken as a
/// real root perturbed by rounding: double roots spread by about `√ε·|t|`.
const NEARLY_REAL: f64 = 1e-4;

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
        let (s, c) = sin_cos(theta);
        let (s2, c2) = (2.0 * s * c, c * c - s * s);
        self.a0 + self.a1 * c + self.b1 * s + self.a2 * c2 + self.b2 * s2
    }

    /// The first and second derivatives at `theta`.
    #[inline]
    fn derivatives(&self, theta: f64) -> (f64, f64) {
        let (s, c) = sin_cos(theta);
        let (s2, c2) = (2.0 * s * c, c * c - s * s);
        (
            -self.a1 * s + self.b1 * c - 2.0 * self.a2 * s2 + 2.0 * self.b2 * c2,
            -self.a1 * c - self.b1 * s - 4.0 * self.a2 * c2 - 4.0 * self.b2 * s2,
        )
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
        for k in 0..8 {
            let theta = f64::from(k) * std::f64::consts::FRAC_PI_4;
            let v = self.value(theta).abs();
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
        let c = [
            (a0 + a1 + a2) / c4,
            (2.0 * b1 + 4.0 * b2) / c4,
            (2.0 * a0 - 6.0 * a2) / c4,
            (2.0 * b1 - 4.0 * b2) / c4,
        ];
        #[rustfmt::skip]
        let companion = Matrix4::new(
            0.0, 0.0, 0.0, -c[0],
            1.0, 0.0, 0.0, -c[1],
            0.0, 1.0, 0.0, -c[2],
            0.0, 0.0, 1.0, -c[3],
        );
        let Some(schur) = Schur::try_new(companion, f64::EPSILON, 200) else {
            return none;
        };
        let eigenvalues = schur.complex_eigenvalues();
        let mut roots = [0.0; 4];
        let mut double = [false; 4];
        let mut count = 0;
        for z in eigenvalues.iter() {
            if !(z.re.is_finite() && z.im.is_finite())
                || z.im.abs() > NEARLY_REAL * (1.0 + z.re.abs())
            {
                continue;
            }
            // A nearly real conjugate pair r ± i·m stands for two real roots near r ± m (or a
            // tangency at r): each eigenvalue starts Newton's method from one side.
            let start = phi + 2.0 * atan2(z.re + z.im, 1.0);
            let Some(root) = self.refine(start, size) else {
                continue;
            };
            let root = wrap_angle(root);
            let flat = self.derivatives(root).0.abs() <= DOUBLE_SLOPE * size;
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
        let mut value = self.value(theta);
        for _ in 0..12 {
            if value == 0.0 {
                break;
            }
            let (d1, _) = self.derivatives(theta);
            let step = value / d1;
            if !step.is_finite() || step.abs() > 0.5 {
                break;
            }
            let next = theta - step;
            let next_value = self.value(next);
            if next_value.abs() >= value.abs() {
                break;
            }
            theta = next;
            value = next_value;
        }
        if value.abs() <= tol {
            return Some(theta);
        }
        // A tangency: Newton's method on f' finds the extremum.
        let mut theta = start;
        for _ in 0..12 {
            let (d1, d2) = self.derivatives(theta);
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
