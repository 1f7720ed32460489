//! The template-matching pipeline of §3.2: filter the scene, drop the support plane,
//! describe it with FPFH, register the template coarsely (SAC-IA) and finely (point-to-plane
//! ICP), and warn when a clearly different pose fits almost as well. For a part with
//! rotational symmetries ([`Template::symmetry`]) the result lists the poses equivalent to
//! the reported one, and says whether the rival of the warning is one of them.
//!
//! Poses: [`Registration::pose`] is camera ← template (the template's pose in the scene's
//! frame). Internally the scene is registered onto the template (template ← scene) and the
//! result inverted.

use nalgebra::{Isometry3, Point3, Vector3};

use super::cloud::PointCloud;
use super::filters::{bilateral_filter_with, statistical_outlier_removal_with, voxel_downsample};
use super::fpfh::{compute_fpfh, Fpfh};
use super::icp::{evaluate, icp_point_to_plane, IcpOptions, IcpResult};
use super::neighbours::Neighbourhoods;
use super::normals::{estimate_normals, estimate_normals_with, NormalOrientation};
use super::plane::{segment_plane, Plane, PlaneOptions};
use super::sac_ia::{sac_ia, SacIaOptions};
pub use super::template::{FeatureOptions, Template, TemplateOptions, Views};
use super::visibility::DepthBins;
pub use super::visibility::Visibility;
use crate::error::{CalibError, Result};

/// Bilateral filter settings (see [`bilateral_filter`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BilateralOptions {
    /// Neighbours.
    pub k: usize,
    /// Spatial sigma, m.
    pub sigma_spatial: f64,
    /// Range sigma (along the normal), m.
    pub sigma_range: f64,
}

/// Settings of [`estimate_pose`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PipelineOptions {
    /// Voxel edge of the working cloud, m.
    pub voxel: f64,
    /// Support-plane segmentation (`None`: the scene has no support plane to drop).
    pub plane: Option<PlaneOptions>,
    /// Neighbours and sigma ratio of the statistical outlier removal.
    pub outlier_k: usize,
    /// See [`statistical_outlier_removal`].
    pub outlier_std_ratio: f64,
    /// Neighbours for the working cloud's normals.
    pub normal_k: usize,
    /// Bilateral filtering of the working cloud (`None` to skip).
    pub bilateral: Option<BilateralOptions>,
    /// Where the sensor is (normals point towards it), in the scene frame.
    pub viewpoint: Point3<f64>,
    /// Coarse registration.
    pub sac_ia: SacIaOptions,
    /// Fine registration (its distance also gates fitness).
    pub icp: IcpOptions,
    /// Coarse hypotheses refined to look for a rival pose.
    pub candidates: usize,
    /// Rival poses farther than this rotation (rad) from the best are "clearly distinct".
    pub ambiguity_angle: f64,
    /// A distinct rival with fitness at least this fraction of the best raises the warning.
    pub ambiguity_fitness_ratio: f64,
    /// Maximum scene points for the final ICP on the unfiltered points.
    pub final_points: usize,
    /// How the refined hypotheses are ranked.
    pub ranking: Ranking,
    /// The self-check behind [`Registration::success`].
    pub acceptance: Acceptance,
    /// Where the coarse poses come from.
    pub coarse: Coarse,
}

/// The sources of coarse poses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coarse {
    /// Point-pair-feature voting first; SAC-IA's hypotheses are added (and the best of all
    /// reported) only when the voted result fails the self-check
    /// ([`Registration::success`]). A template without a point-pair table uses SAC-IA.
    Cascade,
    /// SAC-IA's hypotheses and, when the template has a point-pair table, its clusters.
    Both,
    /// SAC-IA only (the paper's pipeline).
    SacIa,
    /// Point-pair-feature voting only (the template must have a table).
    Ppf,
}

impl std::str::FromStr for Coarse {
    type Err = CalibError;

