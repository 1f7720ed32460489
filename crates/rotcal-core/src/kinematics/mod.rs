//! Kinematics: forward kinematics, Jacobians, analytic and numeric inverse kinematics, and
//! Cartesian (linear + SLERP) paths mapped to joint space.

pub mod cartesian;
mod closed_form;
mod fk;
mod jacobian;
mod lanes;
mod numeric;
mod subproblems;

pub use closed_form::{
    BatchStart, Branch, ClosedFormIk, IkFamily, IkOptions, IkSolution, Positioning, Singularity,
    MAX_SOLUTIONS,
};
pub use fk::KinematicsData;
pub(crate) use fk::{joint_pose, joint_pose_sc, joint_sin_cos};
pub use jacobian::JacobianFrame;
pub use lanes::KinematicsLanes;
pub use numeric::{IkStatus, NumericIk, NumericIkOptions, NumericIkResult};
