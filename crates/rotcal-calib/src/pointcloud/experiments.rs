//! The paper's point-cloud experiments (§3.3, Tables 2–4) run by code on synthetic depth
//! scenes with known ground truth, seeded and small enough for a few seconds in release.
//!
//! * [`table2`]: feature matching rate, match time and success rate of the pipeline under the
//!   paper's six conditions ([`Condition`]).
//! * [`table3`]: five flat parts on the corners and centre of a 100 mm square, each pose in
//!   the camera frame, and the in-plane distance errors between parts.
//! * [`table4`]: five parts stacked at different heights, and the relative depth errors.
//!
//! Parts are registered with [`estimate_pose`]; in Tables 3 and 4 each part is registered in
//! its region of interest: the scene points whose table-plane position lies within
//! [`PositioningOptions::roi_radius`] of the part's nominal placement (the layout is known,
//! as in the paper's setup; the true placement is perturbed around it).

use std::collections::HashMap;

use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_core::math::{floor_i64, pose_distance};
use serde::{Deserialize, Serialize};

use super::kdtree::KdTree;
use super::matching::nearest_descriptors;
use super::registration::{
    estimate_pose, FeatureOptions, PipelineOptions, Registration, Template, TemplateOptions,
};
use super::sac_ia::SacIaOptions;
use super::scene::{render, resting_pose, tilted_camera_pose, SceneObject, SceneSpec};
use super::{PointCloud, TriangleMesh};
use crate::camera::{Camera, Distortion, Intrinsics};
use crate::error::{CalibError, Result};

/// The paper's Table 2, "Our algorithm": (condition, template feature points, matched feature
/// points, matching rate %, match time ms).
pub const PAPER_TABLE2: [(&str, usize, usize, f64, f64); 6] = [
    ("Rotations", 355, 288, 81.13, 22.0),
    ("Slant", 355, 220, 61.97, 22.0),
    ("Occlusion", 355, 199, 56.06, 20.0),
    ("Overshine", 355, 285, 80.28, 45.0),
    ("Overdark", 355, 256, 72.11, 23.0),
    ("Clutter", 355, 171, 48.17, 18.0),
];

/// The paper's Table 3: X, Y, Z (mm), α, β, γ (°) of flat objects 1–5 in the camera frame.
pub const PAPER_TABLE3: [[f64; 6]; 5] = [
    [-35.2, -38.8, 808.9, -0.2, 0.75, 90.5],
    [66.9, -39.2, 808.3, 0.9, 0.32, 88.9],
    [-35.5, 60.5, 804.8, -3.9, -3.85, -0.82],
    [68.2, 60.1, 803.5, -4.4, 0.25, -90.75],
    [20.0, 20.0, 801.7, -4.5, 0.44, -82.48],
];

/// The paper's bound on the in-plane relative positioning error of Table 3, mm.
pub const PAPER_TABLE3_MAX_ERROR_MM: f64 = 2.5;

/// The paper's Table 4: X, Y, Z (mm), α, β, γ (°) of stacked objects 1–5 in the camera frame.
pub const PAPER_TABLE4: [[f64; 6]; 5] = [
    [-36.9, -37.6, 807.7, 0.3, 1.3, 90.2],
    [15.1, -37.0, 774.2, 1.8, -2.4, 89.2],
    [68.6, -40.0, 807.5, 1.0, 0.2, 87.1],
    [15.5, -0.5, 740.2, -3.9, -0.4, -91.1],
    [35.78, 38.25, 811.8, 0.8, 0.8, 45.8],
];

/// The paper's relative depth errors of Table 4 (objects numbered from 1), mm.
pub const PAPER_TABLE4_DEPTH_ERRORS: [(usize, usize, f64); 5] = [
    (1, 2, 0.60),
    (2, 3, 0.33),
    (3, 4, 0.10),
    (1, 4, 0.33),
    (3, 5, 0.60),
];

