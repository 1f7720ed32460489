//! Forward dynamics by Featherstone's articulated-body algorithm, O(n) in the number of joints.
//!
//! The recursion runs in world-frame spatial coordinates (as Pinocchio's ABA does): every
//! body's inertia is moved to the world once, after which articulated inertias and bias forces
//! are summed into the parent without any 6 x 6 change of frame.

use super::friction::friction_torque;
use super::spatial::ArticulatedInertia;
use super::DynamicsData;
use crate::error::{check_vector, CoreError, Result};
use crate::model::Robot;

/// Relative size (to the data's inertia scale) below which a joint-space articulated inertia
/// counts as zero.
const SINGULAR_TOLERANCE: f64 = 1e-12;

impl Robot {
    /// Forward dynamics by the articulated-body algorithm: the joint accelerations under
    /// torques `tau` at `(q, v)`, with the friction, payload and TCP wrench set in `data`.
    /// Agrees with [`Robot::forward_dynamics`] to rounding; fails with
    /// [`CoreError::InvalidModel`] when a joint moves no mass or inertia about its axis.
    /// Does not allocate.
    pub fn aba<'d>(
        &self,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        data: &'d mut DynamicsData,
    ) -> Result<&'d [f64]> {
        self.check_q(q)?;
        check_vector("joint velocity", v, self.dof())?;
        check_vector("joint torque", tau, self.dof())?;
        self.check_dynamics_data(data)?;
        let joints = self.joints();

        // Pass 1, root to leaves: world poses, motion subspaces, velocities,
        // velocity-product accelerations, inertias and bias forces.
        for (i, (&qi, &vi_rate)) in q.iter().zip(v).enumerate().take(joints.len()) {
            let (pose, s, parent_v) = self.world_joint(i, qi, data);
            let sv = s.scaled(vi_rate);
            let vi = parent_v + sv;
            let body = data.bodies[i].in_parent(&pose);
            data.world[i] = pose;
            data.s[i] = s;
            data.v[i] = vi;
            data.c[i] = vi.cross(&sv);
            data.ia[i] = ArticulatedInertia::from_rigid(&body);
            data.pa[i] = vi.cross_force(&body.apply(&vi));
        }
        if let Some((tip, w)) = self.tip_wrench_world(data) {
            data.pa[tip] = data.pa[tip] - w;
        }

        // Pass 2, leaves to root: articulated inertias and bias forces.
        let limit = SINGULAR_TOLERANCE * data.inertia_scale;
        for (i, j) in joints.iter().enumerate().rev() {
            let s = data.s[i];
            let u = data.ia[i].apply(&s);
            let d = s.dot(&u);
            if d.is_nan() || d <= limit {
                return Err(CoreError::InvalidModel(format!(
                    "joint '{}' moves no mass or inertia about its axis (articulated inertia \
                     {d:.3e}); its acceleration is undefined",
                    j.name
                )));
            }
            let mut t = tau[i];
            if data.friction {
                t -= friction_torque(j, v[i]);
            }
            let uu = t - s.dot(&data.pa[i]);
            let d_inv = 1.0 / d;
            data.u[i] = u;
            data.d_inv[i] = d_inv;
            data.uu[i] = uu;
            if let Some(p) = j.parent {
                let ia = data.ia[i].minus_outer(&u, d_inv);
                let pa = data.pa[i] + ia.apply(&data.c[i]) + u.scaled(uu * d_inv);
                data.ia[p] += ia;
                data.pa[p] += pa;
            }
        }

        // Pass 3, root to leaves: accelerations.
        let a0 = self.root_acceleration_world(data);
        for (i, j) in joints.iter().enumerate() {
            let parent = match j.parent {
                Some(p) => data.a[p],
                None => a0,
            };
            let ai = parent + data.c[i];
            let qdd = (data.uu[i] - ai.dot(&data.u[i])) * data.d_inv[i];
            data.qdd[i] = qdd;
            data.a[i] = ai + data.s[i].scaled(qdd);
        }
        Ok(&data.qdd)
    }
}
