//! The template-matching pipeline of §3.2: filter the scene, drop the support plane,
//! describe it with FPFH, register the template coarsely (SAC-IA) and finely (point-to-plane
//! ICP), and warn when a clearly different pose fits almost as well.
//!
//! Poses: [`Registration::pose`] is camera ← template (the template's pose in the scene's
//! frame). Internally the scene is registered onto the template (template ← scene) and the
//! result inverted.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::camera::Camera;

use super::cloud::PointCloud;
use super::filters::{bilateral_filter_with, statistical_outlier_removal_with, voxel_downsample};
use super::fpfh::{compute_fpfh, Fpfh};
use super::icp::{icp_point_to_plane, IcpOptions, IcpResult, IcpTarget};
use super::mesh::TriangleMesh;
use super::neighbours::Neighbourhoods;
use super::normals::{estimate_normals, estimate_normals_with, NormalOrientation};
use super::occupancy::OccupancyGrid;
use super::plane::{segment_plane, Plane, PlaneOptions};
use super::sac_ia::{sac_ia, SacIaOptions, SacIaTarget};
use super::scene::{render, tilted_camera_pose, SceneObject, SceneSpec};
use crate::error::{CalibError, Result};

/// How the feature (FPFH) clouds of template and scene are built; both must use the same.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeatureOptions {
    /// Voxel edge of the feature cloud, m.
    pub voxel: f64,
    /// Neighbours for the normals of the feature cloud.
    pub normal_k: usize,
    /// FPFH radius, m.
    pub radius: f64,
    /// Cell of the occupancy grid that scores SAC-IA hypotheses, m.
    pub score_cell: f64,
}

impl Default for FeatureOptions {
    fn default() -> Self {
        Self {
            voxel: 5e-3,
            normal_k: 12,
            radius: 16e-3,
            score_cell: 1.5e-3,
        }
    }
}

/// How a [`Template`] is trained: dense samples for ICP, and the views its features are
/// computed from.
///
/// FPFH of a partial scan differs from FPFH of the complete model near every occluding
/// boundary (a test on a box with a bore seen at 35° matched under 5 % of the scene points
/// correctly against full-model features). So the features are computed, like the scene's,
/// on synthetic depth views of the mesh: `azimuths` views around the vertical at each camera
/// tilt in `tilts`, from `distance` with `camera`. The target feature set is the union of
/// the views (points in the template frame).
#[derive(Debug, Clone, PartialEq)]
pub struct TemplateOptions {
    /// Dense surface samples (ICP target).
    pub samples: usize,
    /// Feature-cloud settings (the scene uses the same).
    pub features: FeatureOptions,
    /// Camera of the training views (distortion-free).
    pub camera: Camera,
    /// Camera distance of the training views, m.
    pub distance: f64,
    /// Camera tilts from the template's +z axis, rad.
    pub tilts: Vec<f64>,
    /// Views around +z per tilt.
    pub azimuths: usize,
    /// Seed of the surface sampling.
    pub seed: u64,
}

impl TemplateOptions {
    /// Training views for a scene camera at `distance` tilted by `tilt`: views at that tilt
    /// and 25° either side, 8 azimuths each, 20,000 samples.
    pub fn for_camera(camera: Camera, distance: f64, tilt: f64) -> Self {
        let d = 25f64.to_radians();
        Self {
            samples: 20_000,
            features: FeatureOptions::default(),
            camera,
            distance,
            tilts: vec![(tilt - d).max(0.0), tilt, tilt + d],
            azimuths: 8,
            seed: 0,
        }
    }
}

/// The offline part ("training"): the template's dense surface samples for ICP and its
/// feature points with FPFH descriptors for SAC-IA.
#[derive(Debug, Clone)]
pub struct Template {
    target: IcpTarget,
    coarse: SacIaTarget,
    options: FeatureOptions,
}

