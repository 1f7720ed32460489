//! A synthetic depth-camera scene: workpieces and clutter on a table seen by a [`Camera`],
//! rendered by z-buffer rasterisation (so occlusion is exact), with seeded Gaussian depth
//! noise and random pixel dropout.
//!
//! Depth is exact before noise: each pixel's ray (through the pixel centre) is intersected
//! with the plane of the nearest triangle covering it, so a noise-free point lies on the mesh
//! surface to rounding. Rasterisation uses straight-edge pinhole projection, so the camera
//! must be distortion-free.

use nalgebra::{Isometry3, Point2, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_core::simulation::Gaussian;

use super::cloud::PointCloud;
use super::mesh::TriangleMesh;
use crate::camera::Camera;
use crate::error::{CalibError, Result};

/// An object in the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneObject {
    /// Its mesh in its own frame.
    pub mesh: TriangleMesh,
    /// World ← object.
    pub pose: Isometry3<f64>,
}

/// What to render.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSpec {
    /// The depth camera (distortion-free).
    pub camera: Camera,
    /// World ← camera.
    pub camera_pose: Isometry3<f64>,
    /// Half extents (x, y) of a table top at world z = 0 (`None`: no table).
    pub table: Option<[f64; 2]>,
    /// The objects; label `k + 1` in [`RenderedScene::labels`] is `objects[k]`.
    pub objects: Vec<SceneObject>,
    /// Standard deviation of the depth noise, m.
    pub depth_noise: f64,
    /// Fraction of valid pixels dropped at random (0..1).
    pub dropout: f64,
    /// Seed of noise and dropout.
    pub seed: u64,
}

/// A rendered scene.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderedScene {
    /// The measured points in the camera frame.
    pub cloud: PointCloud,
    /// What each point belongs to: 0 the table, `k + 1` object `k`.
    pub labels: Vec<u32>,
}

impl RenderedScene {
    /// The points of one label.
    pub fn points_of(&self, label: u32) -> Vec<Point3<f64>> {
        self.cloud
            .points()
            .iter()
            .zip(&self.labels)
            .filter(|(_, &l)| l == label)
            .map(|(p, _)| *p)
            .collect()
    }
}

/// A camera at distance `distance` (m) from the world origin, looking at it, its optical
/// axis tilted by `tilt` (rad) from the vertical towards -y (world ← camera). Image x stays
/// along world x; `tilt = 0` looks straight down. Oblique views show the side faces, which
/// the features need (a straight-down view of a prismatic part is nearly a flat outline).
pub fn tilted_camera_pose(distance: f64, tilt: f64) -> Isometry3<f64> {
    // Straight down: camera z = -world z, camera y = -world y; then tilt about world x.
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    let r = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -tilt) * down;
    let eye = r * Vector3::new(0.0, 0.0, -distance);
    Isometry3::from_parts(Translation3::from(eye), r)
}

/// The pose that rests `mesh`, rotated by `rotation`, on the table (lowest vertex at z = 0)
/// with its origin above `(x, y)` (world ← object).
pub fn resting_pose(
    mesh: &TriangleMesh,
    rotation: Rotation3<f64>,
    x: f64,
    y: f64,
) -> Isometry3<f64> {
    let zmin = mesh
        .vertices()
        .iter()
        .map(|v| (rotation * v).z)
        .fold(f64::INFINITY, f64::min);
    Isometry3::from_parts(
        Translation3::new(x, y, -zmin),
        UnitQuaternion::from_rotation_matrix(&rotation),
    )
}

/// Renders the scene (see the module docs).
pub fn render(spec: &SceneSpec) -> Result<RenderedScene> {
    let cam = &spec.camera;
    if !cam.distortion().is_zero() {
        return Err(CalibError::InvalidArgument(
            "the scene rasteriser needs a distortion-free camera".into(),
        ));
    }
    let noise_ok = spec.depth_noise.is_finite() && spec.depth_noise >= 0.0;
    if !noise_ok || !(0.0..1.0).contains(&spec.dropout) {
        return Err(CalibError::InvalidArgument(format!(
            "depth noise must be >= 0 and dropout in [0, 1), got {} and {}",
            spec.depth_noise, spec.dropout
        )));
    }
    crate::error::check_poses("camera pose", std::slice::from_ref(&spec.camera_pose))?;
    let (w, h) = (cam.width(), cam.height());
    let mut zbuf = vec![f64::INFINITY; w * h];
    let mut label = vec![u32::MAX; w * h];
    let to_cam = spec.camera_pose.inverse();
    let mut meshes: Vec<(u32, TriangleMesh)> = Vec::new();
    if let Some([hx, hy]) = spec.table {
        let table = TriangleMesh::new(
            vec![
                Point3::new(-hx, -hy, 0.0),
                Point3::new(hx, -hy, 0.0),
                Point3::new(hx, hy, 0.0),
                Point3::new(-hx, hy, 0.0),
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        )?;
        meshes.push((0, table));
    }
    for (k, o) in spec.objects.iter().enumerate() {
        crate::error::check_poses("object pose", std::slice::from_ref(&o.pose))?;
        meshes.push((k as u32 + 1, o.mesh.clone()));
    }
    let poses: Vec<Isometry3<f64>> = spec
        .table
        .iter()
        .map(|_| Isometry3::identity())
        .chain(spec.objects.iter().map(|o| o.pose))
        .collect();
    for ((lab, mesh), pose) in meshes.iter().zip(&poses) {
        let m = mesh.transformed(&(to_cam * pose));
        for t in 0..m.triangles().len() {
            rasterise(cam, &m, t, *lab, &mut zbuf, &mut label);
        }
    }
    let mut noise = Gaussian::new(spec.seed);
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed ^ 0x9e37_79b9_7f4a_7c15);
    let (mut pts, mut labels) = (Vec::new(), Vec::new());
    for k in 0..w * h {
        if label[k] == u32::MAX {
            continue;
        }
        if spec.dropout > 0.0 && rng.random::<f64>() < spec.dropout {
            continue;
        }
        let z = zbuf[k] + spec.depth_noise * noise.sample();
        if z <= 0.0 {
            continue;
        }
        let px = Point2::new((k % w) as f64, (k / w) as f64);
        pts.push(cam.unproject(&px, z)?);
        labels.push(label[k]);
    }
    Ok(RenderedScene {
        cloud: PointCloud::new(pts)?,
        labels,
    })
}

