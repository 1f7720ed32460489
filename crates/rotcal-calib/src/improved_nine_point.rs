//! The improved nine-point calibration (paper §3.1.2): recompute the robot coordinates of the
//! nine touches with a calibrated tool and refit, and a simulation on a real arm model that
//! shows what a tool-length assembly error does to the plain method and how much the improved
//! one recovers.
//!
//! The plain method takes the TCP positions the controller reports, which use the nominal
//! tool. When the mounted tool is longer or shorter than its nominal length and the tool is
//! tilted differently at the touches (as it must be to reach, or to show the camera a
//! target), each reported position is off by `R_k Δt`: a point-dependent error that the map
//! partly absorbs and partly keeps. Calibrating the tool first (pivot calibration or the
//! closed form for d6, [`crate::tcp`]) removes it.

use nalgebra::{Isometry3, Point2, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_core::kinematics::ClosedFormIk;
use rotcal_core::simulation::Gaussian;
use rotcal_core::Robot;

use crate::camera::Camera;
use crate::error::{CalibError, Result};
use crate::nine_point::{fit_map, MapFit, MapModel};
use crate::tcp::{pivot_calibration, PivotOptions, PivotResult};

/// One touch of the nine-point procedure.
#[derive(Debug, Clone, PartialEq)]
pub struct Touch {
    /// Joint values when the TCP touched the point.
    pub q: Vec<f64>,
    /// Where the camera saw the point, px.
    pub pixel: Point2<f64>,
}

/// The robot-frame (x, y) of every touch with the tool offset `tool_offset` (flange frame,
/// replacing the robot's own tool transform).
pub fn touch_points(
    robot: &Robot,
    touches: &[Touch],
    tool_offset: &Vector3<f64>,
) -> Result<Vec<Point2<f64>>> {
    crate::error::check_finite("tool offset", tool_offset.as_slice(), 3)?;
    let tool_inv = robot.tool().inverse();
    touches
        .iter()
        .map(|t| {
            let flange = robot.fk(&t.q)? * tool_inv;
            let p = flange * Point3::from(*tool_offset);
            Ok(Point2::new(p.x, p.y))
        })
        .collect()
}

/// The improved nine-point calibration: the touches' robot coordinates recomputed with the
/// calibrated tool offset, then the pixel → robot map refitted.
pub fn improved_nine_point(
    robot: &Robot,
    touches: &[Touch],
    tool_offset: &Vector3<f64>,
    model: MapModel,
) -> Result<MapFit> {
    let pixels: Vec<_> = touches.iter().map(|t| t.pixel).collect();
    fit_map(&pixels, &touch_points(robot, touches, tool_offset)?, model)
}

/// Settings of [`simulate_tool_error`] (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToolErrorConfig {
    /// The tool offset the controller believes in (flange frame).
    pub nominal_tool: Vector3<f64>,
    /// Assembly error: true tool = nominal + this.
    pub tool_error: Vector3<f64>,
    /// Tilt of the tool axis from the vertical at the nine touches, rad; the tilt direction
    /// turns by 40° from touch to touch.
    pub tilt: f64,
    /// Height of the touched plane in the base frame.
    pub plane_height: f64,
    /// Centre of the 3 x 3 grid of touches (base x, y).
    pub grid_centre: Point2<f64>,
    /// Spacing of the grid.
    pub grid_spacing: f64,
    /// Height of the fixed, downward-looking camera (the paper's 5 mm global camera) above
    /// the plane.
    pub camera_height: f64,
    /// Standard deviation of the detected pixel positions, px.
    pub pixel_noise: f64,
    /// Standard deviation of the joint encoder readings, rad.
    pub joint_noise: f64,
    /// Number of poses of the pivot calibration.
    pub pivot_poses: usize,
    /// Largest tool tilt of the pivot poses, rad.
    pub pivot_tilt: f64,
    /// Seed of every random draw.
    pub seed: u64,
}

