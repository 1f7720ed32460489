//! Inverse dynamics by the recursive Newton–Euler algorithm (paper eqs. 12–20, in
//! Featherstone's spatial form), and the gravity and nonlinear-effect torques it yields.

use super::friction::add_friction;
use super::spatial::Motion;
use super::DynamicsData;
use crate::error::{check_vector, Result};
use crate::math::Plain;
use crate::model::Robot;

impl Robot {
    /// Inverse dynamics: the joint torques `τ = M(q) q̈ + C(q, q̇) q̇ + G(q)` for positions `q`,
    /// velocities `v` and accelerations `a`, plus friction and minus `Jᵀ w` for an external
    /// TCP wrench when `data` has them switched on. Does not allocate.
    ///
    /// ```
    /// let robot = rotcal_core::robots::rotcal6();
    /// let mut data = robot.dynamics_data();
    /// let q = robot.neutral();
    /// let zero = vec![0.0; robot.dof()];
    /// let tau = robot.rnea(&q, &zero, &zero, &mut data).unwrap().to_vec();
    /// let g = robot.gravity_torque(&q, &mut data).unwrap();
    /// assert!(tau.iter().zip(g).all(|(a, b)| (a - b).abs() < 1e-12));
    /// ```
    pub fn rnea<'d>(
        &self,
        q: &[f64],
        v: &[f64],
        a: &[f64],
        data: &'d mut DynamicsData,
    ) -> Result<&'d [f64]> {
        self.check_q(q)?;
        check_vector("joint velocity", v, self.dof())?;
        check_vector("joint acceleration", a, self.dof())?;
        self.check_dynamics_data(data)?;
        self.rnea_unchecked(q, Some(v), Some(a), true, data);
        Ok(&data.tau)
    }

    /// The gravity torque `G(q)` (payload included, friction and external wrench not).
    pub fn gravity_torque<'d>(&self, q: &[f64], data: &'d mut DynamicsData) -> Result<&'d [f64]> {
        self.check_q(q)?;
        self.check_dynamics_data(data)?;
        self.rnea_unchecked(q, None, None, false, data);
        Ok(&data.tau)
    }

    /// The nonlinear effects `C(q, q̇) q̇ + G(q)` (payload included, friction and external
    /// wrench not).
    pub fn nonlinear_effects<'d>(
        &self,
        q: &[f64],
        v: &[f64],
        data: &'d mut DynamicsData,
    ) -> Result<&'d [f64]> {
        self.check_q(q)?;
        check_vector("joint velocity", v, self.dof())?;
        self.check_dynamics_data(data)?;
        self.rnea_unchecked(q, Some(v), None, false, data);
        Ok(&data.tau)
    }

    /// RNEA into `data.tau`. `None` velocities or accelerations count as zero; `extras` adds
    /// friction and the external wrench. Inputs must have been validated.
    pub(crate) fn rnea_unchecked(
        &self,
        q: &[f64],
        v: Option<&[f64]>,
        a: Option<&[f64]>,
        extras: bool,
        data: &mut DynamicsData,
    ) {
        let a0 = self.root_acceleration(data);
        let joints = self.joints();
        for (i, j) in joints.iter().enumerate() {
            let sc = crate::kinematics::joint_sin_cos::<Plain>(j.kind, q[i]);
            let x = j.fast.local_frame(j.kind, q[i], sc);
            let (mut vi, mut ai) = match j.parent {
                Some(p) => (data.v[p].in_child(&x), data.a[p].in_child(&x)),
                None => (Motion::zero(), a0.in_child(&x)),
            };
            if let Some(v) = v {
                vi.add_joint(j.kind, v[i]);
                ai += vi.cross_joint(j.kind, v[i]);
            }
            if let Some(a) = a {
                ai.add_joint(j.kind, a[i]);
            }
            let body = &data.bodies[i];
            data.f[i] = body.apply(&ai) + vi.cross_force(&body.apply(&vi));
            data.v[i] = vi;
            data.a[i] = ai;
            data.sc[i] = sc;
        }
        if extras && data.tcp_wrench.is_some() {
            self.local_poses(q, data);
            if let Some((tip, w)) = self.tip_wrench(data) {
                data.f[tip] = data.f[tip] - w;
            }
        }
        for (i, j) in joints.iter().enumerate().rev() {
            data.tau[i] = data.f[i].joint_component(j.kind);
            if let Some(p) = j.parent {
                let x = j.fast.local_frame(j.kind, q[i], data.sc[i]);
                let fp = data.f[i].in_parent(&x);
                data.f[p] += fp;
            }
        }
        if extras && data.friction {
            if let Some(v) = v {
                add_friction(joints, v, &mut data.tau);
            }
        }
    }
}
