//! Point-to-plane ICP (Chen & Medioni 1992) with a maximum correspondence distance and a
//! convergence test.
//!
//! Each iteration pairs every source point `p` (moved by the current pose) with its nearest
//! target point `q` (normal `n`) within the maximum distance and solves the linearised
//! least-squares problem `min Σ (n · (p + ω × p + v - q))²` for the small motion `(ω, v)`,
//! applied on the left. When the target was sampled from a mesh and
//! [`IcpOptions::exact_surface`] is set, the iterations after the update has fallen below
//! [`EXACT_SWITCH`] (or all of them, with [`IcpOptions::exact_from_start`]) replace `q` and
//! `n` by the closest point on, and the normal of, the mesh's nearest triangle, so the
//! planes are the CAD model's own: a source point lying on the surface has residual zero,
//! which makes noise-free registration exact. (The cheaper sample planes do the bulk of the
//! motion.)
//!
//! The correspondences are discrete (nearest samples, a gate a point can drift across), so
//! the iteration can settle into a cycle: two or three correspondence sets whose updates
//! undo each other, the pose repeating every second or third step at a step size that
//! never falls below the tolerance. A pose that comes back within [`CYCLE_CLOSURE`] of its
//! own last step to where it was two or three steps earlier is such a cycle: the sample
//! planes then hand over to the exact ones (when the options and the target allow), and
//! a cycle on the exact planes ends the iteration as converged (further steps would only
//! go round it).
//!
//! The nearest triangle is found through the nearest sample `s` at distance `δ`: the
//! closest surface point lies within `δ` of the query, hence within `2δ` of `s`, so when
//! `2δ` is at most the lists' radius `R` (three sample spacings) the triangles within `R`
//! of `s`, listed per sample on its first query (`mesh_index`), contain it. Farther queries
//! try the triangles of the [`MESH_CANDIDATES`] nearest samples and those sharing a vertex
//! with the best of them.

use nalgebra::{Isometry3, Matrix6, Point3, Translation3, UnitQuaternion, Vector3, Vector6};

use super::cloud::PointCloud;
use super::kdtree::KdTree;
use super::mesh::TriangleMesh;
use super::mesh_index::MeshIndex;
use super::surface_index::SurfaceIndex;
use crate::error::{CalibError, Result};

/// Samples whose triangles are tried for the closest surface point.
pub const MESH_CANDIDATES: usize = 8;

/// Update size (rad + m) below which ICP moves on to the mesh's exact planes.
pub const EXACT_SWITCH: f64 = 1e-5;

/// A pose back within this fraction of the last step's size (rotation in rad plus
/// translation in m) of the pose two or three steps earlier is cycling (see the module
/// docs).
pub const CYCLE_CLOSURE: f64 = 1e-3;

/// A registration target: points with normals and a [`SurfaceIndex`], optionally backed by
/// the mesh the points were sampled from.
#[derive(Debug, Clone)]
pub struct IcpTarget {
    cloud: PointCloud,
    index: SurfaceIndex,
    mesh: Option<MeshIndex>,
}

impl IcpTarget {
    /// A target from a cloud with normals.
    pub fn new(cloud: PointCloud) -> Result<Self> {
        cloud.require_normals("an ICP target")?;
        cloud.check_min("ICP target", 3)?;
        let index = SurfaceIndex::new(cloud.points());
        Ok(Self {
            cloud,
            index,
            mesh: None,
        })
    }

    /// A target sampled from `mesh`: `triangle[i]` is the triangle point `i` lies on.
    pub fn from_mesh_sample(
        cloud: PointCloud,
        mesh: TriangleMesh,
        triangle: Vec<u32>,
    ) -> Result<Self> {
        if triangle.len() != cloud.len() {
            return Err(CalibError::WrongLength {
                what: "triangle index per target point",
                expected: cloud.len(),
                got: triangle.len(),
            });
        }
        if triangle
            .iter()
            .any(|&t| t as usize >= mesh.triangles().len())
        {
            return Err(CalibError::InvalidArgument(
                "a target point names a triangle the mesh does not have".into(),
            ));
        }
        let mut t = Self::new(cloud)?;
        t.mesh = Some(MeshIndex::new(mesh, triangle, t.cloud.points()));
        Ok(t)
    }

    /// The target points.
    pub fn cloud(&self) -> &PointCloud {
        &self.cloud
    }

    /// The mesh behind the samples and the triangle of each sample, when built from one.
    pub fn mesh_sample(&self) -> Option<(&TriangleMesh, &[u32])> {
        self.mesh.as_ref().map(|m| (&m.mesh, m.triangle.as_slice()))
    }