/// A condition row of Table 2 and how it is simulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Condition {
    /// A random yaw in [0, 2π) on the table; 0.3 mm depth noise.
    Rotations,
    /// The part tilted 10–20° about a random horizontal axis (resting on an edge), random yaw.
    Slant,
    /// A 70 mm cylinder between camera and part hides part of it (partial occlusion).
    Occlusion,
    /// Overexposure: a structured-light sensor saturates on bright surfaces, so depth gets
    /// noisy and returns go missing: 0.6 mm depth noise (twice the base) and 25 % random dropout.
    Overshine,
    /// Underexposure: dark pixels give no depth: 55 % random dropout, 0.5 mm depth noise.
    Overdark,
    /// Four distractor objects (boxes, cylinders, an L-bracket) around the part.
    Clutter,
}

impl Condition {
    /// The six rows in the paper's order.
    pub const ALL: [Condition; 6] = [
        Condition::Rotations,
        Condition::Slant,
        Condition::Occlusion,
        Condition::Overshine,
        Condition::Overdark,
        Condition::Clutter,
    ];

    /// The row's name in the paper.
    pub fn name(self) -> &'static str {
        match self {
            Condition::Rotations => "Rotations",
            Condition::Slant => "Slant",
            Condition::Occlusion => "Occlusion",
            Condition::Overshine => "Overshine",
            Condition::Overdark => "Overdark",
            Condition::Clutter => "Clutter",
        }
    }
}

/// Settings of [`table2`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Table2Options {
    /// Trials per condition.
    pub trials: usize,
    /// Seed of every scene.
    pub seed: u64,
    /// A template feature point is matched when its FPFH match lies within this distance
    /// of it after registration, m.
    pub match_distance: f64,
    /// Success: rotation error at most this, rad.
    pub max_rotation_error: f64,
    /// Success: translation error at most this, m.
    pub max_translation_error: f64,
}

impl Default for Table2Options {
    fn default() -> Self {
        Self {
            trials: 10,
            seed: 0,
            match_distance: 5e-3,
            max_rotation_error: 1f64.to_radians(),
            max_translation_error: 1e-3,
        }
    }
}

/// One row of Table 2 (means over the trials).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table2Row {
    /// The condition.
    pub condition: Condition,
    /// Trials run.
    pub trials: usize,
    /// Template feature points: the template's feature cloud (the union of its training
    /// views, each point with an FPFH descriptor) merged on the feature voxel grid: one
    /// feature point per occupied voxel (the views overlap, so a raw count would count a
    /// surface patch once per view that saw it).
    pub template_points: usize,
    /// Mean matched feature points: template feature points (voxels) holding at least one
    /// training point whose nearest scene feature point, after mapping the scene into the
    /// template frame with the estimated pose, lies within the match distance, *and* whose
    /// FPFH nearest neighbour among the scene descriptors is a scene point within the match
    /// distance of it (the descriptor match lands at the right place). A failed
    /// registration matches nothing. A single view sees at most about half the part.
    pub matched_points: f64,
    /// 100 · matched / template points.
    pub matching_rate_pct: f64,
    /// Mean wall time of [`estimate_pose`], ms.
    pub mean_time_ms: f64,
    /// Trials with rotation and translation errors within the bounds, %.
    pub success_rate_pct: f64,
    /// Mean rotation error over the registrations that returned, °.
    pub mean_rotation_error_deg: f64,
    /// Mean translation error over the registrations that returned, mm.
    pub mean_translation_error_mm: f64,
    /// Trials where the pipeline returned an error.
    pub failures: usize,
}

/// Table 2: the rows in [`Condition::ALL`] order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table2 {
    /// The settings used.
    pub options: Table2Options,
    /// One row per condition.
    pub rows: Vec<Table2Row>,
}

/// The Table 2 camera: 256 x 200 px, f = 500 px, [`TABLE2_DISTANCE`] from the part, tilted
/// [`TABLE2_TILT_DEG`] (also the scene of the point-cloud bench and tests).
pub fn table2_camera() -> Result<Camera> {
    Camera::new(
        Intrinsics {
            fx: 500.0,
            fy: 500.0,
            cx: 127.5,
            cy: 99.5,
        },
        Distortion::default(),
        256,
        200,
    )
}

/// Distance of the Table 2 camera from the part (m).
pub const TABLE2_DISTANCE: f64 = 0.5;
/// Tilt of the Table 2 camera from the vertical (degrees).
pub const TABLE2_TILT_DEG: f64 = 35.0;

