//! The alignment procedure and its statistics (Tables 8 and 9).
//!
//! 1. Step 0: the robot at its start configuration.
//! 2. Coarse step: the global camera measures the hole; the controller computes the aligned
//!    TCP pose in the world (with the calibrated camera extrinsics) and moves there with the
//!    nominal inverse kinematics. An estimate far from the station's nominal (CAD) pose is
//!    replaced by the CAD pose.
//! 3. Fine steps: the local camera measures the hole relative to the TCP (through the
//!    calibrated hand–eye transform); the controller moves its nominal TCP by `gain` times
//!    the measured correction, until the measured correction is below the tolerances or the
//!    step cap is reached. When the hole is not in view (a bad coarse step), the run
//!    re-acquires it with a search pattern ([`super::recovery`]) instead of failing.
//! 4. Verification: an independent touch-off measures the remaining error directly (with its
//!    own noise, independent of the hand–eye calibration the camera loop cannot see). The run
//!    is `Converged` only when that verified error, plus `margin_sigmas` of the touch-off
//!    noise, is within the tolerances; otherwise the measured error is corrected (up to
//!    `max_verified_corrections` times) and verified again, and a run that still misses is
//!    `Stopped` with its estimated remaining error. A run that cannot continue (hole never
//!    found, no IK solution) is `Failed` with the reason; `align` raises only for bad
//!    arguments.
//! 5. Insertion check of the final pose ([`super::insertion`]).
//!
//! The deviation of a step is the true TCP relative to the aligned pose, `ΔT = T_aligned⁻¹ ·
//! T_tcp` in the hole's frame: Δα, Δβ, Δγ are its roll, pitch, yaw (X-Y-Z fixed axes, °) and
//! ΔX, ΔY, ΔZ its translation (mm).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rotcal_core::simulation::Gaussian;
use serde::{Deserialize, Serialize};

use super::cell::AlignmentCell;
use super::insertion::{self, Insertion};
use super::recovery;
use crate::error::{CalibError, Result};

/// The independent check of the final error (a touch-off probe).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Verification {
    /// Noise of the touch-off position measurement per axis, m.
    pub translation_noise: f64,
    /// Noise of its axis-direction measurement per axis, rad.
    pub rotation_noise: f64,
    /// Noise standard deviations the verified error must stay inside the tolerance by.
    pub margin_sigmas: f64,
}

impl Default for Verification {
    fn default() -> Self {
        Self {
            translation_noise: 3e-6,
            rotation_noise: 0.002f64.to_radians(),
            margin_sigmas: 3.0,
        }
    }
}

/// Settings of [`align`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AlignmentOptions {
    /// Fraction of the measured correction applied per fine step (0, 1].
    pub gain: f64,
    /// Tolerance on the final translation error, m (and on the measured correction that ends
    /// the camera loop) ...
    pub translation_tolerance: f64,
    /// ... and on the final rotation error, rad.
    pub rotation_tolerance: f64,
    /// Maximum number of fine steps (1 to 1000).
    pub max_fine_steps: usize,
    /// The touch-off check.
    pub verification: Verification,
    /// Corrections from the touch-off measurement before the run is `Stopped` (at most 100;
    /// default 0, the paper's procedure: the touch-off only verifies).
    pub max_verified_corrections: usize,
    /// Poses of the re-acquisition search pattern (at most 1000; 0: no search).
    pub search_steps: usize,
}

impl Default for AlignmentOptions {
    fn default() -> Self {
        Self {
            gain: 0.8,
            translation_tolerance: 0.03e-3,
            rotation_tolerance: 0.03f64.to_radians(),
            max_fine_steps: 8,
            verification: Verification::default(),
            max_verified_corrections: 0,
            search_steps: 24,
        }
    }
}

