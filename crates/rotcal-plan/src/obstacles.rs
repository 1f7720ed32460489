//! Exact obstacle geometry for the paper's point maps: circles and convex polygons (rectangles,
//! hexagons) in 2-D; spheres and vertical prisms (boxes, hexagonal prisms) in 3-D.
//!
//! Every shape answers three questions exactly: does it contain a point, does it touch a
//! segment (touching counts as collision), and what is the signed Euclidean distance from a point
//! to its boundary (negative inside). A vertical prism is a convex polygon in `xy` times an
//! interval in `z`, so its signed distance is exact as well: outside both factors it is the
//! hypotenuse of the two factor distances, otherwise their maximum.

use crate::error::{PlanError, Result};
use crate::kdtree::squared_distance;

/// What the point maps need from an obstacle in `N` dimensions.
pub trait Shape<const N: usize> {
    /// Whether `p` lies inside or on the boundary.
    fn contains(&self, p: &[f64; N]) -> bool;
    /// Whether the closed segment `a`–`b` touches the shape.
    fn intersects_segment(&self, a: &[f64; N], b: &[f64; N]) -> bool;
    /// Signed Euclidean distance from `p` to the boundary, negative inside.
    fn signed_distance(&self, p: &[f64; N]) -> f64;
    /// Axis-aligned bounding box `(lower, upper)`.
    fn aabb(&self) -> ([f64; N], [f64; N]);
}

fn check_finite(values: &[f64], what: &str) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(PlanError::InvalidGeometry(format!("non-finite {what}")))
    }
}

/// A disc (`N = 2`) or ball (`N = 3`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ball<const N: usize> {
    /// Centre.
    pub center: [f64; N],
    /// Radius (> 0).
    pub radius: f64,
}

impl<const N: usize> Ball<N> {
    /// A ball; errors on a non-positive radius or non-finite values.
    pub fn new(center: [f64; N], radius: f64) -> Result<Self> {
        check_finite(&center, "ball centre")?;
        if !(radius > 0.0 && radius.is_finite()) {
            return Err(PlanError::InvalidGeometry(format!(
                "ball radius {radius} must be > 0"
            )));
        }
        Ok(Self { center, radius })
    }
}

impl<const N: usize> Shape<N> for Ball<N> {
    fn contains(&self, p: &[f64; N]) -> bool {
        squared_distance(p, &self.center) <= self.radius * self.radius
    }

    fn intersects_segment(&self, a: &[f64; N], b: &[f64; N]) -> bool {
        let (mut ab2, mut dot) = (0.0, 0.0);
        for i in 0..N {
            let ab = b[i] - a[i];
            ab2 += ab * ab;
            dot += (self.center[i] - a[i]) * ab;
        }
        let t = if ab2 > 0.0 {
            (dot / ab2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let mut d2 = 0.0;
        for i in 0..N {
            let d = a[i] + t * (b[i] - a[i]) - self.center[i];
            d2 += d * d;
        }
        d2 <= self.radius * self.radius
    }

    fn signed_distance(&self, p: &[f64; N]) -> f64 {
        squared_distance(p, &self.center).sqrt() - self.radius
    }

    fn aabb(&self) -> ([f64; N], [f64; N]) {
        let lo = self.center.map(|c| c - self.radius);
        let hi = self.center.map(|c| c + self.radius);
        (lo, hi)
    }
}

/// A convex polygon in the plane, stored counter-clockwise with outward edge half-planes
/// `n · p <= c`.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvexPolygon {
    vertices: Vec<[f64; 2]>,
    /// Outward unit normals and offsets, one per edge `vertices[i] -> vertices[i + 1]`.
    planes: Vec<([f64; 2], f64)>,
}

impl ConvexPolygon {
    /// A polygon from its vertices in either orientation; errors when there are fewer than three,
    /// when the polygon is not strictly convex, or on non-finite values.
    pub fn new(mut vertices: Vec<[f64; 2]>) -> Result<Self> {
        if vertices.len() < 3 {
            return Err(PlanError::InvalidGeometry(format!(
                "polygon needs at least 3 vertices, got {}",
                vertices.len()
            )));
        }
        check_finite(vertices.as_flattened(), "polygon vertex")?;
        let n = vertices.len();
        let cross = |v: &[[f64; 2]], i: usize| {
            let (a, b, c) = (v[i], v[(i + 1) % n], v[(i + 2) % n]);
            (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])
        };
        let area2: f64 = (0..n)
            .map(|i| {
                let (a, b) = (vertices[i], vertices[(i + 1) % n]);
                a[0] * b[1] - a[1] * b[0]
            })
            .sum();
        if area2 < 0.0 {
            vertices.reverse();
        }
        if (0..n).any(|i| cross(&vertices, i) <= 0.0) {
            return Err(PlanError::InvalidGeometry(
                "polygon is not strictly convex (or has repeated vertices)".into(),
            ));
        }
        let planes = (0..n)
            .map(|i| {
                let (a, b) = (vertices[i], vertices[(i + 1) % n]);
                let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
                let len = ex.hypot(ey);
                let normal = [ey / len, -ex / len];
                (normal, normal[0] * a[0] + normal[1] * a[1])
            })
            .collect();
        Ok(Self { vertices, planes })
    }

