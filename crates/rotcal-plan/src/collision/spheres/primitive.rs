//! Posed primitives in world coordinates and their exact sphere tests.

use crate::collision::world::Obstacle;
use rotcal_core::model::Shape;

/// `max(v, 0)` as a plain select (vectorises to `maxpd`; `f64::max`'s NaN rules do not).
#[inline(always)]
pub(super) fn pos(v: f64) -> f64 {
    if v > 0.0 {
        v
    } else {
        0.0
    }
}

/// One posed primitive in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Primitive {
    /// Centre (world).
    pub centre: [f64; 3],
    /// World directions of the local x, y, z axes (rows: axis k = `axes[k]`).
    axes: [[f64; 3]; 3],
    kind: Kind,
    /// Half extents of the world-axis-aligned box around `centre` containing the primitive.
    pub aabb: [f64; 3],
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// Box of half extents `half` grown by `rounding`.
    RoundedBox { half: [f64; 3], rounding: f64 },
    /// Cylinder along local z.
    Cylinder { radius: f64, half_length: f64 },
}

impl Primitive {
    pub(super) fn new(o: &Obstacle) -> Option<Self> {
        let kind = match o.shape {
            Shape::Box { size } => Kind::RoundedBox {
                half: [size.x / 2.0, size.y / 2.0, size.z / 2.0],
                rounding: 0.0,
            },
            Shape::Sphere { radius } => Kind::RoundedBox {
                half: [0.0; 3],
                rounding: radius,
            },
            Shape::Capsule { radius, length } => Kind::RoundedBox {
                half: [0.0, 0.0, length.max(0.0) / 2.0],
                rounding: radius,
            },
            Shape::Cylinder { radius, length } => Kind::Cylinder {
                radius,
                half_length: length / 2.0,
            },
            _ => return None,
        };
        let m = o.origin.rotation.to_rotation_matrix().into_inner();
        let axes = std::array::from_fn(|k| std::array::from_fn(|i| m[(i, k)]));
        let aabb = std::array::from_fn(|i| match kind {
            Kind::RoundedBox { half, rounding } => {
                (0..3).map(|k| axes[k][i].abs() * half[k]).sum::<f64>() + rounding
            }
            Kind::Cylinder {
                radius,
                half_length,
            } => {
                let a: f64 = axes[2][i];
                half_length * a.abs() + radius * (1.0 - a * a).max(0.0).sqrt()
            }
        });
        let t = o.origin.translation.vector;
        Some(Self {
            centre: [t.x, t.y, t.z],
            axes,
            kind,
            aabb,
        })
    }

    /// Whether a ball (centre `p`, radius `r`) touches the primitive's world box.
    #[inline(always)]
    pub(super) fn box_touches(&self, p: [f64; 3], r: f64) -> bool {
        let e = |i: usize| pos((p[i] - self.centre[i]).abs() - self.aabb[i]);
        let (ex, ey, ez) = (e(0), e(1), e(2));
        ex * ex + ey * ey + ez * ez <= r * r
    }

    /// Whether a ball (centre `p`, radius `r`) touches the primitive.
    #[inline(always)]
    pub(super) fn touches(&self, p: [f64; 3], r: f64) -> bool {
        self.touches_in_lanes(&[[p[0]], [p[1]], [p[2]]], r, true)
    }

    /// Whether, in any of the lanes `l` of the centres `c[k][l]`, a ball of radius `r` touches
    /// the primitive (after touching its world box too, unless `skip_box`): the tests of
    /// [`Primitive::box_touches`] and [`Primitive::touches`] lane by lane, branch-free (the same
    /// bits, and it vectorises).
    #[inline(always)]
    pub(super) fn touches_in_lanes<const L: usize>(
        &self,
        c: &[[f64; L]; 3],
        r: f64,
        skip_box: bool,
    ) -> bool {
        let mut near = [true; L];
        if !skip_box {
            for (l, near) in near.iter_mut().enumerate() {
                *near = self.box_touches([c[0][l], c[1][l], c[2][l]], r);
            }
        }
        let d: [[f64; L]; 3] = std::array::from_fn(|k| c[k].map(|v| v - self.centre[k]));
        let local = |k: usize, l: usize| {
            self.axes[k][0] * d[0][l] + self.axes[k][1] * d[1][l] + self.axes[k][2] * d[2][l]
        };
        let mut any = false;
        match self.kind {
            Kind::RoundedBox { half, rounding } => {
                let rr = r + rounding;
                for (l, &near) in near.iter().enumerate() {
                    let e = |k: usize| pos(local(k, l).abs() - half[k]);
                    let (ex, ey, ez) = (e(0), e(1), e(2));
                    any |= near & (ex * ex + ey * ey + ez * ez <= rr * rr);
                }
            }
            Kind::Cylinder {
                radius,
                half_length,
            } => {
                for (l, &near) in near.iter().enumerate() {
                    let (lx, ly, lz) = (local(0, l), local(1, l), local(2, l));
                    let dr = pos((lx * lx + ly * ly).sqrt() - radius);
                    let dz = pos(lz.abs() - half_length);
                    any |= near & (dr * dr + dz * dz <= r * r);
                }
            }
        }
        any
    }

    /// Whether any of the balls `(x[i], y[i], z[i], r[i] + grow(i))` touches the primitive: a
    /// branch-free loop over the slices (vectorised), one match outside it.
    #[inline(always)]
    pub(super) fn touches_any(
        &self,
        x: &[f64],
        y: &[f64],
        z: &[f64],
        r: &[f64],
        grow: impl Fn(usize) -> f64,
    ) -> bool {
        let n = x.len().min(y.len()).min(z.len()).min(r.len());
        let (x, y, z, r) = (&x[..n], &y[..n], &z[..n], &r[..n]);
        let [a0, a1, a2] = self.axes;
        let [cx, cy, cz] = self.centre;
        let mut hit = false;
        match self.kind {
            Kind::RoundedBox { half, rounding } => {
                for i in 0..n {
                    let (dx, dy, dz) = (x[i] - cx, y[i] - cy, z[i] - cz);
                    let ex = pos((a0[0] * dx + a0[1] * dy + a0[2] * dz).abs() - half[0]);
                    let ey = pos((a1[0] * dx + a1[1] * dy + a1[2] * dz).abs() - half[1]);
                    let ez = pos((a2[0] * dx + a2[1] * dy + a2[2] * dz).abs() - half[2]);
                    let rr = r[i] + grow(i) + rounding;
                    hit |= ex * ex + ey * ey + ez * ez <= rr * rr;
                }
            }
            Kind::Cylinder {
                radius,
                half_length,
            } => {
                for i in 0..n {
                    let (dx, dy, dz) = (x[i] - cx, y[i] - cy, z[i] - cz);
                    let lx = a0[0] * dx + a0[1] * dy + a0[2] * dz;
                    let ly = a1[0] * dx + a1[1] * dy + a1[2] * dz;
                    let lz = a2[0] * dx + a2[1] * dy + a2[2] * dz;
                    let dr = pos((lx * lx + ly * ly).sqrt() - radius);
                    let dh = pos(lz.abs() - half_length);
                    let rr = r[i] + grow(i);
                    hit |= dr * dr + dh * dh <= rr * rr;
                }
            }
        }
        hit
    }
}
