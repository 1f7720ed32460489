//! The alignment procedure and its statistics (Tables 8 and 9).
//!
//! 1. Step 0: the robot at its start configuration.
//! 2. Coarse step: the global camera measures the hole; the controller computes the aligned
//!    TCP pose in the world (with the calibrated camera extrinsics) and moves there with the
//!    nominal inverse kinematics.
//! 3. Fine steps: the local camera measures the hole relative to the TCP (through the
//!    calibrated hand–eye transform); the controller moves its nominal TCP by `gain` times
//!    the measured correction, until the measured correction is below the tolerances or the
//!    iteration cap is reached.
//!
//! The deviation of a step is the true TCP relative to the aligned pose, `ΔT = T_aligned⁻¹ ·
//! T_tcp` in the hole's frame: Δα, Δβ, Δγ are its roll, pitch, yaw (X-Y-Z fixed axes, °) and
//! ΔX, ΔY, ΔZ its translation (mm).

use nalgebra::Isometry3;
use rotcal_core::simulation::Gaussian;
use serde::{Deserialize, Serialize};

use super::cell::AlignmentCell;
use crate::error::{CalibError, Result};

/// Settings of [`align`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AlignmentOptions {
    /// Fraction of the measured correction applied per fine step (0, 1].
    pub gain: f64,
    /// Stop when the measured correction is below this translation, m ...
    pub translation_tolerance: f64,
    /// ... and this rotation, rad.
    pub rotation_tolerance: f64,
    /// Maximum number of fine steps.
    pub max_fine_steps: usize,
}

impl Default for AlignmentOptions {
    fn default() -> Self {
        Self {
            gain: 0.8,
            translation_tolerance: 0.03e-3,
            rotation_tolerance: 0.03f64.to_radians(),
            max_fine_steps: 8,
        }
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
        let d = desired.inverse() * actual;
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
            angle_deg: rotcal_core::math::pose_distance(desired, actual)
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
}

/// One alignment: the deviation after every step (index 0 the start, 1 the coarse step).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AlignmentRun {
    /// Station index.
    pub station: usize,
    /// Deviation per step.
    pub steps: Vec<Deviation>,
    /// Whether the measured correction fell below the tolerances.
    pub converged: bool,
}

impl AlignmentRun {
    /// The final deviation.
    pub fn last(&self) -> &Deviation {
        &self.steps[self.steps.len() - 1]
    }
}

/// Aligns the shaft with hole `station`, starting from `start` (seeded pixel noise).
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
    if !(options.gain > 0.0 && options.gain <= 1.0) || options.max_fine_steps == 0 {
        return Err(CalibError::InvalidArgument(format!(
            "gain must be in (0, 1] and at least one fine step allowed, got {options:?}"
        )));
    }
    let mut noise = Gaussian::new(seed);
    let desired = st.hole * cell.aligned_in_hole();
    let mut q = *start;
    let mut steps = vec![Deviation::between(&desired, &cell.truth.tcp(&q)?)];
    // Coarse: global camera. The PnP starts from the station's nominal (CAD) pose.
    let guess = cell.global_pose_calibrated.inverse() * st.hole;
    let cam_hole = cell.measure(
        &cell.global_camera,
        &cell.global_pose,
        &st,
        &guess,
        &mut noise,
    )?;
    let hole_world = cell.global_pose_calibrated * cam_hole;
    q = cell.solve_nominal(&(hole_world * cell.aligned_in_hole()), &q)?;
    steps.push(Deviation::between(&desired, &cell.truth.tcp(&q)?));
    // Fine: local camera.
    let mut converged = false;
    for _ in 0..options.max_fine_steps {
        let flange_true = cell.truth.flange(&q)?;
        let cam_true = flange_true * cell.hand_eye;
        let guess = (cell.nominal.flange(&q)? * cell.hand_eye_calibrated).inverse() * hole_world;
        let cam_hole = cell.measure(&cell.local_camera, &cam_true, &st, &guess, &mut noise)?;
        // TCP ← hole as measured, then the correction TCP ← aligned TCP.
        let tcp_hole = cell.nominal.tool.inverse() * cell.hand_eye_calibrated * cam_hole;
        let correction = tcp_hole * cell.aligned_in_hole();
        let (dt, dr) = (
            correction.translation.vector.norm(),
            correction.rotation.angle(),
        );
        if dt < options.translation_tolerance && dr < options.rotation_tolerance {
            converged = true;
            break;
        }
        let scaled = Isometry3::from_parts(
            (correction.translation.vector * options.gain).into(),
            nalgebra::UnitQuaternion::from_scaled_axis(
                correction.rotation.scaled_axis() * options.gain,
            ),
        );
        let target = cell.nominal.tcp(&q)? * scaled;
        q = cell.solve_nominal(&target, &q)?;
        steps.push(Deviation::between(&desired, &cell.truth.tcp(&q)?));
    }
    Ok(AlignmentRun {
        station,
        steps,
        converged,
    })
}

/// Mean, maximum and standard deviation of the absolute final deviations per axis
/// (α, β, γ in °, X, Y, Z in mm) over repeated runs (Table 9), plus the means of the total
/// angle and distance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DeviationStats {
    /// Number of runs.
    pub runs: usize,
    /// Mean of |Δ| per axis.
    pub mean: [f64; 6],
    /// Maximum of |Δ| per axis.
    pub max: [f64; 6],
    /// Standard deviation of |Δ| per axis.
    pub std: [f64; 6],
    /// Mean total rotation error, °.
    pub mean_angle_deg: f64,
    /// Mean total position error, mm.
    pub mean_distance_mm: f64,
    /// Runs whose measured correction met the tolerances.
    pub converged: usize,
    /// The individual runs.
    pub all: Vec<AlignmentRun>,
}

/// Repeats the alignment of `station` `runs` times: run `k` starts from
/// [`AlignmentCell::start_configuration`]`(seed + k)` with pixel-noise seed `seed + k`.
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
    let all = (0..runs as u64)
        .map(|k| {
            let start = cell.start_configuration(seed + k);
            align(cell, station, &start, options, seed + k)
        })
        .collect::<Result<Vec<_>>>()?;
    let n = runs as f64;
    let (mut mean, mut max, mut sq) = ([0.0; 6], [0.0f64; 6], [0.0; 6]);
    for r in &all {
        for (i, v) in r.last().axes().iter().enumerate() {
            let a = v.abs();
            mean[i] += a / n;
            max[i] = max[i].max(a);
            sq[i] += a * a / n;
        }
    }
    let std = [0, 1, 2, 3, 4, 5].map(|i| (sq[i] - mean[i] * mean[i]).max(0.0).sqrt());
    Ok(DeviationStats {
        runs,
        mean,
        max,
        std,
        mean_angle_deg: all.iter().map(|r| r.last().angle_deg).sum::<f64>() / n,
        mean_distance_mm: all.iter().map(|r| r.last().distance_mm).sum::<f64>() / n,
        converged: all.iter().filter(|r| r.converged).count(),
        all,
    })
}