impl AlignmentOptions {
    /// Checks every setting.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(CalibError::InvalidArgument(format!("alignment: {m}")));
        if !(self.gain > 0.0 && self.gain <= 1.0) {
            return bad(format!("gain must be in (0, 1], got {}", self.gain));
        }
        for (name, v) in [
            ("translation_tolerance", self.translation_tolerance),
            ("rotation_tolerance", self.rotation_tolerance),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(format!("{name} must be finite and > 0, got {v}"));
            }
        }
        for (name, v) in [
            (
                "verification translation_noise",
                self.verification.translation_noise,
            ),
            (
                "verification rotation_noise",
                self.verification.rotation_noise,
            ),
            (
                "verification margin_sigmas",
                self.verification.margin_sigmas,
            ),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(format!("{name} must be finite and >= 0, got {v}"));
            }
        }
        if !(1..=1000).contains(&self.max_fine_steps) {
            return bad(format!(
                "max_fine_steps must be 1 to 1000 (at least one fine step), got {}",
                self.max_fine_steps
            ));
        }
        if self.max_verified_corrections > 100 || self.search_steps > 1000 {
            return bad(format!(
                "max_verified_corrections must be at most 100 and search_steps at most 1000, got {} and {}",
                self.max_verified_corrections, self.search_steps
            ));
        }
        Ok(())
    }
}

/// A pose deviation in the paper's units (Table 8).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Deviation {
    /// Roll about X, °.
    pub alpha_deg: f64,
    /// Pitch about Y, °.
    pub beta_deg: f64,
    /// Yaw about Z, °.
    pub gamma_deg: f64,
    /// Along X, mm.
    pub x_mm: f64,
    /// Along Y, mm.
    pub y_mm: f64,
    /// Along Z, mm.
    pub z_mm: f64,
    /// Total rotation angle, °.
    pub angle_deg: f64,
    /// Total translation, mm.
    pub distance_mm: f64,
}

impl Deviation {
    /// The deviation of `actual` from `desired` (in the desired pose's frame).
    pub fn between(desired: &Isometry3<f64>, actual: &Isometry3<f64>) -> Self {
        Self::of(&(desired.inverse() * actual))
    }

    /// The deviation `d` (the actual pose in the desired pose's frame).
    pub fn of(d: &Isometry3<f64>) -> Self {
        let (r, p, y) = d.rotation.euler_angles();
        let t = d.translation.vector * 1e3;
        Self {
            alpha_deg: r.to_degrees(),
            beta_deg: p.to_degrees(),
            gamma_deg: y.to_degrees(),
            x_mm: t.x,
            y_mm: t.y,
            z_mm: t.z,
            // The rotation log, not nalgebra's acos-based angle (imprecise below ~1e-8 rad).
            angle_deg: rotcal_core::math::pose_distance(&Isometry3::identity(), d)
                .1
                .to_degrees(),
            distance_mm: t.norm(),
        }
    }

    fn axes(&self) -> [f64; 6] {
        [
            self.alpha_deg,
            self.beta_deg,
            self.gamma_deg,
            self.x_mm,
            self.y_mm,
            self.z_mm,
        ]
    }

