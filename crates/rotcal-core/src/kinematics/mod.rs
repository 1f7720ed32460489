//! Kinematics: forward kinematics, Jacobians, analytic and numeric inverse kinematics, and
//! Cartesian (linear + SLERP) paths mapped to joint space.

mod fk;
mod jacobian;

pub(crate) use fk::joint_motion;
pub use fk::KinematicsData;
pub use jacobian::JacobianFrame;
