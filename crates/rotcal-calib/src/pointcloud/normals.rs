//! Normal estimation by principal component analysis over the k nearest neighbours.

use nalgebra::{Matrix3, Point3, Vector3};

use super::cloud::PointCloud;
use super::neighbours::{check_k, Neighbourhoods};
use crate::error::{CalibError, Result};

/// How estimated normals are oriented (PCA gives a direction up to sign).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NormalOrientation {
    /// Towards a viewpoint (the camera centre for a depth image): `n · (v - p) >= 0`.
    Viewpoint(Point3<f64>),
    /// Along a reference normal per point (e.g. the outward normal of a sampled mesh).
    Reference,
}

/// Estimates a unit normal for every point as the eigenvector of the smallest eigenvalue of
/// the covariance of the point and its `k` nearest neighbours, oriented as asked
/// ([`NormalOrientation::Reference`] uses the cloud's existing normals as reference and
/// needs them). Returns the cloud with the new normals.
pub fn estimate_normals(
    cloud: &PointCloud,
    k: usize,
    orientation: NormalOrientation,
) -> Result<PointCloud> {
    if k < 2 {
        return Err(CalibError::InvalidArgument(format!(
            "normal estimation needs k >= 2 neighbours, got {k}"
        )));
    }
    check_k("normal estimation", cloud, k)?;
    estimate_normals_with(cloud, &Neighbourhoods::knn(cloud, k)?, k, orientation)
}

/// [`estimate_normals`] with precomputed neighbourhoods (the first `k`, at least two, of
/// each point).
pub fn estimate_normals_with(
    cloud: &PointCloud,
    neighbours: &Neighbourhoods,
    k: usize,
    orientation: NormalOrientation,
) -> Result<PointCloud> {
    check_k("normal estimation", cloud, k.max(2))?;
    neighbours.check_len("normal estimation neighbourhoods", cloud.len())?;
    let reference = match orientation {
        NormalOrientation::Reference => Some(cloud.require_normals("reference orientation")?),
        NormalOrientation::Viewpoint(v) => {
            crate::error::check_finite("viewpoint", v.coords.as_slice(), 3)?;
            None
        }
    };
    let pts = cloud.points();
    let mut normals = Vec::with_capacity(pts.len());
    for (i, p) in pts.iter().enumerate() {
        let nb = neighbours.of(i, k.max(2));
        let mut n = pca_normal(std::iter::once(p).chain(nb.iter().map(|e| &pts[e.0 as usize])))
            .ok_or_else(|| CalibError::Degenerate {
                what: "normal estimation",
                reason: format!("the neighbours of point {i} coincide"),
            })?;
        let flip = match (orientation, reference) {
            (NormalOrientation::Viewpoint(v), _) => n.dot(&(v - p)) < 0.0,
            (_, Some(r)) => n.dot(&r[i]) < 0.0,
            _ => false,
        };
        if flip {
            n = -n;
        }
        normals.push(n);
    }
    PointCloud::with_normals(pts.to_vec(), normals)
}

/// The unit normal of the best-fit plane through `points` (smallest-eigenvalue eigenvector
/// of their covariance); `None` when they coincide.
pub(crate) fn pca_normal<'a>(
    points: impl Iterator<Item = &'a Point3<f64>>,
) -> Option<Vector3<f64>> {
    let mut n = 0usize;
    let mut s = Vector3::zeros();
    let mut ss = Matrix3::zeros();
    for p in points {
        n += 1;
        s += p.coords;
        ss += p.coords * p.coords.transpose();
    }
    if n < 3 {
        return None;
    }
    let mean = s / n as f64;
    let cov = ss / n as f64 - mean * mean.transpose();
    if cov.trace() <= 0.0 {
        return None;
    }
    let eig = cov.symmetric_eigen();
    let (imin, _) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    Some(eig.eigenvectors.column(imin).normalize())
}
