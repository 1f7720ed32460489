//! Spatial algebra in padded SIMD lanes for the articulated-body algorithm.
//!
//! A 3-vector takes four lanes ([`V4`], the fourth always zero), so that every vector
//! operation is one instruction, and the articulated inertia is a full 6 x 6 matrix stored by
//! columns ([`Inertia6`]), so that applying it, subtracting a rank-one term and summing it into
//! the parent are all whole-column multiply-adds. Every operation takes the [`Lanes`] value that
//! runs it ([`crate::simd`]: portable Rust, or AVX2 + FMA intrinsics that the compiler does not
//! reliably find on its own for this code).
//!
//! Conventions as in [`super::spatial`]: linear part first, quantities about the frame origin.
//! Every helper is `#[inline(always)]`, so that it is compiled inside the caller's target
//! features.

use nalgebra::{Matrix3, Vector3};

use super::layout::Layout;
use super::spatial::RigidInertia;
use crate::simd::V4;

impl V4 {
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
}

/// The same `v` for every sample of the layout `P`.
#[inline(always)]
pub(crate) fn constant_vector<P: Layout>(ln: P, v: &Vector3<f64>) -> P::V {
    ln.vector(v.x, v.y, v.z)
}

/// A 3 x 3 matrix by columns.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct M3<V>(pub [V; 3]);

impl<V: Copy> M3<V> {
    /// The same `m` for every sample of the layout `P`.
    #[inline(always)]
    pub fn constant<P: Layout<V = V>>(ln: P, m: &Matrix3<f64>) -> Self {
        M3([
            ln.vector(m[(0, 0)], m[(1, 0)], m[(2, 0)]),
            ln.vector(m[(0, 1)], m[(1, 1)], m[(2, 1)]),
            ln.vector(m[(0, 2)], m[(1, 2)], m[(2, 2)]),
        ])
    }

    /// `self · v`.
    #[inline(always)]
    pub fn mul<P: Layout<V = V>>(&self, ln: P, v: V) -> V {
        self.mul_components(
            ln,
            ln.component::<0>(v),
            ln.component::<1>(v),
            ln.component::<2>(v),
        )
    }

    /// `self · m · selfᵀ` (a rotation of the symmetric `m` when `self` is a rotation).
    #[inline(always)]
    pub fn conjugate<P: Layout<V = V>>(&self, ln: P, m: &M3<V>) -> M3<V> {
        let t = M3([
            self.mul(ln, m.0[0]),
            self.mul(ln, m.0[1]),
            self.mul(ln, m.0[2]),
        ]);
        // Column j of t selfᵀ is Σₖ tₖ · self[j][k]: component j of self's columns.
        let [r0, r1, r2] = self.0;
        M3([
            t.mul_components(
                ln,
                ln.component::<0>(r0),
                ln.component::<0>(r1),
                ln.component::<0>(r2),
            ),
            t.mul_components(
                ln,
                ln.component::<1>(r0),
                ln.component::<1>(r1),
                ln.component::<1>(r2),
            ),
            t.mul_components(
                ln,
                ln.component::<2>(r0),
                ln.component::<2>(r1),
                ln.component::<2>(r2),
            ),
        ])
    }

    /// `self · (x, y, z)`.
    #[inline(always)]
    fn mul_components<P: Layout<V = V>>(&self, ln: P, x: V4, y: V4, z: V4) -> V {
        let [c0, c1, c2] = self.0;
        ln.madd_b(c2, z, ln.madd_b(c1, y, ln.mul_b(c0, x)))
    }
}

/// A spatial vector, motion or force: linear and angular parts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Spatial<V> {
    pub lin: V,
    pub ang: V,
}

impl<V: Copy> Spatial<V> {
    /// `self + o`.
    #[inline(always)]
    pub fn add<P: Layout<V = V>>(self, ln: P, o: Self) -> Self {
        Spatial {
            lin: ln.add(self.lin, o.lin),
            ang: ln.add(self.ang, o.ang),
        }
    }

