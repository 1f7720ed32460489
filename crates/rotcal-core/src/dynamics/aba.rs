//! Forward dynamics by Featherstone's articulated-body algorithm, O(n) in the number of joints.
//!
//! The recursion runs in world-frame spatial coordinates (as Pinocchio's ABA does): every
//! body's inertia is moved to the world once, after which articulated inertias and bias forces
//! are summed into the parent without any 6 x 6 change of frame. The quantities live in the
//! padded lanes of [`super::packed`] and the first pass is shared with RNEA and CRBA
//! ([`super::world`]); on CPUs with AVX2 and FMA (detected at run time) the
//! whole algorithm runs in a copy compiled with fused multiply-adds.

use super::friction::friction_torque;
use super::rnea::overflow_check;
use super::world::{root_acceleration_world, Poses};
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
        let (v, tau) = (&v[..n], &tau[..n]);

        // Pass 1, root to leaves: world kinematics and body inertias, then bias forces and
        // each body's own `I S`.
        self.world_first_pass(ln, q, Some(v), self.payload_body(options), data);
        let ws = &mut data.world_ws;
        for i in 0..n {
            let vi = ws.v[i];
            ws.f[i] = vi.cross_force(ln, ws.ia[i].apply(ln, &vi));
            let u = ws.ia[i].apply(ln, &ws.s[i]);
            ws.u[i] = u;
            ws.d[i] = ws.s[i].dot_splat(ln, u);
        }
        self.subtract_tip_wrench(ln, options, data);

        // Pass 2, leaves to root: articulated inertias and bias forces. A joint's `U = IA S`
        // and pivot `D = Sᵀ U` are summed into its parent's as each child is reduced
        // (`IA'_c S_p = IA_c S_p − U_c (U_c · S_p) / D_c`), so the next pivot waits on one
        // division and one multiply-add instead of on a whole 6 x 6 product and a dot product.
        let limit = SINGULAR_TOLERANCE * self.dynamics.inertia_scale;
        let a0 = root_acceleration_world(options);
        let ws = &mut data.world_ws;
        let one = ln.splat(1.0);
        for (i, j) in joints.iter().enumerate().rev() {
            let (s, u, d) = (ws.s[i], ws.u[i], ws.d[i]);
            if d.0[0].is_nan() || d.0[0] <= limit {
                return Err(singular_joint(&j.name, d.0[0]));
            }
            let d_inv = ln.div(one, d);
            let w = u.scale_lanes(ln, d_inv);
            let mut t = tau[i];
            if options.friction() {
                t -= friction_torque(j, v[i]);
            }
            let uu = t - s.dot(ln, ws.f[i]);
            ws.w[i] = w;
            ws.k[i] = ln.splat((uu - ws.c[i].dot(ln, u)) * d_inv.0[0]);
            if let Some(p) = j.parent {
                let sp = ws.s[p];
                let ia_sp = ws.ia[i].apply(ln, &sp);
                // l = wᵀ S_p, also the coupling of this joint's q̈ to the parent's in pass 3.
                let l = w.dot_splat(ln, sp);
                let usp = u.dot_splat(ln, sp);
                ws.l[i] = l;
                ws.u[p] = ws.u[p].add(ln, u.nmadd_lanes(ln, l, ia_sp));
                ws.d[p] = ln.add(ws.d[p], ln.nmadd(usp, l, sp.dot_splat(ln, ia_sp)));
                let ia = ws.ia[i].minus_outer(ln, &u, &w);
                let pa = u.madd(ln, uu * d_inv.0[0], ws.f[i].add(ln, ia.apply(ln, &ws.c[i])));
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
                    let qdd = ln.nmadd(ws.l[i], qp, ln.sub(k, w.dot_splat(ln, bp)));
                    (qdd, ws.s[p].madd_lanes(ln, qp, bp))
                }
                None => (ln.sub(k, w.dot_splat(ln, a0)), a0),
            };
            ws.qdd[i] = qdd;
            ws.a[i] = parent_a.add(ln, ws.c[i]);
            data.qdd[i] = qdd.0[0];
        }
        Ok(())
    }
}

/// The error for a joint whose articulated inertia about its axis is `d` (zero or NaN).
#[cold]
fn singular_joint(name: &str, d: f64) -> CoreError {
    CoreError::InvalidModel(format!(
        "joint '{name}' moves no mass or inertia about its axis (articulated inertia {d:.3e}); \
         its acceleration is undefined"
    ))
}
