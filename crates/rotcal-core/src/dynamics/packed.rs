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

use nalgebra::{IsometryMatrix3, Matrix3, Vector3};

use super::spatial::RigidInertia;
use crate::simd::{Lanes, V4};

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
    pub fn madd<L: Lanes>(self, ln: L, s: f64, acc: V4) -> Self {
        ln.madd(self, ln.splat(s), acc)
    }

    /// Cross product `self × o`.
    #[inline(always)]
    pub fn cross<L: Lanes>(self, ln: L, o: V4) -> Self {
        ln.nmadd(ln.zxy(self), ln.yzx(o), ln.mul(ln.yzx(self), ln.zxy(o)))
    }

    /// Dot product.
    #[inline(always)]
    pub fn dot<L: Lanes>(self, ln: L, o: V4) -> f64 {
        ln.sum(ln.mul(self, o))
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
    pub fn mul<L: Lanes>(&self, ln: L, v: V4) -> V4 {
        let [c0, c1, c2] = self.0;
        let x = ln.mul(c0, ln.broadcast::<0>(v));
        ln.madd(
            c2,
            ln.broadcast::<2>(v),
            ln.madd(c1, ln.broadcast::<1>(v), x),
        )
    }

    /// `self · m · selfᵀ` (a rotation of the symmetric `m` when `self` is a rotation).
    #[inline(always)]
    pub fn conjugate<L: Lanes>(&self, ln: L, m: &M3) -> M3 {
        let t = M3([
            self.mul(ln, m.0[0]),
            self.mul(ln, m.0[1]),
            self.mul(ln, m.0[2]),
        ]);
        // Column j of t selfᵀ is Σₖ tₖ · self[j][k]: lane j of self's columns, broadcast.
        let [r0, r1, r2] = self.0;
        M3([
            t.mul_lanes(
                ln,
                ln.broadcast::<0>(r0),
                ln.broadcast::<0>(r1),
                ln.broadcast::<0>(r2),
            ),
            t.mul_lanes(
                ln,
                ln.broadcast::<1>(r0),
                ln.broadcast::<1>(r1),
                ln.broadcast::<1>(r2),
            ),
            t.mul_lanes(
                ln,
                ln.broadcast::<2>(r0),
                ln.broadcast::<2>(r1),
                ln.broadcast::<2>(r2),
            ),
        ])
    }

    /// `self · (x, y, z)` with the three components given broadcast in every lane.
    #[inline(always)]
    fn mul_lanes<L: Lanes>(&self, ln: L, x: V4, y: V4, z: V4) -> V4 {
        let [c0, c1, c2] = self.0;
        ln.madd(c2, z, ln.madd(c1, y, ln.mul(c0, x)))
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
    pub fn add<L: Lanes>(self, ln: L, o: Spatial) -> Self {
        Spatial {
            lin: ln.add(self.lin, o.lin),
            ang: ln.add(self.ang, o.ang),
        }
    }

    /// `self − o`.
    #[inline(always)]
    pub fn sub<L: Lanes>(self, ln: L, o: Spatial) -> Self {
        Spatial {
            lin: ln.sub(self.lin, o.lin),
            ang: ln.sub(self.ang, o.ang),
        }
    }

    /// `self · s`.
    #[inline(always)]
    pub fn scale<L: Lanes>(self, ln: L, s: f64) -> Self {
        let s = ln.splat(s);
        Spatial {
            lin: ln.mul(self.lin, s),
            ang: ln.mul(self.ang, s),
        }
    }

    /// `self · s + acc`.
    #[inline(always)]
    pub fn madd<L: Lanes>(self, ln: L, s: f64, acc: Spatial) -> Self {
        let s = ln.splat(s);
        Spatial {
            lin: ln.madd(self.lin, s, acc.lin),
            ang: ln.madd(self.ang, s, acc.ang),
        }
    }

    /// `self · s` with `s` given in every lane.
    #[inline(always)]
    pub fn scale_lanes<L: Lanes>(self, ln: L, s: V4) -> Self {
        Spatial {
            lin: ln.mul(self.lin, s),
            ang: ln.mul(self.ang, s),
        }
    }

    /// `self · s + acc` with `s` given in every lane.
    #[inline(always)]
    pub fn madd_lanes<L: Lanes>(self, ln: L, s: V4, acc: Spatial) -> Self {
        Spatial {
            lin: ln.madd(self.lin, s, acc.lin),
            ang: ln.madd(self.ang, s, acc.ang),
        }
    }

    /// `acc − self · s` with `s` given in every lane.
    #[inline(always)]
    pub fn nmadd_lanes<L: Lanes>(self, ln: L, s: V4, acc: Spatial) -> Self {
        Spatial {
            lin: ln.nmadd(self.lin, s, acc.lin),
            ang: ln.nmadd(self.ang, s, acc.ang),
        }
    }

    /// The pairing of a motion and a force (power), or a plain 6-D dot product.
    #[inline(always)]
    pub fn dot<L: Lanes>(self, ln: L, o: Spatial) -> f64 {
        ln.sum(ln.madd(self.lin, o.lin, ln.mul(self.ang, o.ang)))
    }

    /// [`Spatial::dot`] in every lane.
    #[inline(always)]
    pub fn dot_splat<L: Lanes>(self, ln: L, o: Spatial) -> V4 {
        ln.sum_splat(ln.madd(self.lin, o.lin, ln.mul(self.ang, o.ang)))
    }

    /// Motion cross product `self × m` (both motions).
    #[inline(always)]
    pub fn cross_motion<L: Lanes>(self, ln: L, m: Spatial) -> Spatial {
        Spatial {
            lin: ln.add(self.ang.cross(ln, m.lin), self.lin.cross(ln, m.ang)),
            ang: self.ang.cross(ln, m.ang),
        }
    }

    /// Dual cross product `self ×* f` (`self` a motion, `f` a force).
    #[inline(always)]
    pub fn cross_force<L: Lanes>(self, ln: L, f: Spatial) -> Spatial {
        Spatial {
            lin: self.ang.cross(ln, f.lin),
            ang: ln.add(self.ang.cross(ln, f.ang), self.lin.cross(ln, f.lin)),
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
    pub fn rigid_in_parent<L: Lanes>(ln: L, body: &RigidInertia, x: &IsometryMatrix3<f64>) -> Self {
        let r = M3::from_matrix(x.rotation.matrix());
        let p = V4::from_vector(&x.translation.vector);
        let m = body.mass;
        let hr = r.mul(ln, V4::from_vector(&body.h));
        let h = p.madd(ln, m, hr);
        // I_p = R I Rᵀ − hr pᵀ − p hᵀ + (p · (hr + h)) 1, with h = hr + m p.
        let rot = r.conjugate(ln, &M3::from_matrix(&body.rot));
        let diag = p.dot(ln, ln.add(hr, h));
        // Column k: rot_k − hr p_k − p h_k + diag e_k.
        let mut i0 = ln.nmadd(
            p,
            ln.broadcast::<0>(h),
            ln.nmadd(hr, ln.broadcast::<0>(p), rot.0[0]),
        );
        let mut i1 = ln.nmadd(
            p,
            ln.broadcast::<1>(h),
            ln.nmadd(hr, ln.broadcast::<1>(p), rot.0[1]),
        );
        let mut i2 = ln.nmadd(
            p,
            ln.broadcast::<2>(h),
            ln.nmadd(hr, ln.broadcast::<2>(p), rot.0[2]),
        );
        i0.0[0] += diag;
        i1.0[1] += diag;
        i2.0[2] += diag;
        // The linear-force rows: m 1 and −[h], built by lane permutes and constant masks
        // (whole-vector stores instead of assembling lanes).
        let (hzy, hxz, hyx) = (
            ln.permute::<0b11_01_10_11>(h), // (0, hz, hy, 0)
            ln.permute::<0b11_00_11_10>(h), // (hz, 0, hx, 0)
            ln.permute::<0b11_11_00_01>(h), // (hy, hx, 0, 0)
        );
        let m = ln.splat(m);
        // [h] e_k, the k-th column of the cross-product matrix of h, and −[h] e_k.
        let skew = [
            ln.mul(hzy, V4([0.0, 1.0, -1.0, 0.0])),
            ln.mul(hxz, V4([-1.0, 0.0, 1.0, 0.0])),
            ln.mul(hyx, V4([1.0, -1.0, 0.0, 0.0])),
        ];
        let neg = [
            ln.mul(hzy, V4([0.0, -1.0, 1.0, 0.0])),
            ln.mul(hxz, V4([1.0, 0.0, -1.0, 0.0])),
            ln.mul(hyx, V4([-1.0, 1.0, 0.0, 0.0])),
        ];
        Inertia6([
            Spatial {
                lin: ln.mul(m, V4::new(1.0, 0.0, 0.0)),
                ang: skew[0],
            },
            Spatial {
                lin: ln.mul(m, V4::new(0.0, 1.0, 0.0)),
                ang: skew[1],
            },
            Spatial {
                lin: ln.mul(m, V4::new(0.0, 0.0, 1.0)),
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
    pub fn apply<L: Lanes>(&self, ln: L, m: &Spatial) -> Spatial {
        let c = &self.0;
        let (l, w) = (m.lin, m.ang);
        let (l0, l1, l2) = (
            ln.broadcast::<0>(l),
            ln.broadcast::<1>(l),
            ln.broadcast::<2>(l),
        );
        let (w0, w1, w2) = (
            ln.broadcast::<0>(w),
            ln.broadcast::<1>(w),
            ln.broadcast::<2>(w),
        );
        // Two partial sums (linear and angular inputs) for a shorter dependency chain.
        let lin_a = ln.madd(c[2].lin, l2, ln.madd(c[1].lin, l1, ln.mul(c[0].lin, l0)));
        let lin_b = ln.madd(c[5].lin, w2, ln.madd(c[4].lin, w1, ln.mul(c[3].lin, w0)));
        let ang_a = ln.madd(c[2].ang, l2, ln.madd(c[1].ang, l1, ln.mul(c[0].ang, l0)));
        let ang_b = ln.madd(c[5].ang, w2, ln.madd(c[4].ang, w1, ln.mul(c[3].ang, w0)));
        Spatial {
            lin: ln.add(lin_a, lin_b),
            ang: ln.add(ang_a, ang_b),
        }
    }

    /// `self − u wᵀ` (with `w = u / d`, the rank-one reduction `IA − U Uᵀ / D`).
    #[inline(always)]
    pub fn minus_outer<L: Lanes>(&self, ln: L, u: &Spatial, w: &Spatial) -> Self {
        let c = &self.0;
        let (l, a) = (u.lin, u.ang);
        // The broadcasts depend on `u` only, so they are ready before `w`.
        let uk = [
            ln.broadcast::<0>(l),
            ln.broadcast::<1>(l),
            ln.broadcast::<2>(l),
            ln.broadcast::<0>(a),
            ln.broadcast::<1>(a),
            ln.broadcast::<2>(a),
        ];
        let mut out = *self;
        for k in 0..6 {
            out.0[k] = w.nmadd_lanes(ln, uk[k], c[k]);
        }
        out
    }

    /// `self += o`.
    #[inline(always)]
    pub fn add_assign<L: Lanes>(&mut self, ln: L, o: &Inertia6) {
        for k in 0..6 {
            self.0[k] = self.0[k].add(ln, o.0[k]);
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
    fn check<L: Lanes>(ln: L) {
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
        let ia = Inertia6::rigid_in_parent(ln, &body, &x);
        let dense = body.in_parent(&x).matrix();
        assert!((matrix(&ia) - dense).norm() < 1e-13);
        let (a, b) = (
            spatial([0.3, -1.0, 2.0, -0.4, 0.8, 0.1]),
            spatial([1.0, 2.0, -0.5, 0.2, -0.3, 0.9]),
        );
        assert!((vector(&ia.apply(ln, &a)) - dense * vector(&a)).norm() < 1e-13);
        let w = a.scale_lanes(ln, ln.splat(0.5));
        let reduced = ia.minus_outer(ln, &a, &w);
        let expected = dense - vector(&a) * vector(&a).transpose() * 0.5;
        assert!((matrix(&reduced) - expected).norm() < 1e-13);
        let mut sum = ia;
        sum.add_assign(ln, &reduced);
        assert!((matrix(&sum) - dense - expected).norm() < 1e-13);
        let dot = vector(&a).dot(&vector(&b));
        assert!((a.dot(ln, b) - dot).abs() < 1e-14);
        assert_eq!(a.dot_splat(ln, b).0, [a.dot(ln, b); 4]);
        let m = super::super::spatial::Motion {
            lin: Vector3::new(0.3, -1.0, 2.0),
            ang: Vector3::new(-0.4, 0.8, 0.1),
        };
        let motion_cross = m.cross_matrix() * vector(&b);
        assert!((vector(&a.cross_motion(ln, b)) - motion_cross).norm() < 1e-14);
        let force_cross = m.cross_force_matrix() * vector(&b);
        assert!((vector(&a.cross_force(ln, b)) - force_cross).norm() < 1e-14);
        let sum_lanes = ln.sum(V4([1.0, 2.0, 4.0, 8.0]));
        assert_eq!(sum_lanes, 15.0);
        assert_eq!(
            ln.div(V4([1.0, 2.0, 3.0, 4.0]), ln.splat(2.0)).0,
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
}