    /// A rectangle of full side lengths `size`, centred on `center`, rotated by `angle` (rad).
    pub fn rectangle(center: [f64; 2], size: [f64; 2], angle: f64) -> Result<Self> {
        if !(size[0] > 0.0 && size[1] > 0.0) {
            return Err(PlanError::InvalidGeometry(format!(
                "rectangle size {size:?} must be > 0"
            )));
        }
        let (hx, hy) = (size[0] / 2.0, size[1] / 2.0);
        Self::new(place(
            center,
            angle,
            &[[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]],
        ))
    }

    /// A regular polygon with `sides` vertices on a circle of `circumradius`, first vertex at
    /// angle `angle` (rad). `sides = 6` is the paper's hexagon.
    pub fn regular(center: [f64; 2], circumradius: f64, sides: usize, angle: f64) -> Result<Self> {
        if circumradius.is_nan() || circumradius <= 0.0 || sides < 3 {
            return Err(PlanError::InvalidGeometry(format!(
                "regular polygon needs circumradius > 0 and >= 3 sides, got {circumradius}, {sides}"
            )));
        }
        let local: Vec<[f64; 2]> = (0..sides)
            .map(|k| {
                let t = 2.0 * std::f64::consts::PI * k as f64 / sides as f64;
                [circumradius * t.cos(), circumradius * t.sin()]
            })
            .collect();
        Self::new(place(center, angle, &local))
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }

