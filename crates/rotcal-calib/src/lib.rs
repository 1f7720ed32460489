//! # rotcal-calib
//!
//! Measurement for rotcal: cameras, nine-point, TCP and hand-eye calibration, point-cloud pose
//! estimation and multi-station alignment. Being built: nothing is public yet (see the project
//! issues).
#![warn(missing_docs)]
