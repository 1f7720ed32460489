//! The discretised time-optimal program solved by reachability analysis (TOPP-RA: Pham and
//! Pham 2018, "A new approach to time-optimal path parameterization based on reachability
//! analysis"), on the same grid and constraints as the second-order cone program of
//! `convex.rs`.
//!
//! Every constraint of the program couples only the squared path speeds `x = b_k` and
//! `y = b_{k+1}` of one interval (its acceleration `(y − x) / (2 h_k)` is imposed at both
//! ends), so the feasible set is a chain of 2-D polygons `P_k` in `(x, y)`. The backward
//! pass computes the controllable sets `K_k` (the `b_k` from which the end speed can still be
//! met): `K_K = {b_end}`, `K_k` the projection onto `x` of `P_k ∩ {y ∈ K_{k+1}}`, an interval
//! found from the polygon's vertices (two small linear programs per stage, solved together).
//! The forward pass then starts at `b_start` and takes the largest `b_{k+1}` in `K_{k+1}`
//! reachable from `b_k`. Where the largest reachable next speed does not decrease with the
//! current one (every grid fine enough that an interval's own acceleration cannot undo a
//! higher entry speed), this greedy profile dominates every feasible one sample by sample and
//! so minimises the travel time `Σ 2 h_k / (√b_k + √b_{k+1})`; the tests check it against the
//! cone program.
//!
//! Scale: every half-plane has a unit normal in `(x, y)` and all tolerances are relative to the
//! magnitudes in the computation, so limits scaled by any factor give the same motion at the
//! scaled speeds (limits of 1e-6 are met as well as limits of 1e3).

use super::constraints::{HalfPlane, PathConstraints};

/// Relative tolerance by which the other half-planes are widened when a boundary line is
/// clipped (rounding in the vertex computation).
const WIDEN: f64 = 1e-11;

/// A half-plane `cx x + cy y ≤ d` with unit normal on one interval's `(b_k, b_{k+1})`; the
/// zero normal with `d < 0` stands for an empty set.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Edge {
    pub cx: f64,
    pub cy: f64,
    pub d: f64,
}

impl Edge {
    /// The normalised half-plane, or the empty marker for a zero normal with `d < 0`, or
    /// `None` for a constant condition that always holds.
    fn new(cx: f64, cy: f64, d: f64) -> Option<Self> {
        let norm = cx.hypot(cy);
        if norm == 0.0 {
            return (d < 0.0).then_some(Self {
                cx: 0.0,
                cy: 0.0,
                d: -1.0,
            });
        }
        Some(Self {
            cx: cx / norm,
            cy: cy / norm,
            d: d / norm,
        })
    }

    /// Whether this is the empty marker.
    fn is_empty_marker(&self) -> bool {
        self.cx == 0.0 && self.cy == 0.0
    }
}

/// A closed interval `[lo, hi]` of squared path speeds (`hi` may be `+∞`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Range {
    pub lo: f64,
    pub hi: f64,
}

/// Outcome of the reachability solve.
pub(crate) enum Reach {
    /// Squared path speeds `b_k` of the time-optimal motion.
    Optimal(Vec<f64>),
    /// No motion meets the limits with the given boundary speeds.
    Infeasible,
    /// The limits leave the path speed unbounded after the given sample.
    Unbounded(usize),
}

/// The constraint polygons of all intervals, flattened.
pub(crate) struct Stages {
    edges: Vec<Edge>,
    /// Interval `k` owns `edges[offsets[k]..offsets[k + 1]]`.
    offsets: Vec<usize>,
    /// Interval lengths `h_k = s_{k+1} − s_k`.
    pub h: Vec<f64>,
}

impl Stages {
    /// The half-planes of every interval of `constraints`: the bounding half-planes of both end
    /// samples with the interval's acceleration, and `0 ≤ b ≤ b_max` at both ends.
    pub fn new(constraints: &PathConstraints) -> Self {
        let samples = constraints.samples();
        let planes: Vec<Vec<HalfPlane>> = (0..samples)
            .map(|k| constraints.bounding_half_planes(k))
            .collect();
        let mut edges = Vec::with_capacity(2 * planes.iter().map(Vec::len).sum::<usize>());
        let mut offsets = Vec::with_capacity(samples);
        offsets.push(0);
        for k in 0..samples - 1 {
            let inv = 1.0 / (2.0 * (constraints.s[k + 1] - constraints.s[k]));
            // alpha (y − x) inv + beta b_sample ≤ bound, b_sample = x at the start, y at the end.
            for h in &planes[k] {
                edges.extend(Edge::new(h.beta - h.alpha * inv, h.alpha * inv, h.bound));
            }
            for h in &planes[k + 1] {
                edges.extend(Edge::new(-h.alpha * inv, h.beta + h.alpha * inv, h.bound));
            }
            edges.extend(Edge::new(-1.0, 0.0, 0.0));
            edges.extend(Edge::new(0.0, -1.0, 0.0));
            if constraints.b_max[k].is_finite() {
                edges.extend(Edge::new(1.0, 0.0, constraints.b_max[k]));
            }
            if constraints.b_max[k + 1].is_finite() {
                edges.extend(Edge::new(0.0, 1.0, constraints.b_max[k + 1]));
            }
            offsets.push(edges.len());
        }
        let h = constraints.s.windows(2).map(|w| w[1] - w[0]).collect();
        Self { edges, offsets, h }
    }

    /// Number of intervals.
    pub fn intervals(&self) -> usize {
        self.offsets.len() - 1
    }