    /// `"cascade"`, `"both"`, `"sac_ia"` or `"ppf"`.
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "cascade" => Ok(Self::Cascade),
            "both" => Ok(Self::Both),
            "sac_ia" => Ok(Self::SacIa),
            "ppf" => Ok(Self::Ppf),
            _ => Err(CalibError::InvalidArgument(format!(
                "coarse registration '{s}': expected 'cascade', 'both', 'sac_ia' or 'ppf'"
            ))),
        }
    }
}

/// How refined hypotheses are ranked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ranking {
    /// By fitness, then inlier RMSE (the paper's pipeline).
    Fitness,
    /// By the visibility-aware score ([`Visibility::score`]): the camera-facing part
    /// surface the scan explains, less a penalty for surface in front of measured points.
    Visibility,
}

/// The self-check of a result: [`Registration::success`] holds when all hold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Acceptance {
    /// Least [`Visibility::coverage`].
    pub min_coverage: f64,
    /// Largest [`Visibility::violation`].
    pub max_violation: f64,
    /// Largest inlier RMSE as a fraction of the ICP correspondence distance.
    pub max_rmse_ratio: f64,
    /// Least explained direction bins (a part seen by a handful of pixels is not found).
    pub min_explained: usize,
    /// Largest [`ScoredPose::below_support`]: a part resting on the support plane does not
    /// reach through it.
    pub max_below_support: f64,
}

impl Default for Acceptance {
    fn default() -> Self {
        Self {
            min_coverage: 0.6,
            max_violation: 0.1,
            max_rmse_ratio: 0.35,
            min_explained: 20,
            max_below_support: 0.02,
        }
    }
}

impl Default for PipelineOptions {
    fn default() -> Self {
        Self {
            voxel: 2e-3,
            plane: Some(PlaneOptions {
                threshold: 1.5e-3,
                iterations: 60,
                seed: 0,
            }),
            outlier_k: 12,
            outlier_std_ratio: 2.5,
            normal_k: 12,
            bilateral: Some(BilateralOptions {
                k: 12,
                sigma_spatial: 3e-3,
                sigma_range: 0.6e-3,
            }),
            viewpoint: Point3::origin(),
            sac_ia: SacIaOptions::default(),
            icp: IcpOptions::default(),
            candidates: 6,
            ambiguity_angle: 5f64.to_radians(),
            ambiguity_fitness_ratio: 0.95,
            final_points: 1500,
            ranking: Ranking::Fitness,
            acceptance: Acceptance::default(),
            coarse: Coarse::Both,
        }
    }
}

impl PipelineOptions {
    /// The defaults with every length scaled to `template`'s size (see
    /// [`FeatureOptions::for_diameter`]); lengths set by the sensor's noise (plane and ICP
    /// gates, the bilateral range sigma) keep a floor of the defaults' values.
    pub fn for_template(template: &Template) -> Self {
        let s = template.diameter() / super::template::REFERENCE_DIAMETER;
        let d = Self::default();
        let noise_floor = s.max(1.0);
        Self {
            voxel: d.voxel * s,
            plane: d.plane.map(|p| PlaneOptions {
                threshold: p.threshold * s.clamp(1.0, 2.0),
                ..p
            }),
            bilateral: d.bilateral.map(|b| BilateralOptions {
                sigma_spatial: b.sigma_spatial * noise_floor,
                ..b
            }),
            sac_ia: SacIaOptions {
                min_sample_distance: d.sac_ia.min_sample_distance * s,
                inlier_distance: d.sac_ia.inlier_distance * noise_floor,
                ..d.sac_ia
            },
            icp: IcpOptions {
                max_correspondence_distance: d.icp.max_correspondence_distance * noise_floor,
                ..d.icp
            },
            ranking: Ranking::Visibility,
            coarse: Coarse::Cascade,
            ..d
        }
    }
}

