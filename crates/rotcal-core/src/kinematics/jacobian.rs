//! Geometric Jacobians and manipulability.

use nalgebra::{IsometryMatrix3, Matrix6xX, Vector3, Vector6};

use super::KinematicsData;
use crate::error::{CoreError, Result};
use crate::model::{JointKind, Robot};
use crate::spec::Named;

/// The axes a Jacobian is expressed in. In both cases the reference point is the origin of
/// the frame in question (the TCP unless stated otherwise) and rows are
/// `(vx, vy, vz, wx, wy, wz)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum JacobianFrame {
    /// World-aligned axes (Pinocchio's `LOCAL_WORLD_ALIGNED`).
    #[default]
    World,
    /// The frame's own axes (Pinocchio's `LOCAL`).
    Local,
}

impl Named for JacobianFrame {
    const WHAT: &'static str = "Jacobian frame";
    const NAMES: &'static [(&'static str, Self)] =
        &[("world", Self::World), ("local", Self::Local)];
}

impl Robot {
    /// Geometric Jacobian of the TCP (6 x dof). Columns of joints off the TCP chain are zero;
    /// a mimic joint's column is added to its leader's, times its multiplier (`J G`).
    pub fn jacobian(&self, q: &[f64], reference: JacobianFrame) -> Result<Matrix6xX<f64>> {
        let mut data = self.kinematics_data();
        let mut out = Matrix6xX::zeros(self.dof());
        self.jacobian_into(q, reference, &mut data, &mut out)?;
        Ok(out)
    }

    /// [`Robot::jacobian`] into preallocated buffers. Does not allocate.
    pub fn jacobian_into(
        &self,
        q: &[f64],
        reference: JacobianFrame,
        data: &mut KinematicsData,
        out: &mut Matrix6xX<f64>,
    ) -> Result<()> {
        self.check_q(q)?;
        self.check_data(data)?;
        self.check_jacobian_shape(out)?;
        let tcp = self.fk_chain_unchecked(q, data);
        if self.coupling().is_some() || self.chain().len() != self.dof() {
            out.as_mut_slice().fill(0.0); // columns of joints off the chain stay zero
        }
        self.fill_columns(self.chain().iter().copied(), data, &tcp, reference, out);
        Ok(())
    }

    /// Geometric Jacobian of the link frame `frame` (6 x dof), about that frame's origin.
    pub fn frame_jacobian(
        &self,
        q: &[f64],
        frame: usize,
        reference: JacobianFrame,
    ) -> Result<Matrix6xX<f64>> {
        let mut data = self.kinematics_data();
        let mut out = Matrix6xX::zeros(self.dof());
        self.frame_jacobian_into(q, frame, reference, &mut data, &mut out)?;
        Ok(out)
    }

    /// [`Robot::frame_jacobian`] into preallocated buffers. Does not allocate.
    pub fn frame_jacobian_into(
        &self,
        q: &[f64],
        frame: usize,
        reference: JacobianFrame,
        data: &mut KinematicsData,
        out: &mut Matrix6xX<f64>,
    ) -> Result<()> {
        self.check_frame(frame)?;
        self.check_jacobian_shape(out)?;
        self.forward_kinematics(q, data)?;
        out.as_mut_slice().fill(0.0); // columns of joints off the frame's chain stay zero
        let chain = std::iter::successors(self.frames()[frame].parent_joint, |&j| {
            self.joints()[j].parent
        });
        let pose = data.frames[frame];
        self.fill_columns(chain, data, &pose, reference, out);
        Ok(())
    }

    /// Checks a link frame index.
    pub(crate) fn check_frame(&self, frame: usize) -> Result<()> {
        if frame >= self.frames().len() {
            return Err(CoreError::InvalidArgument(format!(
                "frame index {frame} out of range ({} frames)",
                self.frames().len()
            )));
        }
        Ok(())
    }