    /// The k-d tree over the target points.
    pub fn tree(&self) -> &KdTree {
        self.index.tree()
    }

    /// The nearest-point index over the target points (tree and near-surface cells).
    pub fn surface_index(&self) -> &SurfaceIndex {
        &self.index
    }

    /// The closest surface point and its normal for `p`, with the squared distance used for
    /// the correspondence gate (`None` beyond `max_d2`): the nearest sample and its normal,
    /// or, when `exact`, the closest point on the mesh and its triangle's normal (see the
    /// module docs).
    fn correspondence(
        &self,
        p: &Point3<f64>,
        max_d2: f64,
        buf: &mut Vec<(usize, f64)>,
        exact: bool,
    ) -> Option<(Point3<f64>, Vector3<f64>, f64)> {
        let normals = self.cloud.normals()?;
        match self.mesh.as_ref().filter(|_| exact) {
            None => {
                let (i, d2) = self.index.nearest_within(p, max_d2)?;
                Some((self.cloud.points()[i], normals[i], d2))
            }
            Some(index) => {
                let MeshIndex {
                    mesh,
                    triangle: tri,
                    ..
                } = index;
                // Skip the search for points far from every sample: within the gate of the
                // surface means within the gate plus the sample spacing of a sample, less
                // than twice the gate for any sensible sampling.
                let (i, d2_nearest) = self.index.nearest_within(p, 4.0 * max_d2)?;
                if 4.0 * d2_nearest <= index.near_radius * index.near_radius {
                    let (d, c, t) = index.closest_near(i, &self.cloud.points()[i], p)?;
                    return Some((c, mesh.face_normal(t as usize), d.min(d2_nearest)));
                }
                self.index.tree().knn(p, MESH_CANDIDATES, buf);
                let d2_sample = buf.first()?.1;
                let mut best: Option<(f64, Point3<f64>, u32)> = None;
                let mut seen = [u32::MAX; MESH_CANDIDATES];
                for (k, &(i, _)) in buf.iter().enumerate() {
                    let t = tri[i];
                    if seen[..k].contains(&t) {
                        continue;
                    }
                    seen[k] = t;
                    let c = mesh.closest_point_on_triangle(t as usize, p);
                    let d = (p - c).norm_squared();
                    if best.is_none_or(|b| d < b.0) {
                        best = Some((d, c, t));
                    }
                }
                let (mut d, mut c, mut t) = best?;
                // The containing triangle may have no sample among the nearest (slivers,
                // concave edges): try the triangles around the best one.
                for _ in 0..3 {
                    let start = t;
                    for u in index.neighbours(start) {
                        let cu = mesh.closest_point_on_triangle(u as usize, p);
                        let du = (p - cu).norm_squared();
                        if du < d {
                            (d, c, t) = (du, cu, u);
                        }
                    }
                    if t == start || d == 0.0 {
                        break;
                    }
                }
                Some((c, mesh.face_normal(t as usize), d.min(d2_sample)))
            }
        }
    }
}

/// Settings of [`icp_point_to_plane`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IcpOptions {
    /// Pairs farther apart than this are ignored, m.
    pub max_correspondence_distance: f64,
    /// Iteration cap.
    pub max_iterations: usize,
    /// Converged when the update moves less than this (rotation in rad plus translation in m).
    pub tolerance: f64,
    /// Finish on the mesh's exact planes when the target has a mesh (see the module docs).
    pub exact_surface: bool,
    /// With [`IcpOptions::exact_surface`], use the exact planes from the first iteration: for
    /// a start that an earlier refinement on them has converged (the sample planes would
    /// first pull it off the surface, then the exact ones back).
    pub exact_from_start: bool,
}

impl Default for IcpOptions {
    fn default() -> Self {
        Self {
            max_correspondence_distance: 3e-3,
            max_iterations: 30,
            tolerance: 1e-9,
            exact_surface: true,
            exact_from_start: false,
        }
    }
}

/// The result of an ICP run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IcpResult {
    /// Target ← source pose.
    pub pose: Isometry3<f64>,
    /// Fraction of source points with a correspondence within the maximum distance.
    pub fitness: f64,
    /// RMS point-to-plane residual of those correspondences, m.
    pub inlier_rmse: f64,
    /// Iterations run.
    pub iterations: usize,
    /// Whether the update fell below the tolerance, or the iteration settled into a cycle
    /// of correspondence sets (see the module docs).
    pub converged: bool,
}

