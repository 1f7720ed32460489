//! Point-pair-feature voting (Drost, Ulrich, Navab and Ilic, "Model globally, match locally",
//! CVPR 2010): the method behind HALCON's surface-based matching and OpenCV's
//! `ppf_match_3d`.
//!
//! **Training.** The template's surface samples are thinned to one point per cell of
//! `step` (a fraction of the part's diameter). Every ordered pair of them `(m_r, m_i)` gets
//! its feature `F = (|d|, ∠(n_r, d), ∠(n_i, d), ∠(n_r, n_i))` with `d = m_i − m_r`,
//! quantised to `step` and `angle_bins` bins over `[0, π]`, and is filed under it in a flat
//! table together with `α_m`, the angle about the reference normal that turns `m_i` into
//! the half-plane `z = 0, y > 0` of the reference's local frame (the reference at the
//! origin, its normal along `+x`).
//!
//! **Matching.** Every `reference_stride`-th scene point is paired with the scene points
//! within the part's diameter. Each pair's feature is looked up (with the neighbouring bin
//! of every component that lies within [`NEAR_EDGE`] of a bin edge, as Vidal et al. 2018
//! suggest against noise) and every model pair filed there votes for the model reference
//! and the rotation `α = α_m − α_s` about the normal. The peak of each scene reference's
//! accumulator is one pose, `scene ← model = T_s⁻¹ R_x(−α) T_m`. The poses are clustered
//! (rotation and the position of the model's centre), cluster votes summed, and the best
//! clusters returned, their votes as the score.
//!
//! Everything is deterministic: no random sampling is involved.

use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rayon::prelude::*;
use rotcal_core::math::floor_i64;

use super::cloud::PointCloud;
use super::filters::voxel_downsample;
use super::kdtree::KdTree;
use crate::error::{CalibError, Result};

/// Settings of [`PpfModel`] training and [`PpfModel::vote`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PpfOptions {
    /// Sampling and distance step as a fraction of the part's diameter (Drost's τ_d).
    pub step_ratio: f64,
    /// Bins of each feature angle over `[0, π]` and of the voting angle over `[0, 2π)`.
    pub angle_bins: usize,
    /// Every how many-th scene point is a reference.
    pub reference_stride: usize,
    /// Clusters returned.
    pub keep: usize,
    /// Poses closer than this rotation (rad) whose model centres lie within
    /// `cluster_distance_ratio` of the diameter join one cluster.
    pub cluster_angle: f64,
    /// See `cluster_angle`.
    pub cluster_distance_ratio: f64,
}

impl Default for PpfOptions {
    fn default() -> Self {
        Self {
            step_ratio: 0.05,
            angle_bins: 30,
            reference_stride: 5,
            keep: 8,
            cluster_angle: 20f64.to_radians(),
            cluster_distance_ratio: 0.08,
        }
    }
}

/// The most model points a [`PpfModel`] keeps (its table holds their squared count): the
/// thinning step grows until the sample fits.
pub const MAX_PPF_MODEL_POINTS: usize = 1500;

/// A trained point-pair-feature table of a part (template frame).
#[derive(Debug, Clone)]
pub struct PpfModel {
    points: Vec<Point3<f64>>,
    normals: Vec<Vector3<f64>>,
    /// The local frame of each point.
    frames: Vec<LocalFrame>,
    centre: Point3<f64>,
    step: f64,
    diameter: f64,
    options: PpfOptions,
    distance_bins: usize,
    /// `offsets[key]..offsets[key + 1]` indexes `entries` of that key.
    offsets: Vec<u32>,
    /// Each filed pair as `model reference << 16 | α_m` (α_m in 1/65536 turns), grouped by
    /// key.
    entries: Vec<u32>,
}

/// A voted pose (scene ← model) and its cluster's votes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VotedPose {
    /// Scene ← model.
    pub pose: Isometry3<f64>,
    /// Summed votes of the cluster.
    pub votes: f64,
}