    /// `self − o`.
    #[inline(always)]
    pub fn sub<P: Layout<V = V>>(self, ln: P, o: Self) -> Self {
        Spatial {
            lin: ln.sub(self.lin, o.lin),
            ang: ln.sub(self.ang, o.ang),
        }
    }

    /// `self · s`.
    #[inline(always)]
    pub fn scale<P: Layout<V = V>>(self, ln: P, s: P::S) -> Self {
        self.scale_b(ln, ln.splat(s))
    }

    /// `self · s + acc`.
    #[inline(always)]
    pub fn madd<P: Layout<V = V>>(self, ln: P, s: P::S, acc: Self) -> Self {
        self.madd_b(ln, ln.splat(s), acc)
    }

    /// `self · s`.
    #[inline(always)]
    pub fn scale_b<P: Layout<V = V>>(self, ln: P, s: V4) -> Self {
        Spatial {
            lin: ln.mul_b(self.lin, s),
            ang: ln.mul_b(self.ang, s),
        }
    }

    /// `self · s + acc`.
    #[inline(always)]
    pub fn madd_b<P: Layout<V = V>>(self, ln: P, s: V4, acc: Self) -> Self {
        Spatial {
            lin: ln.madd_b(self.lin, s, acc.lin),
            ang: ln.madd_b(self.ang, s, acc.ang),
        }
    }

    /// `acc − self · s`.
    #[inline(always)]
    pub fn nmadd_b<P: Layout<V = V>>(self, ln: P, s: V4, acc: Self) -> Self {
        Spatial {
            lin: ln.nmadd_b(self.lin, s, acc.lin),
            ang: ln.nmadd_b(self.ang, s, acc.ang),
        }
    }

    /// The pairing of a motion and a force (power), or a plain 6-D dot product.
    #[inline(always)]
    pub fn dot<P: Layout<V = V>>(self, ln: P, o: Self) -> P::S {
        ln.dot6(self.lin, o.lin, self.ang, o.ang)
    }

    /// [`Spatial::dot`], ready to scale vectors.
    #[inline(always)]
    pub fn dot_b<P: Layout<V = V>>(self, ln: P, o: Self) -> V4 {
        ln.splat(self.dot(ln, o))
    }

    /// Motion cross product `self × m` (both motions).
    #[inline(always)]
    pub fn cross_motion<P: Layout<V = V>>(self, ln: P, m: Self) -> Self {
        Spatial {
            lin: ln.add(ln.cross(self.ang, m.lin), ln.cross(self.lin, m.ang)),
            ang: ln.cross(self.ang, m.ang),
        }
    }

    /// Dual cross product `self ×* f` (`self` a motion, `f` a force).
    #[inline(always)]
    pub fn cross_force<P: Layout<V = V>>(self, ln: P, f: Self) -> Self {
        Spatial {
            lin: ln.cross(self.ang, f.lin),
            ang: ln.add(ln.cross(self.ang, f.ang), ln.cross(self.lin, f.lin)),
        }
    }
}

/// A rigid body's spatial inertia about the frame origin by its parameters: the mass `m`, the
/// first moment `h = m c` and the rotational inertia `I` about the origin (symmetric, by
/// columns). The matrix is `[[m 1, −[h]], [[h], I]]`; applying it and summing two of them take
/// fewer operations than with the full 6 x 6 columns of [`Inertia6`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct BodyInertia<V> {
    /// The mass, ready to scale vectors.
    pub m: V4,
    /// The first moment `h = m c`.
    pub h: V,
    /// The rotational inertia about the origin.
    pub rot: M3<V>,
}

