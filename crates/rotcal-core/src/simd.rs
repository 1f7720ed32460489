//! Run-time selected SIMD: the [`Isa`] token, the [`Lanes`] of the packed spatial algebra and
//! the one dispatch point, [`dispatch!`].
//!
//! The hot kernels (forward kinematics, RNEA, CRBA, ABA) are written once, generic over a
//! [`Lanes`] value. [`Portable`] lanes are plain Rust and run everywhere. On x86-64, [`Avx2`]
//! lanes run AVX2 and FMA intrinsics; an `Avx2` value can only be made from an [`Isa`], and an
//! `Isa` only by [`Isa::detect`] after the CPU said it has both extensions, so holding one is
//! the proof that its instructions may run. [`dispatch!`] detects once per call (the standard
//! library caches the answer) and runs the kernel with the best lanes, compiled inside a
//! function that enables the target features, so that every `#[inline(always)]` lane operation
//! becomes one instruction.
//!
//! The scalar side follows the lanes: [`Lanes::Arith`] is [`Plain`] (multiply, then add) for
//! the portable lanes and [`Fused`] (one rounding) for AVX2 + FMA, so the last bits of a result
//! can differ between CPUs (well below 1e-15 relative).

use crate::math::{Arith, Plain};

/// Proof that this CPU runs AVX2 and FMA instructions: only [`Isa::detect`] makes one.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Isa {
    _checked: (),
}

impl Isa {
    /// The token, if this CPU has AVX2 and FMA (x86-64 only; `None` elsewhere).
    #[inline(always)]
    pub(crate) fn detect() -> Option<Isa> {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            return Some(Isa { _checked: () });
        }
        None
    }

    /// Runs `kernel` with AVX2 lanes inside a function compiled with the `avx2` and `fma`
    /// target features, so that the kernel (inlined there) is compiled with them too. `data`,
    /// the buffers the kernel writes, is handed over as a parameter of that function, so the
    /// compiler knows that nothing else the kernel reads aliases it.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    pub(crate) fn run<D: ?Sized, R>(
        self,
        data: &mut D,
        kernel: impl FnOnce(Avx2, &mut D) -> R,
    ) -> R {
        #[target_feature(enable = "avx2,fma")]
        #[inline]
        fn with_features<D: ?Sized, R>(
            lanes: Avx2,
            data: &mut D,
            kernel: impl FnOnce(Avx2, &mut D) -> R,
        ) -> R {
            kernel(lanes, data)
        }
        // SAFETY: `self` exists only after `Isa::detect` found AVX2 and FMA on this CPU, which
        // is all that calling a function with these target features requires.
        unsafe { with_features(Avx2(self), data, kernel) }
    }

    /// Runs `kernel` with the portable lanes: without AVX2 there is no faster choice.
    #[cfg(not(target_arch = "x86_64"))]
    #[inline(always)]
    pub(crate) fn run<D: ?Sized, R>(
        self,
        data: &mut D,
        kernel: impl FnOnce(Portable, &mut D) -> R,
    ) -> R {
        kernel(Portable, data)
    }
}

/// Runs `kernel` inside a function compiled with AVX2 and FMA when this CPU has both (x86-64),
/// and as it is otherwise: plain Rust loops that the kernel inlines (`#[inline(always)]` down to
/// the loops) are then auto-vectorised four `f64` wide instead of two. The arithmetic stays IEEE
/// operation by operation (Rust never fuses a multiply and an add unless asked), so both paths
/// give the same bits. The entry point for other crates' hot loops (the planner's sphere lanes):
/// the one `unsafe` stays in [`Isa::run`]. `data` is handed to the kernel as in [`Isa::run`].
#[inline(always)]
pub fn run_wide<D: ?Sized, R>(data: &mut D, kernel: impl FnOnce(&mut D) -> R) -> R {
    match Isa::detect() {
        Some(isa) => isa.run(
            data,
            #[inline(always)]
            move |_lanes, data| kernel(data),
        ),
        None => kernel(data),
    }
}

