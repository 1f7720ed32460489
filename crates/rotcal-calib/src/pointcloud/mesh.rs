//! Triangle meshes: part meshes read from STL, OBJ, Collada or PLY files (through the
//! workspace's one reader, [`rotcal_core::mesh`]), area-weighted seeded surface sampling,
//! closest points on triangles, and procedural workpieces (box, box with a bore, L-bracket,
//! cylinder).
//!
//! Triangles are wound counter-clockwise seen from outside, so `(b - a) × (c - a)` is the
//! outward normal.

use nalgebra::{Isometry3, Point3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use rotcal_core::mesh::{enclosed_volume, surface_area, MeshFormat, TriMesh};

use super::cloud::{check_points, PointCloud};
use crate::error::{CalibError, Result};

/// The most points [`TriangleMesh::sample`] draws (with normals, about 1 GB).
pub const MAX_MESH_SAMPLES: usize = 20_000_000;

/// The most segments of [`TriangleMesh::cylinder`] and of the bore of
/// [`TriangleMesh::box_with_bore`].
pub const MAX_CYLINDER_SEGMENTS: usize = 100_000;

/// An indexed triangle mesh (m).
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct TriangleMesh {
    vertices: Vec<Point3<f64>>,
    triangles: Vec<[u32; 3]>,
}

/// Points sampled on a mesh: the cloud (with the outward face normals) and the triangle each
/// point lies on.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshSample {
    /// The points with their face normals.
    pub cloud: PointCloud,
    /// Triangle index of each point.
    pub triangle: Vec<u32>,
}

impl TriangleMesh {
    /// A mesh; vertices finite, indices in range, at least one triangle of positive area.
    pub fn new(vertices: Vec<Point3<f64>>, triangles: Vec<[u32; 3]>) -> Result<Self> {
        check_points("mesh vertex", &vertices)?;
        if let Some(t) = triangles
            .iter()
            .position(|t| t.iter().any(|&i| i as usize >= vertices.len()))
        {
            return Err(CalibError::InvalidArgument(format!(
                "triangle {t} indexes a vertex beyond the {} vertices",
                vertices.len()
            )));
        }
        let m = Self {
            vertices,
            triangles,
        };
        if m.area() <= 0.0 {
            return Err(CalibError::Degenerate {
                what: "triangle mesh",
                reason: "no triangle has positive area".into(),
            });
        }
        Ok(m)
    }

    /// The vertices.
    pub fn vertices(&self) -> &[Point3<f64>] {
        &self.vertices
    }

    /// The triangles (vertex indices, counter-clockwise from outside).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The corners of triangle `t`.
    pub fn corners(&self, t: usize) -> [Point3<f64>; 3] {
        let [a, b, c] = self.triangles[t];
        [
            self.vertices[a as usize],
            self.vertices[b as usize],
            self.vertices[c as usize],
        ]
    }

    /// Outward unit normal of triangle `t` (zero for a degenerate triangle).
    pub fn face_normal(&self, t: usize) -> Vector3<f64> {
        let [a, b, c] = self.corners(t);
        let n = (b - a).cross(&(c - a));
        let l = n.norm();
        if l > 0.0 {
            n / l
        } else {
            Vector3::zeros()
        }
    }

    /// Total surface area, m².
    pub fn area(&self) -> f64 {
        surface_area(&self.vertices, &self.triangles)
    }

    fn triangle_area(&self, t: usize) -> f64 {
        surface_area(&self.vertices, std::slice::from_ref(&self.triangles[t]))
    }

    /// Enclosed volume, m³ (meaningful for a closed mesh; see
    /// [`rotcal_core::mesh::enclosed_volume`]).
    pub fn volume(&self) -> f64 {
        enclosed_volume(&self.vertices, &self.triangles)
    }

    /// The mesh moved by `pose`.
    pub fn transformed(&self, pose: &Isometry3<f64>) -> Self {
        Self {
            vertices: self.vertices.iter().map(|p| pose * p).collect(),
            triangles: self.triangles.clone(),
        }
    }

