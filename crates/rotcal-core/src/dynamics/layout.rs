//! Two ways to lay samples out in SIMD lanes, behind one trait that the packed spatial algebra
//! ([`super::packed`]) and the world-frame kernels are written over: [`Layout`].
//!
//! - [`OneSample`]: one sample; a 3-vector takes the lanes of one [`V4`] (x, y, z; the fourth
//!   lane is never read into the first three), a scalar is an `f64`.
//! - [`FourSamples`]: four samples side by side; a 3-vector is three [`V4`]s (the x, y and z of
//!   the four samples), a scalar one `V4`.
//!
//! Each operation computes every component of every sample by the same IEEE operations in both
//! layouts, fused by the same [`Lanes`] where they are fused and summed in the same order. A
//! kernel written once over `Layout` therefore gives each sample of a `FourSamples` pass the
//! bits it gives that sample alone in `OneSample`. What a batch saves are the lane shuffles of
//! `OneSample` (broadcasts, the rotations of a cross product, horizontal sums), which become
//! register picks in `FourSamples`, and the unused fourth lane.

use crate::simd::{Lanes, V4};

/// The operations of the packed spatial algebra on one layout of samples (see the module
/// documentation). `a · b + c` and `c − a · b` round as the [`Lanes`] behind the layout do.
/// A scalar "ready to scale vectors" is a [`V4`] in both layouts: the one sample's value in
/// every lane, or the four samples' values.
pub(crate) trait Layout: Copy {
    /// Samples per value.
    const WIDTH: usize;
    /// A 3-vector per sample.
    type V: Copy + Default;
    /// A scalar per sample.
    type S: Copy + Default;
    /// The lanes that run the operations.
    type Lanes: Lanes;

    /// The lanes of this layout.
    fn lanes(self) -> Self::Lanes;