/// Runs a kernel written once over a [`Lanes`] value with the best lanes this CPU has.
///
/// `dispatch!(data, |lanes| self.rnea_with(lanes, q, data))`: the body is the kernel, with
/// `lanes` bound to [`Avx2`] after a successful [`Isa::detect`] and to [`Portable`] otherwise;
/// `data` names the `&mut` buffers it writes (see [`Isa::run`]). `dispatch!(|lanes| ...)` is
/// the form for a kernel that writes through no reference.
macro_rules! dispatch {
    ($data:ident, |$lanes:ident| $kernel:expr) => {
        match $crate::simd::Isa::detect() {
            Some(isa) => isa.run(
                $data,
                #[inline(always)]
                move |$lanes, $data| $kernel,
            ),
            None => {
                let $lanes = $crate::simd::Portable;
                $kernel
            }
        }
    };
    (|$lanes:ident| $kernel:expr) => {{
        let _unit = &mut ();
        $crate::simd::dispatch!(_unit, |$lanes| $kernel)
    }};
}
pub(crate) use dispatch;

/// Asks the CPU to bring the cache lines of `values` in ahead of a write (a hint; no effect
/// on results, a no-op off x86-64). Batches write their outputs in bursts at the end of each
/// sample; without the hint every burst waits for its lines to be read from memory first.
#[inline(always)]
pub(crate) fn prefetch(values: &[f64]) {
    #[cfg(target_arch = "x86_64")]
    for line in values.chunks(8) {
        // SAFETY: a prefetch never faults and changes no memory; the address is in `values`.
        unsafe {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            _mm_prefetch::<_MM_HINT_T0>(line.as_ptr().cast());
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = values;
}

/// A 3-vector in four lanes; the fourth lane is zero.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C, align(32))]
pub(crate) struct V4(pub [f64; 4]);

/// The lane-wise operations on [`V4`] that the packed algebra is built from, and the scalar
/// multiply-add that goes with them. A value of the type is the permission to run them.
pub(crate) trait Lanes: Copy {
    /// How scalar `a · b + c` is evaluated alongside these lanes.
    type Arith: Arith;
    /// `a + b`.
    fn add(self, a: V4, b: V4) -> V4;
    /// `a − b`.
    fn sub(self, a: V4, b: V4) -> V4;
    /// `a · b`.
    fn mul(self, a: V4, b: V4) -> V4;
    /// `a · b + c`.
    fn madd(self, a: V4, b: V4, c: V4) -> V4;
    /// `c − a · b`.
    fn nmadd(self, a: V4, b: V4, c: V4) -> V4;
    /// Every lane `s`.
    fn splat(self, s: f64) -> V4;
    /// Every lane the `K`-th lane of `a` (`K` < 3).
    fn broadcast<const K: usize>(self, a: V4) -> V4;
    /// `(a[I₀], a[I₁], a[I₂], a[I₃])` for the lane indices packed two bits each in `IMM`
    /// (lowest bits first, as `vpermpd` takes them).
    fn permute<const IMM: i32>(self, a: V4) -> V4;
    /// `(a₁, a₂, a₀, a₃)`.
    fn yzx(self, a: V4) -> V4;
    /// `(a₂, a₀, a₁, a₃)`.
    fn zxy(self, a: V4) -> V4;
    /// `a / b`.
    fn div(self, a: V4, b: V4) -> V4;
    /// The sum of the first three lanes, `(a₀ + a₂) + a₁` (the fourth lane is not read).
    fn sum(self, a: V4) -> f64;
    /// The 4 x 4 transpose: lane `i` of result `j` is lane `j` of `m[i]`.
    fn transpose(self, m: [V4; 4]) -> [V4; 4];
}

/// Plain Rust lanes: what the compiler makes of them depends on the target (two SSE2 halves on
/// baseline x86-64, NEON pairs with fused multiply-adds on AArch64).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Portable;

impl Lanes for Portable {
    type Arith = Plain;
    #[inline(always)]
    fn add(self, a: V4, b: V4) -> V4 {
        let (a, b) = (a.0, b.0);
        V4([a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]])
    }
    #[inline(always)]
    fn sub(self, a: V4, b: V4) -> V4 {
        let (a, b) = (a.0, b.0);
        V4([a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]])
    }
    #[inline(always)]
    fn mul(self, a: V4, b: V4) -> V4 {
        let (a, b) = (a.0, b.0);
        V4([a[0] * b[0], a[1] * b[1], a[2] * b[2], a[3] * b[3]])
    }
    #[inline(always)]
    fn madd(self, a: V4, b: V4, c: V4) -> V4 {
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
        self.add(self.mul(a, b), c)
    }
    #[inline(always)]
    fn nmadd(self, a: V4, b: V4, c: V4) -> V4 {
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
        self.sub(c, self.mul(a, b))
    }
    #[inline(always)]
    fn splat(self, s: f64) -> V4 {
        V4([s; 4])
    }
    #[inline(always)]
    fn broadcast<const K: usize>(self, a: V4) -> V4 {
        V4([a.0[K]; 4])
    }
    #[inline(always)]
    fn permute<const IMM: i32>(self, a: V4) -> V4 {
        let (a, i) = (a.0, IMM as usize);
        V4([a[i & 3], a[(i >> 2) & 3], a[(i >> 4) & 3], a[(i >> 6) & 3]])
    }
    #[inline(always)]
    fn yzx(self, a: V4) -> V4 {
        let a = a.0;
        V4([a[1], a[2], a[0], a[3]])
    }
    #[inline(always)]
    fn zxy(self, a: V4) -> V4 {
        let a = a.0;
        V4([a[2], a[0], a[1], a[3]])
    }
    #[inline(always)]
    fn div(self, a: V4, b: V4) -> V4 {
        let (a, b) = (a.0, b.0);
        V4([a[0] / b[0], a[1] / b[1], a[2] / b[2], a[3] / b[3]])
    }
    #[inline(always)]
    fn sum(self, a: V4) -> f64 {
        let a = a.0;
        (a[0] + a[2]) + a[1]
    }
    #[inline(always)]
    fn transpose(self, m: [V4; 4]) -> [V4; 4] {
        std::array::from_fn(|j| V4(std::array::from_fn(|i| m[i].0[j])))
    }
}

