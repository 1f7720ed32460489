//! The point cloud: positions with optional unit normals.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::error::{CalibError, Result};

/// A set of 3-D points (m) with optional per-point unit normals.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct PointCloud {
    points: Vec<Point3<f64>>,
    normals: Option<Vec<Vector3<f64>>>,
}

impl PointCloud {
    /// A cloud of positions; every coordinate must be finite.
    pub fn new(points: Vec<Point3<f64>>) -> Result<Self> {
        check_points("point", &points)?;
        Ok(Self {
            points,
            normals: None,
        })
    }

    /// A cloud with normals (one per point, finite, non-zero; they are normalised).
    pub fn with_normals(points: Vec<Point3<f64>>, normals: Vec<Vector3<f64>>) -> Result<Self> {
        let mut c = Self::new(points)?;
        c.set_normals(normals)?;
        Ok(c)
    }

    /// Replaces the normals (one per point, finite, non-zero; they are normalised).
    pub fn set_normals(&mut self, mut normals: Vec<Vector3<f64>>) -> Result<()> {
        if normals.len() != self.points.len() {
            return Err(CalibError::WrongLength {
                what: "normals",
                expected: self.points.len(),
                got: normals.len(),
            });
        }
        for (i, n) in normals.iter_mut().enumerate() {
            let l = n.norm();
            if !(l.is_finite() && l > 0.0) {
                return Err(CalibError::NonFinite {
                    what: "normal (non-finite or zero)",
                    index: i,
                });
            }
            *n /= l;
        }
        self.normals = Some(normals);
        Ok(())
    }

    /// The positions.
    pub fn points(&self) -> &[Point3<f64>] {
        &self.points
    }

    /// The normals, if estimated or given.
    pub fn normals(&self) -> Option<&[Vector3<f64>]> {
        self.normals.as_deref()
    }

    /// The normals, or an error naming `what` needs them.
    pub fn require_normals(&self, what: &'static str) -> Result<&[Vector3<f64>]> {
        self.normals.as_deref().ok_or_else(|| {
            CalibError::InvalidArgument(format!("{what} needs a point cloud with normals"))
        })
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the cloud has no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The cloud moved by `pose` (normals rotated).
    pub fn transformed(&self, pose: &Isometry3<f64>) -> Self {
        Self {
            points: self.points.iter().map(|p| pose * p).collect(),
            normals: self
                .normals
                .as_ref()
                .map(|ns| ns.iter().map(|n| pose.rotation * n).collect()),
        }
    }

    /// The sub-cloud of the given indices (in that order).
    pub fn select(&self, indices: &[usize]) -> Self {
        Self {
            points: indices.iter().map(|&i| self.points[i]).collect(),
            normals: self
                .normals
                .as_ref()
                .map(|ns| indices.iter().map(|&i| ns[i]).collect()),
        }
    }

    /// The centroid (an error for an empty cloud).
    pub fn centroid(&self) -> Result<Point3<f64>> {
        self.check_min("centroid", 1)?;
        let s: Vector3<f64> = self.points.iter().map(|p| p.coords).sum();
        Ok(Point3::from(s / self.points.len() as f64))
    }

    /// An error when the cloud holds fewer than `needed` points.
    pub fn check_min(&self, what: &'static str, needed: usize) -> Result<()> {
        if self.points.len() < needed {
            return Err(CalibError::TooFew {
                what,
                unit: "points",
                needed,
                got: self.points.len(),
            });
        }
        Ok(())
    }
}

/// Checks that every coordinate is finite.
pub(crate) fn check_points(what: &'static str, points: &[Point3<f64>]) -> Result<()> {
    match points
        .iter()
        .position(|p| !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()))
    {
        Some(index) => Err(CalibError::NonFinite { what, index }),
        None => Ok(()),
    }
}

/// The corners `(min, max)` of the bounding box of `points` (`(+∞, −∞)` for none).
pub(crate) fn bounds(points: &[Point3<f64>]) -> (Vector3<f64>, Vector3<f64>) {
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for p in points {
        lo = lo.inf(&p.coords);
        hi = hi.sup(&p.coords);
    }
    (lo, hi)
}
