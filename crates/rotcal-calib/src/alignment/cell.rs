//! The simulated cell of §4.3.
//!
//! The robot is rotcal6 with a shaft tool. The *true* arm carries small seeded modified-D-H
//! errors; the controller only knows the *nominal* arm and moves with its inverse
//! kinematics. Each station holds a hole in a 60 mm plate; a camera "sees" the hole as 8 rim
//! points (on the hole's circle) and the 4 plate corners, projected by the true geometry with
//! Gaussian pixel noise, and recovers the hole pose by PnP (Gauss–Newton on the reprojection
//! error). The global camera is fixed 1–1.7 m from the holes (5 mm lens); the local camera
//! rides on the flange (9 mm lens) beside the shaft, looking along it.
//!
//! Alignment target: the shaft (tool z) on the hole axis, pointing into the hole, its tip
//! `standoff` above the hole's mouth. Hole frame: origin at the mouth centre, z out of the
//! hole (towards the approaching shaft).

use nalgebra::{Isometry3, Point2, Point3, Translation3, Unit, UnitQuaternion, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_core::kinematics::ClosedFormIk;
use rotcal_core::math::align_z_to;
use rotcal_core::model::dh::DhTable;
use rotcal_core::robots::rotcal6_table;
use rotcal_core::simulation::Gaussian;
use rotcal_core::Robot;

use crate::camera::Camera;
use crate::error::{CalibError, Result};
use crate::mdh::MdhArm;

/// Half edge of the (fiducial) plate around each hole, m.
const PLATE_HALF: f64 = 0.03;
/// Rim points per hole.
const RIM_POINTS: usize = 8;
/// Gauss–Newton iterations of the PnP.
const PNP_ITERATIONS: usize = 15;
/// Clearance every joint keeps from its limits at a station, rad.
pub const LIMIT_MARGIN: f64 = 0.05;
/// A PnP whose RMS reprojection error exceeds this (px) has not found the hole.
const PNP_MAX_RMS: f64 = 5.0;

/// One station: a hole.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Station {
    /// World ← hole (z out of the hole).
    pub hole: Isometry3<f64>,
    /// Hole diameter, m.
    pub diameter: f64,
}

/// Settings of the cell (every field optional in a cell file, defaults as the paper's).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CellOptions {
    /// Standard deviation of the true arm's length errors (a, d), m.
    pub length_error: f64,
    /// Standard deviation of the true arm's angle errors (alpha, theta offset), rad.
    pub angle_error: f64,
    /// Pixel noise of both cameras (standard deviation per coordinate), px.
    pub pixel_noise: f64,
    /// Residual error of the calibrated eye-in-hand transform (std, translation m).
    pub hand_eye_translation_error: f64,
    /// Residual error of the calibrated eye-in-hand transform (std, rotation rad).
    pub hand_eye_rotation_error: f64,
    /// Residual error of the global camera's extrinsic calibration (std, translation m).
    pub global_translation_error: f64,
    /// Residual error of the global camera's extrinsic calibration (std, rotation rad).
    pub global_rotation_error: f64,
    /// Shaft diameter, m (9.95 mm in the paper).
    pub shaft_diameter: f64,
    /// Shaft tool length from the flange, m.
    pub shaft_length: f64,
    /// Tip height above the hole mouth at alignment, m.
    pub standoff: f64,
    /// Depth below the mouth to which the insertion check follows the shaft, m.
    pub insertion_depth: f64,
    /// Seed of the arm and calibration errors.
    pub seed: u64,
}

impl CellOptions {
    /// Checks the options: finite error levels and noise `>= 0`, a positive shaft diameter,
    /// length and insertion depth, a standoff `>= 0`.
    pub fn validate(&self) -> Result<()> {
        let non_negative = [
            ("length_error", self.length_error),
            ("angle_error", self.angle_error),
            ("pixel_noise", self.pixel_noise),
            (
                "hand_eye_translation_error",
                self.hand_eye_translation_error,
            ),
            ("hand_eye_rotation_error", self.hand_eye_rotation_error),
            ("global_translation_error", self.global_translation_error),
            ("global_rotation_error", self.global_rotation_error),
            ("standoff", self.standoff),
        ];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(CalibError::InvalidArgument(format!(
                    "alignment cell: {name} must be finite and >= 0, got {v}"
                )));
            }
        }
        for (name, v) in [
            ("shaft_diameter", self.shaft_diameter),
            ("shaft_length", self.shaft_length),
            ("insertion_depth", self.insertion_depth),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(CalibError::InvalidArgument(format!(
                    "alignment cell: {name} must be finite and > 0, got {v}"
                )));
            }
        }
        Ok(())
    }
}

