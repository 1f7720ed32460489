//! Path post-processing shared by every planner: redundant-node pruning (§2.2.2), shortcutting,
//! and cubic B-spline smoothing with collision repair (§2.2.3; interpolating as the paper, or
//! corner-cutting). Planners apply it through [`PostProcess`], so an ablation switches the same
//! implementation on or off for all of them.
//!
//! | module | what it holds |
//! |---|---|
//! | `prune` | first-collision one-way and two-way pruning (the paper), greedy farthest-visible |
//! | `shortcut` | deterministic shortcut attempts between points on different edges |
//! | `bspline` | [`Smoothing`] settings, the paper's interpolating spline with repair |
//! | `corner` | corner-cutting spline: never longer, only corner spans checked |

mod bspline;
mod corner;
mod prune;
mod shortcut;

pub use bspline::{smooth_bspline, BSplineCurve, Smoothing, SmoothingMode};
pub use corner::smooth_corners;
pub use prune::{prune_farthest, prune_one_way, prune_two_way, Pruning};
pub use shortcut::shortcut;

use serde::{Deserialize, Serialize};

/// What to do with a raw planner path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PostProcess {
    /// Redundant-node deletion.
    pub pruning: Pruning,
    /// Shortcut attempts after pruning (0: none).
    #[serde(default)]
    pub shortcuts: usize,
    /// Cubic B-spline smoothing (`None`: keep the polyline).
    pub smoothing: Option<Smoothing>,
}

impl PostProcess {
    /// Neither pruning nor smoothing: the raw tree path (the paper's baselines).
    pub const NONE: Self = Self {
        pruning: Pruning::None,
        shortcuts: 0,
        smoothing: None,
    };

    /// The paper's pipeline: two-way pruning, then interpolating B-spline smoothing.
    pub fn paper() -> Self {
        Self {
            pruning: Pruning::TwoWay,
            shortcuts: 0,
            smoothing: Some(Smoothing::default()),
        }
    }

    /// A cheap pipeline for arm planning (the MotionBenchMaker runner's): greedy
    /// farthest-visible pruning, 4 shortcut attempts, corner-cutting B-spline using up to half
    /// of the shorter adjacent edge per corner. The smoothed path is never longer than the
    /// pruned one.
    pub fn shortest() -> Self {
        Self {
            pruning: Pruning::Farthest,
            shortcuts: 4,
            smoothing: Some(Smoothing::corner_cut(0.5)),
        }
    }

    /// Pruning and shortcutting of `path` (first state = start, last = goal); `motion_valid`
    /// tests one straight motion.
    pub fn shorten<const N: usize>(
        &self,
        path: Vec<[f64; N]>,
        motion_valid: &mut impl FnMut(&[f64; N], &[f64; N]) -> bool,
    ) -> Vec<[f64; N]> {
        let pruned = match self.pruning {
            Pruning::None => path,
            Pruning::Forward => prune_one_way(&path, motion_valid),
            Pruning::TwoWay => prune_two_way(&path, motion_valid),
            Pruning::Farthest => prune_farthest(&path, motion_valid),
        };
        if self.shortcuts > 0 {
            shortcut(&pruned, self.shortcuts, motion_valid)
        } else {
            pruned
        }
    }

    /// Smoothing of a shortened path (unchanged without smoothing).
    pub fn smooth<const N: usize>(
        &self,
        path: Vec<[f64; N]>,
        motion_valid: &mut impl FnMut(&[f64; N], &[f64; N]) -> bool,
    ) -> Vec<[f64; N]> {
        match &self.smoothing {
            Some(s) => s.apply(&path, motion_valid),
            None => path,
        }
    }

    /// [`Self::shorten`] then [`Self::smooth`]. Returns the processed path.
    pub fn apply<const N: usize>(
        &self,
        path: Vec<[f64; N]>,
        motion_valid: &mut impl FnMut(&[f64; N], &[f64; N]) -> bool,
    ) -> Vec<[f64; N]> {
        let shortened = self.shorten(path, motion_valid);
        self.smooth(shortened, motion_valid)
    }
}