    pub(crate) fn check_jacobian_shape(&self, out: &Matrix6xX<f64>) -> Result<()> {
        if out.ncols() != self.dof() {
            return Err(CoreError::WrongLength {
                what: "Jacobian columns",
                expected: self.dof(),
                got: out.ncols(),
            });
        }
        Ok(())
    }

    /// The TCP Jacobian columns of the chain (world axes) from the joint poses in `data` and
    /// the TCP pose `tcp`, into `out` (6 x dof; other columns untouched without mimic joints,
    /// zero with them).
    #[inline(always)]
    pub(crate) fn chain_jacobian_world(
        &self,
        data: &KinematicsData,
        tcp: &IsometryMatrix3<f64>,
        out: &mut Matrix6xX<f64>,
    ) {
        if self.coupling().is_some() {
            out.as_mut_slice().fill(0.0);
        }
        let chain = self.chain().iter().copied();
        self.fill_columns(chain, data, tcp, JacobianFrame::World, out);
    }

    #[inline(always)]
    fn fill_columns(
        &self,
        joints: impl Iterator<Item = usize>,
        data: &KinematicsData,
        point: &IsometryMatrix3<f64>,
        reference: JacobianFrame,
        out: &mut Matrix6xX<f64>,
    ) {
        if let Some(c) = self.coupling() {
            return self.fill_columns_coupled(c, joints, data, point, reference, out);
        }
        let p = point.translation.vector;
        let r_t = point.rotation.inverse();
        for i in joints {
            let (v, w) = self.column(i, data, &p, &r_t, reference);
            let mut col = out.column_mut(i);
            col.fixed_rows_mut::<3>(0).copy_from(&v);
            col.fixed_rows_mut::<3>(3).copy_from(&w);
        }
    }

    /// Joint `i`'s Jacobian column `(v, w)` about point `p` (`r_t`: the point frame's inverse
    /// rotation, for local axes).
    #[inline(always)]
    fn column(
        &self,
        i: usize,
        data: &KinematicsData,
        p: &Vector3<f64>,
        r_t: &nalgebra::Rotation3<f64>,
        reference: JacobianFrame,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let m = &data.joints[i];
        let z: Vector3<f64> = m.rotation.matrix().column(2).into_owned();
        let (mut v, mut w) = match self.joints()[i].kind {
            JointKind::Revolute => (z.cross(&(p - m.translation.vector)), z),
            JointKind::Prismatic => (z, Vector3::zeros()),
        };
        if reference == JacobianFrame::Local {
            v = r_t * v;
            w = r_t * w;
        }
        (v, w)
    }

    /// [`Robot::fill_columns`] through a coupling: each joint's column, times its multiplier,
    /// added to its coordinate's (kept out of the plain path).
    #[inline(never)]
    fn fill_columns_coupled(
        &self,
        coupling: &crate::model::JointCoupling,
        joints: impl Iterator<Item = usize>,
        data: &KinematicsData,
        point: &IsometryMatrix3<f64>,
        reference: JacobianFrame,
        out: &mut Matrix6xX<f64>,
    ) {
        let p = point.translation.vector;
        let r_t = point.rotation.inverse();
        for i in joints {
            let (v, w) = self.column(i, data, &p, &r_t, reference);
            coupling.add_column(i, &Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z), out);
        }
    }

    /// Yoshikawa manipulability `sqrt(det(J Jᵀ))` of the TCP over the chain coordinates (with
    /// `sqrt(det(Jᵀ J))` for chains of fewer than six joints).
    pub fn manipulability(&self, q: &[f64]) -> Result<f64> {
        let j = self.jacobian(q, JacobianFrame::World)?;
        let cols: Vec<_> = self
            .chain_coordinates()
            .iter()
            .map(|&i| j.column(i).into_owned())
            .collect();
        let jc = Matrix6xX::from_columns(&cols);
        let det = if jc.ncols() >= 6 {
            (&jc * jc.transpose()).determinant()
        } else {
            (jc.transpose() * &jc).determinant()
        };
        Ok(det.max(0.0).sqrt())
    }
}
