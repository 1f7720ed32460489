//! Multi-station shaft-to-hole alignment in simulation (§4.3, Tables 8 and 9).
//!
//! | module | what it holds |
//! |---|---|
//! | [`cell`] | the simulated cell: true and nominal arm, stations, global and eye-in-hand cameras, PnP measurement of a hole |
//! | [`run`] | the coarse (global camera) + iterative fine (local camera) alignment, per-step deviations and repeated-run statistics |

pub mod cell;
pub mod run;

pub use cell::{AlignmentCell, CellOptions, Station};
pub use run::{align, repeat_alignment, AlignmentOptions, AlignmentRun, Deviation, DeviationStats};
