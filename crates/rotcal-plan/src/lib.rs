//! # rotcal-plan
//!
//! Motion planning for rotcal: collision world, RRT family and the improved RRT, smoothing and
//! time parameterization. Being built: nothing is public yet (see the project issues).
#![warn(missing_docs)]