impl Default for CellOptions {
    fn default() -> Self {
        Self {
            length_error: 0.3e-3,
            angle_error: 0.03f64.to_radians(),
            pixel_noise: 0.2,
            hand_eye_translation_error: 0.02e-3,
            hand_eye_rotation_error: 0.01f64.to_radians(),
            global_translation_error: 1e-3,
            global_rotation_error: 0.1f64.to_radians(),
            shaft_diameter: 9.95e-3,
            shaft_length: 0.15,
            standoff: 0.02,
            insertion_depth: 0.015,
            seed: 0,
        }
    }
}

/// The cameras and their calibration results of a custom cell. `None` poses take the paper's
/// (global camera 1.1–1.6 m from the holes, local camera 60 mm beside the shaft); `None`
/// calibrated poses are the true ones perturbed by the error levels of [`CellOptions`]. Give
/// the calibrated poses that a calibration produced (e.g. `hand_eye::calibrate`) to simulate
/// a cell with those results.
#[derive(Debug, Clone, PartialEq)]
pub struct CellSetup {
    /// The global camera's intrinsics.
    pub global_camera: Camera,
    /// The local (eye-in-hand) camera's intrinsics.
    pub local_camera: Camera,
    /// World ← global camera, true.
    pub global_pose: Option<Isometry3<f64>>,
    /// World ← global camera as calibrated.
    pub global_pose_calibrated: Option<Isometry3<f64>>,
    /// Flange ← local camera, true.
    pub hand_eye: Option<Isometry3<f64>>,
    /// Flange ← local camera as calibrated.
    pub hand_eye_calibrated: Option<Isometry3<f64>>,
}

impl Default for CellSetup {
    fn default() -> Self {
        Self {
            global_camera: Camera::paper_global(),
            local_camera: Camera::paper_local(),
            global_pose: None,
            global_pose_calibrated: None,
            hand_eye: None,
            hand_eye_calibrated: None,
        }
    }
}

/// The simulated cell.
#[derive(Debug, Clone)]
pub struct AlignmentCell {
    /// The arm the controller knows.
    pub nominal: MdhArm,
    /// The arm as built (seeded D-H errors).
    pub truth: MdhArm,
    nominal_robot: Robot,
    ik: ClosedFormIk,
    /// The stations (holes 1–3).
    pub stations: Vec<Station>,
    /// The global camera.
    pub global_camera: Camera,
    /// World ← global camera (true).
    pub global_pose: Isometry3<f64>,
    /// World ← global camera as calibrated (what the controller uses).
    pub global_pose_calibrated: Isometry3<f64>,
    /// The local camera.
    pub local_camera: Camera,
    /// Flange ← local camera (true).
    pub hand_eye: Isometry3<f64>,
    /// Flange ← local camera as calibrated.
    pub hand_eye_calibrated: Isometry3<f64>,
    /// The settings.
    pub options: CellOptions,
}

fn perturb(rng: &mut Gaussian, p: &Isometry3<f64>, t: f64, r: f64) -> Isometry3<f64> {
    let dt = Vector3::new(rng.sample(), rng.sample(), rng.sample()) * t;
    let dr = Vector3::new(rng.sample(), rng.sample(), rng.sample()) * r;
    Isometry3::from_parts(Translation3::from(dt), UnitQuaternion::from_scaled_axis(dr)) * p
}

/// A camera at `eye` looking at `target` (world ← camera).
fn look_at(eye: Point3<f64>, target: Point3<f64>) -> Isometry3<f64> {
    let z = Unit::new_normalize(target - eye);
    Isometry3::from_parts(
        Translation3::from(eye.coords),
        UnitQuaternion::from_rotation_matrix(&align_z_to(&z)),
    )
}

