//! Templates ("training"): a part's dense surface samples for ICP and the FPFH features of
//! partial views of it for SAC-IA, from a mesh or from a model point cloud with normals.
//!
//! Two view sets: [`Views::Ring`], the paper's synthetic depth renderings of the mesh around
//! its +z axis for a known scene camera, and [`Views::Sphere`], views from directions spread
//! evenly over the whole sphere (parts may rest on any face), each made by a point z-buffer
//! over the dense surface samples (orthographic: the closest samples per cell of a grid
//! across the view direction, facing it). The sphere views need no camera and work the
//! same for a mesh and for a scanned model cloud. [`TemplateOptions::for_part`] derives every
//! length from the part's size, so a 20 mm fastener and a 600 mm link both work with it.

use nalgebra::{Isometry3, Point3, Rotation3, Vector3};
use rayon::prelude::*;
use rotcal_core::math::floor_i64;

use crate::camera::Camera;

use super::cloud::{bounds, PointCloud};
use super::filters::voxel_downsample;
use super::fpfh::{compute_fpfh, Fpfh};
use super::icp::IcpTarget;
use super::mesh::{MeshSample, TriangleMesh};
use super::normals::{estimate_normals, NormalOrientation};
use super::occupancy::{grid_dims, OccupancyGrid};
use super::ppf::{PpfModel, PpfOptions};
use super::sac_ia::SacIaTarget;
use super::scene::{render, tilted_camera_pose, SceneObject, SceneSpec};
use super::symmetry::{self, Symmetry};
use crate::error::{CalibError, Result};

/// The diagonal of the reference part the absolute defaults were tuned on (an 80 x 60 x 30 mm
/// box), m; [`FeatureOptions::for_diameter`] scales them by `diameter / REFERENCE_DIAMETER`.
pub const REFERENCE_DIAMETER: f64 = 0.104_403;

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

impl FeatureOptions {
    /// The defaults scaled to a part whose bounding-box diagonal is `diameter` m.
    pub fn for_diameter(diameter: f64) -> Self {
        let s = diameter / REFERENCE_DIAMETER;
        let d = Self::default();
        Self {
            voxel: d.voxel * s,
            radius: d.radius * s,
            score_cell: d.score_cell * s,
            ..d
        }
    }
}

/// The views a template's features are computed on.
#[derive(Debug, Clone, PartialEq)]
pub enum Views {
    /// The paper's set: synthetic depth renderings of the mesh by `camera` from `distance`,
    /// `azimuths` views around +z at each camera tilt in `tilts` (rad from +z).
    Ring {
        /// Camera of the views (distortion-free).
        camera: Camera,
        /// Camera distance, m.
        distance: f64,
        /// Camera tilts from the template's +z axis, rad.
        tilts: Vec<f64>,
        /// Views around +z per tilt.
        azimuths: usize,
    },
    /// `count` view directions on a Fibonacci sphere (the whole sphere), each a point
    /// z-buffer of the dense samples with cells of `cell` m.
    Sphere {
        /// Number of directions.
        count: usize,
        /// Z-buffer cell, m (about twice the sample spacing).
        cell: f64,
    },
}

/// How a [`Template`] is trained (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct TemplateOptions {
    /// Dense surface samples (ICP target) drawn from a mesh.
    pub samples: usize,
    /// Feature-cloud settings (the scene uses the same).
    pub features: FeatureOptions,
    /// The training views.
    pub views: Views,
    /// Seed of the surface sampling.
    pub seed: u64,
    /// Point-pair-feature voting table trained beside the FPFH features (`None`: SAC-IA
    /// only, the paper's pipeline).
    pub ppf: Option<PpfOptions>,
}

impl TemplateOptions {
    /// The paper's training for a scene camera at `distance` tilted by `tilt`: views at that
    /// tilt and 25° either side, 8 azimuths each, 20,000 samples, absolute feature lengths.
    pub fn for_camera(camera: Camera, distance: f64, tilt: f64) -> Self {
        let d = 25f64.to_radians();
        Self {
            samples: 20_000,
            features: FeatureOptions::default(),
            views: Views::Ring {
                camera,
                distance,
                tilts: vec![(tilt - d).max(0.0), tilt, tilt + d],
                azimuths: 8,
            },
            seed: 0,
            ppf: None,
        }
    }

