//! Visibility-aware scoring of a pose hypothesis against a depth scan: what the camera
//! should see of the part at that pose, compared with what it measured.
//!
//! The scan is taken in the camera frame (camera at the origin looking along +z). Both the
//! scan and the template's dense surface samples at the hypothesised pose are binned by
//! viewing direction (`x / z`, `y / z`) into square bins of about two scan pixels. Per bin
//! the nearest depth is kept: for the part only samples facing the camera count, and the
//! nearest one is the part surface the camera would see there (self-occlusion is exact to
//! the bin). Each bin the part covers is then
//! - *explained* when the scan's nearest depth is within `tolerance` of the part's,
//! - *occluded* when the scan is nearer by more than [`TOUCHING`] tolerances (something
//!   in front hides the part),
//! - *violated* when the scan is farther (the camera saw through where the part would be),
//!   or nearer by less than that: a surface just in front of the part's visible surface,
//!   too close for an occluder to fit between, is the scene's own surface running on where
//!   the part's edge should show (this catches a template whose visible faces another
//!   object's faces explain, such as a bracket fitted into the corner of a box),
//! - *missing* when the scan has no point there (dropout or out of view).
//!
//! Coverage is explained / (explained + violated + missing): the fraction of the
//! camera-facing part surface the scan explains, occlusion excused. A wrong pose (a flip of
//! an elongated part, a part placed into clutter) leaves visible surface unexplained or puts
//! surface in front of measured points.

use nalgebra::{Isometry3, Point3};
use rotcal_core::math::floor_i64;

use super::cloud::PointCloud;
use super::filters::KeyMap;

/// Occluders nearer than this many depth tolerances in front of the part's surface touch
/// it and count as violations (see the module docs).
pub const TOUCHING: f64 = 4.0;

/// The binned nearest depths of a scan.
#[derive(Debug, Clone)]
pub struct DepthBins {
    bin: f64,
    depth: KeyMap<f64>,
}

/// The outcome of [`DepthBins::score`].
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Visibility {
    /// Bins of camera-facing part surface the scan explains.
    pub explained: usize,
    /// Bins hidden by something in front of the part.
    pub occluded: usize,
    /// Bins where the scan lies behind the part's surface.
    pub violated: usize,
    /// Bins without scan points.
    pub missing: usize,
}

impl Visibility {
    /// explained / (explained + violated + missing), 0 when nothing is visible.
    pub fn coverage(&self) -> f64 {
        let d = self.explained + self.violated + self.missing;
        if d == 0 {
            0.0
        } else {
            self.explained as f64 / d as f64
        }
    }

    /// violated / (explained + violated + missing).
    pub fn violation(&self) -> f64 {
        let d = self.explained + self.violated + self.missing;
        if d == 0 {
            0.0
        } else {
            self.violated as f64 / d as f64
        }
    }

    /// Fraction of the part's camera-facing bins hidden by occluders.
    pub fn occlusion(&self) -> f64 {
        let d = self.explained + self.violated + self.missing + self.occluded;
        if d == 0 {
            0.0
        } else {
            self.occluded as f64 / d as f64
        }
    }

    /// The ranking score: coverage less twice the violation.
    pub fn score(&self) -> f64 {
        self.coverage() - 2.0 * self.violation()
    }
}

impl DepthBins {
    /// Bins `scan` (camera frame; points at z <= 0 are ignored) with direction bins of
    /// `bin` (tangent units; about two pixels of the scan).
    pub fn new(scan: &[Point3<f64>], bin: f64) -> Self {
        let mut depth = KeyMap::with_capacity_and_hasher(scan.len() / 2, Default::default());
        for p in scan {
            if let Some(k) = key(p, bin) {
                let z = depth.entry(k).or_insert(f64::INFINITY);
                *z = z.min(p.z);
            }
        }
        Self { bin, depth }
    }

    /// A bin size of about two pixels for a depth scan (camera frame): twice the median
    /// angular spacing of neighbouring points (`spacing` m at a median depth).
    pub fn bin_for(scan: &PointCloud, spacing: f64) -> f64 {
        let mut z: Vec<f64> = scan
            .points()
            .iter()
            .step_by((scan.len() / 500).max(1))
            .map(|p| p.z)
            .filter(|z| *z > 0.0)
            .collect();
        if z.is_empty() {
            return f64::INFINITY;
        }
        z.sort_by(f64::total_cmp);
        2.0 * spacing / z[z.len() / 2]
    }

    /// Scores `samples` (template frame, with outward normals) at `pose` (camera ←
    /// template), depths compared within `tolerance` m.
    pub fn score(&self, samples: &PointCloud, pose: &Isometry3<f64>, tolerance: f64) -> Visibility {
        let normals = samples.normals().unwrap_or_default();
        let mut front =
            KeyMap::<f64>::with_capacity_and_hasher(samples.len() / 4, Default::default());
        // A sample faces the camera when its normal points towards the camera's centre
        // (`eye`, template frame): (R n) · (R s + t) = n · (s − eye) with eye = −Rᵀ t.
        let rotation = pose.rotation.to_rotation_matrix();
        let eye = -(rotation.inverse() * pose.translation.vector);
        for (i, s) in samples.points().iter().enumerate() {
            if normals
                .get(i)
                .is_some_and(|n| n.dot(&(s.coords - eye)) >= 0.0)
            {
                continue;
            }
            let p = Point3::from(rotation * s.coords + pose.translation.vector);
            if let Some(k) = key(&p, self.bin) {
                let z = front.entry(k).or_insert(f64::INFINITY);
                *z = z.min(p.z);
            }
        }
        let mut v = Visibility::default();
        for (k, zm) in front {
            match self.depth.get(&k) {
                None => v.missing += 1,
                Some(&zs) if (zs - zm).abs() <= tolerance => v.explained += 1,
                Some(&zs) if zm - zs > TOUCHING * tolerance => v.occluded += 1,
                Some(_) => v.violated += 1,
            }
        }
        v
    }
}

/// The direction bin of `p`, its two `i32` indices packed into one key.
fn key(p: &Point3<f64>, bin: f64) -> Option<u64> {
    if p.z <= 0.0 {
        return None;
    }
    let (u, v) = (p.x / p.z / bin, p.y / p.z / bin);
    // ⌊·⌋ without the library call (NaN and huge values fail the first test).
    if !(u.abs() < 2e9 && v.abs() < 2e9) {
        return None;
    }
    let (u, v) = (floor_i64(u), floor_i64(v));
    (u.abs() < 1_000_000_000 && v.abs() < 1_000_000_000)
        .then_some(((u as i32 as u32 as u64) << 32) | v as i32 as u32 as u64)
}