/// Draws triangle `t` of `m` (camera frame) into the z-buffer.
fn rasterise(
    cam: &Camera,
    m: &TriangleMesh,
    t: usize,
    lab: u32,
    zbuf: &mut [f64],
    label: &mut [u32],
) {
    let corners = m.corners(t);
    if corners.iter().all(|p| p.z > NEAR) {
        rasterise_front(cam, corners, lab, zbuf, label);
        return;
    }
    // Clip against the near plane z = NEAR (Sutherland–Hodgman), then draw the fan: a large
    // table whose far corners pass behind the camera is still seen where it is in front.
    let mut poly: Vec<Point3<f64>> = Vec::with_capacity(4);
    for k in 0..3 {
        let (p, q) = (corners[k], corners[(k + 1) % 3]);
        if p.z > NEAR {
            poly.push(p);
        }
        if (p.z > NEAR) != (q.z > NEAR) {
            let s = (NEAR - p.z) / (q.z - p.z);
            let mut x = p + (q - p) * s;
            x.z = NEAR * (1.0 + 1e-9);
            poly.push(x);
        }
    }
    for k in 1..poly.len().saturating_sub(1) {
        rasterise_front(cam, [poly[0], poly[k], poly[k + 1]], lab, zbuf, label);
    }
}

/// The near clipping plane of [`render`], m in front of the camera.
const NEAR: f64 = 1e-6;

/// Draws a triangle wholly in front of the camera (camera frame) into the z-buffer.
fn rasterise_front(
    cam: &Camera,
    [a, b, c]: [Point3<f64>; 3],
    lab: u32,
    zbuf: &mut [f64],
    label: &mut [u32],
) {
    let n = (b - a).cross(&(c - a));
    // Back-face culling: the camera (origin) must be on the outward side.
    let nd = n.dot(&a.coords);
    if nd >= 0.0 {
        return;
    }
    let i = cam.intrinsics();
    let pr = |p: &Point3<f64>| (i.fx * p.x / p.z + i.cx, i.fy * p.y / p.z + i.cy);
    let (pa, pb, pc) = (pr(&a), pr(&b), pr(&c));
    let (w, h) = (cam.width() as i64, cam.height() as i64);
    let x0 = pa.0.min(pb.0).min(pc.0).ceil().max(0.0) as i64;
    let x1 = (pa.0.max(pb.0).max(pc.0).floor() as i64).min(w - 1);
    let y0 = pa.1.min(pb.1).min(pc.1).ceil().max(0.0) as i64;
    let y1 = (pa.1.max(pb.1).max(pc.1).floor() as i64).min(h - 1);
    if x0 > x1 || y0 > y1 {
        return;
    }
    let edge = |p: (f64, f64), q: (f64, f64), x: f64, y: f64| {
        (q.0 - p.0) * (y - p.1) - (q.1 - p.1) * (x - p.0)
    };
    let area = edge(pa, pb, pc.0, pc.1);
    if area == 0.0 {
        return;
    }
    for y in y0..=y1 {
        for x in x0..=x1 {
            let (xf, yf) = (x as f64, y as f64);
            let (e0, e1, e2) = (
                edge(pb, pc, xf, yf),
                edge(pc, pa, xf, yf),
                edge(pa, pb, xf, yf),
            );
            // Inside when all edge functions share the sign of the area (top-left rule
            // not needed: ties resolve by depth, both faces are valid surface).
            let inside = if area > 0.0 {
                e0 >= 0.0 && e1 >= 0.0 && e2 >= 0.0
            } else {
                e0 <= 0.0 && e1 <= 0.0 && e2 <= 0.0
            };
            if !inside {
                continue;
            }
            // Exact depth: ray (u, v, 1) · s meets the plane n · X = n · a.
            let ray = Vector3::new((xf - i.cx) / i.fx, (yf - i.cy) / i.fy, 1.0);
            let den = n.dot(&ray);
            if den >= 0.0 {
                continue;
            }
            let z = nd / den;
            let k = (y * w + x) as usize;
            if z < zbuf[k] {
                zbuf[k] = z;
                label[k] = lab;
            }
        }
    }
}
