//! SAC-IA coarse registration (Rusu et al. 2009): RANSAC over FPFH correspondences.
//!
//! Every source point is paired with its `k_features` nearest target descriptors. Each
//! iteration draws three source points (at least `min_sample_distance` apart), one of the
//! candidate partners of each at random, and rejects the sample unless every edge of the
//! source triangle and the target triangle agree in length within the ratio
//! `edge_similarity` (polygon-edge pruning, Open3D's `CorrespondenceCheckerBasedOnEdgeLength`).
//! The surviving sample's rigid fit (Kabsch) is scored by the number of source points it
//! moves into the target's occupied surface cells (an [`OccupancyGrid`] lookup, a few ns per
//! point). The best distinct hypotheses are then re-scored against the dense target surface
//! (nearest point within `inlier_distance`: inlier count and RMSE) and returned best first.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::cloud::PointCloud;
use super::fpfh::{nearest_descriptors, Fpfh};
use super::kdtree::KdTree;
use super::occupancy::OccupancyGrid;
use crate::error::{CalibError, Result};

/// Settings of [`sac_ia`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SacIaOptions {
    /// RANSAC iterations (samples drawn, pruned ones included).
    pub iterations: usize,
    /// Candidate partners per source point (nearest descriptors).
    pub k_features: usize,
    /// Minimum length ratio of corresponding triangle edges (0..1).
    pub edge_similarity: f64,
    /// Minimum distance between the three sampled source points, m.
    pub min_sample_distance: f64,
    /// Inlier distance, m.
    pub inlier_distance: f64,
    /// Number of distinct hypotheses returned.
    pub keep: usize,
    /// Hypotheses closer than this rotation (rad) and `inlier_distance` · 2 in translation
    /// count as the same.
    pub distinct_angle: f64,
    /// Fraction of the source points, the most distinctive ones (descriptor farthest from
    /// the cloud's mean descriptor, Rusu's persistence criterion), that samples are drawn
    /// from; flat regions all look alike and only waste samples.
    pub distinctive_fraction: f64,
    /// Seed of the sampler.
    pub seed: u64,
}

impl Default for SacIaOptions {
    fn default() -> Self {
        Self {
            iterations: 4000,
            k_features: 3,
            edge_similarity: 0.9,
            min_sample_distance: 10e-3,
            inlier_distance: 3e-3,
            keep: 6,
            distinct_angle: 5f64.to_radians(),
            distinctive_fraction: 0.4,
            seed: 0,
        }
    }
}

/// A coarse pose hypothesis (target ← source).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hypothesis {
    /// Target ← source.
    pub pose: Isometry3<f64>,
    /// Source points with a target point within the inlier distance.
    pub inliers: usize,
    /// RMS distance of those points, m.
    pub rmse: f64,
}

/// The rigid motion `T` minimising `Σ |T a_i - b_i|²` (Kabsch / Umeyama without scale);
/// `None` for fewer than three pairs or collinear points.
pub fn rigid_fit(a: &[Point3<f64>], b: &[Point3<f64>]) -> Option<Isometry3<f64>> {
    if a.len() != b.len() || a.len() < 3 {
        return None;
    }
    let n = a.len() as f64;
    let ca = a.iter().map(|p| p.coords).sum::<Vector3<f64>>() / n;
    let cb = b.iter().map(|p| p.coords).sum::<Vector3<f64>>() / n;
    let mut h = Matrix3::zeros();
    for (p, q) in a.iter().zip(b) {
        h += (q.coords - cb) * (p.coords - ca).transpose();
    }
    let svd = h.svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let s = &svd.singular_values;
    let smax = s.max();
    // Rank < 2: collinear points do not fix the rotation.
    if smax.is_nan() || smax <= 0.0 || s.iter().filter(|&&v| v > 1e-9 * smax).count() < 2 {
        return None;
    }
    let d = (u * vt).determinant().signum();
    let r = u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * vt;
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    let t = cb - rot * ca;
    Some(Isometry3::from_parts(Translation3::from(t), rot))
}

fn check_features(what: &'static str, cloud: &PointCloud, f: &[Fpfh]) -> Result<()> {
    if f.len() != cloud.len() {
        return Err(CalibError::WrongLength {
            what,
            expected: cloud.len(),
            got: f.len(),
        });
    }
    cloud.check_min("SAC-IA", 3)
}