/// The Table 2 part: an 80 x 60 x 30 mm block with an off-centre 10 mm bore.
pub fn table2_part() -> Result<TriangleMesh> {
    TriangleMesh::box_with_bore(
        Vector3::new(0.08, 0.06, 0.03),
        [0.018, 0.01],
        0.01,
        0.02,
        32,
    )
}

/// Runs Table 2: trains one template, then `trials` scenes per condition.
pub fn table2(options: &Table2Options) -> Result<Table2> {
    let ok = |v: f64| v.is_finite() && v > 0.0;
    if options.trials == 0
        || !ok(options.match_distance)
        || !ok(options.max_rotation_error)
        || !ok(options.max_translation_error)
    {
        return Err(CalibError::InvalidArgument(format!(
            "Table 2 needs trials > 0 and positive distances, got {options:?}"
        )));
    }
    let camera = table2_camera()?;
    let tilt = TABLE2_TILT_DEG.to_radians();
    let mesh = table2_part()?;
    let template = Template::from_mesh(
        &mesh,
        &TemplateOptions::for_camera(camera, TABLE2_DISTANCE, tilt),
    )?;
    let camera_pose = tilted_camera_pose(TABLE2_DISTANCE, tilt);
    let pipeline = PipelineOptions::default();
    let template_points = feature_cells(
        template.features_cloud().points(),
        template.feature_options().voxel,
    )
    .len();
    let mut rows = Vec::new();
    for (c, &condition) in Condition::ALL.iter().enumerate() {
        let (mut matched, mut time, mut success, mut failures) = (0.0, 0.0, 0usize, 0usize);
        let (mut rot, mut trans, mut returned) = (0.0, 0.0, 0usize);
        for k in 0..options.trials {
            let seed = options
                .seed
                .wrapping_mul(1_000_003)
                .wrapping_add((c * 10_000 + k) as u64);
            let (spec, truth) = condition_scene(condition, &mesh, camera, camera_pose, seed)?;
            let cloud = render(&spec)?.cloud;
            let t0 = std::time::Instant::now();
            let reg = estimate_pose(&cloud, &template, &pipeline);
            time += t0.elapsed().as_secs_f64() * 1e3;
            match reg {
                Ok(reg) => {
                    let (dp, dr) = pose_distance(&reg.pose, &truth);
                    rot += dr.to_degrees();
                    trans += dp * 1e3;
                    returned += 1;
                    if dr <= options.max_rotation_error && dp <= options.max_translation_error {
                        success += 1;
                    }
                    let (_, m) = feature_match_counts(&template, &reg, options.match_distance);
                    matched += m as f64;
                }
                Err(_) => failures += 1,
            }
        }
        let n = options.trials as f64;
        let tp = template_points.max(1);
        let mean = |s: f64| {
            if returned > 0 {
                s / returned as f64
            } else {
                f64::NAN
            }
        };
        rows.push(Table2Row {
            condition,
            trials: options.trials,
            template_points,
            matched_points: matched / n,
            matching_rate_pct: 100.0 * matched / n / tp as f64,
            mean_time_ms: time / n,
            success_rate_pct: 100.0 * success as f64 / n,
            mean_rotation_error_deg: mean(rot),
            mean_translation_error_mm: mean(trans),
            failures,
        });
    }
    Ok(Table2 {
        options: *options,
        rows,
    })
}

/// Template feature points and matched feature points of a registration (see
/// [`Table2Row::template_points`] and [`Table2Row::matched_points`]).
pub fn feature_match_counts(
    template: &Template,
    reg: &Registration,
    distance: f64,
) -> (usize, usize) {
    let tpl_pts = template.features_cloud().points();
    let cells = feature_cells(tpl_pts, template.feature_options().voxel);
    let (scene_cloud, scene_desc) = &reg.scene_features;
    let to_template = reg.pose.inverse();
    let mapped: Vec<Point3<f64>> = scene_cloud
        .points()
        .iter()
        .map(|p| to_template * p)
        .collect();
    let tree = KdTree::new(&mapped);
    let d2 = distance * distance;
    let nn = nearest_descriptors(template.features(), scene_desc, 1);
    let matched = |i: usize| {
        let t = &tpl_pts[i];
        let near = tree.nearest(t).is_some_and(|(_, e2)| e2 <= d2);
        let agrees = nn
            .get(i)
            .and_then(|m| m.first())
            .is_some_and(|&j| (mapped[j] - t).norm_squared() <= d2);
        near && agrees
    };
    let hits = cells
        .values()
        .filter(|members| members.iter().any(|&i| matched(i)))
        .count();
    (cells.len(), hits)
}