/// A distinct pose that fits almost as well as the reported one.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Ambiguity {
    /// The rival pose (camera ← template).
    pub pose: Isometry3<f64>,
    /// Its fitness.
    pub fitness: f64,
    /// Its inlier RMSE, m.
    pub inlier_rmse: f64,
    /// Rotation between the two poses, rad.
    pub angle: f64,
    /// Whether the rival places the part as the reported pose does up to one of the
    /// template's symmetries ([`Template::symmetry`]), within the ambiguity angle and the
    /// ICP distance: the pose is then right, only not unique.
    pub symmetric: bool,
}

/// The result of the pipeline.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Registration {
    /// Camera ← template.
    pub pose: Isometry3<f64>,
    /// Fraction of the segmented scene points within the ICP distance of the template.
    pub fitness: f64,
    /// RMS point-to-plane residual of those points, m.
    pub inlier_rmse: f64,
    /// Iterations of the final ICP.
    pub iterations: usize,
    /// Set when a clearly distinct pose fits almost equally (symmetric parts fool fitness).
    pub ambiguity: Option<Ambiguity>,
    /// The poses equivalent to [`Registration::pose`] under the template's symmetries
    /// (camera ← template, the pose itself excluded): `pose * g` for each element `g`.
    pub equivalent_poses: Vec<Isometry3<f64>>,
    /// For a part symmetric about an axis at every angle, that axis in the camera frame (a
    /// point and a unit direction): the pose is free to turn about it.
    pub symmetry_axis: Option<(Point3<f64>, Vector3<f64>)>,
    /// The scene's feature cloud (scene frame) and its descriptors, for diagnostics such as
    /// the matching rate; empty when SAC-IA did not run ([`Coarse::Ppf`], or
    /// [`Coarse::Cascade`] when the voted result passed). Not serialized (a deserialized
    /// registration has none).
    #[serde(skip)]
    pub scene_features: (PointCloud, Vec<Fpfh>),
    /// The support plane that was removed, if any.
    pub plane: Option<Plane>,
    /// The self-check ([`PipelineOptions::acceptance`] on [`Registration::visibility`],
    /// [`Registration::below_support`] and the inlier RMSE): `false` means "not found",
    /// whatever the pose says.
    pub success: bool,
    /// The final pose's visibility check against the scan.
    pub visibility: Visibility,
    /// The final pose's [`ScoredPose::below_support`].
    pub below_support: f64,
    /// The refined hypotheses, best first (the first is the reported pose before the final
    /// ICP).
    pub hypotheses: Vec<ScoredPose>,
    /// Seconds spent per stage.
    pub times: StageTimes,
}

/// A refined hypothesis and its scores.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ScoredPose {
    /// Camera ← template.
    pub pose: Isometry3<f64>,
    /// Its fitness on the working cloud.
    pub fitness: f64,
    /// Its inlier RMSE, m.
    pub inlier_rmse: f64,
    /// Its visibility check.
    pub visibility: Visibility,
    /// Fraction of the part's dense samples farther than the depth tolerance beyond the
    /// removed support plane, on the side away from the sensor (0 without a plane).
    pub below_support: f64,
    /// The visibility ranking score: [`Visibility::score`] less the inlier RMSE over the
    /// depth tolerance, less twice `below_support` (higher is better).
    pub rank: f64,
}

/// The visibility ranking of a refined hypothesis: [`Visibility::score`] less the inlier
/// RMSE as a fraction of the depth `tolerance` (a loose fit that explains the view at the
/// tolerance's edge loses against a tight one) and less twice the share below the support.
fn visibility_rank(v: &Visibility, inlier_rmse: f64, below_support: f64, tolerance: f64) -> f64 {
    v.score() - inlier_rmse / tolerance - 2.0 * below_support
}