impl<V: Copy> BodyInertia<V> {
    /// The rigid body `body`, given in the child frame of the pose `(r, p)` (rotation and
    /// translation), expressed in the parent frame (about its origin): `h` and `I` moved by
    /// the pose.
    #[inline(always)]
    pub fn rigid_in_parent<P: Layout<V = V>>(ln: P, body: &RigidInertia, r: &M3<V>, p: V) -> Self {
        let m = ln.constant(body.mass);
        let hr = r.mul(ln, constant_vector(ln, &body.h));
        let h = ln.madd_b(p, m, hr);
        // I_p = R I Rᵀ − hr pᵀ − p hᵀ + (p · (hr + h)) 1, with h = hr + m p.
        let rot = r.conjugate(ln, &M3::constant(ln, &body.rot));
        let diag = ln.dot(p, ln.add(hr, h));
        // Column k: rot_k − hr p_k − p h_k + diag e_k.
        let i0 = ln.nmadd_b(
            p,
            ln.component::<0>(h),
            ln.nmadd_b(hr, ln.component::<0>(p), rot.0[0]),
        );
        let i1 = ln.nmadd_b(
            p,
            ln.component::<1>(h),
            ln.nmadd_b(hr, ln.component::<1>(p), rot.0[1]),
        );
        let i2 = ln.nmadd_b(
            p,
            ln.component::<2>(h),
            ln.nmadd_b(hr, ln.component::<2>(p), rot.0[2]),
        );
        BodyInertia {
            m,
            h,
            rot: M3([
                ln.add_to::<0>(i0, diag),
                ln.add_to::<1>(i1, diag),
                ln.add_to::<2>(i2, diag),
            ]),
        }
    }

    /// `self · m`: `(m l − h × w, h × l + I w)` for the motion `(l, w)`.
    #[inline(always)]
    pub fn apply<P: Layout<V = V>>(&self, ln: P, m: &Spatial<V>) -> Spatial<V> {
        let (l, w) = (m.lin, m.ang);
        let [c0, c1, c2] = self.rot.0;
        let ang = ln.madd_b(
            c2,
            ln.component::<2>(w),
            ln.madd_b(
                c1,
                ln.component::<1>(w),
                ln.madd_b(c0, ln.component::<0>(w), ln.cross(self.h, l)),
            ),
        );
        Spatial {
            lin: ln.madd_b(l, self.m, ln.cross(w, self.h)),
            ang,
        }
    }

    /// `self += o` (the inertia of the two bodies together).
    #[inline(always)]
    pub fn add_assign<P: Layout<V = V>>(&mut self, ln: P, o: &Self) {
        self.m = ln.add_b(self.m, o.m);
        self.h = ln.add(self.h, o.h);
        for k in 0..3 {
            self.rot.0[k] = ln.add(self.rot.0[k], o.rot.0[k]);
        }
    }
}

/// A spatial (rigid or articulated) inertia as a full 6 x 6 matrix by columns: column `k` is
/// the force the inertia gives the unit motion `e_k`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Inertia6<V>(pub [Spatial<V>; 6]);