/// The points grouped by the voxel of edge `cell` they fall in (indices).
fn feature_cells(points: &[Point3<f64>], cell: f64) -> HashMap<(i64, i64, i64), Vec<usize>> {
    let mut cells: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
    for (i, p) in points.iter().enumerate() {
        let k = p.coords / cell;
        let key = (floor_i64(k.x), floor_i64(k.y), floor_i64(k.z));
        cells.entry(key).or_default().push(i);
    }
    cells
}

/// The scene of one Table 2 trial and the true camera ← part pose.
fn condition_scene(
    condition: Condition,
    mesh: &TriangleMesh,
    camera: Camera,
    camera_pose: Isometry3<f64>,
    seed: u64,
) -> Result<(SceneSpec, Isometry3<f64>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let yaw = rng.random_range(0.0..std::f64::consts::TAU);
    let (x, y) = (rng.random_range(-0.01..0.01), rng.random_range(-0.01..0.01));
    let rotation = if condition == Condition::Slant {
        let axis_angle = rng.random_range(0.0..std::f64::consts::TAU);
        let slant = rng.random_range(10f64..20.0).to_radians();
        let axis = Vector3::new(axis_angle.cos(), axis_angle.sin(), 0.0);
        Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), slant)
            * Rotation3::from_axis_angle(&Vector3::z_axis(), yaw)
    } else {
        Rotation3::from_axis_angle(&Vector3::z_axis(), yaw)
    };
    let pose = resting_pose(mesh, rotation, x, y);
    let mut objects = vec![SceneObject {
        mesh: mesh.clone(),
        pose,
    }];
    let (mut noise, mut dropout) = (0.3e-3, 0.0);
    match condition {
        Condition::Rotations | Condition::Slant => {}
        Condition::Occlusion => {
            // The camera sits at +y; a post in front of the part hides a share of it.
            let post = TriangleMesh::cylinder(0.018, 0.07, 24)?;
            let px = x + rng.random_range(-0.035..0.035);
            objects.push(SceneObject {
                pose: resting_pose(&post, Rotation3::identity(), px, y + 0.065),
                mesh: post,
            });
        }
        Condition::Overshine => (noise, dropout) = (0.6e-3, 0.25),
        Condition::Overdark => (noise, dropout) = (0.5e-3, 0.55),
        Condition::Clutter => {
            let distractors = [
                TriangleMesh::cuboid(Vector3::new(0.04, 0.03, 0.025))?,
                TriangleMesh::cylinder(0.015, 0.04, 20)?,
                TriangleMesh::l_bracket(0.05, 0.04, 0.03, 0.006)?,
                TriangleMesh::cuboid(Vector3::new(0.03, 0.03, 0.05))?,
            ];
            // Four slots around the part (clear of it), jittered, random yaw.
            let slots = [(0.085, 0.0), (-0.085, 0.0), (0.0, 0.075), (0.0, -0.075)];
            for (m, (sx, sy)) in distractors.into_iter().zip(slots) {
                let r = Rotation3::from_axis_angle(
                    &Vector3::z_axis(),
                    rng.random_range(0.0..std::f64::consts::TAU),
                );
                let j = 0.008;
                let p = resting_pose(
                    &m,
                    r,
                    x + sx + rng.random_range(-j..j),
                    y + sy + rng.random_range(-j..j),
                );
                objects.push(SceneObject { mesh: m, pose: p });
            }
        }
    }
    let spec = SceneSpec {
        camera,
        camera_pose,
        table: Some([0.25, 0.25]),
        objects,
        depth_noise: noise,
        dropout,
        seed,
    };
    Ok((spec, camera_pose.inverse() * pose))
}