    /// Largest half-plane violation `max(n · p - c)`; `<= 0` inside.
    fn max_plane(&self, p: &[f64; 2]) -> f64 {
        self.planes
            .iter()
            .map(|(n, c)| n[0] * p[0] + n[1] * p[1] - c)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    fn signed_distance_2d(&self, p: &[f64; 2]) -> f64 {
        let m = self.max_plane(p);
        if m <= 0.0 {
            return m;
        }
        let n = self.vertices.len();
        (0..n)
            .map(|i| point_segment_distance(p, &self.vertices[i], &self.vertices[(i + 1) % n]))
            .fold(f64::INFINITY, f64::min)
    }

    fn bbox(&self) -> ([f64; 2], [f64; 2]) {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for v in &self.vertices {
            for i in 0..2 {
                lo[i] = lo[i].min(v[i]);
                hi[i] = hi[i].max(v[i]);
            }
        }
        (lo, hi)
    }
}

fn place(center: [f64; 2], angle: f64, local: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let (s, c) = angle.sin_cos();
    local
        .iter()
        .map(|v| {
            [
                center[0] + c * v[0] - s * v[1],
                center[1] + s * v[0] + c * v[1],
            ]
        })
        .collect()
}

fn point_segment_distance(p: &[f64; 2], a: &[f64; 2], b: &[f64; 2]) -> f64 {
    let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
    let t = (((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / (ex * ex + ey * ey)).clamp(0.0, 1.0);
    (p[0] - a[0] - t * ex).hypot(p[1] - a[1] - t * ey)
}

/// Cyrus–Beck clipping of the segment `a + t (b - a)`, `t in [0, 1]`, against half-spaces given
/// as `(n · a - c, n · (b - a))` pairs; true when a non-empty part survives.
fn clip_survives(terms: impl Iterator<Item = (f64, f64)>) -> bool {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (num, den) in terms {
        // Constraint: num + t den <= 0.
        if den == 0.0 {
            if num > 0.0 {
                return false;
            }
        } else {
            let t = -num / den;
            if den < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

impl Shape<2> for ConvexPolygon {
    fn contains(&self, p: &[f64; 2]) -> bool {
        self.planes
            .iter()
            .all(|(n, c)| n[0] * p[0] + n[1] * p[1] <= *c)
    }

    fn intersects_segment(&self, a: &[f64; 2], b: &[f64; 2]) -> bool {
        let d = [b[0] - a[0], b[1] - a[1]];
        clip_survives(
            self.planes
                .iter()
                .map(|(n, c)| (n[0] * a[0] + n[1] * a[1] - c, n[0] * d[0] + n[1] * d[1])),
        )
    }

    fn signed_distance(&self, p: &[f64; 2]) -> f64 {
        self.signed_distance_2d(p)
    }

    fn aabb(&self) -> ([f64; 2], [f64; 2]) {
        self.bbox()
    }
}

/// A vertical prism: a convex polygon in `xy` extruded over `z in [z_min, z_max]` (boxes,
/// hexagonal prisms).
#[derive(Debug, Clone, PartialEq)]
pub struct Prism {
    /// The cross-section.
    pub section: ConvexPolygon,
    /// Bottom face height.
    pub z_min: f64,
    /// Top face height.
    pub z_max: f64,
}

impl Prism {
    /// A prism; errors when `z_min >= z_max`.
    pub fn new(section: ConvexPolygon, z_min: f64, z_max: f64) -> Result<Self> {
        check_finite(&[z_min, z_max], "prism height")?;
        if z_min >= z_max {
            return Err(PlanError::InvalidGeometry(format!(
                "prism z range [{z_min}, {z_max}] is empty"
            )));
        }
        Ok(Self {
            section,
            z_min,
            z_max,
        })
    }

    /// A regular hexagonal prism (the obstacles of the paper's Figure 8).
    pub fn hexagonal(
        center: [f64; 2],
        circumradius: f64,
        z_min: f64,
        z_max: f64,
        yaw: f64,
    ) -> Result<Self> {
        Self::new(
            ConvexPolygon::regular(center, circumradius, 6, yaw)?,
            z_min,
            z_max,
        )
    }

    /// A box of full side lengths `size` centred on `center`, rotated by `yaw` about `z`.
    pub fn cuboid(center: [f64; 3], size: [f64; 3], yaw: f64) -> Result<Self> {
        if size[2].is_nan() || size[2] <= 0.0 {
            return Err(PlanError::InvalidGeometry(format!(
                "box size {size:?} must be > 0"
            )));
        }
        let section = ConvexPolygon::rectangle([center[0], center[1]], [size[0], size[1]], yaw)?;
        Self::new(
            section,
            center[2] - size[2] / 2.0,
            center[2] + size[2] / 2.0,
        )
    }
}

impl Shape<3> for Prism {
    fn contains(&self, p: &[f64; 3]) -> bool {
        p[2] >= self.z_min && p[2] <= self.z_max && self.section.contains(&[p[0], p[1]])
    }

    fn intersects_segment(&self, a: &[f64; 3], b: &[f64; 3]) -> bool {
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let sides = self
            .section
            .planes
            .iter()
            .map(|(n, c)| (n[0] * a[0] + n[1] * a[1] - c, n[0] * d[0] + n[1] * d[1]));
        let caps = [(a[2] - self.z_max, d[2]), (self.z_min - a[2], -d[2])];
        clip_survives(caps.into_iter().chain(sides))
    }

    fn signed_distance(&self, p: &[f64; 3]) -> f64 {
        let dxy = self.section.signed_distance_2d(&[p[0], p[1]]);
        let dz = (self.z_min - p[2]).max(p[2] - self.z_max);
        if dxy > 0.0 && dz > 0.0 {
            dxy.hypot(dz)
        } else {
            dxy.max(dz)
        }
    }

    fn aabb(&self) -> ([f64; 3], [f64; 3]) {
        let (lo, hi) = self.section.bbox();
        ([lo[0], lo[1], self.z_min], [hi[0], hi[1], self.z_max])
    }
}

/// A 2-D map obstacle.
#[derive(Debug, Clone, PartialEq)]
pub enum Obstacle2 {
    /// A disc.
    Circle(Ball<2>),
    /// A convex polygon (rectangle, hexagon ...).
    Polygon(ConvexPolygon),
}

/// A 3-D map obstacle.
#[derive(Debug, Clone, PartialEq)]
pub enum Obstacle3 {
    /// A ball.
    Sphere(Ball<3>),
    /// A vertical prism (box, hexagonal prism ...).
    Prism(Prism),
}

macro_rules! delegate_shape {
    ($ty:ty, $n:literal, $($variant:ident),+) => {
        impl Shape<$n> for $ty {
            fn contains(&self, p: &[f64; $n]) -> bool {
                match self { $(Self::$variant(s) => s.contains(p)),+ }
            }
            fn intersects_segment(&self, a: &[f64; $n], b: &[f64; $n]) -> bool {
                match self { $(Self::$variant(s) => s.intersects_segment(a, b)),+ }
            }
            fn signed_distance(&self, p: &[f64; $n]) -> f64 {
                match self { $(Self::$variant(s) => s.signed_distance(p)),+ }
            }
            fn aabb(&self) -> ([f64; $n], [f64; $n]) {
                match self { $(Self::$variant(s) => s.aabb()),+ }
            }
        }
    };
}

delegate_shape!(Obstacle2, 2, Circle, Polygon);
delegate_shape!(Obstacle3, 3, Sphere, Prism);
