//! Joint placements factored for fast composition.
//!
//! A placement rotation `P` is factored as `Rz(β) · Rx(α) · Rz(γ)` (z-x-z Euler angles,
//! stored as cosine/sine pairs, with identity factors left out). Composing a parent pose with
//! a placement and a joint rotation then costs two or three plane rotations of column pairs
//! instead of two 3x3 matrix products, keeps every value in registers, and is exact for the
//! right angles D-H tables and most URDFs use. Modified D-H placements are `Rx(α)` alone.
//! Rotations whose factoring would be ill-conditioned (α close to but not 0 or π) keep the
//! full matrix product.

use nalgebra::{IsometryMatrix3, Matrix3};
use serde::{Deserialize, Serialize};

use super::JointKind;
use crate::math::{Arith, Plain};
use crate::quad::{Frame, Real};

/// `(sin, cos)` of a plane rotation.
type SinCos = (f64, f64);

/// Entries closer than this to 0 or ±1 are snapped (as printed right angles give).
const SNAP: f64 = 1e-15;

/// Below this sin α the z-x-z factoring loses digits; the full product is used instead.
const MIN_SIN_ALPHA: f64 = 1e-3;

/// The middle factor `Rx(α)`: right angles (D-H twists of ±90°) swap two columns with a sign,
/// which is exact and half the work of a plane rotation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
enum XFactor {
    /// α = 0.
    Identity,
    /// α = ±90°, with sin α = ±1.
    Quarter(f64),
    /// Any other α.
    Turn(SinCos),
}

impl XFactor {
    fn from_pair(pair: Option<SinCos>) -> Self {
        match pair {
            None => Self::Identity,
            Some((s, 0.0)) => Self::Quarter(s),
            Some(sc) => Self::Turn(sc),
        }
    }

    /// Right-multiplies the column pair `(y, z)` by `Rx(α)`.
    #[inline(always)]
    fn apply<A: Arith, T: Real>(self, y: [T; 3], z: [T; 3]) -> ([T; 3], [T; 3]) {
        match self {
            Self::Identity => (y, z),
            Self::Quarter(s) => {
                let s = T::splat(s);
                (
                    [z[0] * s, z[1] * s, z[2] * s],
                    [-y[0] * s, -y[1] * s, -y[2] * s],
                )
            }
            Self::Turn(sc) => turn::<A, T>(y, z, splat_pair(sc)),
        }
    }
}

/// The factored rotation of a placement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
enum Factored {
    /// `Rz(β) · Rx(α) · Rz(γ)`; `None` marks an identity factor.
    Zxz {
        z1: Option<SinCos>,
        x: XFactor,
        z2: Option<SinCos>,
    },
    /// No well-conditioned factoring: multiply by the matrix.
    General(Matrix3<f64>),
}

/// A placement (translation and factored rotation) ready for fast composition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct FastPlacement {
    translation: [f64; 3],
    rotation: Factored,
}

fn snap(v: f64) -> f64 {
    if v.abs() < SNAP {
        0.0
    } else if (v.abs() - 1.0).abs() < SNAP {
        v.signum()
    } else {
        v
    }
}

/// A unit `(sin, cos)` pair from unnormalised components (snapped near right angles),
/// `None` for the identity.
fn unit_pair(s: f64, c: f64) -> Option<SinCos> {
    let n = s.hypot(c);
    let (s, c) = (snap(s / n), snap(c / n));
    (s != 0.0 || c != 1.0).then_some((s, c))
}

/// `(s, c)` in every lane.
#[inline(always)]
fn splat_pair<T: Real>((s, c): SinCos) -> (T, T) {
    (T::splat(s), T::splat(c))
}

/// Rotates the column pair `(a, b)` by `(s, c)`: `a' = a c + b s`, `b' = b c − a s`
/// (right-multiplication by a plane rotation about the third axis).
#[inline(always)]
fn turn<A: Arith, T: Real>(a: [T; 3], b: [T; 3], (s, c): (T, T)) -> ([T; 3], [T; 3]) {
    let m = A::madd::<T>;
    (
        [
            m(a[0], c, b[0] * s),
            m(a[1], c, b[1] * s),
            m(a[2], c, b[2] * s),
        ],
        [
            m(b[0], c, -(a[0] * s)),
            m(b[1], c, -(a[1] * s)),
            m(b[2], c, -(a[2] * s)),
        ],
    )
}

