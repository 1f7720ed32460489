//! The joint-space mass matrix by the composite-rigid-body algorithm.

use nalgebra::DMatrix;

use super::packed::{Lanes, Portable};
use super::{DynamicsData, DynamicsOptions};
use crate::error::Result;
use crate::math::{Arith, Plain};
use crate::model::Robot;

impl Robot {
    /// The joint-space mass matrix `M(q)` (dof x dof, symmetric, both halves filled; payload
    /// included). Entries for joints on different branches of the tree are zero. Does not
    /// allocate.
    pub fn mass_matrix<'d>(
        &self,
        q: &[f64],
        options: &DynamicsOptions,
        data: &'d mut DynamicsData,
    ) -> Result<&'d DMatrix<f64>> {
        self.check_q(q)?;
        self.check_dynamics(options, data)?;
        self.crba_unchecked(q, options, data);
        Ok(&data.mass)
    }

    /// CRBA into `data.mass`; `q` must have been validated.
    ///
    /// World-frame, in the padded lanes of [`super::packed`] with the RNEA's first pass: the
    /// composite inertias are plain sums (no change of frame) and `M[a][i] = S_aᵀ I^c_i S_i`
    /// for every ancestor `a`. On CPUs with AVX2 and FMA (detected at run time) it runs in a
    /// copy compiled with fused multiply-adds.
    pub(crate) fn crba_unchecked(
        &self,
        q: &[f64],
        options: &DynamicsOptions,
        data: &mut DynamicsData,
    ) {
        #[cfg(target_arch = "x86_64")]
        if crate::math::has_fma() {
            // SAFETY: the CPU has AVX2 and FMA, checked just above.
            return unsafe { self.crba_fma(q, options, data) };
        }
        self.crba_with::<Plain, Portable>(q, options, data);
    }

    /// [`Robot::crba_unchecked`] compiled with fused multiply-adds.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn crba_fma(&self, q: &[f64], options: &DynamicsOptions, data: &mut DynamicsData) {
        self.crba_with::<crate::math::Fused, super::packed::Avx2>(q, options, data);
    }

    #[inline(always)]
    pub(super) fn crba_with<A: Arith, L: Lanes>(
        &self,
        q: &[f64],
        options: &DynamicsOptions,
        data: &mut DynamicsData,
    ) {
        self.world_first_pass::<A, L>(q, None, self.payload_body(options), data);
        let joints = self.joints();
        let ws = &mut data.world_ws;
        data.mass.fill(0.0);
        for (i, j) in joints.iter().enumerate().rev() {
            // ws.ia[i] is the composite inertia of the subtree at i: its children are done.
            let f = ws.ia[i].apply::<L>(&ws.s[i]);
            data.mass[(i, i)] = ws.s[i].dot::<L>(f);
            let mut k = i;
            while let Some(a) = joints[k].parent {
                let m = ws.s[a].dot::<L>(f);
                data.mass[(a, i)] = m;
                data.mass[(i, a)] = m;
                k = a;
            }
            if let Some(p) = j.parent {
                let composite = ws.ia[i];
                ws.ia[p].add_assign::<L>(&composite);
            }
        }
    }
}