    /// The half-planes of interval `k`.
    pub fn stage(&self, k: usize) -> &[Edge] {
        &self.edges[self.offsets[k]..self.offsets[k + 1]]
    }

    /// The time-optimal squared speeds from `b_start` to `b_end`: controllable sets backward,
    /// then the greedy forward pass.
    pub fn solve(&self, b_start: f64, b_end: f64) -> Reach {
        let intervals = self.intervals();
        let mut controllable = vec![
            Range {
                lo: b_end,
                hi: b_end
            };
            intervals + 1
        ];
        for k in (0..intervals).rev() {
            match project(self.stage(k), None, Some(controllable[k + 1]), Axis::X) {
                Some(r) => controllable[k] = r,
                None => return Reach::Infeasible,
            }
        }
        if !contains(controllable[0], b_start) {
            return Reach::Infeasible;
        }
        let mut b = Vec::with_capacity(intervals + 1);
        b.push(b_start);
        for k in 0..intervals {
            let next = controllable[k + 1];
            let reach = next_range(self.stage(k), b[k]);
            let y = reach.hi.min(next.hi);
            if !y.is_finite() {
                return Reach::Unbounded(k);
            }
            // `b_k ∈ K_k` guarantees a point; rounding may leave `y` a hair below `K_{k+1}`.
            b.push(y.max(next.lo));
        }
        b[intervals] = b_end;
        Reach::Optimal(b)
    }

    /// The index of the first sample that no motion leaving the start at `b_start` reaches
    /// (with a free end speed), or `None` when the last one is reached.
    pub fn first_unreachable_sample(&self, b_start: f64) -> Option<usize> {
        let mut reach = Range {
            lo: b_start,
            hi: b_start,
        };
        for k in 0..self.intervals() {
            match project(self.stage(k), Some(reach), None, Axis::Y) {
                Some(r) => reach = r,
                None => return Some(k + 1),
            }
        }
        None
    }
}

/// Whether `v` lies in `r` up to rounding.
fn contains(r: Range, v: f64) -> bool {
    let tol = WIDEN * 1e3 * (r.lo.abs() + r.hi.abs().min(f64::MAX) + v.abs());
    v >= r.lo - tol && v <= r.hi + tol
}

/// The range of `y` with `(x, y)` in the stage's polygon for a fixed `x`.
fn next_range(edges: &[Edge], x: f64) -> Range {
    let (mut lo, mut hi) = (0.0_f64, f64::INFINITY);
    for e in edges {
        if e.cy.abs() <= 1e-14 {
            continue;
        }
        let bound = (e.d - e.cx * x) / e.cy;
        if e.cy > 0.0 {
            hi = hi.min(bound);
        } else {
            lo = lo.max(bound);
        }
    }
    Range { lo, hi }
}

/// A coordinate of `(x, y)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Axis {
    X,
    Y,
}

/// The projection onto `axis` of the polygon `edges ∩ {x ∈ x_range} ∩ {y ∈ y_range}`, or
/// `None` when it is empty. The polygon is bounded below (`x, y ≥ 0` are among the edges), so
/// it is non-empty exactly when some boundary line keeps a segment, and its extremes along
/// `axis` are attained at segment ends (or are infinite along an unbounded segment).
fn project(
    edges: &[Edge],
    x_range: Option<Range>,
    y_range: Option<Range>,
    axis: Axis,
) -> Option<Range> {
    let mut all: Vec<Edge> = Vec::with_capacity(edges.len() + 4);
    all.extend_from_slice(edges);
    for (range, (cx, cy)) in [(x_range, (1.0, 0.0)), (y_range, (0.0, 1.0))] {
        if let Some(r) = range {
            all.push(Edge {
                cx: -cx,
                cy: -cy,
                d: -r.lo,
            });
            if r.hi.is_finite() {
                all.push(Edge { cx, cy, d: r.hi });
            }
        }
    }
    if all.iter().any(Edge::is_empty_marker) {
        return None;
    }
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (j, h) in all.iter().enumerate() {
        // Points x0 + t dir of the line cx x + cy y = d.
        let (x0, y0) = (h.d * h.cx, h.d * h.cy);
        let (dx, dy) = (-h.cy, h.cx);
        let scale = x0.abs() + y0.abs();
        let (mut t_lo, mut t_hi) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut kept = true;
        for (i, o) in all.iter().enumerate() {
            if i == j {
                continue;
            }
            let rate = o.cx * dx + o.cy * dy;
            let at = o.cx * x0 + o.cy * y0;
            let slack = o.d - at + WIDEN * (o.d.abs() + scale);
            if rate.abs() <= 1e-14 {
                if slack < 0.0 {
                    kept = false;
                    break;
                }
            } else if rate > 0.0 {
                t_hi = t_hi.min(slack / rate);
            } else {
                t_lo = t_lo.max(slack / rate);
            }
        }
        if !kept || t_hi < t_lo {
            continue;
        }
        let dir = if axis == Axis::X { dx } else { dy };
        let base = if axis == Axis::X { x0 } else { y0 };
        for t in [t_lo, t_hi] {
            let v = if t.is_infinite() {
                if dir.abs() <= 1e-14 {
                    base
                } else if (dir > 0.0) == (t > 0.0) {
                    f64::INFINITY
                } else {
                    f64::NEG_INFINITY
                }
            } else {
                base + t * dir
            };
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    (lo <= hi).then_some(Range {
        lo: lo.max(0.0),
        hi,
    })
}