/// Settings of [`table3`] and [`table4`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PositioningOptions {
    /// Seed of the placements and the sensor noise.
    pub seed: u64,
    /// Depth noise, m.
    pub depth_noise: f64,
    /// Random shift of each part from its nominal placement (each axis, up to), m.
    pub placement_jitter: f64,
    /// Radius of each part's region of interest on the table plane, m.
    pub roi_radius: f64,
    /// Camera tilt from the vertical, rad (the paper's camera is "not at 90°").
    pub tilt: f64,
    /// Camera distance from the square's centre, m.
    pub distance: f64,
}

impl Default for PositioningOptions {
    fn default() -> Self {
        Self {
            seed: 0,
            depth_noise: 0.3e-3,
            placement_jitter: 3e-3,
            roi_radius: 0.036,
            tilt: 20f64.to_radians(),
            distance: 0.5,
        }
    }
}

/// One object's estimated pose in the camera frame, as the paper reports it.
///
/// α, β, γ are the x-y-z angles, R = Rx(α) Ry(β) Rz(γ), of R = Rx(π) · (camera ← part)
/// (the half turn makes the part's z face the camera): a part lying flat under a camera
/// tilted by t about its x axis reads α = t, β = 0 and γ its in-plane rotation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObjectPose {
    /// Object number (1–5).
    pub number: usize,
    /// Position of the part's centre in the camera frame, mm.
    pub x_mm: f64,
    /// See `x_mm`.
    pub y_mm: f64,
    /// See `x_mm` (depth).
    pub z_mm: f64,
    /// Roll, °.
    pub alpha_deg: f64,
    /// Pitch, °.
    pub beta_deg: f64,
    /// Yaw, °.
    pub gamma_deg: f64,
    /// Distance to the true position, mm.
    pub position_error_mm: f64,
    /// Rotation to the true orientation, °.
    pub rotation_error_deg: f64,
}

/// A relative positioning error between two objects.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairError {
    /// First object (1–5).
    pub a: usize,
    /// Second object (1–5).
    pub b: usize,
    /// The estimated quantity (distance or depth difference), mm.
    pub measured_mm: f64,
    /// The true quantity, mm.
    pub truth_mm: f64,
    /// |measured − truth|, mm.
    pub error_mm: f64,
}

/// Table 3 or 4.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PositioningTable {
    /// The settings used.
    pub options: PositioningOptions,
    /// Estimated poses of objects 1–5.
    pub objects: Vec<ObjectPose>,
    /// Table 3: in-plane distances between all pairs (distance between the estimated
    /// centres projected onto the table plane). Table 4: camera-depth differences Z_b − Z_a
    /// for the paper's pairs.
    pub pairs: Vec<PairError>,
    /// The largest pair error, mm.
    pub max_error_mm: f64,
}

/// The Tables 3–4 part: a 44 x 32 x 16 mm block with a 10 mm bore well off centre (the
/// bore is what tells the part from its half-turned twin).
fn small_part() -> Result<TriangleMesh> {
    TriangleMesh::box_with_bore(
        Vector3::new(0.044, 0.032, 0.016),
        [0.011, 0.006],
        0.005,
        0.009,
        24,
    )
}

/// Feature scale for the small part: a 3.5 mm feature voxel and a 12 mm FPFH radius (the
/// defaults suit the 80 mm Table 2 part).
const SMALL_PART_FEATURES: FeatureOptions = FeatureOptions {
    voxel: 3.5e-3,
    normal_k: 12,
    radius: 12e-3,
    score_cell: 1.5e-3,
};

/// The Tables 3–4 camera: 320 x 240 px, f = 600 px.
fn positioning_camera() -> Result<Camera> {
    Camera::new(
        Intrinsics {
            fx: 600.0,
            fy: 600.0,
            cx: 159.5,
            cy: 119.5,
        },
        Distortion::default(),
        320,
        240,
    )
}

