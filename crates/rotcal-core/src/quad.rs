//! Four samples side by side: [`Quad`] holds four `f64` (one per sample, say four robot
//! configurations) and [`Real`] is the arithmetic it shares with `f64`. A kernel written once
//! over `Real` gives every lane of a `Quad` the bits it gives one `f64`: lane by lane it runs
//! the same IEEE operations in the same order, with the multiply-adds fused exactly where the
//! kernel's [`Arith`] fuses them. Compiled inside [`crate::simd`]'s AVX2 code path, the lane
//! loops are four-wide vector instructions.
//!
//! [`Frame`] is a rigid transform over a `Real`: four poses, one per lane, in the layout the
//! lane kernels read (each entry a `Quad`).

use std::ops::{Add, Mul, Neg, Sub};

use nalgebra::{ArrayStorage, IsometryMatrix3, Matrix3, Rotation3, Vector3};

use crate::math::{apply_quadrant, sin_cos_in_range, sin_cos_kernel, sin_cos_with, Arith};

/// Samples per [`Quad`].
pub const QUAD: usize = 4;

/// A real number (`f64`) or one per lane ([`Quad`]), with the operations the kernels use.
pub(crate) trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    /// `v` in every lane.
    fn splat(v: f64) -> Self;
    /// `self · b + c`, rounded once.
    fn mul_add(self, b: Self, c: Self) -> Self;
    /// Lane `l`.
    fn lane(self, l: usize) -> f64;
    /// Lane `l` from `f(l)`.
    fn from_lanes(f: impl FnMut(usize) -> f64) -> Self;
    /// `(sin, cos)` lane by lane, by [`sin_cos_with`].
    fn sin_cos<A: Arith>(self) -> (Self, Self);
}

impl Real for f64 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        f64::mul_add(self, b, c)
    }
    #[inline(always)]
    fn lane(self, _l: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn from_lanes(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
    #[inline(always)]
    fn sin_cos<A: Arith>(self) -> (Self, Self) {
        sin_cos_with::<A>(self)
    }
}

/// Four `f64`, one per sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C, align(32))]
pub struct Quad(pub [f64; QUAD]);

macro_rules! lanewise {
    ($trait:ident, $method:ident, $op:tt) => {
        impl $trait for Quad {
            type Output = Quad;
            #[inline(always)]
            fn $method(self, o: Quad) -> Quad {
                let (a, b) = (self.0, o.0);
                Quad([a[0] $op b[0], a[1] $op b[1], a[2] $op b[2], a[3] $op b[3]])
            }
        }
    };
}

lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);

impl Neg for Quad {
    type Output = Quad;
    #[inline(always)]
    fn neg(self) -> Quad {
        let a = self.0;
        Quad([-a[0], -a[1], -a[2], -a[3]])
    }
}

impl Real for Quad {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Quad([v; QUAD])
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        // Lane by lane without a closure: closures do not inherit the caller's target features,
        // so `mul_add` in one would be the library call instead of one instruction.
        let (a, b, c) = (self.0, b.0, c.0);
        Quad([
            a[0].mul_add(b[0], c[0]),
            a[1].mul_add(b[1], c[1]),
            a[2].mul_add(b[2], c[2]),
            a[3].mul_add(b[3], c[3]),
        ])
    }
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        self.0[l]
    }
    #[inline(always)]
    fn from_lanes(mut f: impl FnMut(usize) -> f64) -> Self {
        Quad([f(0), f(1), f(2), f(3)])
    }
    #[inline(always)]
    fn sin_cos<A: Arith>(self) -> (Self, Self) {
        let x = self.0;
        if !(sin_cos_in_range(x[0])
            && sin_cos_in_range(x[1])
            && sin_cos_in_range(x[2])
            && sin_cos_in_range(x[3]))
        {
            let (s0, c0) = sin_cos_with::<A>(x[0]);
            let (s1, c1) = sin_cos_with::<A>(x[1]);
            let (s2, c2) = sin_cos_with::<A>(x[2]);
            let (s3, c3) = sin_cos_with::<A>(x[3]);
            return (Quad([s0, s1, s2, s3]), Quad([c0, c1, c2, c3]));
        }
        let (s, c, n) = sin_cos_kernel::<A, Quad>(self);
        let (s, c, n) = (s.0, c.0, n.0);
        let (s0, c0) = apply_quadrant(s[0], c[0], n[0]);
        let (s1, c1) = apply_quadrant(s[1], c[1], n[1]);
        let (s2, c2) = apply_quadrant(s[2], c[2], n[2]);
        let (s3, c3) = apply_quadrant(s[3], c[3], n[3]);
        (Quad([s0, s1, s2, s3]), Quad([c0, c1, c2, c3]))
    }
}