impl Default for ToolErrorConfig {
    /// A 100 mm tool mounted 2 mm long, 20° tilt at the touches, 60 mm grid at
    /// (0.60, 0.00, 0.25) m, camera 0.6 m above, 0.1 px and 0.001° noise, ten pivot poses.
    fn default() -> Self {
        Self {
            nominal_tool: Vector3::new(0.0, 0.0, 0.100),
            tool_error: Vector3::new(0.0, 0.0, 0.002),
            tilt: 20f64.to_radians(),
            plane_height: 0.25,
            grid_centre: Point2::new(0.60, 0.0),
            grid_spacing: 0.06,
            camera_height: 0.6,
            pixel_noise: 0.1,
            joint_noise: 0.001f64.to_radians(),
            pivot_poses: 10,
            pivot_tilt: 30f64.to_radians(),
            seed: 1,
        }
    }
}

/// Error of a fitted map against the true pixel → plane map, on a 7 x 7 grid of pixels over
/// the calibrated area (robot units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapError {
    /// RMS over the grid.
    pub rms: f64,
    /// Largest error on the grid.
    pub max: f64,
}

/// What [`simulate_tool_error`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct ToolErrorReport {
    /// The plain nine-point fit (nominal tool).
    pub plain: MapFit,
    /// Its error against the truth.
    pub plain_error: MapError,
    /// The pivot calibration of the tool.
    pub pivot: PivotResult,
    /// The improved nine-point fit (calibrated tool).
    pub improved: MapFit,
    /// Its error against the truth.
    pub improved_error: MapError,
}

fn pose(p: Point3<f64>, r: UnitQuaternion<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(p.coords), r)
}

/// Tool pointing down, tilted by `tilt` towards azimuth `azimuth`, spun by `spin` about itself.
fn tilted(tilt: f64, azimuth: f64, spin: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), azimuth)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), tilt)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), spin)
}