    /// Training sized by the part itself: [`SPHERE_VIEWS`] views over the whole sphere and
    /// feature lengths scaled by the bounding-box diagonal of `points` (a mesh's vertices or
    /// a model cloud), 20,000 samples, and a point-pair-feature table. An empty or
    /// single-point extent is an error.
    pub fn for_part(points: &[Point3<f64>]) -> Result<Self> {
        let diameter = extent(points).ok_or_else(|| CalibError::Degenerate {
            what: "template",
            reason: "the part has no extent".into(),
        })?;
        let features = FeatureOptions::for_diameter(diameter);
        Ok(Self {
            samples: 20_000,
            views: Views::Sphere {
                count: SPHERE_VIEWS,
                cell: features.voxel / 3.0,
            },
            features,
            seed: 0,
            ppf: Some(PpfOptions::default()),
        })
    }
}

/// The bounding-box diagonal of `points` (`None` when it is not positive and finite).
pub fn extent(points: &[Point3<f64>]) -> Option<f64> {
    let (lo, hi) = bounds(points);
    let d = (hi - lo).norm();
    (d.is_finite() && d > 0.0).then_some(d)
}

/// The offline part ("training"): the template's dense surface samples for ICP and its
/// feature points with FPFH descriptors for SAC-IA.
#[derive(Debug, Clone)]
pub struct Template {
    pub(super) target: IcpTarget,
    pub(super) coarse: SacIaTarget,
    pub(super) options: FeatureOptions,
    pub(super) ppf: Option<PpfModel>,
    symmetry: Symmetry,
    diameter: f64,
}

impl Template {
    /// Trains a template on `mesh` (see [`TemplateOptions`]).
    pub fn from_mesh(mesh: &TriangleMesh, options: &TemplateOptions) -> Result<Self> {
        check_options(options)?;
        check_size(mesh.vertices(), options)?;
        let MeshSample { cloud, triangle } = mesh.sample(options.samples, options.seed)?;
        // The views and the ICP target are independent: built side by side.
        let (trained, target) = rayon::join(
            || match &options.views {
                ring @ Views::Ring { .. } => ring_features(mesh, ring, &options.features),
                Views::Sphere { count, cell } => {
                    sphere_features(&cloud, *count, *cell, &options.features)
                }
            },
            || IcpTarget::from_mesh_sample(cloud.clone(), mesh.clone(), triangle),
        );
        let (pts, nrm, features) = trained?;
        Self::assemble(target?, pts, nrm, features, options.features, options.ppf)
    }

    /// Trains a template on a model point cloud with outward normals (a scan of the part or
    /// samples of its CAD surface); it needs [`Views::Sphere`].
    pub fn from_cloud(model: &PointCloud, options: &TemplateOptions) -> Result<Self> {
        check_options(options)?;
        check_size(model.points(), options)?;
        model.require_normals("a template from a point cloud")?;
        let Views::Sphere { count, cell } = options.views else {
            return Err(CalibError::InvalidArgument(
                "a template from a point cloud needs sphere views (no mesh to render)".into(),
            ));
        };
        let (trained, target) = rayon::join(
            || sphere_features(model, count, cell, &options.features),
            || IcpTarget::new(model.clone()),
        );
        let (pts, nrm, features) = trained?;
        Self::assemble(target?, pts, nrm, features, options.features, options.ppf)
    }

    /// Builds a template from trained parts (also used when loading one).
    pub(super) fn assemble(
        target: IcpTarget,
        pts: Vec<Point3<f64>>,
        nrm: Vec<Vector3<f64>>,
        features: Vec<Fpfh>,
        options: FeatureOptions,
        ppf: Option<PpfOptions>,
    ) -> Result<Self> {
        if pts.len() < 3 {
            return Err(CalibError::Degenerate {
                what: "template training",
                reason: "the training views saw (almost) nothing of the part".into(),
            });
        }
        let diameter = extent(target.cloud().points()).unwrap_or(0.0);
        // The point-pair table, the SAC-IA target and the symmetries are independent: built
        // side by side.
        let ((ppf, coarse), symmetry) = rayon::join(
            || {
                rayon::join(
                    || {
                        ppf.map(|o| PpfModel::new(target.cloud(), diameter, &o))
                            .transpose()
                    },
                    || {
                        let surface =
                            OccupancyGrid::new(target.cloud().points(), options.score_cell)?;
                        SacIaTarget::new(PointCloud::with_normals(pts, nrm)?, features, surface)
                    },
                )
            },
            || {
                let c = target.cloud();
                symmetry::detect(c.points(), c.normals().unwrap_or_default(), target.tree())
            },
        );
        Ok(Self {
            target,
            coarse: coarse?,
            options,
            ppf: ppf?,
            symmetry,
            diameter,
        })
    }