impl Template {
    /// Trains a template on `mesh` (see [`TemplateOptions`]).
    pub fn from_mesh(mesh: &TriangleMesh, options: &TemplateOptions) -> Result<Self> {
        let fo = &options.features;
        if !(fo.score_cell.is_finite() && fo.score_cell > 0.0)
            || options.azimuths == 0
            || options.tilts.is_empty()
        {
            return Err(CalibError::InvalidArgument(format!(
                "a template needs a positive score cell, azimuths and tilts, got {}, {}, {:?}",
                fo.score_cell, options.azimuths, options.tilts
            )));
        }
        let s = mesh.sample(options.samples, options.seed)?;
        let surface = OccupancyGrid::new(s.cloud.points(), fo.score_cell);
        let (mut pts, mut nrm, mut features) = (Vec::new(), Vec::new(), Vec::new());
        for &tilt in &options.tilts {
            let camera_pose = tilted_camera_pose(options.distance, tilt);
            for a in 0..options.azimuths {
                let yaw = std::f64::consts::TAU * a as f64 / options.azimuths as f64;
                let pose = Isometry3::rotation(Vector3::z() * yaw);
                let view = render(&SceneSpec {
                    camera: options.camera,
                    camera_pose,
                    table: None,
                    objects: vec![SceneObject {
                        mesh: mesh.clone(),
                        pose,
                    }],
                    depth_noise: 0.0,
                    dropout: 0.0,
                    seed: 0,
                })?;
                // Template ← camera of this view.
                let t_from_cam = pose.inverse() * camera_pose;
                let eye = Point3::from(t_from_cam.translation.vector);
                let cloud = view.cloud.transformed(&t_from_cam);
                if cloud.len() <= 4 * fo.normal_k {
                    continue;
                }
                let down = voxel_downsample(&cloud, fo.voxel)?;
                if down.len() <= fo.normal_k {
                    continue;
                }
                let fc = estimate_normals(&down, fo.normal_k, NormalOrientation::Viewpoint(eye))?;
                features.extend(compute_fpfh(&fc, fo.radius)?);
                pts.extend_from_slice(fc.points());
                nrm.extend_from_slice(fc.normals().unwrap_or_default());
            }
        }
        if pts.len() < 3 {
            return Err(CalibError::Degenerate {
                what: "template training",
                reason: "the training views saw (almost) nothing of the mesh".into(),
            });
        }
        Ok(Self {
            target: IcpTarget::from_mesh_sample(s.cloud, mesh.clone(), s.triangle)?,
            coarse: SacIaTarget::new(PointCloud::with_normals(pts, nrm)?, features, surface)?,
            options: *fo,
        })
    }

    /// The ICP target (dense samples backed by the mesh).
    pub fn target(&self) -> &IcpTarget {
        &self.target
    }

    /// The feature cloud ("template feature points").
    pub fn features_cloud(&self) -> &PointCloud {
        self.coarse.cloud()
    }

    /// The FPFH descriptors of the feature cloud.
    pub fn features(&self) -> &[Fpfh] {
        self.coarse.features()
    }

    /// The SAC-IA target: feature cloud, descriptors, surface occupancy grid.
    pub fn coarse_target(&self) -> &SacIaTarget {
        &self.coarse
    }

    /// The feature settings.
    pub fn feature_options(&self) -> &FeatureOptions {
        &self.options
    }
}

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
        }
    }
}

/// A distinct pose that fits almost as well as the reported one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ambiguity {
    /// The rival pose (camera ← template).
    pub pose: Isometry3<f64>,
    /// Its fitness.
    pub fitness: f64,
    /// Its inlier RMSE, m.
    pub inlier_rmse: f64,
    /// Rotation between the two poses, rad.
    pub angle: f64,
}

/// The result of the pipeline.
#[derive(Debug, Clone, PartialEq)]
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
    /// The scene's feature cloud (scene frame) and its descriptors, for diagnostics such as
    /// the matching rate.
    pub scene_features: (PointCloud, Vec<Fpfh>),
    /// The support plane that was removed, if any.
    pub plane: Option<Plane>,
}