    /// Whether the deviation is within `translation` (m) and `rotation` (rad).
    pub fn within(&self, translation: f64, rotation: f64) -> bool {
        self.distance_mm <= translation * 1e3 && self.angle_deg <= rotation.to_degrees()
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AlignmentStatus {
    /// The verified final error is within the tolerances.
    Converged,
    /// The run ended at a pose whose verified error misses the tolerances (see
    /// [`AlignmentRun::estimated_error`]).
    Stopped,
    /// The run could not continue (see [`AlignmentRun::failure`]).
    Failed,
}

/// One alignment: the deviation after every step (index 0 the start, 1 the coarse step).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AlignmentRun {
    /// Station index.
    pub station: usize,
    /// Deviation per step (start, coarse, search, fine and verified-correction moves).
    pub steps: Vec<Deviation>,
    /// Whether the verified final error is within the tolerances (`status == Converged`).
    pub converged: bool,
    /// How the run ended.
    pub status: AlignmentStatus,
    /// The last touch-off measurement of the remaining error (`None` for a failed run).
    pub estimated_error: Option<Deviation>,
    /// The insertion check of the final pose (`None` for a failed run).
    pub insertion: Option<Insertion>,
    /// Times the hole was re-acquired by the search pattern.
    pub reacquisitions: usize,
    /// Touch-off verifications made.
    pub verifications: usize,
    /// Why a failed run stopped.
    pub failure: Option<String>,
}

impl AlignmentRun {
    /// The final deviation.
    pub fn last(&self) -> &Deviation {
        &self.steps[self.steps.len() - 1]
    }
}

/// The touch-off: the true TCP in the aligned frame, measured with independent noise.
fn touch_off(truth: &Isometry3<f64>, v: &Verification, noise: &mut Gaussian) -> Isometry3<f64> {
    let dt = Vector3::new(noise.sample(), noise.sample(), noise.sample()) * v.translation_noise;
    let dr = Vector3::new(noise.sample(), noise.sample(), noise.sample()) * v.rotation_noise;
    Isometry3::from_parts(
        Translation3::from(truth.translation.vector + dt),
        UnitQuaternion::from_scaled_axis(dr) * truth.rotation,
    )
}

/// The state of a run in progress.
struct Progress<'a> {
    cell: &'a AlignmentCell,
    station: usize,
    desired: Isometry3<f64>,
    q: [f64; 6],
    steps: Vec<Deviation>,
    reacquisitions: usize,
}

impl Progress<'_> {
    /// Moves to the nominal IK solution of `target` and records the step.
    fn move_to(&mut self, target: &Isometry3<f64>) -> Result<()> {
        self.q = self.cell.solve_nominal(target, &self.q)?;
        let tcp = self.cell.truth.tcp(&self.q)?;
        self.steps.push(Deviation::between(&self.desired, &tcp));
        Ok(())
    }

    fn failed(self, reason: String) -> AlignmentRun {
        AlignmentRun {
            station: self.station,
            steps: self.steps,
            converged: false,
            status: AlignmentStatus::Failed,
            estimated_error: None,
            insertion: None,
            reacquisitions: self.reacquisitions,
            verifications: 0,
            failure: Some(reason),
        }
    }
}