    /// The ICP target (dense samples, backed by the mesh when trained on one).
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

    /// The point-pair-feature table, when trained with one.
    pub fn ppf(&self) -> Option<&PpfModel> {
        self.ppf.as_ref()
    }

    /// The part's rotational symmetries, found at training (see [`symmetry`]).
    pub fn symmetry(&self) -> &Symmetry {
        &self.symmetry
    }

    /// The bounding-box diagonal of the dense samples, m.
    pub fn diameter(&self) -> f64 {
        self.diameter
    }
}

fn check_options(options: &TemplateOptions) -> Result<()> {
    let fo = &options.features;
    let pos = |v: f64| v.is_finite() && v > 0.0;
    let views_ok = match &options.views {
        Views::Ring {
            azimuths, tilts, ..
        } => *azimuths > 0 && !tilts.is_empty(),
        Views::Sphere { count, cell } => *count > 0 && pos(*cell),
    };
    if !(pos(fo.score_cell) && pos(fo.voxel) && pos(fo.radius) && views_ok) {
        return Err(CalibError::InvalidArgument(format!(
            "a template needs positive feature lengths and at least one view, got {fo:?} and \
             {:?}",
            options.views
        )));
    }
    Ok(())
}

/// Refuses, before any sampling, a part too large for the feature lengths (a mesh in
/// millimetres trained with lengths in metres): its surface occupancy grid at the score cell
/// would exceed [`super::occupancy::MAX_OCCUPANCY_CELLS`], or its extent would span more than
/// [`MAX_VIEW_CELLS_PER_AXIS`] sphere-view cells.
fn check_size(points: &[Point3<f64>], options: &TemplateOptions) -> Result<()> {
    if points.is_empty() {
        return Ok(());
    }
    let (lo, hi) = bounds(points);
    grid_dims(&lo, &hi, options.features.score_cell)?;
    if let Views::Sphere { cell, .. } = options.views {
        let across = (hi - lo).norm() / cell;
        if across > MAX_VIEW_CELLS_PER_AXIS {
            return Err(CalibError::InvalidArgument(format!(
                "a sphere view cell of {cell:e} m spans the part in {across:.3e} cells, over the \
                 limit of {MAX_VIEW_CELLS_PER_AXIS}: use a larger cell (the default is a third \
                 of the voxel)"
            )));
        }
    }
    Ok(())
}

/// Feature points, normals and descriptors of one view's cloud (template frame) seen from
/// `eye`; `None` when the view holds too little.
fn view_features(
    cloud: &PointCloud,
    eye: Point3<f64>,
    fo: &FeatureOptions,
) -> Result<Option<PointCloud>> {
    if cloud.len() <= 4 * fo.normal_k {
        return Ok(None);
    }
    let down = voxel_downsample(cloud, fo.voxel)?;
    if down.len() <= fo.normal_k {
        return Ok(None);
    }
    Ok(Some(estimate_normals(
        &down,
        fo.normal_k,
        NormalOrientation::Viewpoint(eye),
    )?))
}

type Trained = (Vec<Point3<f64>>, Vec<Vector3<f64>>, Vec<Fpfh>);

/// The views' feature points, normals and FPFH descriptors, in view order (descriptors
/// computed view by view, in parallel; the result does not depend on the thread count).
fn collect(views: Vec<PointCloud>, fo: &FeatureOptions) -> Result<Trained> {
    let described: Vec<Vec<Fpfh>> = views
        .par_iter()
        .map(|fc| compute_fpfh(fc, fo.radius))
        .collect::<Result<_>>()?;
    let (mut pts, mut nrm, mut features) = (Vec::new(), Vec::new(), Vec::new());
    for (fc, f) in views.iter().zip(described) {
        features.extend(f);
        pts.extend_from_slice(fc.points());
        nrm.extend_from_slice(fc.normals().unwrap_or_default());
    }
    Ok((pts, nrm, features))
}