/// The fraction of `samples` (template frame) that `pose` (camera ← template) puts farther
/// than `tolerance` beyond `plane` on the side away from `viewpoint`.
fn below_support(
    samples: &PointCloud,
    pose: &Isometry3<f64>,
    plane: Option<&Plane>,
    viewpoint: &Point3<f64>,
    tolerance: f64,
) -> f64 {
    let Some(plane) = plane else {
        return 0.0;
    };
    let side = plane.distance(viewpoint).signum();
    // The plane in the template frame: n · (R s + t) − o = (Rᵀ n) · s − (o − n · t).
    let normal = pose.rotation.inverse_transform_vector(&plane.normal);
    let offset = plane.offset - plane.normal.dot(&pose.translation.vector);
    let below = samples
        .points()
        .iter()
        .filter(|s| side * (normal.dot(&s.coords) - offset) < -tolerance)
        .count();
    below as f64 / samples.len().max(1) as f64
}

/// Wall-clock seconds per stage of [`estimate_pose`].
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct StageTimes {
    /// Down-sampling, plane removal, outlier removal, normals, bilateral filter.
    pub preprocess: f64,
    /// Feature cloud and FPFH.
    pub features: f64,
    /// SAC-IA.
    pub coarse: f64,
    /// ICP of the hypotheses and their scoring.
    pub refine: f64,
    /// The final ICP and self-check.
    pub finish: f64,
}

/// Estimates the template's pose in `scene` (see the module docs).
pub fn estimate_pose(
    scene: &PointCloud,
    template: &Template,
    options: &PipelineOptions,
) -> Result<Registration> {
    scene.check_min("pose estimation", 16)?;
    let clock = std::time::Instant::now();
    let mut lap = {
        let mut last = 0.0;
        move || {
            let t = clock.elapsed().as_secs_f64();
            let d = t - last;
            last = t;
            d
        }
    };
    let mut times = StageTimes::default();
    let scan = Scan::prepare(scene, template, options)?;
    times.preprocess = lap();
    let ppf = match (options.coarse, template.ppf()) {
        (Coarse::SacIa, _) => None,
        (_, Some(m)) => Some(m),
        (Coarse::Both | Coarse::Cascade, None) => None,
        (Coarse::Ppf, None) => {
            return Err(CalibError::InvalidArgument(
                "point-pair-feature voting needs a template trained with a point-pair table \
                 (TemplateOptions::ppf)"
                    .into(),
            ))
        }
    };
    let mut landed = Vec::new();
    if let (Coarse::Cascade, Some(m)) = (options.coarse, ppf) {
        // Point-pair voting first; SAC-IA only when its result fails the self-check.
        let voted = ppf_poses(m, &scan.work)?;
        times.coarse = lap();
        let mut scored = scan.refine(&voted, &mut landed);
        sort_ranked(&mut scored, options.ranking);
        times.refine = lap();
        let first = scan.finish(
            scored.clone(),
            voted.len(),
            (PointCloud::default(), Vec::new()),
        );
        times.finish = lap();
        if matches!(first, Ok(ref r) if r.success) {
            return first.map(|r| Registration { times, ..r });
        }
        let Ok(features) = scan.features() else {
            return first.map(|r| Registration { times, ..r });
        };
        times.features = lap();
        let Ok(sac) = scan.sac_ia_poses(&features) else {
            return first.map(|r| Registration { times, ..r });
        };
        times.coarse += lap();
        scored.extend(scan.refine(&sac, &mut landed));
        sort_ranked(&mut scored, options.ranking);
        times.refine += lap();
        let second = scan.finish(scored, voted.len() + sac.len(), features);
        times.finish += lap();
        return second.map(|r| Registration { times, ..r });
    }
    // Coarse poses (template ← scene): SAC-IA's best, then the point-pair-feature clusters.
    // SAC-IA finding nothing is an error only without the clusters.
    let mut coarse: Vec<Isometry3<f64>> = Vec::new();
    let mut features = (PointCloud::default(), Vec::new());
    if options.coarse != Coarse::Ppf {
        features = scan.features()?;
        times.features = lap();
        match (scan.sac_ia_poses(&features), ppf) {
            (Ok(h), _) => coarse.extend(h),
            (Err(_), Some(_)) => {}
            (Err(e), None) => return Err(e),
        }
    }
    if let Some(m) = ppf {
        coarse.extend(ppf_poses(m, &scan.work)?);
    }
    times.coarse = lap();
    let mut scored = scan.refine(&coarse, &mut landed);
    sort_ranked(&mut scored, options.ranking);
    times.refine = lap();
    let reg = scan.finish(scored, coarse.len(), features);
    times.finish = lap();
    reg.map(|r| Registration { times, ..r })
}

