//! Two-way redundant-node deletion (§2.2.2, Figure 2).

use serde::{Deserialize, Serialize};

use crate::error::{PlanError, Result};
use crate::space::path_length;

/// Which redundant-node deletion to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Pruning {
    /// Keep every node.
    None,
    /// Delete from the start toward the goal only (steps (1)–(2)).
    Forward,
    /// Delete from both ends and keep the shorter result (steps (1)–(4)).
    TwoWay,
    /// Greedy farthest-visible: from each kept state jump to the farthest later state with a
    /// free straight motion, trying the farthest first (not the paper's rule; a colliding
    /// motion usually fails after a few states, so this costs about one check of the result).
    Farthest,
}

impl std::str::FromStr for Pruning {
    type Err = PlanError;

    /// The snake-case names of files and Python: `none`, `forward`, `two_way`, `farthest`.
    fn from_str(name: &str) -> Result<Self> {
        Ok(match name {
            "none" => Self::None,
            "forward" => Self::Forward,
            "two_way" => Self::TwoWay,
            "farthest" => Self::Farthest,
            other => {
                return Err(PlanError::InvalidSetting {
                    name: "pruning",
                    message: format!(
                        "pruning must be 'none', 'forward', 'two_way' or 'farthest', got '{other}'"
                    ),
                })
            }
        })
    }
}

/// One pass of §2.2.2 step (2): from the current anchor, connect to path point 1, 2, ... while
/// the straight motion is free; at the first colliding point keep the point before it as the
/// new anchor and repeat until the goal. (This is the paper's first-collision rule, not a
/// search for the farthest visible point.)
pub fn prune_one_way<const N: usize>(
    path: &[[f64; N]],
    motion_valid: &mut impl FnMut(&[f64; N], &[f64; N]) -> bool,
) -> Vec<[f64; N]> {
    let n = path.len();
    greedy(path, |anchor| {
        let mut j = anchor + 1;
        while j + 1 < n && motion_valid(&path[anchor], &path[j + 1]) {
            j += 1;
        }
        j
    })
}

/// Keep `path[0]`, then jump from each kept index to `pick(index)` (> index) until the end.
fn greedy<const N: usize>(
    path: &[[f64; N]],
    mut pick: impl FnMut(usize) -> usize,
) -> Vec<[f64; N]> {
    if path.len() <= 2 {
        return path.to_vec();
    }
    let mut out = vec![path[0]];
    let mut anchor = 0;
    while anchor < path.len() - 1 {
        anchor = pick(anchor);
        out.push(path[anchor]);
    }
    out
}

/// §2.2.2 steps (1)–(4): prune from the start and, separately, from the goal (on the reversed
/// path), and keep the shorter of the two.
pub fn prune_two_way<const N: usize>(
    path: &[[f64; N]],
    motion_valid: &mut impl FnMut(&[f64; N], &[f64; N]) -> bool,
) -> Vec<[f64; N]> {
    let forward = prune_one_way(path, motion_valid);
    let reversed: Vec<[f64; N]> = path.iter().rev().copied().collect();
    let mut backward = prune_one_way(&reversed, &mut |a: &[f64; N], b: &[f64; N]| {
        motion_valid(b, a)
    });
    backward.reverse();
    if path_length(&backward) < path_length(&forward) {
        backward
    } else {
        forward
    }
}

/// [`Pruning::Farthest`]: from each kept state, the farthest later state it connects to.
pub fn prune_farthest<const N: usize>(
    path: &[[f64; N]],
    motion_valid: &mut impl FnMut(&[f64; N], &[f64; N]) -> bool,
) -> Vec<[f64; N]> {
    let last = path.len().saturating_sub(1);
    greedy(path, |anchor| {
        let mut j = last;
        while j > anchor + 1 && !motion_valid(&path[anchor], &path[j]) {
            j -= 1;
        }
        j
    })
}
