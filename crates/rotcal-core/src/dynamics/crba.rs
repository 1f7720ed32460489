//! The joint-space mass matrix by the composite-rigid-body algorithm.

use nalgebra::DMatrix;

use super::{DynamicsData, DynamicsOptions};
use crate::error::Result;
use crate::model::Robot;
use crate::simd::dispatch;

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
    /// In the joint frames with the sample in every lane of [`super::sample_lanes`] (the
    /// batch runs four samples per pass there, so both agree bit for bit). On CPUs with AVX2
    /// and FMA (detected at run time) it runs in a copy compiled with fused multiply-adds.
    pub(crate) fn crba_unchecked(
        &self,
        q: &[f64],
        options: &DynamicsOptions,
        data: &mut DynamicsData,
    ) {
        let ws = &mut data.lanes;
        ws.load_one(q, None, None);
        dispatch!(ws, |lanes| self.crba_lanes(lanes, true, options, ws));
        let n = self.dof();
        for (k, m) in data.lanes.mass.iter().enumerate() {
            data.mass[(k / n, k % n)] = m.0[0];
        }
    }
}
