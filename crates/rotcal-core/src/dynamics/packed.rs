//! Spatial algebra in padded SIMD lanes for the articulated-body algorithm.
//!
//! A 3-vector takes four lanes ([`V4`], the fourth always zero), so that every vector
//! operation is one instruction, and the articulated inertia is a full 6 x 6 matrix stored by
//! columns ([`Inertia6`]), so that applying it, subtracting a rank-one term and summing it into
//! the parent are all whole-column multiply-adds. The lane operations come from a [`Lanes`]
//! implementation: [`Portable`] (plain Rust, every target) or, on x86-64, [`Avx2`] (AVX2 and
//! FMA intrinsics, one rounding per multiply-add), which the compiler does not reliably find on
//! its own for this code.
//!
//! Conventions as in [`super::spatial`]: linear part first, quantities about the frame origin.
//! Every helper is `#[inline(always)]` and closure-free, so that it is compiled inside the
//! caller's target features.

use nalgebra::{IsometryMatrix3, Matrix3, Vector3};

use super::spatial::RigidInertia;

/// A 3-vector in four lanes; the fourth lane is zero.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C, align(32))]
pub(crate) struct V4(pub [f64; 4]);

/// The lane-wise operations on [`V4`] that the packed algebra is built from.
pub(crate) trait Lanes {
    /// `a + b`.
    fn add(a: V4, b: V4) -> V4;
    /// `a − b`.
    fn sub(a: V4, b: V4) -> V4;
    /// `a · b`.
    fn mul(a: V4, b: V4) -> V4;
    /// `a · b + c`.
    fn madd(a: V4, b: V4, c: V4) -> V4;
    /// `c − a · b`.
    fn nmadd(a: V4, b: V4, c: V4) -> V4;
    /// Every lane `s`.
    fn splat(s: f64) -> V4;
    /// Every lane the `K`-th lane of `a` (`K` < 3).
    fn broadcast<const K: usize>(a: V4) -> V4;
    /// `(a[I₀], a[I₁], a[I₂], a[I₃])` for the lane indices packed two bits each in `IMM`
    /// (lowest bits first, as `vpermpd` takes them).
    fn permute<const IMM: i32>(a: V4) -> V4;
    /// `(a₁, a₂, a₀, a₃)`.
    fn yzx(a: V4) -> V4;
    /// `(a₂, a₀, a₁, a₃)`.
    fn zxy(a: V4) -> V4;
    /// `a / b`.
    fn div(a: V4, b: V4) -> V4;
    /// The sum of the four lanes.
    fn sum(a: V4) -> f64;
    /// The sum of the four lanes, in every lane.
    fn sum_splat(a: V4) -> V4;
}

/// Plain Rust lanes: what the compiler makes of them depends on the target (two SSE2 halves on
/// baseline x86-64, NEON pairs with fused multiply-adds on AArch64).
pub(crate) struct Portable;

impl Lanes for Portable {
    #[inline(always)]
    fn add(a: V4, b: V4) -> V4 {
        let (a, b) = (a.0, b.0);
        V4([a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]])
    }
    #[inline(always)]
    fn sub(a: V4, b: V4) -> V4 {
        let (a, b) = (a.0, b.0);
        V4([a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]])
    }
    #[inline(always)]
    fn mul(a: V4, b: V4) -> V4 {
        let (a, b) = (a.0, b.0);
        V4([a[0] * b[0], a[1] * b[1], a[2] * b[2], a[3] * b[3]])
    }
    #[inline(always)]
    fn madd(a: V4, b: V4, c: V4) -> V4 {
        // AArch64 always has fused multiply-add instructions; elsewhere `mul_add` may be a
        // library call, so multiply and add separately.
        #[cfg(target_arch = "aarch64")]
        {
            let (a, b, c) = (a.0, b.0, c.0);
            V4([
                a[0].mul_add(b[0], c[0]),
                a[1].mul_add(b[1], c[1]),
                a[2].mul_add(b[2], c[2]),
                a[3].mul_add(b[3], c[3]),
            ])
        }
        #[cfg(not(target_arch = "aarch64"))]
        Self::add(Self::mul(a, b), c)
    }
    #[inline(always)]
    fn nmadd(a: V4, b: V4, c: V4) -> V4 {
        #[cfg(target_arch = "aarch64")]
        {
            let (a, b, c) = (a.0, b.0, c.0);
            V4([
                (-a[0]).mul_add(b[0], c[0]),
                (-a[1]).mul_add(b[1], c[1]),
                (-a[2]).mul_add(b[2], c[2]),
                (-a[3]).mul_add(b[3], c[3]),
            ])
        }
        #[cfg(not(target_arch = "aarch64"))]
        Self::sub(c, Self::mul(a, b))
    }
    #[inline(always)]
    fn splat(s: f64) -> V4 {
        V4([s; 4])
    }
    #[inline(always)]
    fn broadcast<const K: usize>(a: V4) -> V4 {
        V4([a.0[K]; 4])
    }
    #[inline(always)]
    fn permute<const IMM: i32>(a: V4) -> V4 {
        let (a, i) = (a.0, IMM as usize);
        V4([a[i & 3], a[(i >> 2) & 3], a[(i >> 4) & 3], a[(i >> 6) & 3]])
    }
    #[inline(always)]
    fn yzx(a: V4) -> V4 {
        let a = a.0;
        V4([a[1], a[2], a[0], a[3]])
    }
    #[inline(always)]
    fn zxy(a: V4) -> V4 {
        let a = a.0;
        V4([a[2], a[0], a[1], a[3]])
    }
    #[inline(always)]
    fn div(a: V4, b: V4) -> V4 {
        let (a, b) = (a.0, b.0);
        V4([a[0] / b[0], a[1] / b[1], a[2] / b[2], a[3] / b[3]])
    }
    #[inline(always)]
    fn sum(a: V4) -> f64 {
        let a = a.0;
        (a[0] + a[2]) + (a[1] + a[3])
    }
    #[inline(always)]
    fn sum_splat(a: V4) -> V4 {
        Self::splat(Self::sum(a))
    }
}

