//! Path post-processing shared by every planner: redundant-node pruning (§2.2.2) and cubic
//! B-spline smoothing with collision repair (§2.2.3). Planners apply it through
//! [`PostProcess`], so an ablation switches the same implementation on or off for all of them.

mod bspline;
mod prune;

pub use bspline::{smooth_bspline, BSplineCurve, Smoothing};
pub use prune::{prune_one_way, prune_two_way, Pruning};

use serde::{Deserialize, Serialize};

/// What to do with a raw planner path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PostProcess {
    /// Redundant-node deletion.
    pub pruning: Pruning,
    /// Cubic B-spline smoothing (`None`: keep the polyline).
    pub smoothing: Option<Smoothing>,
}

impl PostProcess {
    /// Neither pruning nor smoothing: the raw tree path (the paper's baselines).
    pub const NONE: Self = Self {
        pruning: Pruning::None,
        smoothing: None,
    };

    /// The paper's pipeline: two-way pruning, then B-spline smoothing.
    pub fn paper() -> Self {
        Self {
            pruning: Pruning::TwoWay,
            smoothing: Some(Smoothing::default()),
        }
    }

    /// Apply to `path` (first state = start, last = goal); `motion_valid` tests one straight
    /// motion. Returns the processed path.
    pub fn apply<const N: usize>(
        &self,
        path: Vec<[f64; N]>,
        motion_valid: &mut impl FnMut(&[f64; N], &[f64; N]) -> bool,
    ) -> Vec<[f64; N]> {
        let pruned = match self.pruning {
            Pruning::None => path,
            Pruning::Forward => prune_one_way(&path, motion_valid),
            Pruning::TwoWay => prune_two_way(&path, motion_valid),
        };
        match &self.smoothing {
            Some(s) => smooth_bspline(&pruned, s, motion_valid),
            None => pruned,
        }
    }
}
