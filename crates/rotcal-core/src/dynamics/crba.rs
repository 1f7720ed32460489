//! The joint-space mass matrix by the composite-rigid-body algorithm.

use nalgebra::DMatrix;

use super::DynamicsData;
use crate::error::Result;
use crate::model::Robot;

impl Robot {
    /// The joint-space mass matrix `M(q)` (dof x dof, symmetric, both halves filled; payload
    /// included). Entries for joints on different branches of the tree are zero. Does not
    /// allocate.
    pub fn mass_matrix<'d>(
        &self,
        q: &[f64],
        data: &'d mut DynamicsData,
    ) -> Result<&'d DMatrix<f64>> {
        self.check_q(q)?;
        self.check_dynamics_data(data)?;
        self.crba_unchecked(q, data);
        Ok(&data.mass)
    }

    /// CRBA into `data.mass`; `q` must have been validated.
    pub(crate) fn crba_unchecked(&self, q: &[f64], data: &mut DynamicsData) {
        self.local_poses(q, data);
        data.composite.copy_from_slice(&data.bodies);
        data.mass.fill(0.0);
        let joints = self.joints();
        for (i, j) in joints.iter().enumerate().rev() {
            let mut f = data.composite[i].apply_joint(j.kind);
            data.mass[(i, i)] = f.joint_component(j.kind);
            let mut k = i;
            while let Some(p) = joints[k].parent {
                f = f.in_parent(&data.x[k]);
                k = p;
                let m = f.joint_component(joints[k].kind);
                data.mass[(k, i)] = m;
                data.mass[(i, k)] = m;
            }
            if let Some(p) = j.parent {
                let c = data.composite[i].in_parent(&data.x[i]);
                data.composite[p] += c;
            }
        }
    }
}