/// Aligns the shaft with hole `station`, starting from `start` (seeded pixel and touch-off
/// noise). Errors only for bad arguments; a run that cannot finish is `Failed`.
pub fn align(
    cell: &AlignmentCell,
    station: usize,
    start: &[f64; 6],
    options: &AlignmentOptions,
    seed: u64,
) -> Result<AlignmentRun> {
    let st = *cell.stations.get(station).ok_or_else(|| {
        CalibError::InvalidArgument(format!(
            "station {station} does not exist ({} stations)",
            cell.stations.len()
        ))
    })?;
    options.validate()?;
    cell.check_start(start)?;
    let mut noise = Gaussian::new(seed);
    let mut touch_noise = Gaussian::new(seed ^ 0x7c0f_f5ee_d000_0001);
    let desired = st.hole * cell.aligned_in_hole();
    let mut run = Progress {
        cell,
        station,
        desired,
        q: *start,
        steps: vec![Deviation::between(&desired, &cell.truth.tcp(start)?)],
        reacquisitions: 0,
    };
    // Coarse: global camera. The PnP starts from the station's nominal (CAD) pose.
    let guess = cell.global_pose_calibrated.inverse() * st.hole;
    let mut hole_world = match cell.measure(
        &cell.global_camera,
        &cell.global_pose,
        &st,
        &guess,
        &mut noise,
    ) {
        Ok(cam_hole) => cell.global_pose_calibrated * cam_hole,
        Err(_) => st.hole,
    };
    if !recovery::plausible(&hole_world, &st.hole) {
        hole_world = st.hole;
    }
    if let Err(e) = run.move_to(&(hole_world * cell.aligned_in_hole())) {
        return Ok(run.failed(format!("coarse step: {e}")));
    }
    // Fine: local camera, re-acquiring the hole when it is out of view.
    for _ in 0..options.max_fine_steps {
        let cam_hole = match cell.measure_local(&run.q, &st, &hole_world, &mut noise) {
            Ok(m) => m,
            Err(_) => {
                let found = recovery::search(
                    cell,
                    &st,
                    &hole_world,
                    &mut run.q,
                    options.search_steps,
                    &mut noise,
                    |q| Ok(Deviation::between(&desired, &cell.truth.tcp(q)?)),
                );
                match found {
                    Ok((m, moves)) => {
                        run.steps.extend(moves);
                        run.reacquisitions += 1;
                        m
                    }
                    Err((moves, e)) => {
                        run.steps.extend(moves);
                        return Ok(run.failed(format!("hole not found: {e}")));
                    }
                }
            }
        };
        // TCP ← hole as measured, then the correction TCP ← aligned TCP.
        let tcp_hole = cell.nominal.tool.inverse() * cell.hand_eye_calibrated * cam_hole;
        hole_world = cell.nominal.tcp(&run.q)? * tcp_hole;
        let correction = tcp_hole * cell.aligned_in_hole();
        let (dt, dr) = (
            correction.translation.vector.norm(),
            correction.rotation.angle(),
        );
        if dt < options.translation_tolerance && dr < options.rotation_tolerance {
            break;
        }
        let scaled = Isometry3::from_parts(
            (correction.translation.vector * options.gain).into(),
            UnitQuaternion::from_scaled_axis(correction.rotation.scaled_axis() * options.gain),
        );
        let target = cell.nominal.tcp(&run.q)? * scaled;
        if let Err(e) = run.move_to(&target) {
            return Ok(run.failed(format!("fine step: {e}")));
        }
    }
    // Verification by touch-off, with corrections from it.
    let v = options.verification;
    let (tol_t, tol_r) = (
        options.translation_tolerance - v.margin_sigmas * v.translation_noise,
        options.rotation_tolerance - v.margin_sigmas * v.rotation_noise,
    );
    let mut verifications = 0;
    let (status, estimate) = loop {
        let truth = desired.inverse() * cell.truth.tcp(&run.q)?;
        let measured = touch_off(&truth, &v, &mut touch_noise);
        verifications += 1;
        let estimate = Deviation::of(&measured);
        if estimate.within(tol_t, tol_r) {
            break (AlignmentStatus::Converged, estimate);
        }
        if verifications > options.max_verified_corrections {
            break (AlignmentStatus::Stopped, estimate);
        }
        let target = cell.nominal.tcp(&run.q)? * measured.inverse();
        if let Err(e) = run.move_to(&target) {
            return Ok(run.failed(format!("verified correction: {e}")));
        }
    };
    let tcp_in_hole = st.hole.inverse() * cell.truth.tcp(&run.q)?;
    let inserted = insertion::check(
        &tcp_in_hole,
        cell.options.shaft_diameter,
        st.diameter,
        cell.options.insertion_depth,
    );
    Ok(AlignmentRun {
        station,
        steps: run.steps,
        converged: status == AlignmentStatus::Converged,
        status,
        estimated_error: Some(estimate),
        insertion: Some(inserted),
        reacquisitions: run.reacquisitions,
        verifications,
        failure: None,
    })
}