impl AlignmentCell {
    /// The paper's cell: rotcal6 with a 150 mm shaft, holes 1–3 (10.01, 10.18, 10.95 mm) at
    /// different distances, their axes vertical, tilted 42.7° and horizontal (holes 1 and 3 are 90°
    /// apart), the global camera 1.1–1.6 m from them,
    /// the local camera 60 mm beside the shaft.
    pub fn paper(options: &CellOptions) -> Result<Self> {
        let stations = vec![
            Station {
                hole: Isometry3::from_parts(
                    Translation3::new(0.55, 0.0, 0.20),
                    UnitQuaternion::identity(),
                ),
                diameter: 10.01e-3,
            },
            Station {
                hole: Isometry3::from_parts(
                    // Axis tilted 42.7° from the vertical, towards the robot; placed where
                    // rotcal6 reaches it with every joint at least LIMIT_MARGIN inside its
                    // limits for small D-H errors (at (0.55, 0.25, 0.30) joint 3 came within
                    // 0.02 rad of its limit).
                    Translation3::new(0.60, 0.20, 0.32),
                    UnitQuaternion::from_rotation_matrix(&align_z_to(&Unit::new_normalize(
                        Vector3::new(-0.7, -0.6, 1.0),
                    ))),
                ),
                diameter: 10.18e-3,
            },
            Station {
                hole: Isometry3::from_parts(
                    Translation3::new(0.80, -0.20, 0.45),
                    UnitQuaternion::from_rotation_matrix(&align_z_to(&Unit::new_normalize(
                        Vector3::new(-1.0, 0.25, 0.0),
                    ))),
                ),
                diameter: 10.95e-3,
            },
        ];
        Self::new(&rotcal6_table(), stations, options)
    }

    /// A cell on the arm of `table` with the given stations and the paper's cameras.
    pub fn new(table: &DhTable, stations: Vec<Station>, options: &CellOptions) -> Result<Self> {
        Self::with_setup(table, stations, &CellSetup::default(), options)
    }

