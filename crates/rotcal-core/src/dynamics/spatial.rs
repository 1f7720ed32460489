//! Spatial (6-D) algebra for the recursive algorithms, in Pinocchio's convention: linear part
//! first, every quantity expressed in some joint frame about that frame's origin.
//!
//! Transforms are the joint poses `parent ← child` as [`IsometryMatrix3`] (rotation `R`,
//! translation `p`); `in_parent` / `in_child` express a quantity across one such pose. All types
//! are small `Copy` values built from fixed-size nalgebra types, so the hot loops never
//! allocate.

use std::ops::{Add, AddAssign, Sub};

use nalgebra::{IsometryMatrix3, Matrix3, Matrix6, Vector3, Vector6};

use crate::math::skew;
use crate::model::Inertia;

/// `R · m · Rᵀ` for a symmetric `m` (only its lower triangle is read): the lower triangle of
/// the product is computed and mirrored.
#[inline(always)]
fn rotate_symmetric(r: &Matrix3<f64>, m: &Matrix3<f64>) -> Matrix3<f64> {
    let (m00, m10, m20, m11, m21, m22) = (
        m[(0, 0)],
        m[(1, 0)],
        m[(2, 0)],
        m[(1, 1)],
        m[(2, 1)],
        m[(2, 2)],
    );
    // Row i of R times m, then dotted with row j of R.
    let rm = |i: usize| {
        let (a, b, c) = (r[(i, 0)], r[(i, 1)], r[(i, 2)]);
        Vector3::new(
            a * m00 + b * m10 + c * m20,
            a * m10 + b * m11 + c * m21,
            a * m20 + b * m21 + c * m22,
        )
    };
    let row = |i: usize| Vector3::new(r[(i, 0)], r[(i, 1)], r[(i, 2)]);
    let (t0, t1, t2) = (rm(0), rm(1), rm(2));
    let (r0, r1, r2) = (row(0), row(1), row(2));
    let (x00, x10, x20) = (t0.dot(&r0), t1.dot(&r0), t2.dot(&r0));
    let (x11, x21, x22) = (t1.dot(&r1), t2.dot(&r1), t2.dot(&r2));
    Matrix3::new(x00, x10, x20, x10, x11, x21, x20, x21, x22)
}

/// `m v`, written out (faster than nalgebra's generic product for 3 x 3).
#[inline(always)]
fn mul(m: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    m.column(0) * v.x + m.column(1) * v.y + m.column(2) * v.z
}

/// The outer product `a bᵀ`, written out (nalgebra's generic product is slower for 3 x 1 x 3).
#[inline(always)]
fn outer(a: &Vector3<f64>, b: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(
        a.x * b.x,
        a.x * b.y,
        a.x * b.z,
        a.y * b.x,
        a.y * b.y,
        a.y * b.z,
        a.z * b.x,
        a.z * b.y,
        a.z * b.z,
    )
}

/// A spatial motion vector (twist or spatial acceleration): linear part (m/s) at the frame
/// origin, angular part (rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Motion {
    pub lin: Vector3<f64>,
    pub ang: Vector3<f64>,
}

/// A spatial force vector (wrench): force (N) and moment about the frame origin (N·m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Force {
    pub lin: Vector3<f64>,
    pub ang: Vector3<f64>,
}

impl Motion {
    /// The zero vector.
    #[inline(always)]
    pub fn zero() -> Self {
        Self {
            lin: Vector3::zeros(),
            ang: Vector3::zeros(),
        }
    }

    /// `self · s`.
    #[inline(always)]
    pub fn scaled(&self, s: f64) -> Motion {
        Motion {
            lin: self.lin * s,
            ang: self.ang * s,
        }
    }

    /// Motion cross product `self × m`.
    #[inline(always)]
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion {
            lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
            ang: self.ang.cross(&m.ang),
        }
    }

    /// As a 6-vector `(lin, ang)`.
    pub fn to_vector(self) -> Vector6<f64> {
        Vector6::new(
            self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z,
        )
    }

    /// The matrix of `self ×` acting on motion 6-vectors.
    pub fn cross_matrix(&self) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        let w = skew(&self.ang);
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(&self.lin));
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
        m
    }

    /// The matrix of `self ×*` acting on force 6-vectors (`-(self ×)ᵀ`).
    pub fn cross_force_matrix(&self) -> Matrix6<f64> {
        -self.cross_matrix().transpose()
    }
}

impl Add for Motion {
    type Output = Motion;
    #[inline(always)]
    fn add(self, o: Motion) -> Motion {
        Motion {
            lin: self.lin + o.lin,
            ang: self.ang + o.ang,
        }
    }
}

impl AddAssign for Motion {
    #[inline(always)]
    fn add_assign(&mut self, o: Motion) {
        self.lin += o.lin;
        self.ang += o.ang;
    }
}

impl Force {
    /// The matrix of `m ↦ m ×* self` acting on motion 6-vectors (Featherstone's `×̄*`).
    pub fn cross_bar_matrix(&self) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        let f = -skew(&self.lin);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&f);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&f);
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(-skew(&self.ang)));
        m
    }
}

