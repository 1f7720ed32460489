//! Closed-loop simulation: a controller tracks a joint trajectory on a simulated robot (paper
//! Figure 3: controller → torque → forward dynamics → integration → measured state).

use super::energy_balance::{EnergyBalance, MAX_CREATED_ENERGY_SHARE};
use super::integrators::{Integrator, Stepper, DEFAULT_STEP};
use super::noise::{Gaussian, SensorNoise};
use super::summary::TrackingSummary;
use super::trajectory::JointTrajectory;
use crate::control::{Controller, JointReference};
use crate::dynamics::{DynamicsData, DynamicsOptions};
use crate::error::{CoreError, Result};
use crate::model::Robot;

/// Settings of [`simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOptions {
    /// Integration and control period (s); default [`DEFAULT_STEP`] (1 kHz).
    pub step: f64,
    /// Integration method; default RK4. The torque is held constant over a step.
    pub integrator: Integrator,
    /// Noise on the positions and velocities the controller sees; default none.
    pub noise: Option<SensorNoise>,
    /// Extra time simulated after the trajectory's last sample (s); default 0.
    pub settle_time: f64,
}

impl Default for SimulationOptions {
    fn default() -> Self {
        Self {
            step: DEFAULT_STEP,
            integrator: Integrator::Rk4,
            noise: None,
            settle_time: 0.0,
        }
    }
}

/// The fewest integration steps a [`simulate`] call accepts: a step this coarse cannot resolve
/// the motion.
pub const MIN_SIMULATION_STEPS: usize = 10;

/// A tracking error (rad or m) beyond which [`simulate`] reports the run as diverged: half a
/// turn, far beyond any controlled motion.
pub const MAX_TRACKING_ERROR: f64 = std::f64::consts::PI;

/// A joint speed beyond this multiple of the joint's velocity limit (where it has one) makes
/// [`simulate`] report the run as diverged: no controller commands it; an unstable loop
/// reaches it long before its tracking error exceeds [`MAX_TRACKING_ERROR`].
pub const MAX_VELOCITY_FACTOR: f64 = 10.0;

/// The most integration steps one [`simulate`] call takes (its result keeps every step: 10^7
/// steps of a 6-joint arm are about 2 GB).
pub const MAX_SIMULATION_STEPS: usize = 10_000_000;

/// The largest period below `unstable` at which `controller` is stable (bisection; `0` when
/// none is found).
fn stable_bound(controller: &dyn Controller, inertia: &[f64], unstable: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, unstable);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if controller.stable_on(mid, inertia) == Some(true) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Time series of one closed-loop run, sampled once per step (row-major `samples x dof`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SimulationResult {
    /// The controller's name.
    pub controller: String,
    /// Joint names of the simulated robot.
    pub joint_names: Vec<String>,
    /// Sample times (s).
    pub time: Vec<f64>,
    /// True joint positions.
    pub q: Vec<f64>,
    /// True joint velocities.
    pub v: Vec<f64>,
    /// Commanded joint torques.
    pub tau: Vec<f64>,
    /// Tracking error `q_d − q` (true, not measured, state).
    pub error: Vec<f64>,
}

impl SimulationResult {
    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joint_names.len()
    }

    /// Number of samples.
    pub fn samples(&self) -> usize {
        self.time.len()
    }

    /// Maximum and final absolute tracking error per joint.
    pub fn summary(&self) -> TrackingSummary {
        TrackingSummary::from_errors(&self.controller, &self.joint_names, &self.error)
    }
}

