//! The joint-space mass matrix by the composite-rigid-body algorithm.

use nalgebra::DMatrix;

use super::layout::{Layout, OneSample};
use super::world::{PackedPose, Poses, WorkspaceOf};
use super::{DynamicsData, DynamicsOptions};
use crate::error::Result;
use crate::model::Robot;
use crate::simd::{dispatch, Lanes};

impl Robot {
    /// The joint-space mass matrix `M(q)` (dof x dof, symmetric, both halves filled; payload
    /// included). Entries for joints on different branches of the tree are zero; with mimic
    /// joints it is `Gᵀ M G`. Does not allocate.
    pub fn mass_matrix<'d>(
        &self,
        q: &[f64],
        options: &DynamicsOptions,
        data: &'d mut DynamicsData,
    ) -> Result<&'d DMatrix<f64>> {
        self.check_q(q)?;
        self.check_dynamics(options, data)?;
        Ok(self.crba_coords(q, options, data))
    }

    /// CRBA into `data.mass`, on the joints of the tree (see [`Robot::crba_coords`]); `q`
    /// must have been validated.
    ///
    /// World-frame, in the padded lanes of [`super::packed`] with the RNEA's first pass: the
    /// composite inertias are plain sums (no change of frame) and `M[a][i] = S_aᵀ I^c_i S_i`
    /// for every ancestor `a`. On CPUs with AVX2 and FMA (detected at run time) it runs in a
    /// copy compiled with fused multiply-adds.
    pub(crate) fn crba_unchecked(
        &self,
        q: Poses<'_>,
        options: &DynamicsOptions,
        data: &mut DynamicsData,
    ) {
        dispatch!(data, |lanes| self.crba_with(lanes, q, options, data));
    }

    #[inline(always)]
    pub(crate) fn crba_with<L: Lanes>(
        &self,
        ln: L,
        q: Poses<'_>,
        options: &DynamicsOptions,
        data: &mut DynamicsData,
    ) {
        if let Poses::At(q) = q {
            self.world_poses(q, ln, data);
        }
        let (ws, mass) = (&mut data.world_ws, data.mass.as_mut_slice());
        self.crba_packed(OneSample(ln), &data.world, options, ws, mass);
    }

    /// The CRBA in the layout `P` from the world joint poses `poses`: `M` into `mass`
    /// (column-major, dof x dof).
    #[inline(always)]
    pub(crate) fn crba_packed<P: Layout, F: PackedPose<P>>(
        &self,
        ln: P,
        poses: &[F],
        options: &DynamicsOptions,
        ws: &mut WorkspaceOf<P>,
        mass: &mut [P::S],
    ) {
        self.subspaces_and_inertias(ln, poses, self.payload_body(options), ws);
        let joints = self.joints();
        let n = joints.len();
        mass.fill(P::S::default());
        for (i, j) in joints.iter().enumerate().rev() {
            // ws.body[i] is the composite inertia of the subtree at i: its children are done.
            let f = ws.body[i].apply(ln, &ws.s[i]);
            mass[i + i * n] = ws.s[i].dot(ln, f);
            let mut k = i;
            while let Some(a) = joints[k].parent {
                let m = ws.s[a].dot(ln, f);
                mass[a + i * n] = m;
                mass[i + a * n] = m;
                k = a;
            }
            if let Some(p) = j.parent {
                let composite = ws.body[i];
                ws.body[p].add_assign(ln, &composite);
            }
        }
    }
}
