//! Point-cloud filters: voxel down-sampling, statistical outlier removal and bilateral
//! filtering along the normals.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use nalgebra::{Point3, Vector3};

use super::cloud::{bounds, PointCloud};
use super::neighbours::{check_k, Neighbourhoods};
use crate::error::{CalibError, Result};

/// A multiply-shift hasher for packed integer keys (voxels, view bins): std's SipHash is
/// several times slower and the keys are not attacker-controlled.
#[derive(Default)]
pub(crate) struct KeyHasher(u64);

/// A hash map on packed `u64` keys with [`KeyHasher`].
pub(crate) type KeyMap<V> = HashMap<u64, V, BuildHasherDefault<KeyHasher>>;

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x100_0000_01b3);
        }
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = (v ^ (v >> 29)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        self.0 ^= self.0 >> 32;
    }
}

fn check_positive(what: &str, v: f64) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        return Err(CalibError::InvalidArgument(format!(
            "{what} must be positive and finite, got {v}"
        )));
    }
    Ok(())
}

/// Most voxels a cloud may span along one axis in [`voxel_downsample`]: 2^21 (the keys pack
/// 21 bits per axis).
pub const MAX_VOXELS_PER_AXIS: usize = 1 << 21;

/// Replaces the points of each cubic voxel of edge `voxel` (m) by their centroid (normals,
/// when present, by their normalised sum). Voxels are visited in order of first occurrence,
/// so the output is deterministic. A cloud spanning more than [`MAX_VOXELS_PER_AXIS`] voxels
/// along an axis (a voxel far too small for it, e.g. 1e-300 m) is an error.
pub fn voxel_downsample(cloud: &PointCloud, voxel: f64) -> Result<PointCloud> {
    check_positive("voxel size", voxel)?;
    cloud.check_min("voxel down-sampling", 1)?;
    let inv = 1.0 / voxel;
    // The keys keep 21 bits per axis: a cloud spanning more voxels than that along an axis
    // would fold distant voxels together.
    let (lo, hi) = bounds(cloud.points());
    let span = (0..3)
        .map(|a| (hi[a] * inv).floor() - (lo[a] * inv).floor() + 1.0)
        .fold(0.0, f64::max);
    if span.is_nan() || span >= MAX_VOXELS_PER_AXIS as f64 {
        return Err(CalibError::InvalidArgument(format!(
            "voxel down-sampling: the cloud spans {span:.3e} voxels of {voxel:e} m along an \
             axis, over the limit of {MAX_VOXELS_PER_AXIS}: use a larger voxel"
        )));
    }
    let mut slot: KeyMap<usize> =
        KeyMap::with_capacity_and_hasher(cloud.len() / 4 + 16, Default::default());
    let mut sums: Vec<(Vector3<f64>, Vector3<f64>, u32)> = Vec::new();
    let normals = cloud.normals();
    for (i, p) in cloud.points().iter().enumerate() {
        let key = voxel_key(voxel_of(p, inv));
        let s = *slot.entry(key).or_insert_with(|| {
            sums.push((Vector3::zeros(), Vector3::zeros(), 0));
            sums.len() - 1
        });
        let e = &mut sums[s];
        e.0 += p.coords;
        if let Some(ns) = normals {
            e.1 += ns[i];
        }
        e.2 += 1;
    }
    let points = sums
        .iter()
        .map(|(s, _, n)| Point3::from(s / *n as f64))
        .collect();
    let mut out = PointCloud::new(points)?;
    if normals.is_some() {
        // Opposite normals in one voxel can cancel; fall back to the z axis then (rare).
        out.set_normals(
            sums.iter()
                .map(|(_, n, _)| if n.norm() > 1e-12 { *n } else { Vector3::z() })
                .collect(),
        )?;
    }
    Ok(out)
}

/// The integer voxel coordinates of `p` for voxels of edge `1 / inv`.
#[inline]
pub(crate) fn voxel_of(p: &Point3<f64>, inv: f64) -> [i64; 3] {
    [p.x, p.y, p.z].map(|c| rotcal_core::math::floor_i64(c * inv))
}

/// Voxel coordinates packed into one key, 21 bits per axis (±1e6 voxels; voxels farther
/// apart can share a key).
#[inline]
pub(crate) fn voxel_key(v: [i64; 3]) -> u64 {
    v.iter().fold(0u64, |k, &c| {
        (k << 21) | ((c + (1 << 20)) as u64 & 0x1f_ffff)
    })
}

/// Statistical outlier removal: drops the points whose mean distance to their `k` nearest
/// neighbours exceeds the mean of that statistic over the cloud by more than `std_ratio`
/// standard deviations. Returns the kept cloud and the indices of the kept points.
pub fn statistical_outlier_removal(
    cloud: &PointCloud,
    k: usize,
    std_ratio: f64,
) -> Result<(PointCloud, Vec<usize>)> {
    check_k("statistical outlier removal", cloud, k)?;
    statistical_outlier_removal_with(cloud, &Neighbourhoods::knn(cloud, k)?, k, std_ratio)
}