/// The local frame of an oriented point: `x ↦ R (x − p)` puts `p` at the origin and `n`
/// along `+x`.
#[derive(Debug, Clone, Copy)]
struct LocalFrame {
    rotation: Rotation3<f64>,
    origin: Point3<f64>,
}

impl LocalFrame {
    fn new(p: &Point3<f64>, n: &Vector3<f64>) -> Self {
        let x = Vector3::x();
        let rotation = Rotation3::rotation_between(n, &x).unwrap_or_else(|| {
            // n is (anti)parallel to x: a half turn about y if antiparallel.
            if n.x < 0.0 {
                Rotation3::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI)
            } else {
                Rotation3::identity()
            }
        });
        Self {
            rotation,
            origin: *p,
        }
    }

    /// The angle about `+x` of `q` in this frame (`atan2(z, y)`) in 1/65536 turns, so that
    /// differences wrap around the turn in `u16` arithmetic.
    fn alpha(&self, q: &Point3<f64>) -> u16 {
        let v = self.rotation * (q - self.origin);
        (atan2_turns(v.z, v.y) * 65536.0).round() as i64 as u16
    }

    fn isometry(&self) -> Isometry3<f64> {
        let r = UnitQuaternion::from_rotation_matrix(&self.rotation);
        Isometry3::from_parts(Translation3::from(-(r * self.origin.coords)), r)
    }
}

/// The quantised feature of a pair, and for each component whether a neighbouring bin
/// (−1 or +1) is also close.
struct Quantised {
    bins: [usize; 4],
    near: [i8; 4],
}

impl PpfModel {
    /// Trains the table on `model` (template frame, outward normals) for a part of
    /// `diameter` m.
    pub fn new(model: &PointCloud, diameter: f64, options: &PpfOptions) -> Result<Self> {
        check_options(options)?;
        if !(diameter.is_finite() && diameter > 0.0) {
            return Err(CalibError::InvalidArgument(format!(
                "point-pair features need a positive part diameter, got {diameter}"
            )));
        }
        model.require_normals("point-pair-feature training")?;
        let mut step = options.step_ratio * diameter;
        let mut thin = voxel_downsample(model, step)?;
        while thin.len() > MAX_PPF_MODEL_POINTS {
            step *= 1.15;
            thin = voxel_downsample(model, step)?;
        }
        thin.check_min("point-pair-feature training", 4)?;
        let points = thin.points().to_vec();
        let normals: Vec<Vector3<f64>> = thin
            .normals()
            .unwrap_or_default()
            .iter()
            .map(|n| n.normalize())
            .collect();
        let distance_bins = (diameter / step).floor() as usize + 1;
        let keys = distance_bins * options.angle_bins.pow(3);
        if keys > MAX_TABLE_KEYS {
            return Err(CalibError::InvalidArgument(format!(
                "point-pair table of {distance_bins} distance x {}^3 angle bins exceeds \
                 {MAX_TABLE_KEYS} keys: use a larger step ratio or fewer angle bins",
                options.angle_bins
            )));
        }
        let mut shell = Self {
            centre: thin.centroid()?,
            points,
            normals,
            step,
            diameter,
            options: *options,
            distance_bins,
            offsets: Vec::new(),
            entries: Vec::new(),
            frames: Vec::new(),
        };
        shell.frames = shell
            .points
            .iter()
            .zip(&shell.normals)
            .map(|(p, n)| LocalFrame::new(p, n))
            .collect();
        let frames = &shell.frames;
        let n = shell.points.len();
        // Every ordered pair: row r holds the pairs (r, i) and (i, r) for i > r, whose
        // features share one evaluation. Rows run in parallel and are joined in order, so
        // the table does not depend on the thread count.
        let rows: Vec<Vec<(u32, u32)>> = frames
            .par_iter()
            .enumerate()
            .map(|(r, frame)| {
                let (p_r, n_r) = (&shell.points[r], &shell.normals[r]);
                let mut row = Vec::with_capacity(2 * (n - r - 1));
                let others = shell.points.iter().zip(&shell.normals).zip(frames);
                for (i, ((p_i, n_i), frame_i)) in others.enumerate().skip(r + 1) {
                    let Some((forward, reverse)) = shell.pair_values(p_r, n_r, p_i, n_i) else {
                        continue;
                    };
                    if let Some(bins) = shell.bins(&forward) {
                        let alpha = frame.alpha(p_i) as u32;
                        row.push((shell.key(&bins) as u32, (r as u32) << 16 | alpha));
                    }
                    if let Some(bins) = shell.bins(&reverse) {
                        let alpha = frame_i.alpha(p_r) as u32;
                        row.push((shell.key(&bins) as u32, (i as u32) << 16 | alpha));
                    }
                }
                row
            })
            .collect();
        let filed: Vec<(u32, u32)> = rows.concat();
        // Counting sort by key into the flat table.
        let mut offsets = vec![0u32; keys + 1];
        for &(k, _) in &filed {
            offsets[k as usize + 1] += 1;
        }
        for k in 0..keys {
            offsets[k + 1] += offsets[k];
        }
        let mut fill = offsets.clone();
        let mut entries = vec![0u32; filed.len()];
        for &(k, e) in &filed {
            let slot = &mut fill[k as usize];
            entries[*slot as usize] = e;
            *slot += 1;
        }
        shell.offsets = offsets;
        shell.entries = entries;
        Ok(shell)
    }