impl Add for Force {
    type Output = Force;
    #[inline(always)]
    fn add(self, o: Force) -> Force {
        Force {
            lin: self.lin + o.lin,
            ang: self.ang + o.ang,
        }
    }
}

impl Sub for Force {
    type Output = Force;
    #[inline(always)]
    fn sub(self, o: Force) -> Force {
        Force {
            lin: self.lin - o.lin,
            ang: self.ang - o.ang,
        }
    }
}

impl AddAssign for Force {
    #[inline(always)]
    fn add_assign(&mut self, o: Force) {
        self.lin += o.lin;
        self.ang += o.ang;
    }
}

/// A rigid-body spatial inertia in compact form: mass, first moment `h = m c` and rotational
/// inertia about the frame origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RigidInertia {
    pub mass: f64,
    pub h: Vector3<f64>,
    pub rot: Matrix3<f64>,
}

impl RigidInertia {
    /// From inertial parameters in the same frame.
    pub fn from_inertia(i: &Inertia) -> Self {
        Self {
            mass: i.mass,
            h: i.com * i.mass,
            rot: i.inertia_at_origin(),
        }
    }

    /// Momentum `I · m`.
    #[inline(always)]
    pub fn apply(&self, m: &Motion) -> Force {
        Force {
            lin: m.lin * self.mass + m.ang.cross(&self.h),
            ang: mul(&self.rot, &m.ang) + self.h.cross(&m.lin),
        }
    }

    /// The inertia of the child frame of `x` expressed in the parent frame.
    #[inline(always)]
    pub fn in_parent(&self, x: &IsometryMatrix3<f64>) -> RigidInertia {
        let r = x.rotation.matrix();
        let p = x.translation.vector;
        let hr = mul(r, &self.h);
        // I_p = R I Rᵀ − [p][Rh] − [Rh][p] − m [p]², with [a][b] = b aᵀ − (a·b) 1.
        let mp = p * self.mass;
        let mut rot = rotate_symmetric(r, &self.rot) - outer(&hr, &p) - outer(&p, &(hr + mp));
        let diag = 2.0 * p.dot(&hr) + mp.dot(&p);
        rot[(0, 0)] += diag;
        rot[(1, 1)] += diag;
        rot[(2, 2)] += diag;
        RigidInertia {
            mass: self.mass,
            h: hr + mp,
            rot,
        }
    }

    /// The 6 x 6 matrix `[[m 1, -[h]], [[h], I]]`.
    pub fn matrix(&self) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        let h = skew(&self.h);
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * self.mass));
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-h));
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&h);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rot);
        m
    }
}

impl AddAssign for RigidInertia {
    #[inline(always)]
    fn add_assign(&mut self, o: RigidInertia) {
        self.mass += o.mass;
        self.h += o.h;
        self.rot += o.rot;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{rot_x, rot_z};
    use nalgebra::{Rotation3, Translation3};

    fn pose() -> IsometryMatrix3<f64> {
        IsometryMatrix3::from_parts(
            Translation3::new(0.3, -0.2, 0.5),
            Rotation3::from(rot_z(0.7) * rot_x(-1.1)),
        )
    }

    /// The 6 x 6 motion transform child → parent.
    fn motion_matrix(x: &IsometryMatrix3<f64>) -> Matrix6<f64> {
        let r = *x.rotation.matrix();
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        m.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(skew(&x.translation.vector) * r));
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
        m
    }

    fn force_vector(f: &Force) -> Vector6<f64> {
        Vector6::new(f.lin.x, f.lin.y, f.lin.z, f.ang.x, f.ang.y, f.ang.z)
    }

    fn body() -> RigidInertia {
        let i = Inertia::from_components(
            2.5,
            Vector3::new(0.1, 0.05, -0.2),
            [0.04, 0.05, 0.03, 0.004, -0.002, 0.001],
        )
        .unwrap();
        RigidInertia::from_inertia(&i)
    }

    #[test]
    fn transforms_agree_with_6x6_matrices() {
        let x = pose();
        let xm = motion_matrix(&x);
        let xm_inv = xm.try_inverse().unwrap();
        let v = Motion {
            lin: Vector3::new(0.3, -1.0, 2.0),
            ang: Vector3::new(-0.4, 0.8, 0.1),
        };
        let i = body();
        let expected = xm_inv.transpose() * i.matrix() * xm_inv;
        assert!((i.in_parent(&x).matrix() - expected).norm() < 1e-13);
        let f = i.apply(&v);
        let fv = force_vector(&f);
        assert!((fv - i.matrix() * v.to_vector()).norm() < 1e-14);
        let w = Motion {
            lin: Vector3::new(1.0, 2.0, -0.5),
            ang: Vector3::new(0.2, -0.3, 0.9),
        };
        assert!((v.cross(&w).to_vector() - v.cross_matrix() * w.to_vector()).norm() < 1e-14);
        // m ×* f two ways: -(m ×)ᵀ f and f's ×̄* matrix applied to m.
        let vfv = v.cross_force_matrix() * fv;
        assert!((vfv - f.cross_bar_matrix() * v.to_vector()).norm() < 1e-14);
    }
}
