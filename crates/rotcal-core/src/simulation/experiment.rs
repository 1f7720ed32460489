//! The paper's tracking experiment (§4.2, Figures 9–12, Table 7): computed-torque control
//! against PID on rotcal6 along a multi-waypoint joint trajectory, both controllers working
//! from a *mismatched* model (link masses and inertias ±10 %, a wrong payload) and noisy
//! sensors, so that the comparison is honest.

use nalgebra::Vector3;

use super::{
    simulate, JointTrajectory, SensorNoise, SimulationOptions, SimulationResult, TrackingComparison,
};
use crate::control::{ComputedTorque, Pid};
use crate::error::{CoreError, Result};
use crate::model::dh::DhTable;
use crate::{Inertia, Robot};

/// Settings of [`TrackingExperiment::run`]. The defaults are the setup reported by
/// `rotcal reproduce`.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackingExperiment {
    /// Waypoint times (s), increasing.
    pub times: Vec<f64>,
    /// Waypoints, one joint vector of rotcal6 per time.
    pub waypoints: Vec<[f64; 6]>,
    /// The payload the real arm carries (in the TCP frame).
    pub true_payload: Inertia,
    /// The payload the controllers believe in.
    pub believed_payload: Inertia,
    /// Relative error of every link's mass and inertia in the controllers' model, applied
    /// +/- alternately from joint 1.
    pub model_mass_error: f64,
    /// Closed-loop bandwidth ω (rad/s): both controllers get a triple pole at −ω.
    pub bandwidth: f64,
    /// Sensor noise on q (rad) and q̇ (rad/s), one standard deviation.
    pub noise_q: f64,
    /// Velocity noise (rad/s).
    pub noise_v: f64,
    /// Time simulated after the last waypoint (s).
    pub settle_time: f64,
    /// Seed of the sensor noise.
    pub seed: u64,
}

impl Default for TrackingExperiment {
    fn default() -> Self {
        Self {
            times: vec![0.0, 1.0, 2.0, 3.0, 4.0],
            waypoints: vec![
                [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                [0.5, -0.4, 0.3, 0.8, -0.5, 1.0],
                [0.9, 0.2, -0.4, -0.6, 0.7, -0.5],
                [0.2, 0.5, 0.2, 0.4, -0.3, 0.8],
                [-0.4, 0.1, -0.2, 0.0, 0.4, 0.0],
            ],
            // A 3 kg tool, centre of mass 7 cm out on the flange axis.
            true_payload: Inertia {
                mass: 3.0,
                com: Vector3::new(0.0, 0.0, 0.07),
                inertia_com: nalgebra::Matrix3::from_diagonal(&Vector3::new(0.004, 0.004, 0.003)),
            },
            // Believed: 2.4 kg, 5 cm out, a wrong inertia.
            believed_payload: Inertia {
                mass: 2.4,
                com: Vector3::new(0.0, 0.0, 0.05),
                inertia_com: nalgebra::Matrix3::from_diagonal(&Vector3::new(0.003, 0.003, 0.002)),
            },
            model_mass_error: 0.1,
            bandwidth: 20.0,
            noise_q: 1e-4,
            noise_v: 1e-3,
            settle_time: 0.5,
            seed: 42,
        }
    }
}

/// What [`TrackingExperiment::run`] returns: both runs and the Table-7 comparison.
#[derive(Debug, Clone)]
pub struct TrackingExperimentResult {
    /// The computed-torque run.
    pub ctc: SimulationResult,
    /// The PID run.
    pub pid: SimulationResult,
    /// CTC (candidate) against PID (baseline), joint by joint.
    pub comparison: TrackingComparison,
    /// The desired trajectory both tracked.
    pub trajectory: JointTrajectory,
}

impl TrackingExperiment {
    /// The controllers' model: `table`'s link masses and inertias scaled by `1 ± error`.
    pub fn mismatched_model(table: &DhTable, error: f64) -> Result<Robot> {
        if !(error.is_finite() && (0.0..1.0).contains(&error)) {
            return Err(CoreError::InvalidArgument(format!(
                "model mass error must be in [0, 1) (a fraction of each mass), got {error}"
            )));
        }
        let mut table = table.clone();
        for (k, row) in table.rows.iter_mut().enumerate() {
            let s = if k % 2 == 0 { 1.0 + error } else { 1.0 - error };
            if let Some(i) = &mut row.inertia {
                i.mass *= s;
                i.inertia_com *= s;
            }
        }
        table.to_robot()
    }

    /// The two controllers of [`TrackingExperiment::run`] for the controllers' `model` of any
    /// number of joints, which believes in [`TrackingExperiment::believed_payload`].
    ///
    /// Gains: CTC uses `Kp = 3ω², Kd = 3ω, Ki = ω³` on the commanded acceleration (the PID
    /// outer loop of the paper's Figure 3); PID uses the same gains scaled by the model's
    /// mass-matrix diagonal at `start`, so both have the same nominal closed-loop poles
    /// (a triple pole at −ω, ω = [`TrackingExperiment::bandwidth`]). Torques are limited to
    /// the model's joint efforts.
    pub fn controllers(&self, model: &Robot, start: &[f64]) -> Result<(ComputedTorque, Pid)> {
        let n = model.dof();
        let w = self.bandwidth;
        let (kp, kd, ki) = (3.0 * w * w, 3.0 * w, w.powi(3));
        let limits: Vec<f64> = model.effort_limits();
        let mut ctc = ComputedTorque::new(model.clone(), vec![kp; n], vec![kd; n], limits.clone())?
            .with_integral_gain(vec![ki; n])?;
        ctc.options_mut().set_payload(Some(self.believed_payload))?;
        let mut data = model.dynamics_data();
        let m = model.mass_matrix(start, ctc.options_mut(), &mut data)?;
        let diag: Vec<f64> = (0..n).map(|i| m[(i, i)]).collect();
        let scaled = |g: f64| diag.iter().map(|d| d * g).collect::<Vec<f64>>();
        let pid = Pid::new(scaled(kp), scaled(ki), scaled(kd), limits)?;
        Ok((ctc, pid))
    }

    /// Runs CTC and PID on rotcal6 with the same noise and returns both runs; the controllers
    /// are those of [`TrackingExperiment::controllers`].
    pub fn run(&self) -> Result<TrackingExperimentResult> {
        let table = crate::robots::rotcal6_table();
        let robot = table.to_robot()?;
        let mut plant = crate::DynamicsOptions::default();
        plant.set_payload(Some(self.true_payload))?;
        let model = Self::mismatched_model(&table, self.model_mass_error)?;
        let flat: Vec<f64> = self.waypoints.iter().flatten().copied().collect();
        let trajectory = JointTrajectory::from_samples(&self.times, &flat, 6)?;
        let start = self.waypoints.first().copied().unwrap_or([0.0; 6]);
        let (mut ctc, mut pid) = self.controllers(&model, &start)?;

        let options = SimulationOptions {
            noise: Some(SensorNoise {
                q_std: self.noise_q,
                v_std: self.noise_v,
                seed: self.seed,
            }),
            settle_time: self.settle_time,
            ..SimulationOptions::default()
        };
        let ctc_run = simulate(&robot, &plant, &mut ctc, &trajectory, &options)?;
        let pid_run = simulate(&robot, &plant, &mut pid, &trajectory, &options)?;
        let comparison = TrackingComparison {
            candidate: ctc_run.summary(),
            baseline: pid_run.summary(),
        };
        Ok(TrackingExperimentResult {
            ctc: ctc_run,
            pid: pid_run,
            comparison,
            trajectory,
        })
    }
}
