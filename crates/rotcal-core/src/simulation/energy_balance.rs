//! The energy balance of a closed-loop run: energy that the integration creates, beyond the
//! work of the torques and the external wrench, means that the integration has gone unstable
//! (a step too long for the plant's stiffest dynamics, e.g. strong viscous friction).

use crate::dynamics::{DynamicsData, DynamicsOptions};
use crate::error::Result;
use crate::model::Robot;

/// The share of the run's explained energy that the integration may create before
/// [`simulate`] reports the run as diverged. The explained energy is the largest, over the
/// run so far, of the kinetic energy plus the change of potential energy less the energy
/// created, plus the net work done on the arm. A stable integration keeps the created energy
/// many orders of magnitude below it (about 1e-11 of it for RK4 at 1 ms on the tests' runs;
/// semi-implicit Euler with computed torque even loses energy), while an unstable one creates
/// energy that grows exponentially against an explained energy that does not.
///
/// [`simulate`]: super::simulate
pub const MAX_CREATED_ENERGY_SHARE: f64 = 0.1;

/// The balance's energy is evaluated every this many steps (the work of the torques is summed
/// every step): an unstable integration grows exponentially, so a few steps' delay costs
/// nothing, while an energy evaluation every step would add about 12 % to an RK4 run.
pub const ENERGY_CHECK_INTERVAL: usize = 10;

/// Energy (J) below which the balance is not judged: rounding of the potential energy of a
/// heavy arm, and runs that barely move.
const ENERGY_FLOOR: f64 = 1e-6;

/// Tracks `E(t) − E(0) − W(t)` over a run, with `E` the mechanical energy of the plant and `W`
/// the work of the (held) torques and of the external wrench. Friction only removes energy,
/// so it makes the balance negative, never a false alarm.
pub(super) struct EnergyBalance {
    /// Mechanical energy at the start.
    energy0: f64,
    potential0: f64,
    /// Work done on the arm since the start.
    work_done: f64,
    steps: usize,
    /// The largest kinetic energy plus change of potential energy, less the energy created,
    /// so far.
    peak: f64,
    /// The joint torques `Jᵀ w` of the external wrench at the last state and at the new one,
    /// when the plant has a wrench.
    wrench: Option<[Vec<f64>; 2]>,
}

impl EnergyBalance {
    /// The balance at the initial state.
    pub fn new(
        plant: &Robot,
        options: &DynamicsOptions,
        data: &mut DynamicsData,
        q: &[f64],
        v: &[f64],
    ) -> Result<Self> {
        let e = plant.mechanical_energy(q, v, options, data)?;
        let wrench = options.tcp_wrench().map(|_| {
            let mut before = vec![0.0; q.len()];
            wrench_torque(plant, options, data, q, &mut before);
            [before, vec![0.0; q.len()]]
        });
        Ok(Self {
            energy0: e.total(),
            potential0: e.potential,
            work_done: 0.0,
            steps: 0,
            peak: e.kinetic,
            wrench,
        })
    }

    /// Adds one step from `q_before` to the state `(q, v)` under the held torques `tau`.
    /// Every [`ENERGY_CHECK_INTERVAL`] steps, returns the energy created so far and the
    /// explained energy, when the first exceeds [`MAX_CREATED_ENERGY_SHARE`] of the second.
    /// Does not allocate.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        plant: &Robot,
        options: &DynamicsOptions,
        data: &mut DynamicsData,
        q_before: &[f64],
        q: &[f64],
        v: &[f64],
        tau: &[f64],
    ) -> Result<Option<(f64, f64)>> {
        let dq = || q.iter().zip(q_before).map(|(a, b)| a - b);
        // The torques are held over the step, so their work is exactly τ · Δq.
        let mut work: f64 = tau.iter().zip(dq()).map(|(t, d)| t * d).sum();
        if let Some([before, after]) = &mut self.wrench {
            // Trapezoid rule over the step for the configuration-dependent wrench torque.
            wrench_torque(plant, options, data, q, after);
            work += dq()
                .zip(before.iter().zip(after.iter()))
                .map(|(d, (b, a))| 0.5 * (a + b) * d)
                .sum::<f64>();
            std::mem::swap(before, after);
        }
        self.work_done += work;
        self.steps += 1;
        if !self.steps.is_multiple_of(ENERGY_CHECK_INTERVAL) {
            return Ok(None);
        }
        let e = plant.mechanical_energy(q, v, options, data)?;
        let created = e.total() - self.energy0 - self.work_done;
        let moved = e.kinetic + (e.potential - self.potential0).abs();
        self.peak = self.peak.max(moved - created.max(0.0));
        let explained = self.peak + self.work_done.abs();
        let limit = MAX_CREATED_ENERGY_SHARE * explained + ENERGY_FLOOR;
        Ok((created > limit).then_some((created, explained)))
    }
}

/// Writes `Jᵀ w` into `out`: the joint torques with which the external wrench of `options`
/// acts on the arm at `q` (the gravity torque minus the static torque with the wrench).
fn wrench_torque(
    plant: &Robot,
    options: &DynamicsOptions,
    data: &mut DynamicsData,
    q: &[f64],
    out: &mut [f64],
) {
    out.copy_from_slice(plant.rnea_coords(q, None, None, false, options, data));
    let with_wrench = plant.rnea_coords(q, None, None, true, options, data);
    for (o, t) in out.iter_mut().zip(with_wrench) {
        *o -= t;
    }
}
