//! Virtual goal points (§2.2.1 (1)).
//!
//! 1. If the segment start–goal (line L1) is free, the virtual goal is its midpoint `A`.
//! 2. Otherwise lines through `A` perpendicular to L1 are intersected with a sphere of radius
//!    `r` around `A`, and `r` grows by `radius_step` (the paper's `1/rho`) until at least one
//!    intersection point is free; among the free ones the point farthest from the obstacles
//!    (largest clearance) is the virtual goal.
//!
//! The perpendiculars: in 3-D, L2 lies in the horizontal plane (`z = z_A`, direction
//! `(-d_y, d_x, 0)` for `d = goal - start`, eq. 4) and L3 in the plumb plane `y = y_A` (direction
//! `(-d_z, 0, d_x)`, eq. 5). The same rule "rotate `d` in the plane of axes 0 and `j`" gives one
//! line in 2-D (`(-d_y, d_x)`, the only perpendicular) and `N - 1` lines in joint space;
//! degenerate directions are skipped.
//!
//! Choices where the paper is silent: "free" means inside the bounds, collision-free and, when
//! the space reports clearance, at least `min_clearance` from every obstacle (a point just on an
//! obstacle's surface is a poor target); the search gives up (no virtual goal, the planner biases
//! toward the real goal) beyond half the bounds diagonal. Without clearance information the first
//! free candidate found wins.

use super::Checker;
use crate::space::ConfigurationSpace;

/// The unit perpendiculars to `d` used for the candidate lines.
fn perpendiculars<const N: usize>(d: &[f64; N]) -> Vec<[f64; N]> {
    (1..N)
        .filter_map(|j| {
            let mut v = [0.0; N];
            v[0] = -d[j];
            v[j] = d[0];
            let n = (v[0] * v[0] + v[j] * v[j]).sqrt();
            (n > 1e-12).then(|| v.map(|x| x / n))
        })
        .collect()
}

/// Compute the virtual goal of `start`–`goal`; `None` when none was found.
pub(crate) fn virtual_goal<const N: usize, S: ConfigurationSpace<N>>(
    checker: &Checker<N, S>,
    start: &[f64; N],
    goal: &[f64; N],
    radius_step: f64,
    min_clearance: f64,
) -> Option<[f64; N]> {
    let mid: [f64; N] = std::array::from_fn(|i| 0.5 * (start[i] + goal[i]));
    if checker.motion(start, goal) {
        return Some(mid);
    }
    let d: [f64; N] = std::array::from_fn(|i| goal[i] - start[i]);
    let dirs = perpendiculars(&d);
    let bounds = *checker.space().bounds();
    let max_radius = 0.5 * bounds.diagonal();
    let mut r = radius_step;
    while r <= max_radius {
        let mut best: Option<([f64; N], f64)> = None;
        for dir in &dirs {
            for sign in [1.0, -1.0] {
                let p: [f64; N] = std::array::from_fn(|i| mid[i] + sign * r * dir[i]);
                if !bounds.contains(&p) || !checker.valid(&p) {
                    continue;
                }
                let c = checker.clearance(&p).unwrap_or(f64::INFINITY);
                if c < min_clearance {
                    continue;
                }
                if best.is_none_or(|(_, bc)| c > bc) {
                    best = Some((p, c));
                }
            }
        }
        if let Some((p, _)) = best {
            return Some(p);
        }
        r += radius_step;
    }
    None
}