/// A rigid transform over a [`Real`]: rotation columns and translation (with a [`Quad`], one
/// pose per lane).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame<T> {
    /// Rotation matrix by columns.
    pub r: [[T; 3]; 3],
    /// Translation.
    pub t: [T; 3],
}

impl<T: Real> Frame<T> {
    /// The pose of lane `l`.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> IsometryMatrix3<f64> {
        // Entry by entry (an `array::map` here is not inlined and costs several times more).
        let (r, t) = (&self.r, &self.t);
        let column = |c: &[T; 3]| [c[0].lane(l), c[1].lane(l), c[2].lane(l)];
        IsometryMatrix3::from_parts(
            Vector3::new(t[0].lane(l), t[1].lane(l), t[2].lane(l)).into(),
            Rotation3::from_matrix_unchecked(Matrix3::from_data(ArrayStorage([
                column(&r[0]),
                column(&r[1]),
                column(&r[2]),
            ]))),
        )
    }

    /// `pose` in every lane.
    #[inline(always)]
    pub fn splat(pose: &IsometryMatrix3<f64>) -> Self {
        let r = pose.rotation.matrix().data.0;
        Frame {
            r: r.map(|c| c.map(T::splat)),
            t: pose.translation.vector.data.0[0].map(T::splat),
        }
    }
}

impl Frame<f64> {
    /// As a nalgebra isometry.
    #[inline(always)]
    pub fn to_isometry(self) -> IsometryMatrix3<f64> {
        IsometryMatrix3::from_parts(
            Vector3::from(self.t).into(),
            Rotation3::from_matrix_unchecked(Matrix3::from_data(ArrayStorage(self.r))),
        )
    }

    /// From a nalgebra isometry.
    #[inline(always)]
    pub fn from_isometry(pose: &IsometryMatrix3<f64>) -> Self {
        Frame {
            r: pose.rotation.matrix().data.0,
            t: pose.translation.vector.data.0[0],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Plain;

    #[test]
    fn quad_lanes_give_the_scalar_bits() {
        let xs = [0.3, -1.7, 2.9, 1e5 + 0.25];
        let (a, b, c) = (
            Quad(xs),
            Quad(xs.map(|x| x * 0.7 - 0.1)),
            Quad(xs.map(f64::cos)),
        );
        for l in 0..QUAD {
            let (x, y, z) = (a.0[l], b.0[l], c.0[l]);
            assert_eq!((a * b + c).0[l].to_bits(), (x * y + z).to_bits());
            assert_eq!(a.mul_add(b, c).0[l].to_bits(), x.mul_add(y, z).to_bits());
            assert_eq!((-(a - b)).0[l].to_bits(), (-(x - y)).to_bits());
            let (s, co) = a.sin_cos::<Plain>();
            let (s1, c1) = <f64 as Real>::sin_cos::<Plain>(x);
            assert_eq!(
                (s.0[l].to_bits(), co.0[l].to_bits()),
                (s1.to_bits(), c1.to_bits())
            );
        }
    }

    #[test]
    fn frames_convert_without_change() {
        let poses: Vec<IsometryMatrix3<f64>> = (0..QUAD)
            .map(|l| {
                IsometryMatrix3::from_parts(
                    Vector3::new(0.1 * l as f64, -0.2, 0.3).into(),
                    Rotation3::from_euler_angles(0.3 * l as f64, -1.1, 2.0),
                )
            })
            .collect();
        let one = Frame::<f64>::from_isometry(&poses[2]);
        assert_eq!(one.to_isometry(), poses[2]);
        assert_eq!(one.lane(0), poses[2]);
        assert_eq!(Frame::<Quad>::splat(&poses[3]).lane(1), poses[3]);
    }
}