/// The paper's ring of rendered views.
fn ring_features(mesh: &TriangleMesh, views: &Views, fo: &FeatureOptions) -> Result<Trained> {
    let Views::Ring {
        camera,
        distance,
        tilts,
        azimuths,
    } = views
    else {
        return Ok(Default::default());
    };
    let mut clouds = Vec::new();
    for &tilt in tilts {
        let camera_pose = tilted_camera_pose(*distance, tilt);
        for a in 0..*azimuths {
            let yaw = std::f64::consts::TAU * a as f64 / *azimuths as f64;
            let pose = Isometry3::rotation(Vector3::z() * yaw);
            let view = render(&SceneSpec {
                camera: *camera,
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
            if let Some(fc) = view_features(&view.cloud.transformed(&t_from_cam), eye, fo)? {
                clouds.push(fc);
            }
        }
    }
    collect(clouds, fo)
}

/// `n` unit directions spread evenly over the sphere (Fibonacci lattice).
pub fn sphere_directions(n: usize) -> Vec<Vector3<f64>> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - (2 * i + 1) as f64 / n as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let a = golden * i as f64;
            Vector3::new(r * a.cos(), r * a.sin(), z)
        })
        .collect()
}

/// A rotation whose z axis is `-dir` (a camera at `+dir` looking back at the part).
fn looking_along(dir: &Vector3<f64>) -> Rotation3<f64> {
    let z = -dir;
    let helper = if z.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let x = helper.cross(&z).normalize();
    let y = z.cross(&x);
    Rotation3::from_basis_unchecked(&[x, y, z])
}

/// Views of [`TemplateOptions::for_part`]. On the 48 seeded real-part scenes of
/// `scripts/compare/pose_scenes.py` (sets 0 and 1), 40, 24, 16 and 12 views all found 47 of
/// 48 with the default pipeline at the same mean error (0.096–0.120 mm); with SAC-IA alone
/// 40 views found 39 and 24 views 38. 24 keeps SAC-IA's margin at 0.6 of the training time.
pub const SPHERE_VIEWS: usize = 24;

/// Most cells a sphere view's depth grid may span along one axis (the part's extent over
/// the view cell).
pub const MAX_VIEW_CELLS_PER_AXIS: f64 = 2048.0;

/// The points of `cloud` (with normals) visible from direction `dir` far away: facing it and
/// within `cell` of the front-most depth of their cell in a grid across `dir`.
pub(super) fn visible_from(cloud: &PointCloud, dir: &Vector3<f64>, cell: f64) -> Vec<usize> {
    let normals = cloud.normals().unwrap_or_default();
    let r = looking_along(dir).inverse();
    // The facing points: index, grid cell across `dir` and depth (camera z points at the
    // part: smaller z is nearer).
    let facing: Vec<(usize, [i64; 2], f64)> = cloud
        .points()
        .iter()
        .enumerate()
        .filter(|&(i, _)| normals.get(i).is_none_or(|n| n.dot(dir) > 0.05))
        .map(|(i, p)| {
            let q = r * p.coords;
            (i, [floor_i64(q.x / cell), floor_i64(q.y / cell)], q.z)
        })
        .collect();
    if facing.is_empty() {
        return Vec::new();
    }
    let (mut lo, mut hi) = ([i64::MAX; 2], [i64::MIN; 2]);
    for (_, k, _) in &facing {
        for a in 0..2 {
            lo[a] = lo[a].min(k[a]);
            hi[a] = hi[a].max(k[a]);
        }
    }
    // `check_size` bounds the extent in cells, so the dense grid stays small.
    let width = (hi[0] - lo[0] + 1) as usize;
    let slot = |k: &[i64; 2]| (k[1] - lo[1]) as usize * width + (k[0] - lo[0]) as usize;
    let mut front = vec![f64::INFINITY; width * (hi[1] - lo[1] + 1) as usize];
    for (_, k, z) in &facing {
        let f = &mut front[slot(k)];
        *f = f.min(*z);
    }
    facing
        .iter()
        .filter(|(_, k, z)| *z <= front[slot(k)] + 1.5 * cell)
        .map(|&(i, _, _)| i)
        .collect()
}

/// Features of views from every direction of a Fibonacci sphere.
fn sphere_features(
    model: &PointCloud,
    count: usize,
    cell: f64,
    fo: &FeatureOptions,
) -> Result<Trained> {
    let centre = model.centroid()?;
    let far = 10.0 * extent(model.points()).unwrap_or(1.0);
    let views: Vec<Option<PointCloud>> = sphere_directions(count)
        .par_iter()
        .map(|dir| {
            let idx = visible_from(model, dir, cell);
            view_features(&model.select(&idx), centre + dir * far, fo)
        })
        .collect::<Result<_>>()?;
    collect(views.into_iter().flatten().collect(), fo)
}
