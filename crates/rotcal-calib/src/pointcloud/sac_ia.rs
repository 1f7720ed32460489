//! SAC-IA coarse registration (Rusu et al. 2009): RANSAC over FPFH correspondences.
//!
//! Samples are drawn from the most distinctive source points (descriptor farthest from the
//! mean, Rusu's persistence criterion); each is paired with its `k_features` nearest target
//! descriptors among the most distinctive target points. Each iteration draws three source
//! points whose pairwise distances lie between `min_sample_distance` and the target's
//! diameter (a triangle wider than the template cannot lie on one instance of it, which in
//! clutter is most random triangles), then tries every combination of their candidate
//! partners and keeps those whose target triangle agrees edge by edge in length within the
//! ratio `edge_similarity` (polygon-edge pruning, Open3D's
//! `CorrespondenceCheckerBasedOnEdgeLength`). Each surviving combination's rigid fit
//! ([`rigid_fit`]) is scored by the number of source points it moves into the target's
//! occupied surface cells (an [`OccupancyGrid`] lookup, a few ns per point; abandoned as
//! soon as it cannot beat the shortlist). Whenever the best score improves, the share `w`
//! of pooled source points with a candidate partner where the new pose puts them
//! (within twice `inlier_distance`) estimates the share of correct correspondences, and
//! the iteration count is cut to RANSAC's `ln(1 − confidence) / ln(1 − w³)`. The best
//! distinct hypotheses are then re-scored against the dense target surface (nearest point
//! within `inlier_distance`:
//! inlier count and RMSE) and returned best first.

use nalgebra::{Isometry3, Matrix3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::cloud::{bounds, PointCloud};
use super::fpfh::{descriptor_distance2, Fpfh, FPFH_LEN};
use super::matching::DescriptorIndex;
use super::occupancy::OccupancyGrid;
use super::surface_index::SurfaceIndex;
use crate::error::{CalibError, Result};

/// Settings of [`sac_ia`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SacIaOptions {
    /// Cap on the RANSAC iterations (samples drawn, pruned ones included); the adaptive
    /// count of `confidence` usually stops far earlier. In clutter (more distractor points
    /// than part points) a correct sample is rare: 4000 missed the part in one of three
    /// seeded Table 2 clutter scenes, so the cap is 20,000.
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
    /// Hypotheses closer than this rotation (rad), with the template's origin closer than
    /// the displacement this angle causes at the template's radius (at least twice
    /// `inlier_distance`), count as the same placement.
    pub distinct_angle: f64,
    /// Fraction of the source points, the most distinctive ones (descriptor farthest from
    /// the cloud's mean descriptor, Rusu's persistence criterion), that samples are drawn
    /// from; flat regions all look alike and only waste samples.
    pub distinctive_fraction: f64,
    /// Stop early once a sample of three correct correspondences has been drawn with this
    /// probability (RANSAC's adaptive count, see [`sac_ia`]); 1 runs every iteration.
    pub confidence: f64,
    /// Seed of the sampler.
    pub seed: u64,
}