    /// The thinned model points (template frame).
    pub fn points(&self) -> &[Point3<f64>] {
        &self.points
    }

    /// The settings it was trained with.
    pub fn options(&self) -> &PpfOptions {
        &self.options
    }

    /// The sampling and distance step, m.
    pub fn step(&self) -> f64 {
        self.step
    }

    fn key(&self, b: &[usize; 4]) -> usize {
        let a = self.options.angle_bins;
        ((b[0] * a + b[1]) * a + b[2]) * a + b[3]
    }

    /// The quantised feature of the pair `(p_r, n_r) → (p_i, n_i)`; `None` for coincident
    /// points or a distance beyond the diameter.
    fn quantise_pair(
        &self,
        p_r: &Point3<f64>,
        n_r: &Vector3<f64>,
        p_i: &Point3<f64>,
        n_i: &Vector3<f64>,
    ) -> Option<Quantised> {
        self.quantise(&self.pair_values(p_r, n_r, p_i, n_i)?.0)
    }

    /// The feature of the pair `(p_r, n_r) → (p_i, n_i)` and of the reverse pair, in steps
    /// (distance over the step, angles over the angle step); `None` for coincident points.
    /// Each is bit for bit what evaluating its own pair gives: the reverse line is the exact
    /// negation of the forward one.
    fn pair_values(
        &self,
        p_r: &Point3<f64>,
        n_r: &Vector3<f64>,
        p_i: &Point3<f64>,
        n_i: &Vector3<f64>,
    ) -> Option<([f64; 4], [f64; 4])> {
        let d = p_i - p_r;
        let len = d.norm();
        if len < 1e-12 * self.diameter {
            return None;
        }
        let u = d / len;
        let angle_step = std::f64::consts::PI / self.options.angle_bins as f64;
        let (r_out, r_in) = acos_both(n_r.dot(&u));
        let (i_out, i_in) = acos_both(n_i.dot(&u));
        let between = acos(n_r.dot(n_i)) / angle_step;
        let distance = len / self.step;
        Some((
            [distance, r_out / angle_step, i_out / angle_step, between],
            [distance, i_in / angle_step, r_in / angle_step, between],
        ))
    }

