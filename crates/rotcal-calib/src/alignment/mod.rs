//! Multi-station shaft-to-hole alignment in simulation (§4.3, Tables 8 and 9).
//!
//! | module | what it holds |
//! |---|---|
//! | [`cell`] | the simulated cell: true and nominal arm, stations, global and eye-in-hand cameras, PnP measurement of a hole |
//! | [`run`] | the coarse (global camera) + iterative fine (local camera) alignment, touch-off verification, per-step deviations and repeated-run statistics |
//! | [`recovery`] | re-acquisition of a hole out of view by a search pattern |
//! | [`insertion`] | clearance, the insertion check and the insertion rate against clearance |
//! | [`spec`] | custom cells from TOML files: robot, stations, cameras and calibration results |

pub mod cell;
pub mod insertion;
pub mod recovery;
pub mod run;
pub mod spec;

pub use cell::{AlignmentCell, CellOptions, CellSetup, Station};
pub use insertion::Insertion;
pub use run::{
    align, repeat_alignment, statistics, AlignmentOptions, AlignmentRun, AlignmentStatus,
    Deviation, DeviationStats, Verification,
};
pub use spec::{CellSpec, StationSpec};