/// Mean, maximum and standard deviation of the absolute final deviations per axis
/// (α, β, γ in °, X, Y, Z in mm) over repeated runs (Table 9), plus the means of the total
/// angle and distance, the outcome counts and the insertion rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DeviationStats {
    /// Number of runs.
    pub runs: usize,
    /// Mean of |Δ| per axis (runs that did not fail).
    pub mean: [f64; 6],
    /// Maximum of |Δ| per axis.
    pub max: [f64; 6],
    /// Standard deviation of |Δ| per axis.
    pub std: [f64; 6],
    /// Mean total rotation error, °.
    pub mean_angle_deg: f64,
    /// Mean total position error, mm.
    pub mean_distance_mm: f64,
    /// Runs whose verified error met the tolerances.
    pub converged: usize,
    /// Runs stopped with a verified error above the tolerances.
    pub stopped: usize,
    /// Runs that failed.
    pub failed: usize,
    /// Runs whose true final error is within the tolerances.
    pub within_tolerance: usize,
    /// Fraction of all runs whose shaft enters the hole.
    pub insertion_rate: f64,
    /// The individual runs.
    pub all: Vec<AlignmentRun>,
}

impl DeviationStats {
    /// The insertion success rate (fraction of all runs) at each radial clearance of
    /// `clearances_mm` (mm): the runs' final poses checked against other shaft diameters.
    pub fn insertion_rate_vs_clearance(&self, clearances_mm: &[f64]) -> Vec<f64> {
        let required: Vec<f64> = self
            .all
            .iter()
            .map(|r| {
                r.insertion
                    .map_or(f64::INFINITY, |i| i.required_clearance_mm())
            })
            .collect();
        insertion::success_rate(&required, clearances_mm)
    }
}

/// Repeats the alignment of `station` `runs` times: run `k` starts from
/// [`AlignmentCell::start_configuration`]`(seed + k)` with noise seed `seed + k`. Failed runs
/// are counted, not raised.
pub fn repeat_alignment(
    cell: &AlignmentCell,
    station: usize,
    runs: usize,
    options: &AlignmentOptions,
    seed: u64,
) -> Result<DeviationStats> {
    if runs == 0 {
        return Err(CalibError::TooFew {
            what: "repeated alignment",
            unit: "runs",
            needed: 1,
            got: 0,
        });
    }
    if runs > 1_000_000 {
        return Err(CalibError::InvalidArgument(format!(
            "repeated alignment: at most 1000000 runs, got {runs}"
        )));
    }
    let all = (0..runs as u64)
        .map(|k| {
            let start = cell.start_configuration(seed.wrapping_add(k));
            align(cell, station, &start, options, seed.wrapping_add(k))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(statistics(all, options))
}

/// The statistics of finished runs.
pub fn statistics(all: Vec<AlignmentRun>, options: &AlignmentOptions) -> DeviationStats {
    let ended: Vec<&AlignmentRun> = all
        .iter()
        .filter(|r| r.status != AlignmentStatus::Failed)
        .collect();
    let n = ended.len().max(1) as f64;
    let (mut mean, mut max, mut sq) = ([0.0; 6], [0.0f64; 6], [0.0; 6]);
    for r in &ended {
        for (i, v) in r.last().axes().iter().enumerate() {
            let a = v.abs();
            mean[i] += a / n;
            max[i] = max[i].max(a);
            sq[i] += a * a / n;
        }
    }
    let std = [0, 1, 2, 3, 4, 5].map(|i| (sq[i] - mean[i] * mean[i]).max(0.0).sqrt());
    let count = |s: AlignmentStatus| all.iter().filter(|r| r.status == s).count();
    DeviationStats {
        runs: all.len(),
        mean,
        max,
        std,
        mean_angle_deg: ended.iter().map(|r| r.last().angle_deg).sum::<f64>() / n,
        mean_distance_mm: ended.iter().map(|r| r.last().distance_mm).sum::<f64>() / n,
        converged: count(AlignmentStatus::Converged),
        stopped: count(AlignmentStatus::Stopped),
        failed: count(AlignmentStatus::Failed),
        within_tolerance: ended
            .iter()
            .filter(|r| {
                r.last()
                    .within(options.translation_tolerance, options.rotation_tolerance)
            })
            .count(),
        insertion_rate: all
            .iter()
            .filter(|r| r.insertion.is_some_and(|i| i.inserted))
            .count() as f64
            / all.len().max(1) as f64,
        all,
    }
}
