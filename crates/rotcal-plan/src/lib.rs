//! # rotcal-plan
//!
//! Motion planning for rotcal: collision world, RRT family and the improved RRT, smoothing and
//! time parameterization.
//!
//! | module | what it holds |
//! |---|---|
//! | [`timing`] | time-optimal time parameterization under velocity, acceleration and torque limits (Verscheure et al. 2009 SOCP, clarabel) |
#![warn(missing_docs)]

pub mod timing;