/// The point-pair-feature clusters of `work` as template ← scene poses.
fn ppf_poses(model: &super::ppf::PpfModel, work: &PointCloud) -> Result<Vec<Isometry3<f64>>> {
    Ok(model.vote(work)?.iter().map(|v| v.pose.inverse()).collect())
}

/// Sorts refined hypotheses best first under `ranking`.
fn sort_ranked(scored: &mut [ScoredPose], ranking: Ranking) {
    let by_fit = |a: &ScoredPose, b: &ScoredPose| {
        b.fitness
            .total_cmp(&a.fitness)
            .then(a.inlier_rmse.total_cmp(&b.inlier_rmse))
    };
    match ranking {
        Ranking::Fitness => scored.sort_by(by_fit),
        Ranking::Visibility => scored.sort_by(|a, b| b.rank.total_cmp(&a.rank).then(by_fit(a, b))),
    }
}

/// A scene prepared for registration: the filtered working cloud and what the refinement
/// and the final check of every hypothesis need.
struct Scan<'a> {
    template: &'a Template,
    options: &'a PipelineOptions,
    /// Down-sampled, off the support plane, outliers removed, with normals, bilateral-filtered.
    work: PointCloud,
    /// The subsample of `work` the hypotheses are refined on.
    work_points: Vec<Point3<f64>>,
    /// The removed support plane.
    plane: Option<Plane>,
    /// The scan's depth bins for the visibility check.
    bins: DepthBins,
    /// The unfiltered points off the support plane (subsampled) for the final ICP.
    raw: Vec<Point3<f64>>,
}

impl<'a> Scan<'a> {
    /// Down-sampling, plane removal, outlier removal, normals and the bilateral filter.
    fn prepare(
        scene: &PointCloud,
        template: &'a Template,
        options: &'a PipelineOptions,
    ) -> Result<Self> {
        let down = voxel_downsample(scene, options.voxel)?;
        let spacing = check_units(&down, template, options.voxel)?;
        let (objects, plane) = match &options.plane {
            Some(po) => {
                let seg = segment_plane(&down, po)?;
                (down.select(&seg.outliers), Some(seg.plane))
            }
            None => (down, None),
        };
        // One k-nearest-neighbour pass serves the outlier filter, the normals and the
        // bilateral filter (the latter two on the kept points' kept neighbours).
        let k_max = options
            .outlier_k
            .max(options.normal_k.max(2))
            .max(options.bilateral.map_or(0, |b| b.k));
        let need = k_max + 1;
        objects.check_min("pose estimation after plane removal", need.max(16))?;
        let nb = Neighbourhoods::knn(&objects, k_max)?;
        let (kept_cloud, kept) = statistical_outlier_removal_with(
            &objects,
            &nb,
            options.outlier_k,
            options.outlier_std_ratio,
        )?;
        let (filtered, nb) = drop_isolated(kept_cloud, nb.select(&kept));
        filtered.check_min("pose estimation after outlier removal", need)?;
        let view = NormalOrientation::Viewpoint(options.viewpoint);
        let mut work = estimate_normals_with(&filtered, &nb, options.normal_k, view)?;
        if let Some(b) = options.bilateral {
            work = bilateral_filter_with(&work, &nb, b.k, b.sigma_spatial, b.sigma_range)?;
        }
        let raw: Vec<Point3<f64>> = match (&plane, &options.plane) {
            (Some(pl), Some(po)) => scene
                .points()
                .iter()
                .filter(|p| pl.distance(p).abs() > po.threshold)
                .copied()
                .collect(),
            _ => scene.points().to_vec(),
        };
        Ok(Self {
            template,
            options,
            work_points: subsample(work.points(), 250),
            work,
            plane,
            bins: DepthBins::new(scene.points(), DepthBins::bin_for(scene, spacing)),
            raw: subsample(&raw, options.final_points.max(6)),
        })
    }

