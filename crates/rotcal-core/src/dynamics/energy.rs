//! Kinetic and gravitational potential energy of the joint tree (Pinocchio's
//! `computeKineticEnergy` and `computePotentialEnergy`), from the first pass that RNEA, CRBA and
//! ABA share.

use super::layout::OneSample;
use super::world::{Poses, WorldWorkspace};
use super::{DynamicsData, DynamicsOptions};
use crate::error::{check_vector, CoreError, Result};
use crate::model::Robot;
use crate::simd::{dispatch, Lanes};

/// The mechanical energy of a robot state, in joules.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MechanicalEnergy {
    /// `½ q̇ᵀ M(q) q̇`.
    pub kinetic: f64,
    /// `−Σ mᵢ g · cᵢ` over the bodies (world frame, zero at the world origin).
    pub potential: f64,
}

impl MechanicalEnergy {
    /// Kinetic plus potential energy.
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential
    }
}

impl Robot {
    /// The kinetic energy `½ q̇ᵀ M(q) q̇` and the gravitational potential energy `−Σ mᵢ g·cᵢ` at
    /// positions `q` and velocities `v`, payload included (the gravity and payload of
    /// `options`). Does not allocate.
    ///
    /// ```
    /// let robot = rotcal_core::robots::rotcal6();
    /// let mut data = robot.dynamics_data();
    /// let options = rotcal_core::DynamicsOptions::default();
    /// let q = robot.neutral();
    /// let v = vec![0.3; robot.dof()];
    /// let e = robot.mechanical_energy(&q, &v, &options, &mut data).unwrap();
    /// let m = robot.mass_matrix(&q, &options, &mut data).unwrap().clone();
    /// let vv = nalgebra::DVector::from_vec(v);
    /// assert!((e.kinetic - 0.5 * vv.dot(&(m * &vv))).abs() < 1e-9);
    /// ```
    pub fn mechanical_energy(
        &self,
        q: &[f64],
        v: &[f64],
        options: &DynamicsOptions,
        data: &mut DynamicsData,
    ) -> Result<MechanicalEnergy> {
        self.check_q(q)?;
        check_vector("joint velocity", v, self.dof())?;
        self.check_dynamics(options, data)?;
        let energy = self.with_tree_state(q, v, data, |q, v, data| {
            dispatch!(data, |lanes| self.energy_with(lanes, q, v, options, data))
        });
        if energy.kinetic.is_finite() && energy.potential.is_finite() {
            Ok(energy)
        } else {
            Err(CoreError::InvalidArgument(
                "mechanical energy: not finite; joint velocities are too large to compute with"
                    .into(),
            ))
        }
    }

    #[inline(always)]
    fn energy_with<L: Lanes>(
        &self,
        ln: L,
        q: &[f64],
        v: &[f64],
        options: &DynamicsOptions,
        data: &mut DynamicsData,
    ) -> MechanicalEnergy {
        let payload = self.payload_body(options);
        self.world_first_pass(ln, Poses::At(q), Some(v), payload, data);
        let WorldWorkspace {
            v: twists, body, ..
        } = &data.world_ws;
        let kinetic = 0.5
            * twists
                .iter()
                .zip(body)
                .map(|(t, i)| t.dot(OneSample(ln), i.apply(OneSample(ln), t)))
                .sum::<f64>();
        let g = options.gravity();
        let potential = -(0..self.joints().len())
            .map(|i| {
                let body = self.body(i, payload);
                let pose = &data.world[i];
                // The first moment m c in world axes about the world origin.
                let h = pose.translation.vector * body.mass + pose.rotation * body.h;
                g.dot(&h)
            })
            .sum::<f64>();
        MechanicalEnergy { kinetic, potential }
    }
}