/// [`statistical_outlier_removal`] with precomputed neighbourhoods (at least `k` per
/// point; the first `k` are used).
pub fn statistical_outlier_removal_with(
    cloud: &PointCloud,
    neighbours: &Neighbourhoods,
    k: usize,
    std_ratio: f64,
) -> Result<(PointCloud, Vec<usize>)> {
    check_k("statistical outlier removal", cloud, k)?;
    neighbours.check_len("statistical outlier removal neighbourhoods", cloud.len())?;
    if !std_ratio.is_finite() {
        return Err(CalibError::InvalidArgument(format!(
            "std ratio must be finite, got {std_ratio}"
        )));
    }
    let mean_d: Vec<f64> = (0..cloud.len())
        .map(|i| {
            let nb = neighbours.of(i, k);
            nb.iter().map(|e| e.1.sqrt()).sum::<f64>() / nb.len().max(1) as f64
        })
        .collect();
    let n = mean_d.len() as f64;
    let mu = mean_d.iter().sum::<f64>() / n;
    let sd = (mean_d.iter().map(|d| (d - mu).powi(2)).sum::<f64>() / n).sqrt();
    let limit = mu + std_ratio * sd;
    let keep: Vec<usize> = (0..cloud.len()).filter(|&i| mean_d[i] <= limit).collect();
    Ok((cloud.select(&keep), keep))
}

/// Bilateral filtering along the normals (Fleishman et al. 2003, as in PCL's
/// `BilateralFilter` for clouds with normals): each point moves along its normal by
/// `Σ w_s w_r h / Σ w_s w_r` over its `k` nearest neighbours, with `h = n · (p_j - p_i)`,
/// spatial weight `w_s = exp(-d² / 2σ_s²)` (d the distance) and range weight
/// `w_r = exp(-h² / 2σ_r²)`. Small `σ_r` keeps edges: neighbours across an edge have large
/// `h` and little weight. The cloud needs normals; they are kept.
pub fn bilateral_filter(
    cloud: &PointCloud,
    k: usize,
    sigma_spatial: f64,
    sigma_range: f64,
) -> Result<PointCloud> {
    cloud.require_normals("bilateral filter")?;
    check_k("bilateral filter", cloud, k)?;
    let nb = Neighbourhoods::knn(cloud, k)?;
    bilateral_filter_with(cloud, &nb, k, sigma_spatial, sigma_range)
}

/// [`bilateral_filter`] with precomputed neighbourhoods (the first `k` of each point).
pub fn bilateral_filter_with(
    cloud: &PointCloud,
    neighbours: &Neighbourhoods,
    k: usize,
    sigma_spatial: f64,
    sigma_range: f64,
) -> Result<PointCloud> {
    let normals = cloud.require_normals("bilateral filter")?;
    check_k("bilateral filter", cloud, k)?;
    neighbours.check_len("bilateral filter neighbourhoods", cloud.len())?;
    check_positive("spatial sigma", sigma_spatial)?;
    check_positive("range sigma", sigma_range)?;
    let (cs, cr) = (
        -0.5 / (sigma_spatial * sigma_spatial),
        -0.5 / (sigma_range * sigma_range),
    );
    let pts = cloud.points();
    let moved: Vec<Point3<f64>> = pts
        .iter()
        .zip(normals)
        .enumerate()
        .map(|(i, (p, n))| {
            let (mut num, mut den) = (0.0, 0.0);
            for &(j, d2) in neighbours.of(i, k) {
                let h = n.dot(&(pts[j as usize] - p));
                let w = (cs * d2 + cr * h * h).exp();
                num += w * h;
                den += w;
            }
            if den > 0.0 {
                p + n * (num / den)
            } else {
                *p
            }
        })
        .collect();
    PointCloud::with_normals(moved, normals.to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_voxel_too_small_for_the_cloud_is_refused_not_folded() {
        let cloud = PointCloud::new(vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(0.5, 0.2, 0.1),
            Point3::new(1.0, 1.0, 1.0),
        ])
        .unwrap();
        // At 1e-300 m every coordinate maps to a key far beyond 21 bits: the three points
        // once came back as one.
        for voxel in [1e-300, 1e-7] {
            let e = voxel_downsample(&cloud, voxel).unwrap_err();
            assert!(e.to_string().contains("use a larger voxel"), "{e}");
        }
        assert_eq!(voxel_downsample(&cloud, 1e-3).unwrap().len(), 3);
        assert_eq!(voxel_downsample(&cloud, 10.0).unwrap().len(), 1);
    }
}