/// AVX2 + FMA lanes (one `__m256d` per [`V4`]).
///
/// Only for code compiled with the `avx2` and `fma` target features and reached after
/// [`crate::math::has_fma`] said yes: the methods are safe to name but execute AVX2
/// instructions.
#[cfg(target_arch = "x86_64")]
pub(crate) struct Avx2;

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{Avx2, Lanes, V4};
    use std::arch::x86_64::*;

    #[inline(always)]
    fn ld(a: V4) -> __m256d {
        // SAFETY: V4 is 32 bytes of f64 lanes, the layout of __m256d.
        unsafe { std::mem::transmute::<V4, __m256d>(a) }
    }

    #[inline(always)]
    fn st(a: __m256d) -> V4 {
        // SAFETY: as in `ld`.
        unsafe { std::mem::transmute::<__m256d, V4>(a) }
    }

    // SAFETY (every block below): `Avx2` is used only inside functions compiled with the
    // `avx2,fma` target features, called after run-time detection (see the type's docs).
    impl Lanes for Avx2 {
        #[inline(always)]
        fn add(a: V4, b: V4) -> V4 {
            st(unsafe { _mm256_add_pd(ld(a), ld(b)) })
        }
        #[inline(always)]
        fn sub(a: V4, b: V4) -> V4 {
            st(unsafe { _mm256_sub_pd(ld(a), ld(b)) })
        }
        #[inline(always)]
        fn mul(a: V4, b: V4) -> V4 {
            st(unsafe { _mm256_mul_pd(ld(a), ld(b)) })
        }
        #[inline(always)]
        fn madd(a: V4, b: V4, c: V4) -> V4 {
            st(unsafe { _mm256_fmadd_pd(ld(a), ld(b), ld(c)) })
        }
        #[inline(always)]
        fn nmadd(a: V4, b: V4, c: V4) -> V4 {
            st(unsafe { _mm256_fnmadd_pd(ld(a), ld(b), ld(c)) })
        }
        #[inline(always)]
        fn splat(s: f64) -> V4 {
            st(unsafe { _mm256_set1_pd(s) })
        }
        #[inline(always)]
        fn broadcast<const K: usize>(a: V4) -> V4 {
            let a = ld(a);
            st(unsafe {
                match K {
                    0 => _mm256_permute4x64_pd::<0b00_00_00_00>(a),
                    1 => _mm256_permute4x64_pd::<0b01_01_01_01>(a),
                    _ => _mm256_permute4x64_pd::<0b10_10_10_10>(a),
                }
            })
        }
        #[inline(always)]
        fn permute<const IMM: i32>(a: V4) -> V4 {
            st(unsafe { _mm256_permute4x64_pd::<IMM>(ld(a)) })
        }
        #[inline(always)]
        fn yzx(a: V4) -> V4 {
            st(unsafe { _mm256_permute4x64_pd::<0b11_00_10_01>(ld(a)) })
        }
        #[inline(always)]
        fn zxy(a: V4) -> V4 {
            st(unsafe { _mm256_permute4x64_pd::<0b11_01_00_10>(ld(a)) })
        }
        #[inline(always)]
        fn div(a: V4, b: V4) -> V4 {
            st(unsafe { _mm256_div_pd(ld(a), ld(b)) })
        }
        #[inline(always)]
        fn sum_splat(a: V4) -> V4 {
            unsafe {
                let a = ld(a);
                // (a0 + a2, a1 + a3) in both halves, then the two lanes of each half.
                let s = _mm256_add_pd(a, _mm256_permute2f128_pd::<0x01>(a, a));
                st(_mm256_add_pd(s, _mm256_permute_pd::<0b0101>(s)))
            }
        }
        #[inline(always)]
        fn sum(a: V4) -> f64 {
            unsafe {
                let a = ld(a);
                let s = _mm_add_pd(_mm256_castpd256_pd128(a), _mm256_extractf128_pd::<1>(a));
                _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)))
            }
        }
    }
}