impl<V: Copy> Inertia6<V> {
    /// The full matrix `[[m 1, −[h]], [[h], I]]` of a rigid body.
    #[inline(always)]
    pub fn from_body<P: Layout<V = V>>(ln: P, body: &BodyInertia<V>) -> Self {
        let (m, h, [i0, i1, i2]) = (body.m, body.h, body.rot.0);
        // The linear-force rows: m 1 and −[h], by lane picks and constant masks (whole-vector
        // operations instead of assembling lanes).
        let (hxzy, hzyx, hyxz) = (
            ln.pick::<0b00_01_10_00>(h), // (hx, hz, hy)
            ln.pick::<0b00_00_01_10>(h), // (hz, hy, hx)
            ln.pick::<0b00_10_00_01>(h), // (hy, hx, hz)
        );
        // [h] e_k, the k-th column of the cross-product matrix of h, and −[h] e_k.
        let skew = [
            ln.mul_const(hxzy, [0.0, 1.0, -1.0]),
            ln.mul_const(hzyx, [-1.0, 0.0, 1.0]),
            ln.mul_const(hyxz, [1.0, -1.0, 0.0]),
        ];
        let neg = [
            ln.mul_const(hxzy, [0.0, -1.0, 1.0]),
            ln.mul_const(hzyx, [1.0, 0.0, -1.0]),
            ln.mul_const(hyxz, [-1.0, 1.0, 0.0]),
        ];
        Inertia6([
            Spatial {
                lin: ln.mul_b(ln.vector(1.0, 0.0, 0.0), m),
                ang: skew[0],
            },
            Spatial {
                lin: ln.mul_b(ln.vector(0.0, 1.0, 0.0), m),
                ang: skew[1],
            },
            Spatial {
                lin: ln.mul_b(ln.vector(0.0, 0.0, 1.0), m),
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
    pub fn apply<P: Layout<V = V>>(&self, ln: P, m: &Spatial<V>) -> Spatial<V> {
        let c = &self.0;
        let (l, w) = (m.lin, m.ang);
        let (l0, l1, l2) = (
            ln.component::<0>(l),
            ln.component::<1>(l),
            ln.component::<2>(l),
        );
        let (w0, w1, w2) = (
            ln.component::<0>(w),
            ln.component::<1>(w),
            ln.component::<2>(w),
        );
        // Two partial sums (linear and angular inputs) for a shorter dependency chain.
        let lin_a = ln.madd_b(
            c[2].lin,
            l2,
            ln.madd_b(c[1].lin, l1, ln.mul_b(c[0].lin, l0)),
        );
        let lin_b = ln.madd_b(
            c[5].lin,
            w2,
            ln.madd_b(c[4].lin, w1, ln.mul_b(c[3].lin, w0)),
        );
        let ang_a = ln.madd_b(
            c[2].ang,
            l2,
            ln.madd_b(c[1].ang, l1, ln.mul_b(c[0].ang, l0)),
        );
        let ang_b = ln.madd_b(
            c[5].ang,
            w2,
            ln.madd_b(c[4].ang, w1, ln.mul_b(c[3].ang, w0)),
        );
        Spatial {
            lin: ln.add(lin_a, lin_b),
            ang: ln.add(ang_a, ang_b),
        }
    }

    /// `self − u wᵀ` (with `w = u / d`, the rank-one reduction `IA − U Uᵀ / D`).
    #[inline(always)]
    pub fn minus_outer<P: Layout<V = V>>(&self, ln: P, u: &Spatial<V>, w: &Spatial<V>) -> Self {
        let c = &self.0;
        let (l, a) = (u.lin, u.ang);
        // The components depend on `u` only, so they are ready before `w`.
        let uk = [
            ln.component::<0>(l),
            ln.component::<1>(l),
            ln.component::<2>(l),
            ln.component::<0>(a),
            ln.component::<1>(a),
            ln.component::<2>(a),
        ];
        let mut out = *self;
        for k in 0..6 {
            out.0[k] = w.nmadd_b(ln, uk[k], c[k]);
        }
        out
    }

    /// `self += o`.
    #[inline(always)]
    pub fn add_assign<P: Layout<V = V>>(&mut self, ln: P, o: &Self) {
        for k in 0..6 {
            self.0[k] = self.0[k].add(ln, o.0[k]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::layout::{FourSamples, OneSample, V4x3};
    use crate::math::{rot_x, rot_z};
    use crate::model::Inertia;
    use crate::simd::Lanes;
    use nalgebra::{IsometryMatrix3, Matrix6, Rotation3, Translation3, Vector6};

    fn spatial(v: [f64; 6]) -> Spatial<V4> {
        Spatial {
            lin: V4::new(v[0], v[1], v[2]),
            ang: V4::new(v[3], v[4], v[5]),
        }
    }

    fn vector(s: &Spatial<V4>) -> Vector6<f64> {
        Vector6::new(
            s.lin.0[0], s.lin.0[1], s.lin.0[2], s.ang.0[0], s.ang.0[1], s.ang.0[2],
        )
    }

    fn matrix(i: &Inertia6<V4>) -> Matrix6<f64> {
        Matrix6::from_columns(&i.0.map(|c| vector(&c)))
    }

    fn pose(k: f64) -> IsometryMatrix3<f64> {
        IsometryMatrix3::from_parts(
            Translation3::new(0.3 * k, -0.2, 0.5 - k),
            Rotation3::from(rot_z(0.7 + k) * rot_x(-1.1 * k)),
        )
    }

    fn one_pose(x: &IsometryMatrix3<f64>) -> (M3<V4>, V4) {
        let r = x.rotation.matrix();
        let column = |c: usize| V4::new(r[(0, c)], r[(1, c)], r[(2, c)]);
        (
            M3([column(0), column(1), column(2)]),
            V4::from_vector(&x.translation.vector),
        )
    }

    fn body() -> RigidInertia {
        RigidInertia::from_inertia(
            &Inertia::from_components(
                2.5,
                Vector3::new(0.1, 0.05, -0.2),
                [0.04, 0.05, 0.03, 0.004, -0.002, 0.001],
            )
            .unwrap(),
        )
    }

    /// Every packed operation against dense 6 x 6 algebra, for one lane implementation.
    fn check<L: Lanes>(lanes: L) {
        let ln = OneSample(lanes);
        let (x, body) = (pose(1.0), body());
        let (r, p) = one_pose(&x);
        let rigid = BodyInertia::rigid_in_parent(ln, &body, &r, p);
        let ia = Inertia6::from_body(ln, &rigid);
        let dense = body.in_parent(&x).matrix();
        assert!((matrix(&ia) - dense).norm() < 1e-13);
        let (a, b) = (
            spatial([0.3, -1.0, 2.0, -0.4, 0.8, 0.1]),
            spatial([1.0, 2.0, -0.5, 0.2, -0.3, 0.9]),
        );
        assert!((vector(&ia.apply(ln, &a)) - dense * vector(&a)).norm() < 1e-13);
        assert!((vector(&rigid.apply(ln, &a)) - dense * vector(&a)).norm() < 1e-13);
        let other = BodyInertia::rigid_in_parent(ln, &body, &one_pose(&pose(-0.6)).0, p);
        let mut both = rigid;
        both.add_assign(ln, &other);
        let dense_both = dense + matrix(&Inertia6::from_body(ln, &other));
        assert!((matrix(&Inertia6::from_body(ln, &both)) - dense_both).norm() < 1e-13);
        let w = a.scale(ln, 0.5);
        let reduced = ia.minus_outer(ln, &a, &w);
        let expected = dense - vector(&a) * vector(&a).transpose() * 0.5;
        assert!((matrix(&reduced) - expected).norm() < 1e-13);
        let mut sum = ia;
        sum.add_assign(ln, &reduced);
        assert!((matrix(&sum) - dense - expected).norm() < 1e-13);
        let dot = vector(&a).dot(&vector(&b));
        assert!((a.dot(ln, b) - dot).abs() < 1e-14);
        assert_eq!(a.dot_b(ln, b).0, [a.dot(ln, b); 4]);
        let m = super::super::spatial::Motion {
            lin: Vector3::new(0.3, -1.0, 2.0),
            ang: Vector3::new(-0.4, 0.8, 0.1),
        };
        let motion_cross = m.cross_matrix() * vector(&b);
        assert!((vector(&a.cross_motion(ln, b)) - motion_cross).norm() < 1e-14);
        let force_cross = m.cross_force_matrix() * vector(&b);
        assert!((vector(&a.cross_force(ln, b)) - force_cross).norm() < 1e-14);
        // The fourth lane is not read.
        assert_eq!(lanes.sum(V4([1.0, 2.0, 4.0, f64::NAN])), 7.0);
        assert_eq!(
            lanes.div(V4([1.0, 2.0, 3.0, 4.0]), lanes.splat(2.0)).0,
            [0.5, 1.0, 1.5, 2.0]
        );
    }

    #[test]
    fn portable_lanes_agree_with_dense_algebra() {
        check(crate::simd::Portable);
    }

    #[test]
    fn best_lanes_agree_with_dense_algebra() {
        crate::simd::dispatch!(|lanes| check(lanes));
    }

    /// Sample `l` of a four-sample vector.
    fn lane3(v: &V4x3, l: usize) -> [u64; 3] {
        [
            v[0].0[l].to_bits(),
            v[1].0[l].to_bits(),
            v[2].0[l].to_bits(),
        ]
    }

    fn bits3(v: &V4) -> [u64; 3] {
        [v.0[0].to_bits(), v.0[1].to_bits(), v.0[2].to_bits()]
    }

    fn four(vs: [V4; 4]) -> V4x3 {
        std::array::from_fn(|c| V4(std::array::from_fn(|l| vs[l].0[c])))
    }

    fn four_spatial(s: [Spatial<V4>; 4]) -> Spatial<V4x3> {
        Spatial {
            lin: four(s.map(|s| s.lin)),
            ang: four(s.map(|s| s.ang)),
        }
    }

    fn same_spatial(four: &Spatial<V4x3>, l: usize, one: &Spatial<V4>) {
        assert_eq!(lane3(&four.lin, l), bits3(&one.lin), "lane {l} lin");
        assert_eq!(lane3(&four.ang, l), bits3(&one.ang), "lane {l} ang");
    }

    /// Four samples in one pass give every sample the bits it gets alone, operation by
    /// operation (fused multiply-adds included), on one lane implementation.
    fn four_samples_give_one_sample_bits<L: Lanes>(lanes: L) {
        let (one, many) = (OneSample(lanes), FourSamples(lanes));
        let body = body();
        let poses: [(M3<V4>, V4); 4] =
            std::array::from_fn(|l| one_pose(&pose(0.3 * l as f64 - 0.4)));
        let r4 = M3(std::array::from_fn(|c| four(poses.map(|(r, _)| r.0[c]))));
        let p4 = four(poses.map(|(_, p)| p));
        let rigid4 = BodyInertia::rigid_in_parent(many, &body, &r4, p4);
        let ia4 = Inertia6::from_body(many, &rigid4);
        let sample = |l: usize| {
            let k = l as f64;
            spatial([0.3 - k, -1.0, 2.0 * k, -0.4, 0.8 + k, 0.1 / (1.0 + k)])
        };
        let a4 = four_spatial(std::array::from_fn(sample));
        let b4 = four_spatial(std::array::from_fn(|l| sample(3 - l)));
        let f4 = ia4.apply(many, &a4);
        let g4 = rigid4.apply(many, &b4);
        let w4 = a4.scale_b(many, many.constant(0.25));
        let reduced4 = ia4.minus_outer(many, &a4, &w4);
        let cross4 = a4
            .cross_motion(many, b4)
            .add(many, a4.cross_force(many, b4));
        let dot4 = a4.dot(many, b4);
        for (l, (r, p)) in poses.iter().enumerate() {
            let rigid = BodyInertia::rigid_in_parent(one, &body, r, *p);
            let ia = Inertia6::from_body(one, &rigid);
            for k in 0..6 {
                same_spatial(&ia4.0[k], l, &ia.0[k]);
            }
            let (a, b) = (sample(l), sample(3 - l));
            same_spatial(&f4, l, &ia.apply(one, &a));
            same_spatial(&g4, l, &rigid.apply(one, &b));
            let reduced = ia.minus_outer(one, &a, &a.scale_b(one, one.constant(0.25)));
            for k in 0..6 {
                same_spatial(&reduced4.0[k], l, &reduced.0[k]);
            }
            let cross = a.cross_motion(one, b).add(one, a.cross_force(one, b));
            same_spatial(&cross4, l, &cross);
            assert_eq!(dot4.0[l].to_bits(), a.dot(one, b).to_bits());
        }
    }

    #[test]
    fn four_samples_give_one_sample_bits_on_portable_lanes() {
        four_samples_give_one_sample_bits(crate::simd::Portable);
    }

    #[test]
    fn four_samples_give_one_sample_bits_on_the_best_lanes() {
        crate::simd::dispatch!(|lanes| four_samples_give_one_sample_bits(lanes));
    }
}