    /// The scene's feature cloud (the working cloud at the template's feature voxel) and its
    /// FPFH descriptors.
    fn features(&self) -> Result<(PointCloud, Vec<Fpfh>)> {
        let fo = self.template.feature_options();
        let view = NormalOrientation::Viewpoint(self.options.viewpoint);
        let fdown = voxel_downsample(&self.work, fo.voxel)?;
        fdown.check_min("scene feature cloud", fo.normal_k + 1)?;
        let fcloud = estimate_normals(&fdown, fo.normal_k, view)?;
        let ffeat = compute_fpfh(&fcloud, fo.radius)?;
        Ok((fcloud, ffeat))
    }

    /// SAC-IA's leading hypotheses (template ← scene) from the scene's `features`.
    fn sac_ia_poses(&self, features: &(PointCloud, Vec<Fpfh>)) -> Result<Vec<Isometry3<f64>>> {
        let hypotheses = sac_ia(
            &features.0,
            &features.1,
            self.template.coarse_target(),
            self.template.target().surface_index(),
            &self.options.sac_ia,
        )?;
        Ok(hypotheses
            .iter()
            .take(self.options.candidates.max(1))
            .map(|h| h.pose)
            .collect())
    }

    /// The visibility check and the share beyond the support plane of a camera ← template
    /// pose.
    fn check(&self, pose: &Isometry3<f64>) -> (Visibility, f64) {
        let target = self.template.target();
        let tolerance = self.options.icp.max_correspondence_distance;
        let visibility = self.bins.score(target.cloud(), pose, tolerance);
        let below = below_support(
            target.cloud(),
            pose,
            self.plane.as_ref(),
            &self.options.viewpoint,
            tolerance,
        );
        (visibility, below)
    }

    /// ICP of the `coarse` hypotheses (template ← scene) on the working cloud, scored (not
    /// sorted). Every hypothesis gets the wide-gate stage; the tight stage only those that did
    /// not land where an earlier one did (`landed`, which they join; they would refine to the
    /// same pose again) and, when ranking by fitness, that fit within 80 % of the best wide
    /// fit (the others cannot rival it). Under the visibility ranking fitness does not
    /// filter: in clutter a wrong pose across several objects explains more scene points than
    /// the right one.
    fn refine(
        &self,
        coarse: &[Isometry3<f64>],
        landed: &mut Vec<Isometry3<f64>>,
    ) -> Vec<ScoredPose> {
        let options = self.options;
        let target = self.template.target();
        let coarse_icp = IcpOptions {
            max_iterations: options.icp.max_iterations.min(12),
            tolerance: options.icp.tolerance.max(1e-6),
            exact_surface: false,
            ..options.icp
        };
        let wide: Vec<IcpResult> = coarse
            .iter()
            .filter_map(|pose| {
                icp_point_to_plane(&self.work_points, target, pose, &wide_gate(&coarse_icp)).ok()
            })
            .collect();
        let min_wide = match options.ranking {
            Ranking::Fitness => 0.8 * wide.iter().map(|w| w.fitness).fold(0.0, f64::max),
            Ranking::Visibility => 0.0,
        };
        let tolerance = options.icp.max_correspondence_distance;
        let mut scored = Vec::new();
        for w in wide.iter().filter(|w| w.fitness >= min_wide) {
            if landed.iter().any(|p| same_landing(p, &w.pose)) {
                continue;
            }
            landed.push(w.pose);
            if let Ok(r) = icp_point_to_plane(&self.work_points, target, &w.pose, &coarse_icp) {
                let pose = r.pose.inverse();
                let (visibility, below) = self.check(&pose);
                scored.push(ScoredPose {
                    pose,
                    fitness: r.fitness,
                    inlier_rmse: r.inlier_rmse,
                    visibility,
                    below_support: below,
                    rank: visibility_rank(&visibility, r.inlier_rmse, below, tolerance),
                });
            }
        }
        scored
    }

