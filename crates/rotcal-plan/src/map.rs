//! Point maps: a bounded box with exact obstacles, the configuration space of the paper's 2-D
//! and 3-D experiments (§4.1).
//!
//! Broad phase: every obstacle keeps its axis-aligned box; point, segment and clearance queries
//! first reject obstacles by box (the clearance query by the box distance, a lower bound on the
//! true distance), then run the exact test of [`crate::obstacles`].

use crate::error::Result;
use crate::obstacles::{Obstacle2, Obstacle3, Shape};
use crate::space::{Bounds, ConfigurationSpace};

/// A box of states with obstacles of type `O`.
#[derive(Debug, Clone)]
pub struct WorkspaceMap<const N: usize, O> {
    bounds: Bounds<N>,
    obstacles: Vec<O>,
    boxes: Vec<([f64; N], [f64; N])>,
}

/// The 2-D map (circles and convex polygons).
pub type Map2 = WorkspaceMap<2, Obstacle2>;
/// The 3-D map (spheres and vertical prisms).
pub type Map3 = WorkspaceMap<3, Obstacle3>;

impl<const N: usize, O: Shape<N>> WorkspaceMap<N, O> {
    /// A map from its bounds and obstacles.
    pub fn new(bounds: Bounds<N>, obstacles: Vec<O>) -> Result<Self> {
        let boxes = obstacles.iter().map(|o| o.aabb()).collect();
        Ok(Self {
            bounds,
            obstacles,
            boxes,
        })
    }

    /// The obstacles.
    pub fn obstacles(&self) -> &[O] {
        &self.obstacles
    }

    /// Exact signed distance from `p` to the nearest obstacle (`+inf` without obstacles).
    pub fn signed_clearance(&self, p: &[f64; N]) -> f64 {
        let mut best = f64::INFINITY;
        for (o, (lo, hi)) in self.obstacles.iter().zip(&self.boxes) {
            let mut d2 = 0.0;
            for i in 0..N {
                let d = (lo[i] - p[i]).max(p[i] - hi[i]).max(0.0);
                d2 += d * d;
            }
            // The box distance bounds the true distance from below.
            if d2 > 0.0 && (best <= 0.0 || d2 >= best * best) {
                continue;
            }
            best = best.min(o.signed_distance(p));
        }
        best
    }
}

fn point_in_box<const N: usize>(p: &[f64; N], b: &([f64; N], [f64; N])) -> bool {
    (0..N).all(|i| p[i] >= b.0[i] && p[i] <= b.1[i])
}

/// Slab test of a segment against a box.
fn segment_hits_box<const N: usize>(a: &[f64; N], c: &[f64; N], b: &([f64; N], [f64; N])) -> bool {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for i in 0..N {
        let d = c[i] - a[i];
        if d == 0.0 {
            if a[i] < b.0[i] || a[i] > b.1[i] {
                return false;
            }
        } else {
            let (mut ta, mut tb) = ((b.0[i] - a[i]) / d, (b.1[i] - a[i]) / d);
            if ta > tb {
                std::mem::swap(&mut ta, &mut tb);
            }
            t0 = t0.max(ta);
            t1 = t1.min(tb);
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

impl<const N: usize, O: Shape<N>> ConfigurationSpace<N> for WorkspaceMap<N, O> {
    fn bounds(&self) -> &Bounds<N> {
        &self.bounds
    }

    fn is_valid(&self, s: &[f64; N]) -> bool {
        !self
            .obstacles
            .iter()
            .zip(&self.boxes)
            .any(|(o, b)| point_in_box(s, b) && o.contains(s))
    }

    /// Not used for discretisation (motions are tested exactly); 1/1000 of the box diagonal.
    fn resolution(&self) -> f64 {
        self.bounds.diagonal() * 1e-3
    }

    fn clearance(&self, s: &[f64; N]) -> Option<f64> {
        Some(self.signed_clearance(s))
    }

    /// Exact: the segment is tested against every obstacle whose box it crosses.
    fn motion_valid(&self, a: &[f64; N], b: &[f64; N]) -> bool {
        !self
            .obstacles
            .iter()
            .zip(&self.boxes)
            .any(|(o, bx)| segment_hits_box(a, b, bx) && o.intersects_segment(a, b))
    }
}