    /// Bins of a pair's feature values ([`PpfModel::pair_values`]) without the near-edge
    /// flags (training files each pair under its own bins only); `None` beyond the diameter.
    /// [`PpfModel::quantise`] adds the flags to these bins.
    fn bins(&self, values: &[f64; 4]) -> Option<[usize; 4]> {
        let distance = floor_i64(values[0]);
        if distance >= self.distance_bins as i64 {
            return None;
        }
        let last = self.options.angle_bins as i64 - 1;
        Some([
            distance.max(0) as usize,
            floor_i64(values[1]).clamp(0, last) as usize,
            floor_i64(values[2]).clamp(0, last) as usize,
            floor_i64(values[3]).clamp(0, last) as usize,
        ])
    }

    /// Bins of a pair's feature values ([`PpfModel::pair_values`]) and their near-edge
    /// flags; `None` beyond the diameter.
    fn quantise(&self, values: &[f64; 4]) -> Option<Quantised> {
        let bins = self.bins(values)?;
        let limits = [
            self.distance_bins,
            self.options.angle_bins,
            self.options.angle_bins,
            self.options.angle_bins,
        ];
        let mut near = [0i8; 4];
        for c in 0..4 {
            let floor = floor_i64(values[c]);
            // A value clamped into the last bin (beyond it) has no near edge.
            if floor != bins[c] as i64 {
                continue;
            }
            let f = values[c] - floor as f64;
            near[c] = if f < NEAR_EDGE && bins[c] > 0 {
                -1
            } else if f > 1.0 - NEAR_EDGE && bins[c] + 1 < limits[c] {
                1
            } else {
                0
            };
        }
        Some(Quantised { bins, near })
    }

    /// Votes the model into `scene` (scene frame, normals towards the sensor) and returns
    /// up to `options.keep` clustered poses, most votes first.
    pub fn vote(&self, scene: &PointCloud) -> Result<Vec<VotedPose>> {
        scene.require_normals("point-pair-feature matching")?;
        scene.check_min("point-pair-feature matching", 4)?;
        // Down-sampling keeps (summed) normals; they are normalised here.
        let thin = voxel_downsample(scene, self.step)?;
        let pts = thin.points();
        let nrm: Vec<Vector3<f64>> = thin
            .require_normals("point-pair-feature matching")?
            .iter()
            .map(|n| n.normalize())
            .collect();
        let tree = KdTree::new(pts);
        let bins = self.options.angle_bins;
        let n_model = self.points.len();
        let mut acc = vec![0u32; n_model * bins];
        let mut near = Vec::new();
        let mut candidates: Vec<VotedPose> = Vec::new();
        for r in (0..pts.len()).step_by(self.options.reference_stride.max(1)) {
            acc.iter_mut().for_each(|c| *c = 0);
            let frame = LocalFrame::new(&pts[r], &nrm[r]);
            tree.radius(&pts[r], self.diameter, &mut near);
            for &(i, _) in near.iter() {
                if i == r {
                    continue;
                }
                let Some(q) = self.quantise_pair(&pts[r], &nrm[r], &pts[i], &nrm[i]) else {
                    continue;
                };
                // Vote for the bin of α = α_m − α_s (mod one turn, in u16 arithmetic).
                let alpha_s = frame.alpha(&pts[i]);
                self.for_each_key(&q, |key| {
                    let (a, b) = (self.offsets[key] as usize, self.offsets[key + 1] as usize);
                    for &e in &self.entries[a..b] {
                        let alpha = (e as u16).wrapping_sub(alpha_s) as usize;
                        acc[(e >> 16) as usize * bins + ((alpha * bins) >> 16)] += 1;
                    }
                });
            }
            // The most votes, first bin among equals (two vectorisable passes).
            let count = acc.iter().copied().max().unwrap_or(0);
            let Some(best) = acc.iter().position(|&c| c == count).filter(|_| count > 0) else {
                continue;
            };
            let (m, bin) = (best / bins, best % bins);
            let alpha = (bin as f64 + 0.5) / bins as f64 * std::f64::consts::TAU;
            let rx = Isometry3::rotation(Vector3::x() * -alpha);
            let pose = frame.isometry().inverse() * rx * self.frames[m].isometry();
            candidates.push(VotedPose {
                pose,
                votes: count as f64,
            });
        }
        Ok(self.cluster(candidates))
    }