/// Estimates the template's pose in `scene` (see the module docs).
pub fn estimate_pose(
    scene: &PointCloud,
    template: &Template,
    options: &PipelineOptions,
) -> Result<Registration> {
    scene.check_min("pose estimation", 16)?;
    let fo = template.feature_options();
    let down = voxel_downsample(scene, options.voxel)?;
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
    let fdown = voxel_downsample(&work, fo.voxel)?;
    fdown.check_min("scene feature cloud", fo.normal_k + 1)?;
    let fcloud = estimate_normals(&fdown, fo.normal_k, view)?;
    let ffeat = compute_fpfh(&fcloud, fo.radius)?;
    let hyps = sac_ia(
        &fcloud,
        &ffeat,
        &template.coarse,
        template.target().surface_index(),
        &options.sac_ia,
    )?;
    // Refine the leading hypotheses on the working cloud, rank by (fitness, RMSE).
    let target = template.target();
    let coarse_icp = IcpOptions {
        max_iterations: options.icp.max_iterations.min(12),
        tolerance: options.icp.tolerance.max(1e-6),
        exact_surface: false,
        ..options.icp
    };
    let work_pts = subsample(work.points(), 250);
    // Wide-gate stage for every candidate; the tight stage only for those that fit within
    // 80 % of the best wide fit (the others cannot rival the best) and that did not land
    // where an earlier one did (they would refine to the same pose again).
    let wide: Vec<IcpResult> = hyps
        .iter()
        .take(options.candidates.max(1))
        .filter_map(|h| {
            icp_point_to_plane(&work_pts, target, &h.pose, &wide_gate(&coarse_icp)).ok()
        })
        .collect();
    let best_wide = wide.iter().map(|w| w.fitness).fold(0.0, f64::max);
    let mut refined: Vec<(f64, f64, Isometry3<f64>)> = Vec::new();
    let mut landed: Vec<Isometry3<f64>> = Vec::new();
    for w in wide.iter().filter(|w| w.fitness >= 0.8 * best_wide) {
        if landed.iter().any(|p| same_landing(p, &w.pose)) {
            continue;
        }
        landed.push(w.pose);
        if let Ok(r) = icp_point_to_plane(&work_pts, target, &w.pose, &coarse_icp) {
            refined.push((r.fitness, r.inlier_rmse, r.pose));
        }
    }
    refined.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.total_cmp(&b.1)));
    let Some(&(_, _, best)) = refined.first() else {
        return Err(CalibError::NoConvergence {
            what: "pose estimation",
            iterations: hyps.len(),
            detail: "no coarse hypothesis could be refined".into(),
        });
    };
    // Final ICP on the unfiltered scene points off the support plane.
    let raw: Vec<Point3<f64>> = match (&plane, &options.plane) {
        (Some(pl), Some(po)) => scene
            .points()
            .iter()
            .filter(|p| pl.distance(p).abs() > po.threshold)
            .copied()
            .collect(),
        _ => scene.points().to_vec(),
    };
    let raw = subsample(&raw, options.final_points.max(6));
    let fine = icp_point_to_plane(&raw, target, &best, &options.icp)?;
    let ambiguity = refined.iter().skip(1).find_map(|&(f, e, p)| {
        let (_, angle) = rotcal_core::math::pose_distance(&p, &best);
        let best_f = refined[0].0;
        (angle > options.ambiguity_angle && f >= options.ambiguity_fitness_ratio * best_f).then(
            || Ambiguity {
                pose: p.inverse(),
                fitness: f,
                inlier_rmse: e,
                angle,
            },
        )
    });
    Ok(Registration {
        pose: fine.pose.inverse(),
        fitness: fine.fitness,
        inlier_rmse: fine.inlier_rmse,
        iterations: fine.iterations,
        ambiguity,
        scene_features: (fcloud, ffeat),
        plane,
    })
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
    if pts.len() <= n {
        return pts.to_vec();
    }
    let stride = pts.len() as f64 / n as f64;
    (0..n).map(|i| pts[(i as f64 * stride) as usize]).collect()
}
