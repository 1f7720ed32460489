//! Fast Point Feature Histograms (Rusu et al. 2009), 33 bins as in PCL and Open3D.
//!
//! For a point pair (s, t) with the source `s` chosen so that its normal makes the smaller
//! angle with the connecting line, the Darboux frame `u = n_s`, `v = u × d̂`, `w = u × v`
//! (d̂ the unit vector s → t) gives the three angles `α = v · n_t`, `φ = u · d̂`,
//! `θ = atan2(w · n_t, u · n_t)`, each binned into 11 bins. The SPFH of a point sums its
//! pairs with the neighbours within `radius`; the FPFH adds the neighbours' SPFHs weighted by
//! the inverse distance. Each 11-bin block is normalised to sum 100. Matching lives in
//! [`super::matching`].

use super::cloud::PointCloud;
use super::kdtree::KdTree;
use crate::error::{CalibError, Result};

/// Bins per angle.
const BINS: usize = 11;
/// Length of a descriptor.
pub const FPFH_LEN: usize = 3 * BINS;

/// One 33-bin FPFH descriptor.
pub type Fpfh = [f32; FPFH_LEN];

/// Computes the FPFH of every point from its neighbours within `radius` (m). The cloud needs
/// normals. Points with no neighbour get an all-zero descriptor.
pub fn compute_fpfh(cloud: &PointCloud, radius: f64) -> Result<Vec<Fpfh>> {
    let normals = cloud.require_normals("FPFH")?;
    cloud.check_min("FPFH", 2)?;
    if !(radius.is_finite() && radius > 0.0) {
        return Err(CalibError::InvalidArgument(format!(
            "FPFH radius must be positive and finite, got {radius}"
        )));
    }
    let pts = cloud.points();
    let tree = KdTree::new(pts);
    let mut nb = Vec::new();
    let mut neighbours: Vec<Vec<(u32, f32)>> = Vec::with_capacity(pts.len());
    let mut spfh = vec![[0.0f32; FPFH_LEN]; pts.len()];
    // Each pair is evaluated once, from its lower index, for both points: the features of
    // (i, j) and (j, i) agree unless the two normals make the same angle with the line
    // (then the source differs, and (j, i) is evaluated on its own). The histograms count
    // in exact f32 integers, so the order of the additions does not matter.
    for (i, p) in pts.iter().enumerate() {
        tree.radius(p, radius, &mut nb);
        let mut list = Vec::with_capacity(nb.len());
        for &(j, d2) in &nb {
            if j == i || d2 <= 0.0 {
                continue;
            }
            list.push((j as u32, d2.sqrt() as f32));
            if j < i {
                continue;
            }
            let (n_i, n_j) = (&normals[i], &normals[j]);
            let forward = pair_features(p, n_i, &pts[j], n_j);
            count(&mut spfh[i], forward);
            // The line as `pair_features` normalises it.
            let d = pts[j] - p;
            let d = d / d.norm();
            let reverse = if n_i.dot(&d).abs() == n_j.dot(&d).abs() {
                pair_features(&pts[j], n_j, p, n_i)
            } else {
                forward
            };
            count(&mut spfh[j], reverse);
        }
        neighbours.push(list);
    }
    spfh.iter_mut().for_each(normalise);
    let mut out = Vec::with_capacity(pts.len());
    for (i, list) in neighbours.iter().enumerate() {
        let mut f = spfh[i];
        if !list.is_empty() {
            let scale = 1.0 / list.len() as f32;
            for &(j, d) in list {
                let w = scale / d;
                for (a, b) in f.iter_mut().zip(&spfh[j as usize]) {
                    *a += w * b;
                }
            }
        }
        normalise(&mut f);
        out.push(f);
    }
    Ok(out)
}

/// Adds a pair's three angles to a histogram.
fn count(h: &mut Fpfh, features: Option<(f64, f64, f64)>) {
    if let Some((f1, f2, f3)) = features {
        h[bin(f1, -1.0, 1.0)] += 1.0;
        h[BINS + bin(f2, -1.0, 1.0)] += 1.0;
        h[2 * BINS + bin(f3, -std::f64::consts::PI, std::f64::consts::PI)] += 1.0;
    }
}

fn normalise(h: &mut Fpfh) {
    for block in h.chunks_mut(BINS) {
        let s: f32 = block.iter().sum();
        if s > 0.0 {
            let k = 100.0 / s;
            block.iter_mut().for_each(|v| *v *= k);
        }
    }
}

fn bin(v: f64, lo: f64, hi: f64) -> usize {
    // Clamped to ≥ 0 first, so truncation by the cast is the floor (and NaN lands in bin 0).
    let b = ((v - lo) / (hi - lo) * BINS as f64).max(0.0);
    (b as usize).min(BINS - 1)
}

/// The three FPFH angles of a pair (`None` for coincident points).
fn pair_features(
    p1: &nalgebra::Point3<f64>,
    n1: &nalgebra::Vector3<f64>,
    p2: &nalgebra::Point3<f64>,
    n2: &nalgebra::Vector3<f64>,
) -> Option<(f64, f64, f64)> {
    let d = p2 - p1;
    let len = d.norm();
    if len <= 0.0 {
        return None;
    }
    let d = d / len;
    // Source = the point whose normal is closer to the line (PCL's convention).
    let (u, nt, dd) = if n1.dot(&d).abs() >= n2.dot(&d).abs() {
        (n1, n2, d)
    } else {
        (n2, n1, -d)
    };
    let v = u.cross(&dd);
    let vn = v.norm();
    if vn <= 1e-12 {
        return None;
    }
    let v = v / vn;
    let w = u.cross(&v);
    Some((v.dot(nt), u.dot(&dd), w.dot(nt).atan2(u.dot(nt))))
}

/// Squared Euclidean distance between two descriptors.
pub fn descriptor_distance2(a: &Fpfh, b: &Fpfh) -> f32 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}
