//! The Coriolis matrix `C(q, q̇)` with `C q̇` the velocity-product torques and `Ṁ − 2C`
//! skew-symmetric.
//!
//! With world-frame spatial quantities (body Jacobian columns `Sⱼ`, body velocities `vₖ`,
//! inertias `Iₖ`), `M = Σₖ Jₖᵀ Iₖ Jₖ` and the factorisation
//! `C = Σₖ Jₖᵀ (Iₖ J̇ₖ + B(Iₖ, vₖ) Jₖ)` with
//! `B(I, v) = ½ ((v×*) I + (I v)×̄* − I (v×))` (Echeverri et al., 2017) satisfies
//! `Ṁ − 2C = Σₖ (J̇ₖᵀ Iₖ Jₖ − Jₖᵀ Iₖ J̇ₖ) − Jₖᵀ (Iₖ vₖ)×̄* Jₖ`, which is skew because
//! `(f)×̄*` is. Summing `Iₖ` and `B(Iₖ, vₖ)` over subtrees gives every entry in one backward
//! pass, like the composite-rigid-body algorithm.

use nalgebra::DMatrix;

use super::{DynamicsData, DynamicsOptions};
use crate::error::{check_vector, Result};
use crate::model::Robot;

impl Robot {
    /// The Coriolis matrix `C(q, q̇)` (dof x dof, payload included): `C q̇` equals
    /// [`Robot::nonlinear_effects`] minus [`Robot::gravity_torque`], and `Ṁ − 2C` is
    /// skew-symmetric. With mimic joints it is `Gᵀ C G`. Does not allocate.
    pub fn coriolis_matrix<'d>(
        &self,
        q: &[f64],
        v: &[f64],
        options: &DynamicsOptions,
        data: &'d mut DynamicsData,
    ) -> Result<&'d DMatrix<f64>> {
        self.check_q(q)?;
        check_vector("joint velocity", v, self.dof())?;
        self.check_dynamics(options, data)?;
        self.with_tree_state(q, v, data, |q, v, data| {
            self.coriolis_tree(q, v, options, data)
        });
        Ok(self.reduce_coriolis(data))
    }

    /// The Coriolis matrix of the joint tree at joint positions `q` and velocities `v` into
    /// `data.coriolis`.
    fn coriolis_tree(
        &self,
        q: &[f64],
        v: &[f64],
        options: &DynamicsOptions,
        data: &mut DynamicsData,
    ) {
        let joints = self.joints();
        let payload = self.payload_body(options);
        for (i, (&qi, &vi_rate)) in q.iter().zip(v).enumerate().take(joints.len()) {
            let (pose, s, parent_v) = self.world_joint(i, qi, data);
            let vi = parent_v + s.scaled(vi_rate);
            let inertia = self.body(i, payload).in_parent(&pose);
            let im = inertia.matrix();
            let momentum = inertia.apply(&vi);
            data.world_b[i] = (vi.cross_force_matrix() * im + momentum.cross_bar_matrix()
                - im * vi.cross_matrix())
                * 0.5;
            data.world_i[i] = im;
            data.world_s[i] = s.to_vector();
            data.world_ds[i] = vi.cross(&s).to_vector();
            data.world[i] = pose;
            data.v[i] = vi;
        }
        data.coriolis.as_mut_slice().fill(0.0);
        for (i, j) in joints.iter().enumerate().rev() {
            let s = data.world_s[i];
            let (inertia, b) = (data.world_i[i], data.world_b[i]);
            let column = inertia * data.world_ds[i] + b * s;
            let row_i = inertia * s;
            let row_b = b.tr_mul(&s);
            data.coriolis[(i, i)] = s.dot(&column);
            let mut k = i;
            while let Some(a) = joints[k].parent {
                data.coriolis[(a, i)] = data.world_s[a].dot(&column);
                data.coriolis[(i, a)] = data.world_ds[a].dot(&row_i) + data.world_s[a].dot(&row_b);
                k = a;
            }
            if let Some(p) = j.parent {
                data.world_i[p] += inertia;
                data.world_b[p] += b;
            }
        }
    }
}
