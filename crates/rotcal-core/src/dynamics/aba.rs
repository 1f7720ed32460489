//! Forward dynamics by Featherstone's articulated-body algorithm, O(n) in the number of joints.

use super::friction::friction_torque;
use super::spatial::{ArticulatedInertia, Motion};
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
        self.local_poses(q, data);
        let joints = self.joints();

        // Pass 1, root to leaves: velocities, velocity-product accelerations, bias forces.
        for (i, j) in joints.iter().enumerate() {
            let s = Motion::joint(j.kind, v[i]);
            let vi = match j.parent {
                Some(p) => data.v[p].in_child(&data.x[i]) + s,
                None => s,
            };
            let body = &data.bodies[i];
            data.v[i] = vi;
            data.c[i] = vi.cross(&s);
            data.ia[i] = ArticulatedInertia::from_rigid(body);
            data.pa[i] = vi.cross_force(&body.apply(&vi));
        }
        if let Some((tip, w)) = self.tip_wrench(data) {
            data.pa[tip] = data.pa[tip] - w;
        }

        // Pass 2, leaves to root: articulated inertias and bias forces.
        let limit = SINGULAR_TOLERANCE * data.inertia_scale;
        for (i, j) in joints.iter().enumerate().rev() {
            let u = data.ia[i].apply(&Motion::joint(j.kind, 1.0));
            let d = u.joint_component(j.kind);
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
            let uu = t - data.pa[i].joint_component(j.kind);
            let d_inv = 1.0 / d;
            data.u[i] = u;
            data.d_inv[i] = d_inv;
            data.uu[i] = uu;
            if let Some(p) = j.parent {
                let ia = data.ia[i].minus_outer(&u, d_inv);
                let pa = data.pa[i] + ia.apply(&data.c[i]) + u.scaled(uu * d_inv);
                let x = &data.x[i];
                let ia_p = ia.in_parent(x);
                let pa_p = pa.in_parent(x);
                data.ia[p] += ia_p;
                data.pa[p] += pa_p;
            }
        }

        // Pass 3, root to leaves: accelerations.
        let a0 = self.root_acceleration(data);
        for (i, j) in joints.iter().enumerate() {
            let parent = match j.parent {
                Some(p) => data.a[p],
                None => a0,
            };
            let ai = parent.in_child(&data.x[i]) + data.c[i];
            let qdd = (data.uu[i] - ai.dot(&data.u[i])) * data.d_inv[i];
            data.qdd[i] = qdd;
            data.a[i] = ai + Motion::joint(j.kind, qdd);
        }
        Ok(&data.qdd)
    }
}