    /// Calls `f` with the table key of `q` and of each neighbouring-bin variant.
    fn for_each_key(&self, q: &Quantised, mut f: impl FnMut(usize)) {
        let mut variants = [q.bins; 16];
        let mut count = 1;
        for c in 0..4 {
            if q.near[c] == 0 {
                continue;
            }
            for v in 0..count {
                let mut b = variants[v];
                b[c] = (b[c] as isize + q.near[c] as isize) as usize;
                variants[count + v] = b;
            }
            count *= 2;
        }
        for b in &variants[..count] {
            f(self.key(b));
        }
    }

    /// Greedy clustering of voted poses, strongest first.
    fn cluster(&self, mut poses: Vec<VotedPose>) -> Vec<VotedPose> {
        poses.sort_by(|a, b| b.votes.total_cmp(&a.votes));
        let max_d = self.options.cluster_distance_ratio * self.diameter;
        let mut clusters: Vec<(VotedPose, Point3<f64>)> = Vec::new();
        for p in poses {
            let c = p.pose * self.centre;
            if let Some(k) = clusters.iter_mut().find(|(q, qc)| {
                (qc - c).norm() < max_d
                    && q.pose.rotation.angle_to(&p.pose.rotation) < self.options.cluster_angle
            }) {
                k.0.votes += p.votes;
            } else {
                clusters.push((p, c));
            }
        }
        let mut out: Vec<VotedPose> = clusters.into_iter().map(|(p, _)| p).collect();
        out.sort_by(|a, b| b.votes.total_cmp(&a.votes));
        out.truncate(self.options.keep.max(1));
        out
    }
}

fn check_options(o: &PpfOptions) -> Result<()> {
    let ok = o.step_ratio.is_finite()
        && o.step_ratio >= MIN_STEP_RATIO
        && o.step_ratio <= 1.0
        && (2..=MAX_ANGLE_BINS).contains(&o.angle_bins)
        && o.reference_stride > 0
        && o.keep > 0
        && o.cluster_angle.is_finite()
        && o.cluster_angle > 0.0
        && o.cluster_distance_ratio.is_finite()
        && o.cluster_distance_ratio > 0.0;
    if ok {
        Ok(())
    } else {
        Err(CalibError::InvalidArgument(format!(
            "point-pair-feature settings out of range: {o:?} (step ratio in [{MIN_STEP_RATIO}, 1], 2 to \
             {MAX_ANGLE_BINS} angle bins, positive stride, count and cluster sizes)"
        )))
    }
}

/// A feature component within this fraction of a bin from a bin edge also looks up the
/// neighbouring bin (noise moves features across edges).
pub const NEAR_EDGE: f64 = 0.15;

/// Most feature angle bins (the table holds distance bins × angle bins³ keys).
pub const MAX_ANGLE_BINS: usize = 60;

/// Least [`PpfOptions::step_ratio`]: a finer step than 1/200 of the part is no feature.
pub const MIN_STEP_RATIO: f64 = 0.005;

/// Most keys of a point-pair table (4 bytes each).
pub const MAX_TABLE_KEYS: usize = 1 << 25;