/// Table 3: five flat parts, objects 1–4 on the corners of a 100 mm square and object 5
/// at its centre, random yaw; each pose estimated in the camera frame; pairs: all ten
/// in-plane distances.
pub fn table3(options: &PositioningOptions) -> Result<PositioningTable> {
    let nominal = [
        Placement::new(-0.05, -0.05, 0.0, PLATE),
        Placement::new(0.05, -0.05, 0.0, PLATE),
        Placement::new(-0.05, 0.05, 0.0, PLATE),
        Placement::new(0.05, 0.05, 0.0, PLATE),
        Placement::new(0.0, 0.0, 0.0, PLATE),
    ];
    let pairs: Vec<(usize, usize)> = (0..5)
        .flat_map(|a| ((a + 1)..5).map(move |b| (a, b)))
        .collect();
    positioning(options, &nominal, &pairs, false)
}

/// Table 4: five parts at four heights (the paper's layers): object 5 on the table, objects
/// 1 and 3 on 4 mm plates (30 x 22 mm, under the part), object 2 on a 36 mm and object 4 on
/// a 56 mm shelf (80 x 80 mm, wider than the region of interest, so only its top shows
/// there); pairs: the paper's relative depth pairs (1-2, 2-3, 3-4, 1-4, 3-5), camera-depth
/// differences.
pub fn table4(options: &PositioningOptions) -> Result<PositioningTable> {
    let nominal = [
        Placement::new(-0.065, -0.04, 0.004, PLATE),
        Placement::new(-0.045, 0.055, 0.036, SHELF),
        Placement::new(0.065, -0.04, 0.004, PLATE),
        Placement::new(0.045, 0.055, 0.056, SHELF),
        Placement::new(0.0, -0.075, 0.0, PLATE),
    ];
    let pairs: Vec<(usize, usize)> = PAPER_TABLE4_DEPTH_ERRORS
        .iter()
        .map(|&(a, b, _)| (a - 1, b - 1))
        .collect();
    positioning(options, &nominal, &pairs, true)
}

/// Footprint of a plate under a part, m.
const PLATE: [f64; 2] = [0.03, 0.022];
/// Footprint of a shelf under a part, m.
const SHELF: [f64; 2] = [0.08, 0.08];

/// A part's nominal placement: table position, height of its support, support footprint.
#[derive(Debug, Clone, Copy)]
struct Placement {
    x: f64,
    y: f64,
    height: f64,
    footprint: [f64; 2],
}

impl Placement {
    const fn new(x: f64, y: f64, height: f64, footprint: [f64; 2]) -> Self {
        Self {
            x,
            y,
            height,
            footprint,
        }
    }
}