/// `(s₁, c₁) ∘ (s₂, c₂)`: sine and cosine of the summed angles.
#[inline(always)]
fn add_angles<T: Real>((s1, c1): (T, T), (s2, c2): (T, T)) -> (T, T) {
    (s1 * c2 + c1 * s2, c1 * c2 - s1 * s2)
}

impl FastPlacement {
    /// Factors `placement`'s rotation, replacing it by the exact product of the stored factors
    /// (entries within 1e-15 of 0 or ±1 snapped), so every algorithm sees the same rotation.
    pub(crate) fn factor(placement: &mut IsometryMatrix3<f64>) -> Self {
        let p = placement.rotation.matrix();
        let ca = snap(p[(2, 2)]);
        let sa = snap(p[(0, 2)].hypot(p[(1, 2)]));
        let rotation = if sa == 0.0 {
            // α = 0 or π: Rz(β) · Rx(α) with β from the first column.
            Factored::Zxz {
                z1: unit_pair(p[(1, 0)], p[(0, 0)]),
                x: XFactor::from_pair(unit_pair(0.0, ca.signum())),
                z2: None,
            }
        } else if sa >= MIN_SIN_ALPHA {
            Factored::Zxz {
                z1: unit_pair(p[(0, 2)], -p[(1, 2)]),
                x: XFactor::from_pair(unit_pair(sa, ca)),
                z2: unit_pair(p[(2, 0)], p[(2, 1)]),
            }
        } else {
            Factored::General(*p)
        };
        let fast = Self {
            translation: placement.translation.vector.into(),
            rotation,
        };
        if let Factored::Zxz { .. } = rotation {
            let exact = fast.fixed_pose::<Plain>(&IsometryMatrix3::identity());
            placement.rotation = exact.rotation;
        }
        fast
    }

    /// `parent · placement · motion(q)` for a joint of `kind` moving about / along its local z
    /// axis, with `sc = (sin q, cos q)` for a revolute joint (ignored for a prismatic one),
    /// lane by lane (the same bits in every lane).
    #[inline(always)]
    pub(crate) fn joint_frame<A: Arith, T: Real>(
        &self,
        parent: &Frame<T>,
        kind: JointKind,
        q: T,
        sc: (T, T),
    ) -> Frame<T> {
        match kind {
            JointKind::Revolute => self.compose::<A, T>(parent, Some(sc), None),
            JointKind::Prismatic => self.compose::<A, T>(parent, None, Some(q)),
        }
    }

    /// `parent · placement`, as for a fixed joint.
    #[inline(always)]
    pub(crate) fn fixed_pose<A: Arith>(
        &self,
        parent: &IsometryMatrix3<f64>,
    ) -> IsometryMatrix3<f64> {
        self.fixed_frame::<A, f64>(&Frame::from_isometry(parent))
            .to_isometry()
    }

    /// [`FastPlacement::fixed_pose`] lane by lane.
    #[inline(always)]
    pub(crate) fn fixed_frame<A: Arith, T: Real>(&self, parent: &Frame<T>) -> Frame<T> {
        self.compose::<A, T>(parent, None, None)
    }

    /// `parent · placement · Rz(spin) · Tz(slide)` (a zero `slide` adds nothing).
    #[inline(always)]
    fn compose<A: Arith, T: Real>(
        &self,
        parent: &Frame<T>,
        spin: Option<(T, T)>,
        slide: Option<T>,
    ) -> Frame<T> {
        let [c0, c1, c2] = parent.r;
        let p = parent.t;
        let [tx, ty, tz] = self.translation;
        let (tx, ty, tz) = (T::splat(tx), T::splat(ty), T::splat(tz));
        let m = A::madd::<T>;
        let mut t = [
            m(c2[0], tz, m(c1[0], ty, m(c0[0], tx, p[0]))),
            m(c2[1], tz, m(c1[1], ty, m(c0[1], tx, p[1]))),
            m(c2[2], tz, m(c1[2], ty, m(c0[2], tx, p[2]))),
        ];
        let (c0, c1, c2) = match self.rotation {
            Factored::Zxz { z1, x, z2 } => {
                let (mut c0, mut c1, mut c2) = (c0, c1, c2);
                if let Some(sc) = z1 {
                    (c0, c1) = turn::<A, T>(c0, c1, splat_pair(sc));
                }
                (c1, c2) = x.apply::<A, T>(c1, c2);
                let last = match (z2, spin) {
                    (Some(a), Some(b)) => Some(add_angles(splat_pair(a), b)),
                    (a, b) => a.map(splat_pair).or(b),
                };
                if let Some(sc) = last {
                    (c0, c1) = turn::<A, T>(c0, c1, sc);
                }
                (c0, c1, c2)
            }
            Factored::General(g) => {
                let c = [c0, c1, c2];
                let (mut d0, mut d1, d2) = (
                    product_column::<A, T>(&c, &g, 0),
                    product_column::<A, T>(&c, &g, 1),
                    product_column::<A, T>(&c, &g, 2),
                );
                if let Some(sc) = spin {
                    (d0, d1) = turn::<A, T>(d0, d1, sc);
                }
                (d0, d1, d2)
            }
        };
        if let Some(q) = slide {
            t = slide_along(t, c2, q);
        }
        Frame { r: [c0, c1, c2], t }
    }
}