    /// The final ICP of the best of `scored` (sorted best first) on the unfiltered points,
    /// the ambiguity warning and the self-check. `tried` counts the coarse hypotheses (for
    /// the error when none could be refined); `features` are the scene's FPFH features, if
    /// they were computed. The stage times are left to the caller.
    fn finish(
        &self,
        scored: Vec<ScoredPose>,
        tried: usize,
        features: (PointCloud, Vec<Fpfh>),
    ) -> Result<Registration> {
        let options = self.options;
        let target = self.template.target();
        let Some(first) = scored.first() else {
            return Err(CalibError::NoConvergence {
                what: "pose estimation",
                iterations: tried,
                detail: "no coarse hypothesis could be refined".into(),
            });
        };
        let best = first.pose.inverse();
        let best_fitness = first.fitness;
        let best_score = first.rank;
        let raw = &self.raw;
        let fine = icp_point_to_plane(raw, target, &best, &options.icp)?;
        // Then with the gate tightened to four inlier RMSEs: points of a neighbouring object
        // within the configured gate no longer pull the pose. The fit statistics are
        // evaluated at the final pose with the configured gate (the tight gate would truncate
        // them). It starts where the first ended, on the exact planes when the options use
        // them.
        let tight = IcpOptions {
            max_correspondence_distance: (4.0 * fine.inlier_rmse)
                .min(options.icp.max_correspondence_distance),
            exact_from_start: options.icp.exact_surface,
            ..options.icp
        };
        let fine = match icp_point_to_plane(raw, target, &fine.pose, &tight) {
            Ok(t) if tight.max_correspondence_distance > 0.0 => {
                let (fitness, inlier_rmse) = evaluate(
                    raw,
                    target,
                    &t.pose,
                    options.icp.max_correspondence_distance,
                    options.icp.exact_surface,
                    &mut Vec::new(),
                );
                IcpResult {
                    pose: t.pose,
                    fitness,
                    inlier_rmse,
                    iterations: fine.iterations + t.iterations,
                    converged: t.converged,
                }
            }
            _ => fine,
        };
        let pose = fine.pose.inverse();
        let symmetry = self.template.symmetry();
        let ambiguity = scored.iter().skip(1).find_map(|h| {
            let p = h.pose.inverse();
            let (_, angle) = rotcal_core::math::pose_distance(&p, &best);
            let rivals = match options.ranking {
                Ranking::Fitness => h.fitness >= options.ambiguity_fitness_ratio * best_fitness,
                Ranking::Visibility => h.rank >= best_score - 0.05,
            };
            (angle > options.ambiguity_angle && rivals).then(|| Ambiguity {
                pose: h.pose,
                fitness: h.fitness,
                inlier_rmse: h.inlier_rmse,
                angle,
                symmetric: symmetry.equivalent(
                    &h.pose,
                    &pose,
                    options.ambiguity_angle,
                    options.icp.max_correspondence_distance,
                ),
            })
        });
        let (visibility, below) = self.check(&pose);
        let a = &options.acceptance;
        let success = visibility.coverage() >= a.min_coverage
            && below <= a.max_below_support
            && visibility.violation() <= a.max_violation
            && visibility.explained >= a.min_explained
            && fine.inlier_rmse <= a.max_rmse_ratio * options.icp.max_correspondence_distance;
        Ok(Registration {
            pose,
            below_support: below,
            success,
            visibility,
            hypotheses: scored,
            times: StageTimes::default(),
            fitness: fine.fitness,
            inlier_rmse: fine.inlier_rmse,
            iterations: fine.iterations,
            ambiguity,
            equivalent_poses: symmetry.elements.iter().map(|g| pose * g).collect(),
            symmetry_axis: symmetry.axis.map(|(p, d)| (pose * p, pose * d)),
            scene_features: features,
            plane: self.plane,
        })
    }
}