/// Simulates `controller` tracking `reference` on the robot `plant`, whose true dynamics
/// settings (payload, friction, gravity, a TCP wrench) are `plant_options`.
///
/// The run starts at rest on the reference's first sample and lasts until its last sample
/// plus [`SimulationOptions::settle_time`]. Each step the controller sees the (noisy) state
/// and sets a torque that is held while the plant is integrated by forward dynamics
/// ([`Robot::aba`]; [`Robot::forward_dynamics`] on the reduced coordinates of a robot with
/// mimic joints, which ABA refuses). Fails with [`CoreError::SimulationDiverged`] (and the time) when the
/// state stops being finite or the dynamics fail, instead of returning NaN, and when the
/// loop is evidently unstable: a tracking error beyond [`MAX_TRACKING_ERROR`], a joint
/// speed beyond [`MAX_VELOCITY_FACTOR`] times its velocity limit, or energy created by the
/// integration beyond the work of the torques and the external wrench (more than
/// [`MAX_CREATED_ENERGY_SHARE`] of the energy they explain). A step at which the
/// controller's gains are unstable ([`Controller::stable_on`]: computed torque from its gains,
/// PID from its gains over the plant's joint inertias at the start) is refused before the run. Allocates the
/// result and one set of work buffers.
pub fn simulate(
    plant: &Robot,
    plant_options: &DynamicsOptions,
    controller: &mut dyn Controller,
    reference: &JointTrajectory,
    options: &SimulationOptions,
) -> Result<SimulationResult> {
    let n = plant.dof();
    for (what, got) in [
        ("controller joints", controller.dof()),
        ("trajectory joints", reference.dof()),
    ] {
        if got != n {
            return Err(CoreError::WrongLength {
                what,
                expected: n,
                got,
            });
        }
    }
    if !(options.settle_time.is_finite() && options.settle_time >= 0.0) {
        return Err(CoreError::InvalidArgument(format!(
            "settle time must be finite and >= 0, got {}",
            options.settle_time
        )));
    }
    if let Some(noise) = &options.noise {
        noise.validate()?;
    }
    let mut plant_data = DynamicsData::new(plant);
    let h = options.step;
    let mut stepper = Stepper::new(options.integrator, n, h)?;
    let t0 = reference.start_time();
    let duration = reference.end_time() - t0 + options.settle_time;
    let steps = duration / h;
    if !(steps.is_finite() && steps <= MAX_SIMULATION_STEPS as f64) {
        return Err(CoreError::InvalidArgument(format!(
            "a {duration} s simulation at step {h} s takes {steps:.3e} steps, over the limit of \
             {MAX_SIMULATION_STEPS}: use a larger step or a shorter trajectory / settle time"
        )));
    }
    let steps = steps.round() as usize;
    if steps < MIN_SIMULATION_STEPS {
        return Err(CoreError::InvalidArgument(format!(
            "a step of {h} s leaves only {steps} steps for the {duration} s simulation: use at \
             least {MIN_SIMULATION_STEPS} steps"
        )));
    }
    // The joint inertias at the start, for controllers whose stability depends on them.
    let (mut q, mut v) = (vec![0.0; n], vec![0.0; n]);
    let (mut qd, mut vd, mut ad) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    reference.sample(t0, &mut q, &mut vd, &mut ad);
    let mass = plant.mass_matrix(&q, plant_options, &mut plant_data)?;
    let inertia: Vec<f64> = (0..n).map(|i| mass[(i, i)]).collect();
    if controller.stable_on(h, &inertia) == Some(false) {
        // Refused before the run: it would diverge from the first steps.
        return Err(CoreError::SimulationDiverged {
            time: t0,
            reason: format!(
                "the step of {h} s is above the stable bound of the {} controller's gains \
                 (about {:.3e} s): the closed loop is unstable at this step; use a smaller step",
                controller.name(),
                stable_bound(controller, &inertia, h)
            ),
        });
    }
    stepper.set_time(t0);
    let mut balance = EnergyBalance::new(plant, plant_options, &mut plant_data, &q, &v)?;
    let mut q_before = vec![0.0; n];

    let mut gauss = options.noise.map(|s| (s, Gaussian::new(s.seed)));
    let (mut qm, mut vm, mut tau) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut out = SimulationResult {
        controller: controller.name().to_string(),
        joint_names: plant.joint_names().into_iter().map(str::to_owned).collect(),
        time: Vec::with_capacity(steps + 1),
        q: Vec::with_capacity((steps + 1) * n),
        v: Vec::with_capacity((steps + 1) * n),
        tau: Vec::with_capacity((steps + 1) * n),
        error: Vec::with_capacity((steps + 1) * n),
    };
    let speed_limits: Vec<f64> = plant.velocity_limits();
    controller.reset();
    for k in 0..=steps {
        let t = t0 + k as f64 * h;
        let diverged = |e: CoreError| CoreError::SimulationDiverged {
            time: t,
            reason: e.to_string(),
        };
        reference.sample(t, &mut qd, &mut vd, &mut ad);
        qm.copy_from_slice(&q);
        vm.copy_from_slice(&v);
        if let Some((noise, g)) = &mut gauss {
            for i in 0..n {
                qm[i] += noise.q_std * g.sample();
                vm[i] += noise.v_std * g.sample();
            }
        }
        let r = JointReference {
            q: &qd,
            v: &vd,
            a: &ad,
        };
        controller
            .torque(&qm, &vm, &r, h, &mut tau)
            .map_err(diverged)?;
        out.time.push(t);
        out.q.extend_from_slice(&q);
        out.v.extend_from_slice(&v);
        out.tau.extend_from_slice(&tau);
        out.error.extend(qd.iter().zip(&q).map(|(d, x)| d - x));
        if let Some(j) = qd
            .iter()
            .zip(&q)
            .position(|(d, x)| (d - x).abs() > MAX_TRACKING_ERROR)
        {
            return Err(CoreError::SimulationDiverged {
                time: t,
                reason: format!(
                    "joint {} is {:.3} rad from its reference (more than {MAX_TRACKING_ERROR:.4} rad): \
                     the closed loop is unstable (step too large for the gains?)",
                    j + 1,
                    (qd[j] - q[j]).abs()
                ),
            });
        }
        if let Some(j) = (0..n).find(|&j| v[j].abs() > MAX_VELOCITY_FACTOR * speed_limits[j]) {
            return Err(CoreError::SimulationDiverged {
                time: t,
                reason: format!(
                    "joint {} moves at {:.3} /s, more than {MAX_VELOCITY_FACTOR} times its \
                     velocity limit of {}: the closed loop is unstable (step too large for \
                     the gains?)",
                    j + 1,
                    v[j].abs(),
                    speed_limits[j]
                ),
            });
        }
        if k == steps {
            break;
        }
        q_before.copy_from_slice(&q);
        stepper
            .step(&mut q, &mut v, |q, v, acc| {
                let qdd = if plant.coupling().is_some() {
                    plant.forward_dynamics(q, v, &tau, plant_options, &mut plant_data)?
                } else {
                    plant.aba(q, v, &tau, plant_options, &mut plant_data)?
                };
                acc.copy_from_slice(qdd);
                Ok(())
            })
            .map_err(|e| match e {
                CoreError::SimulationDiverged { .. } => e,
                other => diverged(other),
            })?;
        let created = balance
            .step(
                plant,
                plant_options,
                &mut plant_data,
                &q_before,
                &q,
                &v,
                &tau,
            )
            .map_err(diverged)?;
        if let Some((created, explained)) = created {
            return Err(CoreError::SimulationDiverged {
                time: t + h,
                reason: format!(
                    "the integration created {created:.3e} J beyond the work of the torques, \
                     more than {MAX_CREATED_ENERGY_SHARE} of the {explained:.3e} J that the \
                     work and the motion explain: the step of {h} s is too long for the \
                     plant's dynamics (stiff friction?); use a smaller step"
                ),
            });
        }
    }
    Ok(out)
}