    /// Appends another mesh (e.g. to build a scene object from parts).
    pub fn merge(&mut self, other: &TriangleMesh) {
        let off = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + off, t[1] + off, t[2] + off]),
        );
    }

    /// `n` points sampled uniformly over the surface (triangles chosen with probability
    /// proportional to area, then uniform barycentric coordinates), seeded; at most
    /// [`MAX_MESH_SAMPLES`].
    pub fn sample(&self, n: usize, seed: u64) -> Result<MeshSample> {
        if n == 0 {
            return Err(CalibError::InvalidArgument(
                "mesh sampling needs at least one point".into(),
            ));
        }
        if n > MAX_MESH_SAMPLES {
            return Err(CalibError::InvalidArgument(format!(
                "mesh sampling: {n} points asked, over the limit of {MAX_MESH_SAMPLES}"
            )));
        }
        let mut cdf = Vec::with_capacity(self.triangles.len());
        let mut acc = 0.0;
        for t in 0..self.triangles.len() {
            acc += self.triangle_area(t);
            cdf.push(acc);
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (mut pts, mut nrm, mut tri) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        while pts.len() < n {
            let r = rng.random::<f64>() * acc;
            let t = cdf.partition_point(|&c| c < r).min(cdf.len() - 1);
            let normal = self.face_normal(t);
            if normal == Vector3::zeros() {
                continue;
            }
            let [a, b, c] = self.corners(t);
            let (mut u, mut v) = (rng.random::<f64>(), rng.random::<f64>());
            if u + v > 1.0 {
                u = 1.0 - u;
                v = 1.0 - v;
            }
            pts.push(a + (b - a) * u + (c - a) * v);
            nrm.push(normal);
            tri.push(t as u32);
        }
        Ok(MeshSample {
            cloud: PointCloud::with_normals(pts, nrm)?,
            triangle: tri,
        })
    }

    /// Closest point on triangle `t` to `p` (Ericson, Real-Time Collision Detection §5.1.5).
    pub fn closest_point_on_triangle(&self, t: usize, p: &Point3<f64>) -> Point3<f64> {
        let [a, b, c] = self.corners(t);
        closest_point_on_triangle(p, &a, &b, &c)
    }

    /// Parses mesh bytes of `format` (STL, OBJ, Collada or PLY; see [`rotcal_core::mesh`]).
    pub fn from_bytes(bytes: &[u8], format: MeshFormat) -> Result<Self> {
        Self::from_core(TriMesh::parse(bytes, format)?)
    }

    /// Parses an STL file's bytes (ASCII or binary).
    pub fn from_stl_bytes(bytes: &[u8]) -> Result<Self> {
        Self::from_bytes(bytes, MeshFormat::Stl)
    }

    /// Reads a mesh file, its format by the extension (`.stl`, `.obj`, `.dae`, `.ply`), in
    /// the file's length unit (Collada: metres by its `<unit>`).
    pub fn read(path: &std::path::Path) -> Result<Self> {
        Self::from_core(TriMesh::read(path)?)
    }

    fn from_core(mesh: TriMesh) -> Result<Self> {
        Self::new(mesh.vertices().to_vec(), mesh.triangles().to_vec())
    }

    /// An axis-aligned box of the given edge lengths (m), centred on the origin.
    pub fn cuboid(size: Vector3<f64>) -> Result<Self> {
        positive_dims("box", &[size.x, size.y, size.z])?;
        let h = size / 2.0;
        let v = |x: f64, y: f64, z: f64| Point3::new(x * h.x, y * h.y, z * h.z);
        let vertices = vec![
            v(-1.0, -1.0, -1.0),
            v(1.0, -1.0, -1.0),
            v(1.0, 1.0, -1.0),
            v(-1.0, 1.0, -1.0),
            v(-1.0, -1.0, 1.0),
            v(1.0, -1.0, 1.0),
            v(1.0, 1.0, 1.0),
            v(-1.0, 1.0, 1.0),
        ];
        let quads = [
            [0, 3, 2, 1],
            [4, 5, 6, 7],
            [0, 1, 5, 4],
            [1, 2, 6, 5],
            [2, 3, 7, 6],
            [3, 0, 4, 7],
        ];
        let mut triangles = Vec::new();
        for q in quads {
            triangles.push([q[0], q[1], q[2]]);
            triangles.push([q[0], q[2], q[3]]);
        }
        Self::new(vertices, triangles)
    }

    /// A box (edges `size`, centred on the origin) with a blind cylindrical bore of `radius`
    /// and `depth` drilled down from the top face (+z) at `centre` (x, y). The bore is a
    /// `segments`-gon. The bore must stay inside the top face.
    pub fn box_with_bore(
        size: Vector3<f64>,
        centre: [f64; 2],
        radius: f64,
        depth: f64,
        segments: usize,
    ) -> Result<Self> {
        positive_dims("box with bore", &[size.x, size.y, size.z, radius, depth])?;
        let h = size / 2.0;
        if centre[0].abs() + radius >= h.x || centre[1].abs() + radius >= h.y || depth >= size.z {
            return Err(CalibError::InvalidArgument(
                "the bore must lie inside the top face and be shallower than the box".into(),
            ));
        }
        if !(8..=MAX_CYLINDER_SEGMENTS).contains(&segments) {
            return Err(CalibError::InvalidArgument(format!(
                "a bore needs 8 to {MAX_CYLINDER_SEGMENTS} segments, got {segments}"
            )));
        }
        // Everything but the top face comes from the box.
        let full = Self::cuboid(size)?;
        let mut m = Self {
            vertices: full.vertices.clone(),
            triangles: full.triangles[..2]
                .iter()
                .chain(&full.triangles[4..])
                .copied()
                .collect(),
        };
        let (cx, cy) = (centre[0], centre[1]);
        // Boundary angles: the segment angles plus the four corners, sorted.
        let mut angles: Vec<f64> = (0..segments)
            .map(|k| std::f64::consts::TAU * k as f64 / segments as f64)
            .collect();
        for (x, y) in [(h.x, h.y), (-h.x, h.y), (-h.x, -h.y), (h.x, -h.y)] {
            angles.push((y - cy).atan2(x - cx).rem_euclid(std::f64::consts::TAU));
        }
        angles.sort_by(f64::total_cmp);
        let ztop = h.z;
        let zbot = h.z - depth;
        let base = m.vertices.len() as u32;
        for &a in &angles {
            let (s, c) = a.sin_cos();
            // Ray from the bore centre to the box outline.
            let tx = if c.abs() > 1e-15 {
                (h.x * c.signum() - cx) / c
            } else {
                f64::INFINITY
            };
            let ty = if s.abs() > 1e-15 {
                (h.y * s.signum() - cy) / s
            } else {
                f64::INFINITY
            };
            let t = tx.min(ty);
            m.vertices.push(Point3::new(cx + t * c, cy + t * s, ztop)); // outline
            m.vertices
                .push(Point3::new(cx + radius * c, cy + radius * s, ztop)); // rim
            m.vertices
                .push(Point3::new(cx + radius * c, cy + radius * s, zbot)); // bottom
        }
        let bottom_centre = m.vertices.len() as u32;
        m.vertices.push(Point3::new(cx, cy, zbot));
        let n = angles.len() as u32;
        for k in 0..n {
            let (o0, r0, b0) = (base + 3 * k, base + 3 * k + 1, base + 3 * k + 2);
            let k1 = (k + 1) % n;
            let (o1, r1, b1) = (base + 3 * k1, base + 3 * k1 + 1, base + 3 * k1 + 2);
            // Top ring (normal +z): rim → outline counter-clockwise.
            m.triangles.push([r0, o0, o1]);
            m.triangles.push([r0, o1, r1]);
            // Bore wall (normal towards the bore axis).
            m.triangles.push([r0, r1, b1]);
            m.triangles.push([r0, b1, b0]);
            // Bore bottom (normal +z).
            m.triangles.push([bottom_centre, b0, b1]);
        }
        // Drop the zero-area triangles of duplicated angles (a corner on a segment angle).
        m.triangles.retain(|t| {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| m.vertices[i as usize]);
            (b - a).cross(&(c - a)).norm() > 1e-18
        });
        Self::new(m.vertices, m.triangles)
    }

    /// An L-bracket: the L-shaped profile in the x-z plane (a base plate `length` x
    /// `thickness` and an upright leg `height` x `thickness` at x = 0), extruded along y by
    /// `width`. The base's bottom lies at z = 0, the corner at x = 0.
    pub fn l_bracket(length: f64, height: f64, width: f64, thickness: f64) -> Result<Self> {
        positive_dims("L-bracket", &[length, height, width, thickness])?;
        if thickness >= length || thickness >= height {
            return Err(CalibError::InvalidArgument(
                "L-bracket thickness must be below its length and height".into(),
            ));
        }
        // Profile counter-clockwise in (x, z).
        let prof = [
            (0.0, 0.0),
            (length, 0.0),
            (length, thickness),
            (thickness, thickness),
            (thickness, height),
            (0.0, height),
        ];
        extrude_profile(&prof, &[[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5]], width)
    }

    /// A closed cylinder of `radius` and `length` along z, centred on the origin, as a
    /// `segments`-gon prism (clutter objects).
    pub fn cylinder(radius: f64, length: f64, segments: usize) -> Result<Self> {
        positive_dims("cylinder", &[radius, length])?;
        if !(3..=MAX_CYLINDER_SEGMENTS).contains(&segments) {
            return Err(CalibError::InvalidArgument(format!(
                "a cylinder needs 3 to {MAX_CYLINDER_SEGMENTS} segments, got {segments}"
            )));
        }
        let mut vertices = Vec::with_capacity(2 * segments + 2);
        for k in 0..segments {
            let (s, c) = (std::f64::consts::TAU * k as f64 / segments as f64).sin_cos();
            vertices.push(Point3::new(radius * c, radius * s, -length / 2.0));
            vertices.push(Point3::new(radius * c, radius * s, length / 2.0));
        }
        let (bot, top) = (vertices.len() as u32, vertices.len() as u32 + 1);
        vertices.push(Point3::new(0.0, 0.0, -length / 2.0));
        vertices.push(Point3::new(0.0, 0.0, length / 2.0));
        let n = segments as u32;
        let mut triangles = Vec::new();
        for k in 0..n {
            let (b0, t0, b1, t1) = (2 * k, 2 * k + 1, 2 * ((k + 1) % n), 2 * ((k + 1) % n) + 1);
            triangles.push([b0, b1, t1]);
            triangles.push([b0, t1, t0]);
            triangles.push([bot, b1, b0]);
            triangles.push([top, t0, t1]);
        }
        Self::new(vertices, triangles)
    }
}