/// Rejects a scene whose size or point spacing cannot go with the template's: a template
/// larger than the whole scene, or a scene whose median point spacing is a quarter of the
/// part's size or more (a scene in mm with a template in m, or the reverse).
/// Returns the scene's median point spacing.
fn check_units(scene: &PointCloud, template: &Template, voxel: f64) -> Result<f64> {
    let d = template.diameter();
    let scene_d = super::template::extent(scene.points()).unwrap_or(0.0);
    let spacing = median_spacing(scene.points(), voxel);
    if d > 2.0 * scene_d || spacing > 0.25 * d {
        return Err(CalibError::InvalidArgument(format!(
            "the template ({d:.4} across) does not fit the scene ({scene_d:.4} across, points \
             {spacing:.4} apart): are scene and template in the same unit (m vs mm)?"
        )));
    }
    Ok(spacing)
}

/// The median nearest-neighbour distance of (at most 200 regularly chosen) points, found
/// on cells of `cell` (the scene's voxel).
fn median_spacing(points: &[Point3<f64>], cell: f64) -> f64 {
    let picks = subsample_indices(points.len(), 200);
    let mut d: Vec<f64> = super::neighbours::nearest_other_distances(points, &picks, cell)
        .into_iter()
        .flatten()
        .map(f64::sqrt)
        .collect();
    if d.is_empty() {
        return 0.0;
    }
    d.sort_by(f64::total_cmp);
    d[d.len() / 2]
}

/// Drops the points left with fewer than two neighbours (a normal needs three points) once
/// the outlier filter removed theirs, repeatedly (a removal can isolate another point).
fn drop_isolated(mut cloud: PointCloud, mut nb: Neighbourhoods) -> (PointCloud, Neighbourhoods) {
    loop {
        let keep: Vec<usize> = (0..cloud.len())
            .filter(|&i| nb.of(i, 2).len() >= 2)
            .collect();
        if keep.len() == cloud.len() {
            return (cloud, nb);
        }
        cloud = cloud.select(&keep);
        nb = nb.select(&keep);
    }
}

/// The first refinement stage of a coarse hypothesis: a gate three times wider (the coarse
/// pose is only as good as the feature voxel) and up to 8 iterations; the configured gate
/// follows.
fn wide_gate(icp: &IcpOptions) -> IcpOptions {
    IcpOptions {
        max_correspondence_distance: icp.max_correspondence_distance * 3.0,
        max_iterations: 8,
        ..*icp
    }
}

/// Two template ← scene poses that place the template within 0.5° and 0.5 mm of each other
/// (compared as scene ← template, see [`super::sac_ia`]'s sameness).
fn same_landing(a: &Isometry3<f64>, b: &Isometry3<f64>) -> bool {
    let (dp, dr) = rotcal_core::math::pose_distance(&a.inverse(), &b.inverse());
    dr < 0.5f64.to_radians() && dp < 0.5e-3
}

/// At most `n` points taken at a regular stride (deterministic, keeps the points exact).
fn subsample(pts: &[Point3<f64>], n: usize) -> Vec<Point3<f64>> {
    subsample_indices(pts.len(), n)
        .into_iter()
        .map(|i| pts[i])
        .collect()
}

/// The indices [`subsample`] takes from `len` points.
fn subsample_indices(len: usize, n: usize) -> Vec<usize> {
    if len <= n {
        return (0..len).collect();
    }
    let stride = len as f64 / n as f64;
    (0..n).map(|i| (i as f64 * stride) as usize).collect()
}