/// `atan2(y, x)` in turns (`(-1/2, 1/2]`) by an odd minimax polynomial for `atan` on
/// `[0, 1]` (absolute error below 1e-5 rad, a tenth of the 1/65536 turn α is kept in) and
/// octant reduction: several times cheaper than the libm call, and the model's and the
/// scene's α both come from it.
fn atan2_turns(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = (ax.min(ay), ax.max(ay));
    if hi == 0.0 {
        return 0.0;
    }
    let a = lo / hi;
    let s = a * a;
    let p = -0.011_721_200;
    let p = p * s + 0.052_653_320;
    let p = p * s - 0.116_432_870;
    let p = p * s + 0.193_543_460;
    let p = p * s - 0.332_623_470;
    let p = p * s + 0.999_977_260;
    let mut r = a * p / std::f64::consts::TAU;
    if ay > ax {
        r = 0.25 - r;
    }
    if x < 0.0 {
        r = 0.5 - r;
    }
    if y < 0.0 {
        -r
    } else {
        r
    }
}

/// `acos` of `x` clamped to `[-1, 1]` by Abramowitz and Stegun 4.4.46 (absolute error below
/// 2e-8 rad): a few times cheaper than the libm call, and the same function quantises the
/// model's and the scene's features, so bins stay consistent.
fn acos(x: f64) -> f64 {
    let r = acos_of_magnitude(x);
    if x < 0.0 {
        std::f64::consts::PI - r
    } else {
        r
    }
}

/// [`acos`] of `x` and of `-x`, from one evaluation.
fn acos_both(x: f64) -> (f64, f64) {
    let r = acos_of_magnitude(x);
    let flipped = std::f64::consts::PI - r;
    (
        if x < 0.0 { flipped } else { r },
        if -x < 0.0 { flipped } else { r },
    )
}

/// The A&S 4.4.46 polynomial at `|x|` clamped to 1 (`acos(|x|)`).
fn acos_of_magnitude(x: f64) -> f64 {
    let a = x.abs().min(1.0);
    let p = -0.001_262_491_1;
    let p = p * a + 0.006_670_090_1;
    let p = p * a - 0.017_088_125_6;
    let p = p * a + 0.030_891_881_0;
    let p = p * a - 0.050_174_304_6;
    let p = p * a + 0.088_978_987_4;
    let p = p * a - 0.214_598_801_6;
    let p = p * a + 1.570_796_305_0;
    (1.0 - a).sqrt() * p
}

#[cfg(test)]
mod tests {
    #[test]
    fn acos_matches_libm() {
        let worst = (0..=200_000)
            .map(|i| -1.0 + i as f64 * 1e-5)
            .map(|x: f64| (super::acos(x) - x.clamp(-1.0, 1.0).acos()).abs())
            .fold(0.0, f64::max);
        assert!(worst < 5e-8, "{worst}");
        assert_eq!(super::acos(2.0), 0.0);
        for x in [-1.0, -0.7, -1e-300, -0.0, 0.0, 1e-300, 0.3, 1.0, 2.0] {
            let both = super::acos_both(x);
            assert_eq!(both, (super::acos(x), super::acos(-x)), "{x}");
        }
        assert!((super::acos(-2.0) - std::f64::consts::PI).abs() < 5e-8);
    }

    #[test]
    fn atan2_turns_matches_libm() {
        let mut worst = 0f64;
        for i in 0..100_000 {
            let t = i as f64 / 100_000.0 * std::f64::consts::TAU;
            for r in [1e-3, 1.0, 7.0] {
                let (y, x) = (r * t.sin(), r * t.cos());
                let d = super::atan2_turns(y, x) - y.atan2(x) / std::f64::consts::TAU;
                // The same angle a whole turn apart is no error.
                worst = worst.max((d - d.round()).abs());
            }
        }
        assert!(worst * std::f64::consts::TAU < 1e-5, "{worst}");
        for (y, x) in [
            (0.0, 0.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (1.0, 1.0),
        ] {
            let d = super::atan2_turns(y, x) - f64::atan2(y, x) / std::f64::consts::TAU;
            assert!(
                (d - d.round()).abs() * std::f64::consts::TAU < 1e-5,
                "({y}, {x})"
            );
        }
    }
}
