//! Kinematics: forward kinematics, Jacobians, analytic and numeric inverse kinematics, and
//! Cartesian (linear + SLERP) paths mapped to joint space.

mod fk;
mod jacobian;

pub use fk::KinematicsData;
pub use jacobian::JacobianFrame;