/// Extrudes a counter-clockwise (x, z) profile with a given triangulation along y over
/// `[-width/2, width/2]`.
fn extrude_profile(prof: &[(f64, f64)], tris: &[[u32; 3]], width: f64) -> Result<TriangleMesh> {
    let n = prof.len() as u32;
    let mut vertices = Vec::with_capacity(2 * prof.len());
    // Front (y = -w/2) then back (y = +w/2). A (x, z) profile that is counter-clockwise seen
    // from -y has outward normal -y for the front cap.
    for &y in &[-width / 2.0, width / 2.0] {
        for &(x, z) in prof {
            vertices.push(Point3::new(x, y, z));
        }
    }
    let mut triangles = Vec::new();
    for t in tris {
        // Front cap faces -y: (x, z) CCW seen from -y is CCW in the x-z plane viewed with z up
        // and x right, which is the winding for normal -y.
        triangles.push([t[0], t[1], t[2]]);
        triangles.push([n + t[0], n + t[2], n + t[1]]);
    }
    for k in 0..n {
        let k1 = (k + 1) % n;
        triangles.push([k, n + k, n + k1]);
        triangles.push([k, n + k1, k1]);
    }
    let m = TriangleMesh::new(vertices, triangles)?;
    Ok(m)
}

fn positive_dims(what: &str, v: &[f64]) -> Result<()> {
    if let Some(x) = v.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
        return Err(CalibError::InvalidArgument(format!(
            "{what}: dimensions must be positive and finite, got {x}"
        )));
    }
    Ok(())
}

/// Closest point on triangle `abc` to `p` (Ericson's region test).
pub(crate) fn closest_point_on_triangle(
    p: &Point3<f64>,
    a: &Point3<f64>,
    b: &Point3<f64>,
    c: &Point3<f64>,
) -> Point3<f64> {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}