/// Simulates the nine-point calibration on `robot` (e.g. rotcal6) with a tool-length assembly
/// error: the true tool tip touches nine points of a plane with a tilted tool, a fixed camera
/// sees them, the controller reports TCP positions with the nominal tool. Fits the plain map,
/// calibrates the tool by pivoting about a fixed point, fits the improved map, and measures
/// both maps against the exact pixel → plane relation. Joint readings and pixels carry seeded
/// Gaussian noise.
pub fn simulate_tool_error(robot: &Robot, config: &ToolErrorConfig) -> Result<ToolErrorReport> {
    let c = config;
    crate::error::check_finite(
        "tool-error configuration value",
        &[
            c.nominal_tool.x,
            c.nominal_tool.y,
            c.nominal_tool.z,
            c.tool_error.x,
            c.tool_error.y,
            c.tool_error.z,
            c.tilt,
            c.plane_height,
            c.grid_centre.x,
            c.grid_centre.y,
            c.grid_spacing,
            c.camera_height,
            c.pixel_noise,
            c.joint_noise,
            c.pivot_tilt,
        ],
        1,
    )?;
    if c.grid_spacing <= 0.0 || c.camera_height <= 0.0 {
        return Err(CalibError::InvalidArgument(
            "grid spacing and camera height must be positive".into(),
        ));
    }
    let ik = ClosedFormIk::new(robot)?;
    let true_tool = c.nominal_tool + c.tool_error;
    let tool_m = robot.tool();
    let mut gauss = Gaussian::new(c.seed);
    let mut rng = ChaCha8Rng::seed_from_u64(c.seed ^ 0x9e37_79b9_7f4a_7c15);
    let neutral = robot.neutral();
    let mut seed6 = [0.0; 6];
    seed6.copy_from_slice(&neutral[..6.min(neutral.len())]);

    // Joint values that put the true tool tip at `tip` with orientation `r`, read with noise.
    let reach =
        |tip: Point3<f64>, r: UnitQuaternion<f64>, gauss: &mut Gaussian| -> Result<Vec<f64>> {
            let tcp = pose(tip, r);
            let flange = tcp * pose(Point3::from(-true_tool), UnitQuaternion::identity());
            let sol = ik.solve_nearest(&(flange * tool_m), &seed6)?;
            Ok(sol
                .q
                .iter()
                .map(|q| q + c.joint_noise * gauss.sample())
                .collect())
        };

    // The fixed camera above the grid centre, looking down, yawed by 25°.
    let camera = Camera::paper_global();
    let cam_pose = pose(
        Point3::new(
            c.grid_centre.x,
            c.grid_centre.y,
            c.plane_height + c.camera_height,
        ),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 25f64.to_radians())
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    );
    let cam_inv = cam_pose.inverse();

    let mut touches = Vec::with_capacity(9);
    for k in 0..9 {
        let (i, j) = ((k % 3) as f64 - 1.0, (k / 3) as f64 - 1.0);
        let tip = Point3::new(
            c.grid_centre.x + i * c.grid_spacing,
            c.grid_centre.y + j * c.grid_spacing,
            c.plane_height,
        );
        let q = reach(
            tip,
            tilted(c.tilt, (40.0 * k as f64).to_radians(), 0.0),
            &mut gauss,
        )?;
        let px = camera.project(&(cam_inv * tip))?;
        let pixel = Point2::new(
            px.x + c.pixel_noise * gauss.sample(),
            px.y + c.pixel_noise * gauss.sample(),
        );
        touches.push(Touch { q, pixel });
    }

    // Pivot calibration about a fixed point beside the grid.
    let pivot_tip = Point3::new(
        c.grid_centre.x - 2.0 * c.grid_spacing,
        c.grid_centre.y + 2.0 * c.grid_spacing,
        c.plane_height,
    );
    let mut flanges = Vec::with_capacity(c.pivot_poses);
    let tool_inv = tool_m.inverse();
    for k in 0..c.pivot_poses {
        let tilt = c.pivot_tilt * (0.4 + 0.6 * (k % 3) as f64 / 2.0);
        let azimuth = std::f64::consts::TAU * k as f64 / c.pivot_poses as f64;
        let spin = rng.random_range(-1.0..1.0);
        // Poses the arm cannot reach are skipped, as an operator would.
        if let Ok(q) = reach(pivot_tip, tilted(tilt, azimuth, spin), &mut gauss) {
            flanges.push(robot.fk(&q)? * tool_inv);
        }
    }
    let pivot = pivot_calibration(&flanges, &PivotOptions::default())?;

    let pixels: Vec<_> = touches.iter().map(|t| t.pixel).collect();
    let plain = fit_map(
        &pixels,
        &touch_points(robot, &touches, &c.nominal_tool)?,
        MapModel::Affine,
    )?;
    let improved = improved_nine_point(robot, &touches, &pivot.tool_offset, MapModel::Affine)?;

    // The truth: the camera ray through a pixel meets the plane.
    let (lo, hi) = pixels.iter().fold(
        (
            Point2::new(f64::MAX, f64::MAX),
            Point2::new(f64::MIN, f64::MIN),
        ),
        |(lo, hi), p| {
            (
                Point2::new(lo.x.min(p.x), lo.y.min(p.y)),
                Point2::new(hi.x.max(p.x), hi.y.max(p.y)),
            )
        },
    );
    let mut truth = Vec::with_capacity(49);
    for i in 0..7 {
        for j in 0..7 {
            let px = Point2::new(
                lo.x + (hi.x - lo.x) * i as f64 / 6.0,
                lo.y + (hi.y - lo.y) * j as f64 / 6.0,
            );
            let n = camera.pixel_to_normalized(&px)?;
            let d = cam_pose.rotation * Vector3::new(n.x, n.y, 1.0);
            let o = cam_pose.translation.vector;
            let lambda = (c.plane_height - o.z) / d.z;
            truth.push((px, Point2::new(o.x + lambda * d.x, o.y + lambda * d.y)));
        }
    }
    let error = |fit: &MapFit| {
        let e: Vec<f64> = truth
            .iter()
            .map(|(px, t)| (fit.map.apply(px) - t).norm())
            .collect();
        MapError {
            rms: (e.iter().map(|v| v * v).sum::<f64>() / e.len() as f64).sqrt(),
            max: e.iter().cloned().fold(0.0, f64::max),
        }
    };
    Ok(ToolErrorReport {
        plain_error: error(&plain),
        improved_error: error(&improved),
        plain,
        pivot,
        improved,
    })
}
