//! Inverse dynamics by the recursive Newton–Euler algorithm (paper eqs. 12–20, in
//! Featherstone's spatial form), and the gravity and nonlinear-effect torques it yields.

use super::friction::add_friction;
use super::layout::{Layout, OneSample};
use super::packed::Spatial;
use super::world::{root_acceleration_world, PackedPose, Poses, WorkspaceOf};
use super::{DynamicsData, DynamicsOptions};
use crate::error::{check_vector, CoreError, Result};
use crate::model::Robot;
use crate::simd::{dispatch, Lanes};

impl Robot {
    /// Inverse dynamics: the joint torques `τ = M(q) q̈ + C(q, q̇) q̇ + G(q)` for positions `q`,
    /// velocities `v` and accelerations `a`, plus friction and minus `Jᵀ w` for an external
    /// TCP wrench when `options` has them switched on. Does not allocate.
    ///
    /// ```
    /// let robot = rotcal_core::robots::rotcal6();
    /// let mut data = robot.dynamics_data();
    /// let options = rotcal_core::DynamicsOptions::default();
    /// let q = robot.neutral();
    /// let zero = vec![0.0; robot.dof()];
    /// let tau = robot.rnea(&q, &zero, &zero, &options, &mut data).unwrap().to_vec();
    /// let g = robot.gravity_torque(&q, &options, &mut data).unwrap();
    /// assert!(tau.iter().zip(g).all(|(a, b)| (a - b).abs() < 1e-12));
    /// ```
    pub fn rnea<'d>(
        &self,
        q: &[f64],
        v: &[f64],
        a: &[f64],
        options: &DynamicsOptions,
        data: &'d mut DynamicsData,
    ) -> Result<&'d [f64]> {
        self.check_q(q)?;
        check_vector("joint velocity", v, self.dof())?;
        check_vector("joint acceleration", a, self.dof())?;
        self.check_dynamics(options, data)?;
        overflow_check(
            "RNEA",
            self.rnea_coords(q, Some(v), Some(a), true, options, data),
        )
    }

    /// The gravity torque `G(q)` (payload included, friction and external wrench not).
    pub fn gravity_torque<'d>(
        &self,
        q: &[f64],
        options: &DynamicsOptions,
        data: &'d mut DynamicsData,
    ) -> Result<&'d [f64]> {
        self.check_q(q)?;
        self.check_dynamics(options, data)?;
        Ok(self.rnea_coords(q, None, None, false, options, data))
    }

    /// The nonlinear effects `C(q, q̇) q̇ + G(q)` (payload included, friction and external
    /// wrench not).
    pub fn nonlinear_effects<'d>(
        &self,
        q: &[f64],
        v: &[f64],
        options: &DynamicsOptions,
        data: &'d mut DynamicsData,
    ) -> Result<&'d [f64]> {
        self.check_q(q)?;
        check_vector("joint velocity", v, self.dof())?;
        self.check_dynamics(options, data)?;
        overflow_check(
            "nonlinear effects",
            self.rnea_coords(q, Some(v), None, false, options, data),
        )
    }

    /// RNEA into `data.tau`, on the joints of the tree (see [`Robot::rnea_coords`] for
    /// coordinates). `None` velocities or accelerations count as zero; `extras` adds friction
    /// and the external wrench. Inputs must have been validated.
    ///
    /// World-frame, in the padded lanes of [`super::packed`] with the first pass shared with
    /// [`Robot::aba`]; on CPUs with AVX2 and FMA (detected at run time) it runs in a copy
    /// compiled with fused multiply-adds, so the last bits can differ from other CPUs.
    pub(crate) fn rnea_unchecked(
        &self,
        q: Poses<'_>,
        v: Option<&[f64]>,
        a: Option<&[f64]>,
        extras: bool,
        options: &DynamicsOptions,
        data: &mut DynamicsData,
    ) {
        dispatch!(data, |lanes| self
            .rnea_with(lanes, q, v, a, extras, options, data));
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn rnea_with<L: Lanes>(
        &self,
        ln: L,
        q: Poses<'_>,
        v: Option<&[f64]>,
        a: Option<&[f64]>,
        extras: bool,
        options: &DynamicsOptions,
        data: &mut DynamicsData,
    ) {
        if let Poses::At(q) = q {
            self.world_poses(q, ln, data);
        }
        let wrench = if extras {
            self.tip_wrench_one(options, data)
        } else {
            None
        };
        let forces = RneaInputs {
            v,
            a,
            wrench,
            options,
        };
        let ws = &mut data.world_ws;
        self.rnea_packed(OneSample(ln), &data.world, forces, ws, &mut data.tau);
        if extras && options.friction() {
            if let Some(v) = v {
                add_friction(self.joints(), v, &mut data.tau);
            }
        }
    }

    /// The RNEA in the layout `P` from the world joint poses `poses`: the torques into `tau`
    /// (without friction).
    #[inline(always)]
    pub(crate) fn rnea_packed<P: Layout, F: PackedPose<P>>(
        &self,
        ln: P,
        poses: &[F],
        inputs: RneaInputs<'_, P>,
        ws: &mut WorkspaceOf<P>,
        tau: &mut [P::S],
    ) {
        let RneaInputs {
            v,
            a,
            wrench,
            options,
        } = inputs;
        self.first_pass(ln, poses, v, self.payload_body(options), ws);
        let joints = self.joints();
        let a0 = root_acceleration_world(ln, options);
        // Accelerations and body forces, root to leaves.
        for (i, j) in joints.iter().enumerate() {
            let parent = match j.parent {
                Some(p) => ws.a[p],
                None => a0,
            };
            let mut ai = parent.add(ln, ws.c[i]);
            if let Some(a) = a {
                ai = ws.s[i].madd(ln, a[i], ai);
            }
            ws.a[i] = ai;
            let inertia = &ws.body[i];
            let mut f = inertia.apply(ln, &ai);
            if v.is_some() {
                let vi = ws.v[i];
                f = f.add(ln, vi.cross_force(ln, inertia.apply(ln, &vi)));
            }
            ws.f[i] = f;
        }
        if let Some((tip, w)) = wrench {
            ws.f[tip] = ws.f[tip].sub(ln, w);
        }
        // Joint torques and subtree forces, leaves to root.
        for (i, j) in joints.iter().enumerate().rev() {
            tau[i] = ws.s[i].dot(ln, ws.f[i]);
            if let Some(p) = j.parent {
                ws.f[p] = ws.f[p].add(ln, ws.f[i]);
            }
        }
    }
}

/// The per-sample inputs of [`Robot::rnea_packed`] besides the poses.
#[derive(Clone, Copy)]
pub(crate) struct RneaInputs<'a, P: Layout> {
    /// Joint velocities (`None`: at rest).
    pub v: Option<&'a [P::S]>,
    /// Joint accelerations (`None`: zero).
    pub a: Option<&'a [P::S]>,
    /// The external wrench on the tip body, world frame ([`Robot::tip_wrench_world`]).
    pub wrench: Option<(usize, Spatial<P::V>)>,
    /// Gravity and payload.
    pub options: &'a DynamicsOptions,
}

/// `result` (torques or accelerations) if every entry is finite; finite inputs so large that
/// the products overflow (joint velocities of 1e200 rad/s) are an error instead of a vector of
/// NaN.
pub(crate) fn overflow_check<'d>(what: &str, result: &'d [f64]) -> Result<&'d [f64]> {
    // Without short-circuiting, so that long results (batches) are checked in vector lanes.
    if result.iter().fold(true, |finite, t| finite & t.is_finite()) {
        return Ok(result);
    }
    Err(CoreError::InvalidArgument(format!(
        "{what}: the result overflowed (not finite); joint velocities, accelerations or \
         torques are too large to compute with"
    )))
}