    /// A custom cell: the arm of `table`, the stations, the cameras and their calibration
    /// results. Refuses stations the arm cannot serve (see [`LIMIT_MARGIN`]) or the global
    /// camera cannot see, and holes not wider than the shaft.
    pub fn with_setup(
        table: &DhTable,
        stations: Vec<Station>,
        setup: &CellSetup,
        options: &CellOptions,
    ) -> Result<Self> {
        options.validate()?;
        let poses: Vec<Isometry3<f64>> = [
            setup.global_pose,
            setup.global_pose_calibrated,
            setup.hand_eye,
            setup.hand_eye_calibrated,
        ]
        .into_iter()
        .flatten()
        .collect();
        crate::error::check_poses("camera pose", &poses)?;
        if stations.is_empty() {
            return Err(CalibError::TooFew {
                what: "alignment cell",
                unit: "stations",
                needed: 1,
                got: 0,
            });
        }
        for (k, st) in stations.iter().enumerate() {
            crate::error::check_poses("station hole pose", &[st.hole])?;
            if !(st.diameter.is_finite() && st.diameter > options.shaft_diameter) {
                return Err(CalibError::InvalidArgument(format!(
                    "alignment cell: station {k}: the hole diameter {} m must be finite and larger \
                     than the shaft diameter {} m",
                    st.diameter, options.shaft_diameter
                )));
            }
        }
        let mut nominal = MdhArm::from_table(table)?;
        nominal.tool = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, options.shaft_length),
            UnitQuaternion::identity(),
        );
        let mut g = Gaussian::new(options.seed);
        let mut truth = nominal.clone();
        for r in &mut truth.rows {
            r.a += options.length_error * g.sample();
            r.d += options.length_error * g.sample();
            r.alpha += options.angle_error * g.sample();
            r.theta_offset += options.angle_error * g.sample();
        }
        let nominal_robot = nominal.to_robot(table)?;
        let ik = ClosedFormIk::new(&nominal_robot)?;
        let global_pose = setup
            .global_pose
            .unwrap_or_else(|| look_at(Point3::new(-0.35, 0.0, 1.45), Point3::new(0.5, 0.0, 0.25)));
        // Drawn in any case, so that a given seed draws the same arm and hand-eye errors.
        let perturbed = perturb(
            &mut g,
            &global_pose,
            options.global_translation_error,
            options.global_rotation_error,
        );
        let global_pose_calibrated = setup.global_pose_calibrated.unwrap_or(perturbed);
        // Local camera 60 mm beside the shaft, looking at the point on the shaft axis one
        // standoff beyond the tip (where the hole mouth is at alignment).
        let flange_eye = Point3::new(0.06, 0.0, 0.05);
        let aim = Point3::new(0.0, 0.0, options.shaft_length + options.standoff);
        let hand_eye = setup.hand_eye.unwrap_or_else(|| look_at(flange_eye, aim));
        let perturbed = perturb(
            &mut g,
            &hand_eye,
            options.hand_eye_translation_error,
            options.hand_eye_rotation_error,
        );
        let hand_eye_calibrated = setup.hand_eye_calibrated.unwrap_or(perturbed);
        let cell = Self {
            nominal,
            truth,
            nominal_robot,
            ik,
            stations,
            global_camera: setup.global_camera,
            global_pose,
            global_pose_calibrated,
            local_camera: setup.local_camera,
            hand_eye,
            hand_eye_calibrated,
            options: *options,
        };
        for k in 0..cell.stations.len() {
            cell.check_station(k)?;
        }
        Ok(cell)
    }

    /// Refuses a station the arm cannot serve: the aligned pose and the first search poses
    /// around it need an IK solution at least [`LIMIT_MARGIN`] inside every joint limit, and
    /// the global camera must see the hole's markers.
    fn check_station(&self, k: usize) -> Result<()> {
        let st = &self.stations[k];
        let refuse = |why: String| {
            Err(CalibError::InvalidArgument(format!(
                "alignment cell: station {k} (hole at {:.3?} m) {why}",
                st.hole.translation.vector.as_slice()
            )))
        };
        let home = self.start_configuration(0);
        let (lo, hi) = self.nominal_robot.position_limits();
        let mut targets = vec![st.hole * self.aligned_in_hole()];
        targets.extend(
            (0..4).map(|i| {
                super::recovery::pattern_pose(i, &st.hole, &st.hole, self.options.standoff)
            }),
        );
        for t in &targets {
            let q = match self.solve_nominal(t, &home) {
                Ok(q) => q,
                Err(e) => return refuse(format!("cannot be reached: {e}")),
            };
            for j in 0..6 {
                let margin = (q[j] - lo[j]).min(hi[j] - q[j]);
                if margin < LIMIT_MARGIN {
                    return refuse(format!(
                        "is reached with joint {} at {:.3} rad, {margin:.3} rad from its limit \
                         (at least {LIMIT_MARGIN} needed)",
                        j + 1,
                        q[j]
                    ));
                }
            }
        }
        let in_camera = self.global_pose.inverse() * st.hole;
        for m in Self::markers(st) {
            let visible = self
                .global_camera
                .project(&(in_camera * m))
                .is_ok_and(|p| self.global_camera.in_image(&p));
            if !visible {
                return refuse("is not in the global camera's view".into());
            }
        }
        Ok(())
    }

    /// Checks a start configuration: finite and within the joint limits.
    pub fn check_start(&self, q: &[f64; 6]) -> Result<()> {
        crate::error::check_finite("start configuration", q, 1)?;
        if !self.nominal_robot.within_limits(q) {
            return Err(CalibError::InvalidArgument(format!(
                "start configuration {q:?} is outside the joint limits"
            )));
        }
        Ok(())
    }

    /// Measures camera ← hole with the local camera at the joint values `q`, the PnP starting
    /// from the hole estimate `hole_world`.
    pub fn measure_local(
        &self,
        q: &[f64; 6],
        station: &Station,
        hole_world: &Isometry3<f64>,
        noise: &mut Gaussian,
    ) -> Result<Isometry3<f64>> {
        let cam_true = self.truth.flange(q)? * self.hand_eye;
        let guess = (self.nominal.flange(q)? * self.hand_eye_calibrated).inverse() * hole_world;
        self.measure(&self.local_camera, &cam_true, station, &guess, noise)
    }

    /// The nominal robot model (for IK seeds and limits).
    pub fn nominal_robot(&self) -> &Robot {
        &self.nominal_robot
    }

    /// Hole ← TCP at alignment: the tip `standoff` out along the hole axis, tool z into the
    /// hole.
    pub fn aligned_in_hole(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(0.0, 0.0, self.options.standoff),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
        )
    }

    /// The joint values that put the *nominal* TCP at `pose`, nearest to `seed`.
    pub fn solve_nominal(&self, pose: &Isometry3<f64>, seed: &[f64; 6]) -> Result<[f64; 6]> {
        Ok(self.ik.solve_nearest(pose, seed)?.q)
    }

    /// The hole's marker points in the hole frame (rim then plate corners).
    fn markers(station: &Station) -> Vec<Point3<f64>> {
        let r = station.diameter / 2.0;
        let mut m: Vec<Point3<f64>> = (0..RIM_POINTS)
            .map(|k| {
                let (s, c) = (std::f64::consts::TAU * k as f64 / RIM_POINTS as f64).sin_cos();
                Point3::new(r * c, r * s, 0.0)
            })
            .collect();
        for (x, y) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
            m.push(Point3::new(x * PLATE_HALF, y * PLATE_HALF, 0.0));
        }
        m
    }

    /// Measures camera ← hole: projects the markers with the true geometry
    /// (`camera_in_world` true), adds pixel noise, and solves PnP from `guess`.
    pub fn measure(
        &self,
        camera: &Camera,
        camera_in_world: &Isometry3<f64>,
        station: &Station,
        guess: &Isometry3<f64>,
        noise: &mut Gaussian,
    ) -> Result<Isometry3<f64>> {
        let markers = Self::markers(station);
        let truth = camera_in_world.inverse() * station.hole;
        let mut pixels = Vec::with_capacity(markers.len());
        for m in &markers {
            let p = camera.project(&(truth * m))?;
            if !camera.in_image(&p) {
                return Err(CalibError::InvalidArgument(format!(
                    "hole marker projects outside the image at ({:.0}, {:.0}) px",
                    p.x, p.y
                )));
            }
            let sigma = self.options.pixel_noise;
            pixels.push(Point2::new(
                p.x + sigma * noise.sample(),
                p.y + sigma * noise.sample(),
            ));
        }
        pnp(camera, &markers, &pixels, guess)
    }

    /// A random start configuration near the home pose, seeded.
    pub fn start_configuration(&self, seed: u64) -> [f64; 6] {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut q = [0.0; 6];
        for (i, v) in q.iter_mut().enumerate() {
            *v = rng.random_range(-0.3..0.3) + if i == 4 { 0.6 } else { 0.0 };
        }
        q
    }
}