impl V4 {
    /// The zero vector.
    pub const ZERO: V4 = V4([0.0; 4]);

    /// `(x, y, z)`.
    #[inline(always)]
    pub fn new(x: f64, y: f64, z: f64) -> Self {
        V4([x, y, z, 0.0])
    }

    /// From a nalgebra vector.
    #[inline(always)]
    pub fn from_vector(v: &Vector3<f64>) -> Self {
        V4::new(v.x, v.y, v.z)
    }

    /// `self · s + acc`.
    #[inline(always)]
    pub fn madd<L: Lanes>(self, s: f64, acc: V4) -> Self {
        L::madd(self, L::splat(s), acc)
    }

    /// Cross product `self × o`.
    #[inline(always)]
    pub fn cross<L: Lanes>(self, o: V4) -> Self {
        L::nmadd(L::zxy(self), L::yzx(o), L::mul(L::yzx(self), L::zxy(o)))
    }

    /// Dot product.
    #[inline(always)]
    pub fn dot<L: Lanes>(self, o: V4) -> f64 {
        L::sum(L::mul(self, o))
    }
}

/// A 3 x 3 matrix by padded columns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct M3(pub [V4; 3]);

impl M3 {
    /// From a nalgebra matrix.
    #[inline(always)]
    pub fn from_matrix(m: &Matrix3<f64>) -> Self {
        M3([
            V4::new(m[(0, 0)], m[(1, 0)], m[(2, 0)]),
            V4::new(m[(0, 1)], m[(1, 1)], m[(2, 1)]),
            V4::new(m[(0, 2)], m[(1, 2)], m[(2, 2)]),
        ])
    }

    /// `self · v`.
    #[inline(always)]
    pub fn mul<L: Lanes>(&self, v: V4) -> V4 {
        let [c0, c1, c2] = self.0;
        let x = L::mul(c0, L::broadcast::<0>(v));
        L::madd(
            c2,
            L::broadcast::<2>(v),
            L::madd(c1, L::broadcast::<1>(v), x),
        )
    }

    /// `self · m · selfᵀ` (a rotation of the symmetric `m` when `self` is a rotation).
    #[inline(always)]
    pub fn conjugate<L: Lanes>(&self, m: &M3) -> M3 {
        let t = M3([
            self.mul::<L>(m.0[0]),
            self.mul::<L>(m.0[1]),
            self.mul::<L>(m.0[2]),
        ]);
        // Column j of t selfᵀ is Σₖ tₖ · self[j][k]: lane j of self's columns, broadcast.
        let [r0, r1, r2] = self.0;
        M3([
            t.mul_lanes::<L>(
                L::broadcast::<0>(r0),
                L::broadcast::<0>(r1),
                L::broadcast::<0>(r2),
            ),
            t.mul_lanes::<L>(
                L::broadcast::<1>(r0),
                L::broadcast::<1>(r1),
                L::broadcast::<1>(r2),
            ),
            t.mul_lanes::<L>(
                L::broadcast::<2>(r0),
                L::broadcast::<2>(r1),
                L::broadcast::<2>(r2),
            ),
        ])
    }

    /// `self · (x, y, z)` with the three components given broadcast in every lane.
    #[inline(always)]
    fn mul_lanes<L: Lanes>(&self, x: V4, y: V4, z: V4) -> V4 {
        let [c0, c1, c2] = self.0;
        L::madd(c2, z, L::madd(c1, y, L::mul(c0, x)))
    }
}