/// Column `j` of `R · G` (`R` by columns): `Σₖ Rₖ G[k][j]`. A function, not a closure: see
/// [`crate::kinematics`]'s `joint_sin_cos` on target features.
#[inline(always)]
fn product_column<A: Arith, T: Real>(r: &[[T; 3]; 3], g: &Matrix3<f64>, j: usize) -> [T; 3] {
    let (g0, g1, g2) = (
        T::splat(g[(0, j)]),
        T::splat(g[(1, j)]),
        T::splat(g[(2, j)]),
    );
    let m = A::madd::<T>;
    [
        m(r[2][0], g2, m(r[1][0], g1, r[0][0] * g0)),
        m(r[2][1], g2, m(r[1][1], g1, r[0][1] * g0)),
        m(r[2][2], g2, m(r[1][2], g1, r[0][2] * g0)),
    ]
}

/// `t + axis · q` in the lanes where `q` is not zero (`t` as it is where it is).
#[inline(always)]
fn slide_along<T: Real>(t: [T; 3], axis: [T; 3], q: T) -> [T; 3] {
    let moved = [t[0] + axis[0] * q, t[1] + axis[1] * q, t[2] + axis[2] * q];
    std::array::from_fn(|k| {
        T::from_lanes(|l| {
            if q.lane(l) != 0.0 {
                moved[k].lane(l)
            } else {
                t[k].lane(l)
            }
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Translation3, UnitQuaternion, Vector3};

    fn check(rotation: Rotation3<f64>) {
        let mut m = IsometryMatrix3::from_parts(Translation3::new(0.1, -0.2, 0.3), rotation);
        let original = m;
        let fast = FastPlacement::factor(&mut m);
        assert!((m.rotation.matrix() - original.rotation.matrix()).norm() < 1e-14);
        let parent = IsometryMatrix3::from_parts(
            Translation3::new(0.4, 0.5, -0.6),
            Rotation3::from_euler_angles(0.3, -1.1, 2.0),
        );
        for (kind, q) in [(JointKind::Revolute, 0.7), (JointKind::Prismatic, 0.25)] {
            let motion = match kind {
                JointKind::Revolute => IsometryMatrix3::rotation(Vector3::z() * q),
                JointKind::Prismatic => IsometryMatrix3::translation(0.0, 0.0, q),
            };
            let expected = parent * original * motion;
            let got = fast
                .joint_frame::<Plain, f64>(&Frame::from_isometry(&parent), kind, q, q.sin_cos())
                .to_isometry();
            assert!((got.to_homogeneous() - expected.to_homogeneous()).norm() < 1e-14);
        }
        let got = fast.fixed_pose::<Plain>(&parent);
        assert!((got.to_homogeneous() - (parent * original).to_homogeneous()).norm() < 1e-14);
    }

    #[test]
    fn factoring_reproduces_every_kind_of_rotation() {
        check(Rotation3::identity());
        for angle in [0.3, -1.2, std::f64::consts::FRAC_PI_2, std::f64::consts::PI] {
            for axis in [Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis()] {
                check(Rotation3::from_axis_angle(&axis, angle));
            }
        }
        // α near (but not) zero falls back to the full product.
        check(Rotation3::from_euler_angles(1e-5, 0.0, 0.4));
        let q = UnitQuaternion::from_euler_angles(0.2, 0.9, -2.5);
        check(q.to_rotation_matrix());
    }

    #[test]
    fn right_angles_are_snapped_exactly() {
        let mut m = IsometryMatrix3::from_parts(
            Translation3::identity(),
            Rotation3::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2),
        );
        FastPlacement::factor(&mut m);
        let r = m.rotation.matrix();
        for v in r.iter() {
            assert!(*v == 0.0 || v.abs() == 1.0, "{r}");
        }
    }
}