    /// `a + b`.
    fn add(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a − b`.
    fn sub(self, a: Self::V, b: Self::V) -> Self::V;
    /// The cross product `a × b`.
    fn cross(self, a: Self::V, b: Self::V) -> Self::V;
    /// `(p₀ + p₂) + p₁` of the products `p = a · b`.
    fn dot(self, a: Self::V, b: Self::V) -> Self::S;
    /// `(p₀ + p₂) + p₁` of `p = a · b + c · d` (a 6-D pairing).
    fn dot6(self, a: Self::V, b: Self::V, c: Self::V, d: Self::V) -> Self::S;
    /// Component `K` (< 3) of `a`, ready to scale vectors.
    fn component<const K: usize>(self, a: Self::V) -> V4;
    /// `a · b`.
    fn mul_b(self, a: Self::V, b: V4) -> Self::V;
    /// `a · b + c`.
    fn madd_b(self, a: Self::V, b: V4, c: Self::V) -> Self::V;
    /// `c − a · b`.
    fn nmadd_b(self, a: Self::V, b: V4, c: Self::V) -> Self::V;
    /// `(a[IMM & 3], a[(IMM >> 2) & 3], a[(IMM >> 4) & 3])`, each index below 3.
    fn pick<const IMM: i32>(self, a: Self::V) -> Self::V;
    /// `a · k` with the same `k` for every sample.
    fn mul_const(self, a: Self::V, k: [f64; 3]) -> Self::V;
    /// `(x, y, z)` for every sample.
    fn vector(self, x: f64, y: f64, z: f64) -> Self::V;
    /// `a` with `s` added to component `K` (< 3).
    fn add_to<const K: usize>(self, a: Self::V, s: Self::S) -> Self::V;
    /// `s`, ready to scale vectors.
    fn splat(self, s: Self::S) -> V4;
    /// `c` for every sample, ready to scale vectors.
    #[inline(always)]
    fn constant(self, c: f64) -> V4 {
        self.lanes().splat(c)
    }
    /// The scalar of `b`.
    fn first(self, b: V4) -> Self::S;
    /// `a + b`.
    #[inline(always)]
    fn add_b(self, a: V4, b: V4) -> V4 {
        self.lanes().add(a, b)
    }
    /// `a − b`.
    #[inline(always)]
    fn sub_b(self, a: V4, b: V4) -> V4 {
        self.lanes().sub(a, b)
    }
    /// `a / b`.
    #[inline(always)]
    fn div_b(self, a: V4, b: V4) -> V4 {
        self.lanes().div(a, b)
    }
    /// `c − a · b`.
    #[inline(always)]
    fn nmadd_bb(self, a: V4, b: V4, c: V4) -> V4 {
        self.lanes().nmadd(a, b, c)
    }
    /// `a − b`.
    fn sub_s(self, a: Self::S, b: Self::S) -> Self::S;
    /// `a · b`.
    fn mul_s(self, a: Self::S, b: Self::S) -> Self::S;
    /// Sample `l` of `s`.
    fn lane(s: Self::S, l: usize) -> f64;
}

/// One sample, x, y, z in the lanes of a [`V4`], run by the lanes `L`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct OneSample<L>(pub L);

/// Four samples side by side, run by the lanes `L`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FourSamples<L>(pub L);

/// A 3-vector of four samples: the x, y and z of each.
pub(crate) type V4x3 = [V4; 3];

impl<L: Lanes> Layout for OneSample<L> {
    const WIDTH: usize = 1;
    type V = V4;
    type S = f64;
    type Lanes = L;

    #[inline(always)]
    fn lanes(self) -> L {
        self.0
    }

    #[inline(always)]
    fn add(self, a: V4, b: V4) -> V4 {
        self.0.add(a, b)
    }
    #[inline(always)]
    fn sub(self, a: V4, b: V4) -> V4 {
        self.0.sub(a, b)
    }
    #[inline(always)]
    fn cross(self, a: V4, b: V4) -> V4 {
        let ln = self.0;
        ln.nmadd(ln.zxy(a), ln.yzx(b), ln.mul(ln.yzx(a), ln.zxy(b)))
    }
    #[inline(always)]
    fn dot(self, a: V4, b: V4) -> f64 {
        self.0.sum(self.0.mul(a, b))
    }
    #[inline(always)]
    fn dot6(self, a: V4, b: V4, c: V4, d: V4) -> f64 {
        let ln = self.0;
        ln.sum(ln.madd(a, b, ln.mul(c, d)))
    }
    #[inline(always)]
    fn component<const K: usize>(self, a: V4) -> V4 {
        self.0.broadcast::<K>(a)
    }
    #[inline(always)]
    fn mul_b(self, a: V4, b: V4) -> V4 {
        self.0.mul(a, b)
    }
    #[inline(always)]
    fn madd_b(self, a: V4, b: V4, c: V4) -> V4 {
        self.0.madd(a, b, c)
    }
    #[inline(always)]
    fn nmadd_b(self, a: V4, b: V4, c: V4) -> V4 {
        self.0.nmadd(a, b, c)
    }
    #[inline(always)]
    fn pick<const IMM: i32>(self, a: V4) -> V4 {
        const {
            assert!(IMM & 3 < 3 && (IMM >> 2) & 3 < 3 && (IMM >> 4) & 3 < 3);
        }
        self.0.permute::<IMM>(a)
    }
    #[inline(always)]
    fn mul_const(self, a: V4, k: [f64; 3]) -> V4 {
        self.0.mul(a, V4([k[0], k[1], k[2], 0.0]))
    }
    #[inline(always)]
    fn vector(self, x: f64, y: f64, z: f64) -> V4 {
        V4([x, y, z, 0.0])
    }
    #[inline(always)]
    fn add_to<const K: usize>(self, mut a: V4, s: f64) -> V4 {
        a.0[K] += s;
        a
    }
    #[inline(always)]
    fn splat(self, s: f64) -> V4 {
        self.0.splat(s)
    }
    #[inline(always)]
    fn first(self, b: V4) -> f64 {
        b.0[0]
    }
    #[inline(always)]
    fn sub_s(self, a: f64, b: f64) -> f64 {
        a - b
    }
    #[inline(always)]
    fn mul_s(self, a: f64, b: f64) -> f64 {
        a * b
    }
    #[inline(always)]
    fn lane(s: f64, _l: usize) -> f64 {
        s
    }
}

impl<L: Lanes> Layout for FourSamples<L> {
    const WIDTH: usize = 4;
    type V = V4x3;
    type S = V4;
    type Lanes = L;

    #[inline(always)]
    fn lanes(self) -> L {
        self.0
    }

    #[inline(always)]
    fn add(self, a: V4x3, b: V4x3) -> V4x3 {
        let ln = self.0;
        [ln.add(a[0], b[0]), ln.add(a[1], b[1]), ln.add(a[2], b[2])]
    }
    #[inline(always)]
    fn sub(self, a: V4x3, b: V4x3) -> V4x3 {
        let ln = self.0;
        [ln.sub(a[0], b[0]), ln.sub(a[1], b[1]), ln.sub(a[2], b[2])]
    }
    #[inline(always)]
    fn cross(self, a: V4x3, b: V4x3) -> V4x3 {
        // OneSample's nmadd(zxy(a), yzx(b), yzx(a) · zxy(b)), component by component.
        let ln = self.0;
        [
            ln.nmadd(a[2], b[1], ln.mul(a[1], b[2])),
            ln.nmadd(a[0], b[2], ln.mul(a[2], b[0])),
            ln.nmadd(a[1], b[0], ln.mul(a[0], b[1])),
        ]
    }
    #[inline(always)]
    fn dot(self, a: V4x3, b: V4x3) -> V4 {
        let ln = self.0;
        let p = [ln.mul(a[0], b[0]), ln.mul(a[1], b[1]), ln.mul(a[2], b[2])];
        ln.add(ln.add(p[0], p[2]), p[1])
    }
    #[inline(always)]
    fn dot6(self, a: V4x3, b: V4x3, c: V4x3, d: V4x3) -> V4 {
        let ln = self.0;
        let p = [
            ln.madd(a[0], b[0], ln.mul(c[0], d[0])),
            ln.madd(a[1], b[1], ln.mul(c[1], d[1])),
            ln.madd(a[2], b[2], ln.mul(c[2], d[2])),
        ];
        ln.add(ln.add(p[0], p[2]), p[1])
    }
    #[inline(always)]
    fn component<const K: usize>(self, a: V4x3) -> V4 {
        a[K]
    }
    #[inline(always)]
    fn mul_b(self, a: V4x3, b: V4) -> V4x3 {
        let ln = self.0;
        [ln.mul(a[0], b), ln.mul(a[1], b), ln.mul(a[2], b)]
    }
    #[inline(always)]
    fn madd_b(self, a: V4x3, b: V4, c: V4x3) -> V4x3 {
        let ln = self.0;
        [
            ln.madd(a[0], b, c[0]),
            ln.madd(a[1], b, c[1]),
            ln.madd(a[2], b, c[2]),
        ]
    }
    #[inline(always)]
    fn nmadd_b(self, a: V4x3, b: V4, c: V4x3) -> V4x3 {
        let ln = self.0;
        [
            ln.nmadd(a[0], b, c[0]),
            ln.nmadd(a[1], b, c[1]),
            ln.nmadd(a[2], b, c[2]),
        ]
    }
    #[inline(always)]
    fn pick<const IMM: i32>(self, a: V4x3) -> V4x3 {
        const {
            assert!(IMM & 3 < 3 && (IMM >> 2) & 3 < 3 && (IMM >> 4) & 3 < 3);
        }
        let i = IMM as usize;
        [a[i & 3], a[(i >> 2) & 3], a[(i >> 4) & 3]]
    }
    #[inline(always)]
    fn mul_const(self, a: V4x3, k: [f64; 3]) -> V4x3 {
        let ln = self.0;
        [
            ln.mul(a[0], ln.splat(k[0])),
            ln.mul(a[1], ln.splat(k[1])),
            ln.mul(a[2], ln.splat(k[2])),
        ]
    }
    #[inline(always)]
    fn vector(self, x: f64, y: f64, z: f64) -> V4x3 {
        let ln = self.0;
        [ln.splat(x), ln.splat(y), ln.splat(z)]
    }
    #[inline(always)]
    fn add_to<const K: usize>(self, mut a: V4x3, s: V4) -> V4x3 {
        a[K] = self.0.add(a[K], s);
        a
    }
    #[inline(always)]
    fn splat(self, s: V4) -> V4 {
        s
    }
    #[inline(always)]
    fn first(self, b: V4) -> V4 {
        b
    }
    #[inline(always)]
    fn sub_s(self, a: V4, b: V4) -> V4 {
        self.0.sub(a, b)
    }
    #[inline(always)]
    fn mul_s(self, a: V4, b: V4) -> V4 {
        self.0.mul(a, b)
    }
    #[inline(always)]
    fn lane(s: V4, l: usize) -> f64 {
        s.0[l]
    }
}
