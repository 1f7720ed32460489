//! RANSAC plane segmentation (to drop the support surface).

use nalgebra::{Point3, Unit, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::cloud::PointCloud;
use super::normals::pca_normal;
use crate::error::{CalibError, Result};

/// A plane `normal · x = offset`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Plane {
    /// Unit normal.
    pub normal: Unit<Vector3<f64>>,
    /// Signed offset along the normal, m.
    pub offset: f64,
}

impl Plane {
    /// Signed distance of a point, m.
    pub fn distance(&self, p: &Point3<f64>) -> f64 {
        self.normal.dot(&p.coords) - self.offset
    }
}

/// Settings of [`segment_plane`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneOptions {
    /// Inlier distance, m.
    pub threshold: f64,
    /// RANSAC iterations.
    pub iterations: usize,
    /// Seed of the sampler.
    pub seed: u64,
}

impl Default for PlaneOptions {
    fn default() -> Self {
        Self {
            threshold: 2e-3,
            iterations: 200,
            seed: 0,
        }
    }
}

/// The dominant plane found by RANSAC and refitted by least squares on its inliers.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneSegmentation {
    /// The plane.
    pub plane: Plane,
    /// Indices of the points within the threshold.
    pub inliers: Vec<usize>,
    /// Indices of the other points (the objects on the surface).
    pub outliers: Vec<usize>,
}

/// Most iterations a RANSAC of this crate runs ([`segment_plane`], the robust nine-point
/// fit): one million (each tests every point; a 99.9 % chance of a clean three-point sample
/// with 10 % inliers takes ~7,000).
pub const MAX_RANSAC_ITERATIONS: usize = 1_000_000;

/// Points [`segment_plane`] counts between checks that a candidate can still win.
const COUNT_CHUNK: usize = 1024;

/// Finds the plane with the most points within `threshold` (seeded RANSAC on three-point
/// samples), refits it to its inliers (PCA) and splits the cloud. Fewer than three points or
/// no non-degenerate sample is an error.
pub fn segment_plane(cloud: &PointCloud, options: &PlaneOptions) -> Result<PlaneSegmentation> {
    cloud.check_min("plane segmentation", 3)?;
    if !(options.threshold.is_finite()
        && options.threshold > 0.0
        && (1..=MAX_RANSAC_ITERATIONS).contains(&options.iterations))
    {
        return Err(CalibError::InvalidArgument(format!(
            "plane segmentation needs a positive threshold and 1 to {MAX_RANSAC_ITERATIONS} \
             iterations (the limit), got {} and {}",
            options.threshold, options.iterations
        )));
    }
    let pts = cloud.points();
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let mut best: Option<(usize, Plane)> = None;
    for _ in 0..options.iterations {
        let (a, b, c) = (
            pts[rng.random_range(0..pts.len())],
            pts[rng.random_range(0..pts.len())],
            pts[rng.random_range(0..pts.len())],
        );
        let n = (b - a).cross(&(c - a));
        let Some(normal) = Unit::try_new(n, 1e-12) else {
            continue;
        };
        let plane = Plane {
            normal,
            offset: normal.dot(&a.coords),
        };
        // Counted in chunks, abandoned once the rest cannot lift it above the best.
        let to_beat = best.as_ref().map_or(0, |b| b.0);
        let mut count = 0;
        for (k, chunk) in pts.chunks(COUNT_CHUNK).enumerate() {
            let rest = pts.len() - k * COUNT_CHUNK;
            if best.is_some() && count + rest <= to_beat {
                break;
            }
            count += chunk
                .iter()
                .filter(|p| plane.distance(p).abs() <= options.threshold)
                .count();
        }
        if best.is_none_or(|(c, _)| count > c) {
            best = Some((count, plane));
        }
    }
    let Some((_, plane)) = best else {
        return Err(CalibError::Degenerate {
            what: "plane segmentation",
            reason: "every sample was collinear".into(),
        });
    };
    let inl: Vec<usize> = (0..pts.len())
        .filter(|&i| plane.distance(&pts[i]).abs() <= options.threshold)
        .collect();
    // Least-squares refit, oriented like the RANSAC plane.
    let plane = match pca_normal(inl.iter().map(|&i| &pts[i])) {
        Some(n) => {
            let n = if n.dot(&plane.normal) < 0.0 { -n } else { n };
            let c = inl.iter().map(|&i| pts[i].coords).sum::<Vector3<f64>>() / inl.len() as f64;
            Plane {
                normal: Unit::new_normalize(n),
                offset: n.dot(&c),
            }
        }
        None => plane,
    };
    let (mut inliers, mut outliers) = (Vec::new(), Vec::new());
    for (i, p) in pts.iter().enumerate() {
        if plane.distance(p).abs() <= options.threshold {
            inliers.push(i);
        } else {
            outliers.push(i);
        }
    }
    Ok(PlaneSegmentation {
        plane,
        inliers,
        outliers,
    })
}