/// AVX2 + FMA lanes (one `__m256d` per [`V4`]), made only from an [`Isa`].
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy)]
pub(crate) struct Avx2(Isa);

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{Avx2, Lanes, V4};
    use crate::math::Fused;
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

    // SAFETY (every `unsafe` block below): each method takes `self`, an `Avx2` made from an
    // `Isa`, which exists only after run-time detection found AVX2 and FMA on this CPU; the
    // intrinsics need nothing else.
    impl Lanes for Avx2 {
        type Arith = Fused;
        #[inline(always)]
        fn add(self, a: V4, b: V4) -> V4 {
            // SAFETY: `self` proves AVX2 + FMA (see above).
            st(unsafe { _mm256_add_pd(ld(a), ld(b)) })
        }
        #[inline(always)]
        fn sub(self, a: V4, b: V4) -> V4 {
            // SAFETY: `self` proves AVX2 + FMA (see above).
            st(unsafe { _mm256_sub_pd(ld(a), ld(b)) })
        }
        #[inline(always)]
        fn mul(self, a: V4, b: V4) -> V4 {
            // SAFETY: `self` proves AVX2 + FMA (see above).
            st(unsafe { _mm256_mul_pd(ld(a), ld(b)) })
        }
        #[inline(always)]
        fn madd(self, a: V4, b: V4, c: V4) -> V4 {
            // SAFETY: `self` proves AVX2 + FMA (see above).
            st(unsafe { _mm256_fmadd_pd(ld(a), ld(b), ld(c)) })
        }
        #[inline(always)]
        fn nmadd(self, a: V4, b: V4, c: V4) -> V4 {
            // SAFETY: `self` proves AVX2 + FMA (see above).
            st(unsafe { _mm256_fnmadd_pd(ld(a), ld(b), ld(c)) })
        }
        #[inline(always)]
        fn splat(self, s: f64) -> V4 {
            // SAFETY: `self` proves AVX2 + FMA (see above).
            st(unsafe { _mm256_set1_pd(s) })
        }
        #[inline(always)]
        fn broadcast<const K: usize>(self, a: V4) -> V4 {
            let a = ld(a);
            // SAFETY: `self` proves AVX2 + FMA (see above).
            st(unsafe {
                match K {
                    0 => _mm256_permute4x64_pd::<0b00_00_00_00>(a),
                    1 => _mm256_permute4x64_pd::<0b01_01_01_01>(a),
                    _ => _mm256_permute4x64_pd::<0b10_10_10_10>(a),
                }
            })
        }
        #[inline(always)]
        fn permute<const IMM: i32>(self, a: V4) -> V4 {
            // SAFETY: `self` proves AVX2 + FMA (see above).
            st(unsafe { _mm256_permute4x64_pd::<IMM>(ld(a)) })
        }
        #[inline(always)]
        fn yzx(self, a: V4) -> V4 {
            // SAFETY: `self` proves AVX2 + FMA (see above).
            st(unsafe { _mm256_permute4x64_pd::<0b11_00_10_01>(ld(a)) })
        }
        #[inline(always)]
        fn zxy(self, a: V4) -> V4 {
            // SAFETY: `self` proves AVX2 + FMA (see above).
            st(unsafe { _mm256_permute4x64_pd::<0b11_01_00_10>(ld(a)) })
        }
        #[inline(always)]
        fn div(self, a: V4, b: V4) -> V4 {
            // SAFETY: `self` proves AVX2 + FMA (see above).
            st(unsafe { _mm256_div_pd(ld(a), ld(b)) })
        }
        #[inline(always)]
        fn sum(self, a: V4) -> f64 {
            // SAFETY: as for every method here (see above).
            unsafe {
                let a = ld(a);
                let low = _mm256_castpd256_pd128(a);
                // (a0 + a2, a1 + a3), then a1 (not a1 + a3) added to the first.
                let s = _mm_add_pd(low, _mm256_extractf128_pd::<1>(a));
                _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(low, low)))
            }
        }
        #[inline(always)]
        fn transpose(self, m: [V4; 4]) -> [V4; 4] {
            let [a, b, c, d] = m.map(ld);
            // SAFETY: as for every method here (see above).
            unsafe {
                // (a0 b0 a2 b2), (a1 b1 a3 b3), (c0 d0 c2 d2), (c1 d1 c3 d3).
                let (ab0, ab1) = (_mm256_unpacklo_pd(a, b), _mm256_unpackhi_pd(a, b));
                let (cd0, cd1) = (_mm256_unpacklo_pd(c, d), _mm256_unpackhi_pd(c, d));
                [
                    st(_mm256_permute2f128_pd::<0x20>(ab0, cd0)),
                    st(_mm256_permute2f128_pd::<0x20>(ab1, cd1)),
                    st(_mm256_permute2f128_pd::<0x31>(ab0, cd0)),
                    st(_mm256_permute2f128_pd::<0x31>(ab1, cd1)),
                ]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_wide_gives_the_plain_loops_bits() {
        // Products and sums that round (no fused multiply-add may sneak in under AVX2 + FMA).
        let xs: Vec<f64> = (0..64).map(|i| 0.1 + i as f64 / 7.0).collect();
        let kernel = |out: &mut Vec<f64>| {
            out.clear();
            out.extend(
                xs.windows(3)
                    .map(|w| w[0] * w[1] + w[2] * 1e-3 - w[1] / 3.0),
            );
        };
        let (mut wide, mut plain) = (Vec::new(), Vec::new());
        run_wide(&mut wide, kernel);
        kernel(&mut plain);
        assert_eq!(wide, plain);
        assert_eq!(run_wide(&mut (), |_| 7), 7);
    }

    #[test]
    fn transpose_swaps_vectors_and_lanes_on_every_lane_type() {
        let m: [V4; 4] = std::array::from_fn(|i| V4(std::array::from_fn(|j| (10 * i + j) as f64)));
        let check = |t: [V4; 4]| {
            for (j, row) in t.iter().enumerate() {
                assert_eq!(row.0, std::array::from_fn(|i| (10 * i + j) as f64));
            }
        };
        check(Portable.transpose(m));
        check(dispatch!(|lanes| lanes.transpose(m)));
    }
}