impl Default for SacIaOptions {
    fn default() -> Self {
        Self {
            iterations: 20_000,
            k_features: 3,
            edge_similarity: 0.9,
            min_sample_distance: 10e-3,
            inlier_distance: 3e-3,
            keep: 6,
            distinct_angle: 15f64.to_radians(),
            distinctive_fraction: 0.4,
            confidence: 0.999,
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
    let rot = UnitQuaternion::from_rotation_matrix(&crate::procrustes::kabsch_rotation(&h)?);
    let t = cb - rot * ca;
    Some(Isometry3::from_parts(Translation3::from(t), rot))
}

/// The target side of SAC-IA, prepared once (a template's feature points): points with
/// normals, their descriptors ranked by distinctiveness, the occupancy grid of the dense
/// surface that scores hypotheses, and the diameter that bounds a sample triangle.
#[derive(Debug, Clone)]
pub struct SacIaTarget {
    cloud: PointCloud,
    features: Vec<Fpfh>,
    /// Point indices, most distinctive first.
    ranked: Vec<usize>,
    /// The descriptors indexed in `ranked` order (a prefix is the matching pool).
    ranked_index: DescriptorIndex,
    surface: OccupancyGrid,
    diameter: f64,
}

impl SacIaTarget {
    /// Prepares `cloud` (at least three points) with one descriptor per point; `surface`
    /// marks the dense target surface.
    pub fn new(cloud: PointCloud, features: Vec<Fpfh>, surface: OccupancyGrid) -> Result<Self> {
        check_features("target features", &cloud, &features)?;
        let ranked = distinctive(&features, 1.0, 0);
        let ranked_features: Vec<Fpfh> = ranked.iter().map(|&i| features[i]).collect();
        let ranked_index = DescriptorIndex::new(&ranked_features);
        let (lo, hi) = bounds(cloud.points());
        Ok(Self {
            cloud,
            features,
            ranked,
            ranked_index,
            surface,
            diameter: (hi - lo).norm(),
        })
    }

    /// The feature points.
    pub fn cloud(&self) -> &PointCloud {
        &self.cloud
    }

    /// Their descriptors.
    pub fn features(&self) -> &[Fpfh] {
        &self.features
    }

    /// The occupancy grid of the dense surface.
    pub fn surface(&self) -> &OccupancyGrid {
        &self.surface
    }

    /// The diagonal of the feature points' bounding box: no two points of one instance of
    /// the target lie farther apart, m.
    pub fn diameter(&self) -> f64 {
        self.diameter
    }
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

/// Coarse registration of `source` onto `target` (see the module docs): `surface`
/// indexes the target's dense surface samples for the final scoring. Returns up to `keep`
/// distinct hypotheses, best (most inliers, then lowest RMSE) first; an error when no
/// sample passes the pruning.
pub fn sac_ia(
    source: &PointCloud,
    source_features: &[Fpfh],
    target: &SacIaTarget,
    surface: &SurfaceIndex,
    options: &SacIaOptions,
) -> Result<Vec<Hypothesis>> {
    check_features("source features", source, source_features)?;
    if options.iterations == 0
        || options.k_features == 0
        || options.keep == 0
        || options.inlier_distance.is_nan()
        || options.inlier_distance <= 0.0
        || !(0.0..1.0).contains(&options.edge_similarity)
        || !(options.distinctive_fraction > 0.0 && options.distinctive_fraction <= 1.0)
        || options.min_sample_distance.is_nan()
        || options.min_sample_distance < 0.0
        || !(options.confidence > 0.0 && options.confidence <= 1.0)
    {
        return Err(CalibError::InvalidArgument(format!(
            "invalid SAC-IA options {options:?}"
        )));
    }
    let pool = distinctive(source_features, options.distinctive_fraction, 3);
    let n_target = ((target.ranked.len() as f64 * options.distinctive_fraction).ceil() as usize)
        .max(3)
        .min(target.ranked.len());
    let sfeat: Vec<Fpfh> = pool.iter().map(|&i| source_features[i]).collect();
    // Candidates of the pooled source points, as target indices.
    let candidates: Vec<Vec<usize>> = target
        .ranked_index
        .nearest(&sfeat, options.k_features, n_target)
        .into_iter()
        .map(|c| c.into_iter().map(|j| target.ranked[j]).collect())
        .collect();
    let (sp, tp) = (source.points(), target.cloud.points());
    let (min_d, max_d) = (options.min_sample_distance, target.diameter);
    let in_range = |d2: f64| d2 >= min_d * min_d && d2 <= max_d * max_d;
    // For every pooled point, the pooled points at a distance a sample edge may have.
    let partners: Vec<Vec<u32>> = pool
        .iter()
        .map(|&a| {
            (0..pool.len() as u32)
                .filter(|&b| in_range((sp[a] - sp[pool[b as usize]]).norm_squared()))
                .collect()
        })
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let in2 = options.inlier_distance.powi(2);
    let sim2 = options.edge_similarity.powi(2);
    // Edge lengths agree when the shorter is at least `sim` times the longer (squared).
    let similar = |x: f64, y: f64| x.min(y) >= sim2 * x.max(y);
    // Distinct best hypotheses by the cheap correspondence score.
    let mut top: Vec<(usize, Isometry3<f64>)> = Vec::new();
    let shortlist = 4 * options.keep;
    let sameness = Sameness::new(options, target.diameter);
    let mut needed = options.iterations;
    let mut it = 0;
    while it < needed {
        it += 1;
        let a = rng.random_range(0..pool.len());
        let pa = &partners[a];
        if pa.len() < 2 {
            continue;
        }
        let (b, c) = (
            pa[rng.random_range(0..pa.len())] as usize,
            pa[rng.random_range(0..pa.len())] as usize,
        );
        let s = [sp[pool[a]], sp[pool[b]], sp[pool[c]]];
        let d12 = (s[1] - s[2]).norm_squared();
        if b == c || !in_range(d12) {
            continue;
        }
        let ds = [
            (s[0] - s[1]).norm_squared(),
            d12,
            (s[2] - s[0]).norm_squared(),
        ];
        for &j0 in &candidates[a] {
            for &j1 in &candidates[b] {
                if !similar(ds[0], (tp[j0] - tp[j1]).norm_squared()) {
                    continue;
                }
                for &j2 in &candidates[c] {
                    if !(similar(ds[1], (tp[j1] - tp[j2]).norm_squared())
                        && similar(ds[2], (tp[j2] - tp[j0]).norm_squared()))
                    {
                        continue;
                    }
                    let t = [tp[j0], tp[j1], tp[j2]];
                    let Some(pose) = rigid_fit(&s, &t) else {
                        continue;
                    };
                    // A hypothesis enters the shortlist only above its worst score.
                    let floor = if top.len() < shortlist {
                        0
                    } else {
                        top[top.len() - 1].0
                    };
                    let Some(score) = occupancy_score(sp, &target.surface, &pose, floor) else {
                        continue;
                    };
                    let best = top.first().map_or(0, |t| t.0);
                    insert_distinct(&mut top, score, pose, &sameness, shortlist);
                    if score > best && options.confidence < 1.0 {
                        let w = correct_fraction(&pool, &candidates, sp, tp, &pose, in2 * 4.0);
                        needed = needed.min(ransac_iterations(w, options.confidence));
                    }
                }
            }
        }
    }
    if top.is_empty() {
        return Err(CalibError::Degenerate {
            what: "SAC-IA",
            reason: "no sample passed the edge-length pruning".into(),
        });
    }
    // Full scoring against the dense target surface.
    let mut hyps: Vec<Hypothesis> = top
        .into_iter()
        .map(|(_, pose)| score_full(sp, surface, &pose, in2))
        .collect();
    hyps.sort_by(|a, b| b.inliers.cmp(&a.inliers).then(a.rmse.total_cmp(&b.rmse)));
    let mut out: Vec<Hypothesis> = Vec::new();
    for h in hyps {
        if out.len() < options.keep && !out.iter().any(|o| sameness.same(&o.pose, &h.pose)) {
            out.push(h);
        }
    }
    Ok(out)
}

/// The number of source points `pose` moves into occupied cells, `None` as soon as it can
/// no longer exceed `floor`.
fn occupancy_score(
    sp: &[Point3<f64>],
    grid: &OccupancyGrid,
    pose: &Isometry3<f64>,
    floor: usize,
) -> Option<usize> {
    let mut n = 0;
    for (i, p) in sp.iter().enumerate() {
        if grid.contains(&(pose * p)) {
            n += 1;
        } else if n + (sp.len() - i - 1) <= floor {
            return None;
        }
    }
    (n > floor || floor == 0).then_some(n)
}

/// Fraction of the pooled source points with a candidate partner within `d2` (squared)
/// of where `pose` puts them: the estimated share of correct correspondences.
fn correct_fraction(
    pool: &[usize],
    candidates: &[Vec<usize>],
    sp: &[Point3<f64>],
    tp: &[Point3<f64>],
    pose: &Isometry3<f64>,
    d2: f64,
) -> f64 {
    let hits = pool
        .iter()
        .zip(candidates)
        .filter(|(&i, c)| {
            let p = pose * sp[i];
            c.iter().any(|&j| (tp[j] - p).norm_squared() <= d2)
        })
        .count();
    hits as f64 / pool.len().max(1) as f64
}

/// Draws needed to pick three correct correspondences at least once with probability
/// `confidence` when a fraction `w` of them is correct: `ln(1 − c) / ln(1 − w³)`.
fn ransac_iterations(w: f64, confidence: f64) -> usize {
    let p = w.powi(3);
    if p <= 0.0 {
        return usize::MAX;
    }
    if p >= 1.0 {
        return 1;
    }
    let n = (1.0 - confidence).ln() / (1.0 - p).ln();
    if n.is_finite() {
        n.ceil() as usize
    } else {
        usize::MAX
    }
}

/// Indices of the `fraction` of descriptors farthest from their mean (at least `min`),
/// most distinctive first.
fn distinctive(f: &[Fpfh], fraction: f64, min: usize) -> Vec<usize> {
    let mut mean = [0.0f32; FPFH_LEN];
    for d in f {
        for (m, v) in mean.iter_mut().zip(d) {
            *m += v / f.len() as f32;
        }
    }
    let mut idx: Vec<(f32, usize)> = f
        .iter()
        .enumerate()
        .map(|(i, d)| (descriptor_distance2(d, &mean), i))
        .collect();
    idx.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let n = ((f.len() as f64 * fraction).ceil() as usize)
        .max(min)
        .min(f.len());
    idx.into_iter().take(n).map(|e| e.1).collect()
}

/// When two hypotheses (target ← source) are the same placement: the target's frames in
/// the source frame (the inverses; comparing the poses' own translations would add the
/// rotation's lever arm to the source frame's origin, e.g. the camera half a metre away)
/// within `distinct_angle` and within the displacement that angle causes at the target's
/// radius (at least twice `inlier_distance`).
#[derive(Debug, Clone, Copy)]
struct Sameness {
    angle: f64,
    distance: f64,
}

impl Sameness {
    fn new(o: &SacIaOptions, diameter: f64) -> Self {
        Self {
            angle: o.distinct_angle,
            distance: (2.0 * o.inlier_distance).max(o.distinct_angle * diameter / 2.0),
        }
    }

    fn same(&self, a: &Isometry3<f64>, b: &Isometry3<f64>) -> bool {
        let (dp, dr) = rotcal_core::math::pose_distance(&a.inverse(), &b.inverse());
        dr < self.angle && dp < self.distance
    }
}

fn insert_distinct(
    top: &mut Vec<(usize, Isometry3<f64>)>,
    score: usize,
    pose: Isometry3<f64>,
    sameness: &Sameness,
    cap: usize,
) {
    if top.len() >= cap && top.last().is_some_and(|l| l.0 >= score) {
        return;
    }
    if let Some(k) = top.iter().position(|(_, p)| sameness.same(p, &pose)) {
        if score > top[k].0 {
            top.remove(k);
        } else {
            return;
        }
    }
    let pos = top.partition_point(|e| e.0 >= score);
    top.insert(pos, (score, pose));
    top.truncate(cap);
}

fn score_full(
    sp: &[Point3<f64>],
    tree: &SurfaceIndex,
    pose: &Isometry3<f64>,
    in2: f64,
) -> Hypothesis {
    let (mut n, mut ss) = (0usize, 0.0);
    for s in sp {
        if let Some((_, d2)) = tree.nearest_within(&(pose * s), in2) {
            n += 1;
            ss += d2;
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