/// A spatial vector, motion or force: linear and angular parts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Spatial {
    pub lin: V4,
    pub ang: V4,
}

impl Spatial {
    /// The zero vector.
    pub const ZERO: Spatial = Spatial {
        lin: V4::ZERO,
        ang: V4::ZERO,
    };

    /// `self + o`.
    #[inline(always)]
    pub fn add<L: Lanes>(self, o: Spatial) -> Self {
        Spatial {
            lin: L::add(self.lin, o.lin),
            ang: L::add(self.ang, o.ang),
        }
    }

    /// `self − o`.
    #[inline(always)]
    pub fn sub<L: Lanes>(self, o: Spatial) -> Self {
        Spatial {
            lin: L::sub(self.lin, o.lin),
            ang: L::sub(self.ang, o.ang),
        }
    }

    /// `self · s`.
    #[inline(always)]
    pub fn scale<L: Lanes>(self, s: f64) -> Self {
        let s = L::splat(s);
        Spatial {
            lin: L::mul(self.lin, s),
            ang: L::mul(self.ang, s),
        }
    }

    /// `self · s + acc`.
    #[inline(always)]
    pub fn madd<L: Lanes>(self, s: f64, acc: Spatial) -> Self {
        let s = L::splat(s);
        Spatial {
            lin: L::madd(self.lin, s, acc.lin),
            ang: L::madd(self.ang, s, acc.ang),
        }
    }

    /// `self · s` with `s` given in every lane.
    #[inline(always)]
    pub fn scale_lanes<L: Lanes>(self, s: V4) -> Self {
        Spatial {
            lin: L::mul(self.lin, s),
            ang: L::mul(self.ang, s),
        }
    }

    /// `self · s + acc` with `s` given in every lane.
    #[inline(always)]
    pub fn madd_lanes<L: Lanes>(self, s: V4, acc: Spatial) -> Self {
        Spatial {
            lin: L::madd(self.lin, s, acc.lin),
            ang: L::madd(self.ang, s, acc.ang),
        }
    }

    /// `acc − self · s` with `s` given in every lane.
    #[inline(always)]
    pub fn nmadd_lanes<L: Lanes>(self, s: V4, acc: Spatial) -> Self {
        Spatial {
            lin: L::nmadd(self.lin, s, acc.lin),
            ang: L::nmadd(self.ang, s, acc.ang),
        }
    }

    /// The pairing of a motion and a force (power), or a plain 6-D dot product.
    #[inline(always)]
    pub fn dot<L: Lanes>(self, o: Spatial) -> f64 {
        L::sum(L::madd(self.lin, o.lin, L::mul(self.ang, o.ang)))
    }

    /// [`Spatial::dot`] in every lane.
    #[inline(always)]
    pub fn dot_splat<L: Lanes>(self, o: Spatial) -> V4 {
        L::sum_splat(L::madd(self.lin, o.lin, L::mul(self.ang, o.ang)))
    }

    /// Motion cross product `self × m` (both motions).
    #[inline(always)]
    pub fn cross_motion<L: Lanes>(self, m: Spatial) -> Spatial {
        Spatial {
            lin: L::add(self.ang.cross::<L>(m.lin), self.lin.cross::<L>(m.ang)),
            ang: self.ang.cross::<L>(m.ang),
        }
    }

    /// Dual cross product `self ×* f` (`self` a motion, `f` a force).
    #[inline(always)]
    pub fn cross_force<L: Lanes>(self, f: Spatial) -> Spatial {
        Spatial {
            lin: self.ang.cross::<L>(f.lin),
            ang: L::add(self.ang.cross::<L>(f.ang), self.lin.cross::<L>(f.lin)),
        }
    }
}

/// A spatial (rigid or articulated) inertia as a full 6 x 6 matrix by columns: column `k` is
/// the force the inertia gives the unit motion `e_k`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Inertia6(pub [Spatial; 6]);