/// Refines `initial` (target ← source) by point-to-plane ICP. An empty source, a
/// non-positive distance or zero iterations is an error; a pose with fewer than six
/// correspondences is [`CalibError::Degenerate`].
pub fn icp_point_to_plane(
    source: &[Point3<f64>],
    target: &IcpTarget,
    initial: &Isometry3<f64>,
    options: &IcpOptions,
) -> Result<IcpResult> {
    if source.is_empty() {
        return Err(CalibError::TooFew {
            what: "ICP",
            unit: "source points",
            needed: 6,
            got: 0,
        });
    }
    super::cloud::check_points("ICP source point", source)?;
    crate::error::check_poses("ICP initial pose", std::slice::from_ref(initial))?;
    let maxd = options.max_correspondence_distance;
    if !(maxd.is_finite() && maxd > 0.0) || options.max_iterations == 0 {
        return Err(CalibError::InvalidArgument(format!(
            "ICP needs a positive correspondence distance and iteration cap, got {maxd} and {}",
            options.max_iterations
        )));
    }
    let mut pose = *initial;
    let mut buf = Vec::with_capacity(MESH_CANDIDATES);
    let mut converged = false;
    let mut iterations = 0;
    let can_be_exact = options.exact_surface && target.mesh.is_some();
    let mut exact = can_be_exact && options.exact_from_start;
    // The poses two and three steps back, to recognise a cycle.
    let (mut back2, mut back3): (Option<Isometry3<f64>>, Option<Isometry3<f64>>) = (None, None);
    for _ in 0..options.max_iterations {
        iterations += 1;
        let mut h = Matrix6::<f64>::zeros();
        let mut g = Vector6::<f64>::zeros();
        let mut count = 0usize;
        for s in source {
            let p = pose * s;
            let Some((q, n, d2)) = target.correspondence(&p, maxd * maxd, &mut buf, exact) else {
                continue;
            };
            if d2 > maxd * maxd {
                continue;
            }
            let r = n.dot(&(p - q));
            let a = p.coords.cross(&n);
            let j = Vector6::new(a.x, a.y, a.z, n.x, n.y, n.z);
            h += j * j.transpose();
            g += j * r;
            count += 1;
        }
        if count < 6 {
            return Err(CalibError::Degenerate {
                what: "ICP",
                reason: format!("only {count} correspondences within {maxd} m"),
            });
        }
        let Some(x) = h.cholesky().map(|c| c.solve(&(-g))) else {
            return Err(CalibError::Degenerate {
                what: "ICP",
                reason: "the correspondences do not constrain all six degrees of freedom".into(),
            });
        };
        let w = Vector3::new(x[0], x[1], x[2]);
        let v = Vector3::new(x[3], x[4], x[5]);
        let step =
            Isometry3::from_parts(Translation3::from(v), UnitQuaternion::from_scaled_axis(w));
        let previous = pose;
        pose = step * pose;
        let size = w.norm() + v.norm();
        if size < options.tolerance && exact == can_be_exact {
            converged = true;
            break;
        }
        let cycling = [back2, back3].iter().flatten().any(|p| {
            let (dp, dr) = rotcal_core::math::pose_distance(p, &pose);
            dp + dr < CYCLE_CLOSURE * size
        });
        (back3, back2) = (back2, Some(previous));
        if cycling && exact == can_be_exact {
            converged = true;
            break;
        }
        if can_be_exact && (size < EXACT_SWITCH || cycling) {
            if !exact {
                (back2, back3) = (None, None);
            }
            exact = true;
        }
    }
    let (fitness, inlier_rmse) = evaluate(source, target, &pose, maxd, exact, &mut buf);
    Ok(IcpResult {
        pose,
        fitness,
        inlier_rmse,
        iterations,
        converged,
    })
}

/// Fitness (fraction of source points with a target surface point within `maxd`) and the RMS
/// point-to-plane residual of those points.
pub(crate) fn evaluate(
    source: &[Point3<f64>],
    target: &IcpTarget,
    pose: &Isometry3<f64>,
    maxd: f64,
    exact: bool,
    buf: &mut Vec<(usize, f64)>,
) -> (f64, f64) {
    let (mut count, mut ss) = (0usize, 0.0);
    for s in source {
        let p = pose * s;
        if let Some((q, n, d2)) = target.correspondence(&p, maxd * maxd, buf, exact) {
            if d2 <= maxd * maxd {
                let r = n.dot(&(p - q));
                ss += r * r;
                count += 1;
            }
        }
    }
    let fitness = count as f64 / source.len().max(1) as f64;
    let rmse = if count > 0 {
        (ss / count as f64).sqrt()
    } else {
        f64::INFINITY
    };
    (fitness, rmse)
}
