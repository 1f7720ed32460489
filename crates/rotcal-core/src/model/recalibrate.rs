//! Copies of a [`Robot`] with changed joint placements, for kinematic calibration: an
//! identified model keeps the tree, names, limits, inertias and geometry of the nominal one and
//! replaces only where each joint frame sits in its parent.

use nalgebra::IsometryMatrix3;

use super::{FastPlacement, Robot};
use crate::error::{CoreError, Result};

impl Robot {
    /// A copy whose joint `j` sits at `placement` in its parent joint frame (or the root link
    /// frame) at q = 0, for every `(j, placement)` pair; the joint keeps moving about / along
    /// the local z axis of that frame. Everything a joint carries (its links, their inertia and
    /// geometry, the joints below it) moves with it.
    ///
    /// Errors: a joint index out of range, a non-finite placement or one whose rotation is not
    /// orthonormal (to 1e-9).
    pub fn with_joint_placements(
        &self,
        placements: &[(usize, IsometryMatrix3<f64>)],
    ) -> Result<Self> {
        let mut r = self.clone();
        for &(j, placement) in placements {
            if j >= r.joints.len() {
                return Err(CoreError::InvalidArgument(format!(
                    "joint index {j} out of range for {} joints",
                    r.joints.len()
                )));
            }
            let h = placement.to_homogeneous();
            if h.iter().any(|v| !v.is_finite()) {
                return Err(CoreError::InvalidArgument(format!(
                    "placement of joint {j} is not finite"
                )));
            }
            let m = placement.rotation.matrix();
            let err = (m.transpose() * m - nalgebra::Matrix3::identity()).amax();
            if err > 1e-9 || m.determinant() < 0.0 {
                return Err(CoreError::InvalidArgument(format!(
                    "placement of joint {j} has a rotation that is not orthonormal (error {err:e})"
                )));
            }
            let mut p = placement;
            let joint = &mut r.joints[j];
            joint.fast = FastPlacement::factor(&mut p);
            joint.placement = p;
        }
        r.refresh()?;
        Ok(r)
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{Rotation3, Translation3};

    #[test]
    fn moved_joint_moves_everything_below_it() {
        let robot = crate::robots::rotcal6();
        let q = [0.3, -0.4, 0.5, 0.2, -0.6, 0.7];
        let delta = nalgebra::IsometryMatrix3::from_parts(
            Translation3::new(1e-3, -2e-3, 5e-4),
            Rotation3::from_euler_angles(1e-3, -2e-3, 3e-3),
        );
        let j = 2;
        let moved = robot
            .with_joint_placements(&[(j, robot.joints()[j].placement * delta)])
            .unwrap();
        // Joint 2 and above are unchanged; the TCP moves as if the chain were cut after joint 1.
        let mut a = robot.kinematics_data();
        let mut b = moved.kinematics_data();
        robot.forward_kinematics(&q, &mut a).unwrap();
        moved.forward_kinematics(&q, &mut b).unwrap();
        for k in 0..j {
            assert_eq!(a.joint_transform(k), b.joint_transform(k));
        }
        let parent = a.joint_transform(j - 1);
        let before = parent * robot.joints()[j].placement;
        let after = parent * robot.joints()[j].placement * delta;
        let tcp_rel = before.inverse() * robot.fk_matrix(&q).unwrap();
        let expected = after * tcp_rel;
        let got = moved.fk_matrix(&q).unwrap();
        assert!((got.to_homogeneous() - expected.to_homogeneous()).amax() < 1e-12);
        assert!(robot.with_joint_placements(&[(9, delta)]).is_err());
    }
}