/// Camera ← object from 2-D/3-D pairs by Gauss–Newton on the reprojection error, with
/// left-multiplied small motions and a forward-difference Jacobian.
fn pnp(
    camera: &Camera,
    object: &[Point3<f64>],
    pixels: &[Point2<f64>],
    guess: &Isometry3<f64>,
) -> Result<Isometry3<f64>> {
    let residuals = |t: &Isometry3<f64>| -> Result<Vec<f64>> {
        let mut r = Vec::with_capacity(2 * object.len());
        for (x, u) in object.iter().zip(pixels) {
            let p = camera.project(&(t * x))?;
            r.push(p.x - u.x);
            r.push(p.y - u.y);
        }
        Ok(r)
    };
    let step = |d: &Vector6<f64>| {
        Isometry3::from_parts(
            Translation3::new(d[3], d[4], d[5]),
            UnitQuaternion::from_scaled_axis(Vector3::new(d[0], d[1], d[2])),
        )
    };
    let mut t = *guess;
    for _ in 0..PNP_ITERATIONS {
        let r0 = residuals(&t)?;
        let n = r0.len();
        let mut j = nalgebra::DMatrix::<f64>::zeros(n, 6);
        for k in 0..6 {
            let mut d = Vector6::zeros();
            d[k] = 1e-7;
            let rk = residuals(&(step(&d) * t))?;
            for i in 0..n {
                j[(i, k)] = (rk[i] - r0[i]) / 1e-7;
            }
        }
        let r = nalgebra::DVector::from_vec(r0);
        let jt = j.transpose();
        let Some(dx) = (&jt * &j).cholesky().map(|c| c.solve(&(-(&jt * r)))) else {
            return Err(CalibError::Degenerate {
                what: "PnP",
                reason: "the marker image does not fix the pose".into(),
            });
        };
        let d = Vector6::from_iterator(dx.iter().copied());
        t = step(&d) * t;
        if d.norm() < 1e-12 {
            break;
        }
    }
    let r = residuals(&t)?;
    let rms = (r.iter().map(|v| v * v).sum::<f64>() / (r.len() / 2).max(1) as f64).sqrt();
    if rms.is_nan() || rms > PNP_MAX_RMS {
        return Err(CalibError::Degenerate {
            what: "PnP",
            reason: format!("the marker image does not fit the hole ({rms:.1} px RMS)"),
        });
    }
    Ok(t)
}