/// Coarse registration of `source` onto `target` (see the module docs): `surface` and
/// `surface_tree` index the target's dense surface samples for scoring. Returns up to
/// `keep` distinct hypotheses, best (most inliers, then lowest RMSE) first; an error when no
/// sample passes the pruning.
pub fn sac_ia(
    source: &PointCloud,
    source_features: &[Fpfh],
    target: &PointCloud,
    target_features: &[Fpfh],
    surface: &OccupancyGrid,
    surface_tree: &KdTree,
    options: &SacIaOptions,
) -> Result<Vec<Hypothesis>> {
    check_features("source features", source, source_features)?;
    check_features("target features", target, target_features)?;
    if options.iterations == 0
        || options.k_features == 0
        || options.keep == 0
        || options.inlier_distance.is_nan()
        || options.inlier_distance <= 0.0
        || !(0.0..1.0).contains(&options.edge_similarity)
        || !(options.distinctive_fraction > 0.0 && options.distinctive_fraction <= 1.0)
    {
        return Err(CalibError::InvalidArgument(format!(
            "invalid SAC-IA options {options:?}"
        )));
    }
    let pool = distinctive(source_features, options.distinctive_fraction, 3);
    let tpool = distinctive(target_features, options.distinctive_fraction, 3);
    let tfeat: Vec<Fpfh> = tpool.iter().map(|&j| target_features[j]).collect();
    let sfeat: Vec<Fpfh> = pool.iter().map(|&i| source_features[i]).collect();
    // Candidates of the pooled source points, as target indices.
    let candidates: Vec<Vec<usize>> = nearest_descriptors(&sfeat, &tfeat, options.k_features)
        .into_iter()
        .map(|c| c.into_iter().map(|j| tpool[j]).collect())
        .collect();
    let (sp, tp) = (source.points(), target.points());
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let min_d2 = options.min_sample_distance.powi(2);
    let in2 = options.inlier_distance.powi(2);
    let sim = options.edge_similarity;
    let similar = |x: f64, y: f64| x.min(y) >= sim * x.max(y);
    // Distinct best hypotheses by the cheap correspondence score.
    let mut top: Vec<(usize, Isometry3<f64>)> = Vec::new();
    let shortlist = 4 * options.keep;
    for _ in 0..options.iterations {
        let i = [
            rng.random_range(0..pool.len()),
            rng.random_range(0..pool.len()),
            rng.random_range(0..pool.len()),
        ];
        let s = i.map(|k| sp[pool[k]]);
        let ds = [
            (s[0] - s[1]).norm_squared(),
            (s[1] - s[2]).norm_squared(),
            (s[2] - s[0]).norm_squared(),
        ];
        if ds.iter().any(|&d| d < min_d2) {
            continue;
        }
        let j = i.map(|k| {
            let c = &candidates[k];
            c[rng.random_range(0..c.len())]
        });
        let t = j.map(|k| tp[k]);
        let dt = [
            (t[0] - t[1]).norm_squared(),
            (t[1] - t[2]).norm_squared(),
            (t[2] - t[0]).norm_squared(),
        ];
        if !(0..3).all(|e| similar(ds[e].sqrt(), dt[e].sqrt())) {
            continue;
        }
        let Some(pose) = rigid_fit(&s, &t) else {
            continue;
        };
        let score = sp.iter().filter(|p| surface.contains(&(pose * *p))).count();
        insert_distinct(&mut top, score, pose, options, shortlist);
    }
    if top.is_empty() {
        return Err(CalibError::Degenerate {
            what: "SAC-IA",
            reason: "no sample passed the edge-length pruning".into(),
        });
    }
    // Full scoring against the whole target cloud.
    let mut hyps: Vec<Hypothesis> = top
        .into_iter()
        .map(|(_, pose)| score_full(sp, surface_tree, &pose, in2))
        .collect();
    hyps.sort_by(|a, b| b.inliers.cmp(&a.inliers).then(a.rmse.total_cmp(&b.rmse)));
    let mut out: Vec<Hypothesis> = Vec::new();
    for h in hyps {
        if out.len() < options.keep && !out.iter().any(|o| same(&o.pose, &h.pose, options)) {
            out.push(h);
        }
    }
    Ok(out)
}

/// Indices of the `fraction` of descriptors farthest from their mean (at least `min`).
fn distinctive(f: &[Fpfh], fraction: f64, min: usize) -> Vec<usize> {
    let mut mean = [0.0f32; super::fpfh::FPFH_LEN];
    for d in f {
        for (m, v) in mean.iter_mut().zip(d) {
            *m += v / f.len() as f32;
        }
    }
    let mut idx: Vec<(f32, usize)> = f
        .iter()
        .enumerate()
        .map(|(i, d)| (super::fpfh::descriptor_distance2(d, &mean), i))
        .collect();
    idx.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let n = ((f.len() as f64 * fraction).ceil() as usize)
        .max(min)
        .min(f.len());
    idx.into_iter().take(n).map(|e| e.1).collect()
}

fn same(a: &Isometry3<f64>, b: &Isometry3<f64>, o: &SacIaOptions) -> bool {
    let (dp, dr) = rotcal_core::math::pose_distance(a, b);
    dr < o.distinct_angle && dp < 2.0 * o.inlier_distance
}

fn insert_distinct(
    top: &mut Vec<(usize, Isometry3<f64>)>,
    score: usize,
    pose: Isometry3<f64>,
    o: &SacIaOptions,
    cap: usize,
) {
    if let Some(k) = top.iter().position(|(_, p)| same(p, &pose, o)) {
        if score > top[k].0 {
            top.remove(k);
        } else {
            return;
        }
    }
    if top.len() >= cap && top.last().is_some_and(|l| l.0 >= score) {
        return;
    }
    let pos = top.partition_point(|e| e.0 >= score);
    top.insert(pos, (score, pose));
    top.truncate(cap);
}

fn score_full(sp: &[Point3<f64>], tree: &KdTree, pose: &Isometry3<f64>, in2: f64) -> Hypothesis {
    let (mut n, mut ss) = (0usize, 0.0);
    for s in sp {
        if let Some((_, d2)) = tree.nearest(&(pose * s)) {
            if d2 <= in2 {
                n += 1;
                ss += d2;
            }
        }
    }
    Hypothesis {
        pose: *pose,
        inliers: n,
        rmse: if n > 0 {
            (ss / n as f64).sqrt()
        } else {
            f64::INFINITY
        },
    }
}