impl Inertia6 {
    /// The rigid body `body`, given in the child frame of the pose `x`, expressed in the parent
    /// frame (about its origin): `[[m 1, -[h]], [[h], I]]` with `h`, `I` moved by `x`.
    #[inline(always)]
    pub fn rigid_in_parent<L: Lanes>(body: &RigidInertia, x: &IsometryMatrix3<f64>) -> Self {
        let r = M3::from_matrix(x.rotation.matrix());
        let p = V4::from_vector(&x.translation.vector);
        let m = body.mass;
        let hr = r.mul::<L>(V4::from_vector(&body.h));
        let h = p.madd::<L>(m, hr);
        // I_p = R I Rᵀ − hr pᵀ − p hᵀ + (p · (hr + h)) 1, with h = hr + m p.
        let rot = r.conjugate::<L>(&M3::from_matrix(&body.rot));
        let diag = p.dot::<L>(L::add(hr, h));
        // Column k: rot_k − hr p_k − p h_k + diag e_k.
        let mut i0 = L::nmadd(
            p,
            L::broadcast::<0>(h),
            L::nmadd(hr, L::broadcast::<0>(p), rot.0[0]),
        );
        let mut i1 = L::nmadd(
            p,
            L::broadcast::<1>(h),
            L::nmadd(hr, L::broadcast::<1>(p), rot.0[1]),
        );
        let mut i2 = L::nmadd(
            p,
            L::broadcast::<2>(h),
            L::nmadd(hr, L::broadcast::<2>(p), rot.0[2]),
        );
        i0.0[0] += diag;
        i1.0[1] += diag;
        i2.0[2] += diag;
        // The linear-force rows: m 1 and −[h], built by lane permutes and constant masks
        // (whole-vector stores instead of assembling lanes).
        let (hzy, hxz, hyx) = (
            L::permute::<0b11_01_10_11>(h), // (0, hz, hy, 0)
            L::permute::<0b11_00_11_10>(h), // (hz, 0, hx, 0)
            L::permute::<0b11_11_00_01>(h), // (hy, hx, 0, 0)
        );
        let m = L::splat(m);
        // [h] e_k, the k-th column of the cross-product matrix of h, and −[h] e_k.
        let skew = [
            L::mul(hzy, V4([0.0, 1.0, -1.0, 0.0])),
            L::mul(hxz, V4([-1.0, 0.0, 1.0, 0.0])),
            L::mul(hyx, V4([1.0, -1.0, 0.0, 0.0])),
        ];
        let neg = [
            L::mul(hzy, V4([0.0, -1.0, 1.0, 0.0])),
            L::mul(hxz, V4([1.0, 0.0, -1.0, 0.0])),
            L::mul(hyx, V4([-1.0, 1.0, 0.0, 0.0])),
        ];
        Inertia6([
            Spatial {
                lin: L::mul(m, V4::new(1.0, 0.0, 0.0)),
                ang: skew[0],
            },
            Spatial {
                lin: L::mul(m, V4::new(0.0, 1.0, 0.0)),
                ang: skew[1],
            },
            Spatial {
                lin: L::mul(m, V4::new(0.0, 0.0, 1.0)),
                ang: skew[2],
            },
            Spatial {
                lin: neg[0],
                ang: i0,
            },
            Spatial {
                lin: neg[1],
                ang: i1,
            },
            Spatial {
                lin: neg[2],
                ang: i2,
            },
        ])
    }

    /// `self · m`.
    #[inline(always)]
    pub fn apply<L: Lanes>(&self, m: &Spatial) -> Spatial {
        let c = &self.0;
        let (l, w) = (m.lin, m.ang);
        let (l0, l1, l2) = (
            L::broadcast::<0>(l),
            L::broadcast::<1>(l),
            L::broadcast::<2>(l),
        );
        let (w0, w1, w2) = (
            L::broadcast::<0>(w),
            L::broadcast::<1>(w),
            L::broadcast::<2>(w),
        );
        // Two partial sums (linear and angular inputs) for a shorter dependency chain.
        let lin_a = L::madd(c[2].lin, l2, L::madd(c[1].lin, l1, L::mul(c[0].lin, l0)));
        let lin_b = L::madd(c[5].lin, w2, L::madd(c[4].lin, w1, L::mul(c[3].lin, w0)));
        let ang_a = L::madd(c[2].ang, l2, L::madd(c[1].ang, l1, L::mul(c[0].ang, l0)));
        let ang_b = L::madd(c[5].ang, w2, L::madd(c[4].ang, w1, L::mul(c[3].ang, w0)));
        Spatial {
            lin: L::add(lin_a, lin_b),
            ang: L::add(ang_a, ang_b),
        }
    }

    /// `self − u wᵀ` (with `w = u / d`, the rank-one reduction `IA − U Uᵀ / D`).
    #[inline(always)]
    pub fn minus_outer<L: Lanes>(&self, u: &Spatial, w: &Spatial) -> Self {
        let c = &self.0;
        let (l, a) = (u.lin, u.ang);
        // The broadcasts depend on `u` only, so they are ready before `w`.
        let uk = [
            L::broadcast::<0>(l),
            L::broadcast::<1>(l),
            L::broadcast::<2>(l),
            L::broadcast::<0>(a),
            L::broadcast::<1>(a),
            L::broadcast::<2>(a),
        ];
        let mut out = *self;
        for k in 0..6 {
            out.0[k] = w.nmadd_lanes::<L>(uk[k], c[k]);
        }
        out
    }