/// Builds, renders and registers a five-part layout.
fn positioning(
    options: &PositioningOptions,
    nominal: &[Placement; 5],
    pairs: &[(usize, usize)],
    depth_pairs: bool,
) -> Result<PositioningTable> {
    let o = options;
    let ok = |v: f64| v.is_finite() && v > 0.0;
    let non_negative = |v: f64| v.is_finite() && v >= 0.0;
    let valid = ok(o.roi_radius)
        && ok(o.distance)
        && o.tilt.is_finite()
        && non_negative(o.depth_noise)
        && non_negative(o.placement_jitter);
    if !valid {
        return Err(CalibError::InvalidArgument(format!(
            "positioning needs a positive ROI radius and distance, finite tilt and \
             non-negative noise and jitter, got {o:?}"
        )));
    }
    let camera = positioning_camera()?;
    let mesh = small_part()?;
    let template = Template::from_mesh(
        &mesh,
        &TemplateOptions {
            features: SMALL_PART_FEATURES,
            ..TemplateOptions::for_camera(camera, o.distance, o.tilt)
        },
    )?;
    let camera_pose = tilted_camera_pose(o.distance, o.tilt);
    let mut rng = ChaCha8Rng::seed_from_u64(o.seed);
    let mut objects = Vec::new();
    let mut truth = Vec::new();
    for n in nominal {
        let (x, y, h) = (n.x, n.y, n.height);
        let j = o.placement_jitter;
        let (dx, dy) = if j > 0.0 {
            (rng.random_range(-j..j), rng.random_range(-j..j))
        } else {
            (0.0, 0.0)
        };
        let yaw = rng.random_range(0.0..std::f64::consts::TAU);
        let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw);
        let mut pose = resting_pose(&mesh, rot, x + dx, y + dy);
        pose.translation.vector.z += h;
        if h > 0.0 {
            // The support under the part: a plate turns with it, a shelf stays square.
            let [fx, fy] = n.footprint;
            let block = TriangleMesh::cuboid(Vector3::new(fx, fy, h))?;
            let turn = if n.footprint == SHELF {
                Rotation3::identity()
            } else {
                rot
            };
            objects.push(SceneObject {
                mesh: block,
                pose: Isometry3::from_parts(
                    Translation3::new(x + dx, y + dy, h / 2.0),
                    UnitQuaternion::from_rotation_matrix(&turn),
                ),
            });
        }
        objects.push(SceneObject {
            mesh: mesh.clone(),
            pose,
        });
        truth.push(pose);
    }
    let spec = SceneSpec {
        camera,
        camera_pose,
        table: Some([0.3, 0.3]),
        objects,
        depth_noise: o.depth_noise,
        dropout: 0.0,
        seed: o.seed,
    };
    let cloud = render(&spec)?.cloud;
    let pipeline = PipelineOptions {
        sac_ia: SacIaOptions {
            iterations: 8000,
            min_sample_distance: 7e-3,
            ..SacIaOptions::default()
        },
        candidates: 6,
        ..PipelineOptions::default()
    };
    let flip = Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    let mut estimates = Vec::new();
    let mut rows = Vec::new();
    for (k, (n, world_truth)) in nominal.iter().zip(&truth).enumerate() {
        let roi: Vec<Point3<f64>> = cloud
            .points()
            .iter()
            .filter(|p| {
                let w = camera_pose * **p;
                (w.x - n.x).hypot(w.y - n.y) <= o.roi_radius
            })
            .copied()
            .collect();
        let reg = estimate_pose(&PointCloud::new(roi)?, &template, &pipeline)?;
        let t = camera_pose.inverse() * world_truth;
        let (dp, dr) = pose_distance(&reg.pose, &t);
        let p = reg.pose.translation.vector * 1e3;
        // R = Rx(α) Ry(β) Rz(γ) ⇔ Rᵀ = Rz(−γ) Ry(−β) Rx(−α), nalgebra's roll-pitch-yaw of Rᵀ.
        let r = flip * reg.pose.rotation.to_rotation_matrix();
        let (ma, mb, mg) = r.inverse().euler_angles();
        let (a, b, g) = (-ma, -mb, -mg);
        rows.push(ObjectPose {
            number: k + 1,
            x_mm: p.x,
            y_mm: p.y,
            z_mm: p.z,
            alpha_deg: a.to_degrees(),
            beta_deg: b.to_degrees(),
            gamma_deg: g.to_degrees(),
            position_error_mm: dp * 1e3,
            rotation_error_deg: dr.to_degrees(),
        });
        estimates.push(reg.pose);
    }
    let world = |p: &Isometry3<f64>| camera_pose * p;
    let pair_errors: Vec<PairError> = pairs
        .iter()
        .map(|&(a, b)| {
            let (ta, tb) = (
                camera_pose.inverse() * truth[a],
                camera_pose.inverse() * truth[b],
            );
            let (measured, exact) = if depth_pairs {
                (
                    estimates[b].translation.z - estimates[a].translation.z,
                    tb.translation.z - ta.translation.z,
                )
            } else {
                let planar = |p: &Isometry3<f64>, q: &Isometry3<f64>| {
                    let d = world(p).translation.vector - world(q).translation.vector;
                    d.x.hypot(d.y)
                };
                (planar(&estimates[a], &estimates[b]), planar(&ta, &tb))
            };
            PairError {
                a: a + 1,
                b: b + 1,
                measured_mm: measured * 1e3,
                truth_mm: exact * 1e3,
                error_mm: (measured - exact).abs() * 1e3,
            }
        })
        .collect();
    let max_error_mm = pair_errors.iter().map(|e| e.error_mm).fold(0.0, f64::max);
    Ok(PositioningTable {
        options: *options,
        objects: rows,
        pairs: pair_errors,
        max_error_mm,
    })
}
