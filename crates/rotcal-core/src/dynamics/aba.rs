//! Forward dynamics by Featherstone's articulated-body algorithm, O(n) in the number of joints.
//!
//! The recursion runs in world-frame spatial coordinates (as Pinocchio's ABA does): every
//! body's inertia is moved to the world once, after which articulated inertias and bias forces
//! are summed into the parent without any 6 x 6 change of frame. The quantities live in the
//! padded lanes of [`super::packed`] and the first pass is shared with RNEA and CRBA
//! ([`super::world`]); on CPUs with AVX2 and FMA (detected at run time) the
//! whole algorithm runs in a copy compiled with fused multiply-adds.

use super::friction::friction_torque;
use super::layout::{Layout, OneSample};
use super::packed::{Inertia6, Spatial};
use super::rnea::overflow_check;
use super::world::{root_acceleration_world, PackedPose, Poses, WorkspaceOf};
use super::{DynamicsData, DynamicsOptions};
use crate::error::{CoreError, Result};
use crate::model::Robot;
use crate::simd::{dispatch, Lanes};

/// Relative size (to the data's inertia scale) below which a joint-space articulated inertia
/// counts as zero.
const SINGULAR_TOLERANCE: f64 = 1e-12;

impl Robot {
    /// Forward dynamics by the articulated-body algorithm: the joint accelerations under
    /// torques `tau` at `(q, v)`, with the gravity, friction, payload and TCP wrench of
    /// `options`.
    /// Agrees with [`Robot::forward_dynamics`] to rounding; fails with
    /// [`CoreError::InvalidModel`] when a joint moves no mass or inertia about its axis.
    /// Does not allocate.
    ///
    /// On CPUs with AVX2 and FMA it rounds once per multiply-add, so the last bits can differ
    /// from other CPUs. A robot with mimic joints is refused (an error naming them): use
    /// [`Robot::forward_dynamics`].
    pub fn aba<'d>(
        &self,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        options: &DynamicsOptions,
        data: &'d mut DynamicsData,
    ) -> Result<&'d [f64]> {
        self.check_forward_inputs(q, v, tau, options, data)?;
        self.aba_unchecked(Poses::At(q), v, tau, options, data)?;
        Ok(&data.qdd)
    }

    /// ABA into `data.qdd`; inputs must have been validated. Refuses mimic joints.
    pub(crate) fn aba_unchecked(
        &self,
        q: Poses<'_>,
        v: &[f64],
        tau: &[f64],
        options: &DynamicsOptions,
        data: &mut DynamicsData,
    ) -> Result<()> {
        self.refuse_mimic("ABA", "forward_dynamics (method=\"cholesky\")")?;
        dispatch!(data, |lanes| self.aba_with(lanes, q, v, tau, options, data))?;
        overflow_check("ABA", &data.qdd).map(|_| ())
    }

    /// The three passes of [`Robot::aba`]; inputs already checked.
    #[inline(always)]
    pub(crate) fn aba_with<L: Lanes>(
        &self,
        ln: L,
        q: Poses<'_>,
        v: &[f64],
        tau: &[f64],
        options: &DynamicsOptions,
        data: &mut DynamicsData,
    ) -> Result<()> {
        let joints = self.joints();
        let n = joints.len();
        let (v, mut tau) = (&v[..n], &tau[..n]);
        if let Poses::At(q) = q {
            self.world_poses(q, ln, data);
        }
        if options.friction() {
            // The torque left after friction, in `data.tau` (which ABA does not otherwise use).
            for (i, j) in joints.iter().enumerate() {
                data.tau[i] = tau[i] - friction_torque(j, v[i]);
            }
            tau = &data.tau;
        }
        let inputs = AbaInputs {
            v,
            tau,
            wrench: self.tip_wrench_one(options, data),
            options,
        };
        let ws = &mut data.world_ws;
        self.aba_packed(OneSample(ln), &data.world, inputs, ws, &mut data.qdd)
    }

    /// The ABA in the layout `P` from the world joint poses `poses`: the joint accelerations
    /// into `qdd`.
    #[inline(always)]
    pub(crate) fn aba_packed<P: Layout, F: PackedPose<P>>(
        &self,
        ln: P,
        poses: &[F],
        inputs: AbaInputs<'_, P>,
        ws: &mut WorkspaceOf<P>,
        qdd_out: &mut [P::S],
    ) -> Result<()> {
        let AbaInputs {
            v,
            tau,
            wrench,
            options,
        } = inputs;
        let joints = self.joints();
        let n = joints.len();

        // Pass 1, root to leaves: world kinematics and body inertias, then bias forces and
        // each body's own `I S`.
        self.first_pass(ln, poses, Some(v), self.payload_body(options), ws);
        for i in 0..n {
            let vi = ws.v[i];
            let body = &ws.body[i];
            ws.f[i] = vi.cross_force(ln, body.apply(ln, &vi));
            let u = body.apply(ln, &ws.s[i]);
            ws.ia[i] = Inertia6::from_body(ln, body);
            ws.u[i] = u;
            ws.d[i] = ws.s[i].dot_b(ln, u);
        }
        if let Some((tip, w)) = wrench {
            ws.f[tip] = ws.f[tip].sub(ln, w);
        }

        // Pass 2, leaves to root: articulated inertias and bias forces. A joint's `U = IA S`
        // and pivot `D = Sᵀ U` are summed into its parent's as each child is reduced
        // (`IA'_c S_p = IA_c S_p − U_c (U_c · S_p) / D_c`), so the next pivot waits on one
        // division and one multiply-add instead of on a whole 6 x 6 product and a dot product.
        let limit = SINGULAR_TOLERANCE * self.dynamics.inertia_scale;
        let a0 = root_acceleration_world(ln, options);
        let one = ln.constant(1.0);
        for (i, j) in joints.iter().enumerate().rev() {
            let (s, u, d) = (ws.s[i], ws.u[i], ws.d[i]);
            for l in 0..P::WIDTH {
                let d = P::lane(ln.first(d), l);
                if d.is_nan() || d <= limit {
                    return Err(singular_joint(&j.name, d));
                }
            }
            let d_inv = ln.div_b(one, d);
            let w = u.scale_b(ln, d_inv);
            let uu = ln.sub_s(tau[i], s.dot(ln, ws.f[i]));
            let d_inv = ln.first(d_inv);
            ws.w[i] = w;
            ws.k[i] = ln.splat(ln.mul_s(ln.sub_s(uu, ws.c[i].dot(ln, u)), d_inv));
            if let Some(p) = j.parent {
                let sp = ws.s[p];
                let ia_sp = ws.ia[i].apply(ln, &sp);
                // l = wᵀ S_p, also the coupling of this joint's q̈ to the parent's in pass 3.
                let l = w.dot_b(ln, sp);
                let usp = u.dot_b(ln, sp);
                ws.l[i] = l;
                ws.u[p] = ws.u[p].add(ln, u.nmadd_b(ln, l, ia_sp));
                ws.d[p] = ln.add_b(ws.d[p], ln.nmadd_bb(usp, l, sp.dot_b(ln, ia_sp)));
                let ia = ws.ia[i].minus_outer(ln, &u, &w);
                let bias = ws.f[i].add(ln, ia.apply(ln, &ws.c[i]));
                let pa = u.madd(ln, ln.mul_s(uu, d_inv), bias);
                ws.ia[p].add_assign(ln, &ia);
                ws.f[p] = ws.f[p].add(ln, pa);
            }
        }

        // Pass 3, root to leaves: q̈ = k − wᵀ a_parent. With `b` a joint's acceleration
        // without its own joint term (`a = b + S q̈`), `wᵀ a_parent = wᵀ b_parent + l q̈_parent`:
        // the dot product does not wait for the parent's q̈, only a multiply-add does.
        for (i, j) in joints.iter().enumerate() {
            let (w, k) = (ws.w[i], ws.k[i]);
            let (qdd, parent_a) = match j.parent {
                Some(p) => {
                    let (bp, qp) = (ws.a[p], ws.qdd[p]);
                    let qdd = ln.nmadd_bb(ws.l[i], qp, ln.sub_b(k, w.dot_b(ln, bp)));
                    (qdd, ws.s[p].madd_b(ln, qp, bp))
                }
                None => (ln.sub_b(k, w.dot_b(ln, a0)), a0),
            };
            ws.qdd[i] = qdd;
            ws.a[i] = parent_a.add(ln, ws.c[i]);
            qdd_out[i] = ln.first(qdd);
        }
        Ok(())
    }
}

/// The per-sample inputs of [`Robot::aba_packed`] besides the poses.
#[derive(Clone, Copy)]
pub(crate) struct AbaInputs<'a, P: Layout> {
    /// Joint velocities.
    pub v: &'a [P::S],
    /// Joint torques, friction already subtracted.
    pub tau: &'a [P::S],
    /// The external wrench on the tip body, world frame ([`Robot::tip_wrench_world`]).
    pub wrench: Option<(usize, Spatial<P::V>)>,
    /// Gravity and payload.
    pub options: &'a DynamicsOptions,
}

/// The error for a joint whose articulated inertia about its axis is `d` (zero or NaN).
#[cold]
fn singular_joint(name: &str, d: f64) -> CoreError {
    CoreError::InvalidModel(format!(
        "joint '{name}' moves no mass or inertia about its axis (articulated inertia {d:.3e}); \
         its acceleration is undefined"
    ))
}