    /// `self += o`.
    #[inline(always)]
    pub fn add_assign<L: Lanes>(&mut self, o: &Inertia6) {
        for k in 0..6 {
            self.0[k] = self.0[k].add::<L>(o.0[k]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{rot_x, rot_z};
    use crate::model::Inertia;
    use nalgebra::{Matrix6, Rotation3, Translation3, Vector6};

    fn spatial(v: [f64; 6]) -> Spatial {
        Spatial {
            lin: V4::new(v[0], v[1], v[2]),
            ang: V4::new(v[3], v[4], v[5]),
        }
    }

    fn vector(s: &Spatial) -> Vector6<f64> {
        Vector6::new(
            s.lin.0[0], s.lin.0[1], s.lin.0[2], s.ang.0[0], s.ang.0[1], s.ang.0[2],
        )
    }

    fn matrix(i: &Inertia6) -> Matrix6<f64> {
        Matrix6::from_columns(&i.0.map(|c| vector(&c)))
    }

    /// Every packed operation against dense 6 x 6 algebra, for one lane implementation.
    fn check<L: Lanes>() {
        let x = IsometryMatrix3::from_parts(
            Translation3::new(0.3, -0.2, 0.5),
            Rotation3::from(rot_z(0.7) * rot_x(-1.1)),
        );
        let body = RigidInertia::from_inertia(
            &Inertia::from_components(
                2.5,
                Vector3::new(0.1, 0.05, -0.2),
                [0.04, 0.05, 0.03, 0.004, -0.002, 0.001],
            )
            .unwrap(),
        );
        let ia = Inertia6::rigid_in_parent::<L>(&body, &x);
        let dense = body.in_parent(&x).matrix();
        assert!((matrix(&ia) - dense).norm() < 1e-13);
        let (a, b) = (
            spatial([0.3, -1.0, 2.0, -0.4, 0.8, 0.1]),
            spatial([1.0, 2.0, -0.5, 0.2, -0.3, 0.9]),
        );
        assert!((vector(&ia.apply::<L>(&a)) - dense * vector(&a)).norm() < 1e-13);
        let w = a.scale_lanes::<L>(L::splat(0.5));
        let reduced = ia.minus_outer::<L>(&a, &w);
        let expected = dense - vector(&a) * vector(&a).transpose() * 0.5;
        assert!((matrix(&reduced) - expected).norm() < 1e-13);
        let mut sum = ia;
        sum.add_assign::<L>(&reduced);
        assert!((matrix(&sum) - dense - expected).norm() < 1e-13);
        let dot = vector(&a).dot(&vector(&b));
        assert!((a.dot::<L>(b) - dot).abs() < 1e-14);
        assert_eq!(a.dot_splat::<L>(b).0, [a.dot::<L>(b); 4]);
        let m = super::super::spatial::Motion {
            lin: Vector3::new(0.3, -1.0, 2.0),
            ang: Vector3::new(-0.4, 0.8, 0.1),
        };
        let motion_cross = m.cross_matrix() * vector(&b);
        assert!((vector(&a.cross_motion::<L>(b)) - motion_cross).norm() < 1e-14);
        let force_cross = m.cross_force_matrix() * vector(&b);
        assert!((vector(&a.cross_force::<L>(b)) - force_cross).norm() < 1e-14);
        let sum_lanes = L::sum(V4([1.0, 2.0, 4.0, 8.0]));
        assert_eq!(sum_lanes, 15.0);
        assert_eq!(
            L::div(V4([1.0, 2.0, 3.0, 4.0]), L::splat(2.0)).0,
            [0.5, 1.0, 1.5, 2.0]
        );
    }

    #[test]
    fn portable_lanes_agree_with_dense_algebra() {
        check::<Portable>();
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_lanes_agree_with_dense_algebra() {
        if !crate::math::has_fma() {
            eprintln!("skipped: this CPU has no AVX2 + FMA");
            return;
        }
        // SAFETY: the CPU has AVX2 and FMA, checked just above.
        #[target_feature(enable = "avx2,fma")]
        fn run() {
            check::<Avx2>();
        }
        unsafe { run() };
    }
}
