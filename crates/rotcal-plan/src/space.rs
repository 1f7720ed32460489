//! Configuration spaces: bounds, metric, interpolation, state and motion validity.
//!
//! A state is a fixed-size array `[f64; N]`: `N = 2` and `N = 3` for the paper's point maps,
//! `N = dof` for joint space. All planners use the Euclidean metric over these coordinates (the
//! k-d tree of [`crate::kdtree`] assumes it), which is why [`ConfigurationSpace`] has no
//! overridable distance: [`distance`] is a free function.

use rand::Rng;

use crate::error::{PlanError, Result};
use crate::kdtree::squared_distance;

/// An axis-aligned box of admissible states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds<const N: usize> {
    /// Lower corner.
    pub lower: [f64; N],
    /// Upper corner.
    pub upper: [f64; N],
}

impl<const N: usize> Bounds<N> {
    /// Bounds from two corners; errors on non-finite values or `lower >= upper` on any axis.
    pub fn new(lower: [f64; N], upper: [f64; N]) -> Result<Self> {
        for i in 0..N {
            if !lower[i].is_finite() || !upper[i].is_finite() {
                return Err(PlanError::NonFinite {
                    what: "bounds",
                    index: i,
                });
            }
            if lower[i] >= upper[i] {
                return Err(PlanError::InvalidGeometry(format!(
                    "empty bounds on axis {i}: [{}, {}]",
                    lower[i], upper[i]
                )));
            }
        }
        Ok(Self { lower, upper })
    }

    /// Whether `s` lies inside the bounds (inclusive).
    pub fn contains(&self, s: &[f64; N]) -> bool {
        (0..N).all(|i| s[i] >= self.lower[i] && s[i] <= self.upper[i])
    }

    /// A uniformly distributed state inside the bounds.
    pub fn sample<R: Rng>(&self, rng: &mut R) -> [f64; N] {
        let mut s = [0.0; N];
        for (i, v) in s.iter_mut().enumerate() {
            *v = self.lower[i] + rng.random::<f64>() * (self.upper[i] - self.lower[i]);
        }
        s
    }

    /// Length of the box diagonal.
    pub fn diagonal(&self) -> f64 {
        distance(&self.lower, &self.upper)
    }
}

/// Euclidean distance between two states.
#[inline]
pub fn distance<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    squared_distance(a, b).sqrt()
}

/// The state at fraction `t` of the straight segment from `a` to `b`.
#[inline]
pub fn interpolate<const N: usize>(a: &[f64; N], b: &[f64; N], t: f64) -> [f64; N] {
    let mut s = [0.0; N];
    for i in 0..N {
        s[i] = a[i] + t * (b[i] - a[i]);
    }
    s
}

/// The state at most `step` away from `from` on the segment toward `to` (`to` itself when closer).
#[inline]
pub fn steer<const N: usize>(from: &[f64; N], to: &[f64; N], step: f64) -> [f64; N] {
    let d = distance(from, to);
    if d <= step {
        *to
    } else {
        interpolate(from, to, step / d)
    }
}

/// Sum of the Euclidean lengths of a polyline.
pub fn path_length<const N: usize>(path: &[[f64; N]]) -> f64 {
    path.windows(2).map(|w| distance(&w[0], &w[1])).sum()
}

/// A configuration space with obstacles: bounds, state validity and motion validity.
pub trait ConfigurationSpace<const N: usize> {
    /// The admissible box.
    fn bounds(&self) -> &Bounds<N>;

    /// Whether a state (assumed inside the bounds) is collision-free.
    fn is_valid(&self, s: &[f64; N]) -> bool;

    /// Whether every one of `states` (a few, e.g. the next samples of a motion) is valid. The
    /// default asks [`Self::is_valid`] in turn; spaces that check several states at once (the
    /// sphere checker's lanes) override it.
    fn states_valid(&self, states: &[[f64; N]]) -> bool {
        states.iter().all(|s| self.is_valid(s))
    }

    /// Longest step between two states checked by [`Self::motion_valid`]'s default discretisation.
    fn resolution(&self) -> f64;

    /// A lower bound on the Euclidean distance from `s` to the nearest invalid state (negative
    /// inside an obstacle), or `None` when the space cannot tell. A ball of this radius around `s`
    /// is free: the improved RRT's adaptive step uses it to skip collision checks (§2.2.1 (2)).
    fn clearance(&self, _s: &[f64; N]) -> Option<f64> {
        None
    }

    /// Whether the straight motion from `a` to `b` (both valid) is collision-free. The default
    /// is [`discrete_motion_valid`]; spaces with exact or certified segment tests override it.
    fn motion_valid(&self, a: &[f64; N], b: &[f64; N]) -> bool {
        discrete_motion_valid(self, a, b)
    }

    /// The certified check of a segment of a returned path, when [`Self::motion_valid`] is not
    /// already one: `Some(proven free)`, or `None` when there is nothing more to check (the
    /// default). Planners check every segment of the path they return with it.
    fn certify_motion(&self, _a: &[f64; N], _b: &[f64; N]) -> Option<bool> {
        None
    }

    /// Makes [`Self::motion_valid`] the certified check (`on`) or restores the space's own
    /// choice; returns whether the space has a certified check. Planners switch it on to plan
    /// again when a returned path fails [`Self::certify_motion`]; the default has none.
    fn certify_every_motion(&self, _on: bool) -> bool {
        false
    }
}

/// The sampled motion check: states spaced at most [`ConfigurationSpace::resolution`] apart, in
/// van der Corput (bisection) order so that a collision is usually found early. It can miss an
/// obstacle thinner than a step between two samples.
pub fn discrete_motion_valid<const N: usize, S: ConfigurationSpace<N> + ?Sized>(
    space: &S,
    a: &[f64; N],
    b: &[f64; N],
) -> bool {
    let n = (distance(a, b) / space.resolution()).ceil() as usize;
    if n <= 1 {
        return space.is_valid(b);
    }
    // `b`, then the interior points 1..n in bisection order, handed over in groups of
    // `MOTION_GROUP` states ([`ConfigurationSpace::states_valid`]).
    let mut group = [*b; MOTION_GROUP];
    let mut len = 1;
    let mut stride = n.next_power_of_two();
    while stride > 1 {
        let half = stride / 2;
        let mut k = half;
        while k < n {
            if len == MOTION_GROUP {
                if !space.states_valid(&group) {
                    return false;
                }
                len = 0;
            }
            group[len] = interpolate(a, b, k as f64 / n as f64);
            len += 1;
            k += stride;
        }
        stride = half;
    }
    space.states_valid(&group[..len])
}

/// States per [`ConfigurationSpace::states_valid`] call of [`discrete_motion_valid`].
pub const MOTION_GROUP: usize = 4;

/// Check that a state is finite and inside `bounds`; `what` names it in the error.
pub fn check_state<const N: usize>(
    bounds: &Bounds<N>,
    s: &[f64; N],
    what: &'static str,
) -> Result<()> {
    for i in 0..N {
        if !s[i].is_finite() {
            return Err(PlanError::NonFinite { what, index: i });
        }
        if s[i] < bounds.lower[i] || s[i] > bounds.upper[i] {
            return Err(PlanError::OutOfBounds {
                what,
                index: i,
                value: s[i],
            });
        }
    }
    Ok(())
}
