//! The second-order cone program of Verscheure et al. (2009), "Time-optimal path tracking for
//! robots: a convex optimization approach", solved with clarabel.
//!
//! Discretisation (grid `s_k`, `k = 0..=K`, intervals `h_k = s_{k+1} − s_k`): `b_k = ṡ²(s_k)`
//! at the samples and a constant path acceleration `a_k = (b_{k+1} − b_k) / (2 h_k)` on each
//! interval (so `b' = 2a` holds exactly and `b` is piecewise linear). The travel time of
//! interval `k` is then exactly `2 h_k / (√b_k + √b_{k+1})`. Every acceleration and torque row is imposed at
//! both ends of every interval with that interval's `a_k`, so at each sample the limits hold
//! for the accelerations on either side. Variables `x = (b_0..b_K, c_0..c_K, d_0..d_{K−1})`:
//!
//! ```text
//! minimise   Σ_k 2 h_k d_k
//! subject to b_0 = b_start, b_K = b_end,              (zero cone)
//!            b_k ≤ b_max,k,  lo ≤ α a_k + β b ≤ hi,     (non-negative cone)
//!            ‖(2 c_k, b_k − 1)‖ ≤ b_k + 1               (c_k ≤ √b_k, b_k ≥ 0)
//!            ‖(2, d_k − c_k − c_{k+1})‖ ≤ d_k + c_k + c_{k+1}   (d_k ≥ 1 / (c_k + c_{k+1}))
//! ```
//!
//! The path acceleration is eliminated in favour of `b`, so every row has two nonzeros. Of a
//! sample's acceleration and torque rows only the half-planes that bound its admissible
//! `(a, b)` set are imposed (exact pruning, `PathConstraints::bounding_half_planes`): on
//! rotcal6 this keeps about a quarter of them.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

use super::constraints::{HalfPlane, PathConstraints};
use super::{Result, TimingError};

/// Outcome of one solve.
pub(crate) enum Solved {
    /// Squared path speeds `b_k` (clamped to be non-negative).
    Optimal(Vec<f64>),
    /// The solver found the problem infeasible, or failed with the given status.
    NotSolved(SolverStatus),
}

/// Sparse rows of `A x + s = rhs` being assembled, one cone block after another.
struct Assembly {
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
    rhs: Vec<f64>,
}

impl Assembly {
    /// Appends a row `Σ coef x_col + s = rhs`.
    fn row(&mut self, entries: &[(usize, f64)], rhs: f64) {
        let r = self.rhs.len();
        for &(col, val) in entries {
            if val != 0.0 {
                self.rows.push(r);
                self.cols.push(col);
                self.vals.push(val);
            }
        }
        self.rhs.push(rhs);
    }
}

/// Solves the time-optimal program on the grid of `constraints` with `b_0 = b_start` and
/// `b_K = b_end`.
pub(crate) fn solve(
    constraints: &PathConstraints,
    b_start: f64,
    b_end: f64,
    max_iterations: u32,
) -> Result<Solved> {
    let samples = constraints.samples();
    let intervals = samples - 1;
    let h: Vec<f64> = constraints.s.windows(2).map(|w| w[1] - w[0]).collect();
    let (b, c, d) = (0, samples, 2 * samples);
    let n = 2 * samples + intervals;
    let per = 2 * constraints.kinds.len();
    let mut asm = Assembly {
        rows: Vec::with_capacity(2 * intervals * per + 8 * samples),
        cols: Vec::with_capacity(2 * intervals * per + 8 * samples),
        vals: Vec::with_capacity(2 * intervals * per + 8 * samples),
        rhs: Vec::with_capacity(2 * intervals * per + 8 * samples),
    };
    let mut cones = Vec::with_capacity(2 * samples + 2);

    // Boundary speeds.
    asm.row(&[(b, 1.0)], b_start);
    asm.row(&[(b + intervals, 1.0)], b_end);
    cones.push(SupportedConeT::ZeroConeT(asm.rhs.len()));

    // Velocity bounds and the acceleration/torque rows at both ends of every interval.
    let first_linear = asm.rhs.len();
    for (k, &bm) in constraints.b_max.iter().enumerate() {
        if bm.is_finite() {
            asm.row(&[(b + k, 1.0)], bm);
        }
    }
    let planes: Vec<Vec<HalfPlane>> = (0..samples)
        .map(|k| constraints.bounding_half_planes(k))
        .collect();
    for k in 0..intervals {
        let inv = 1.0 / (2.0 * h[k]);
        for (end, sample) in [(0, k), (1, k + 1)] {
            for h in &planes[sample] {
                // alpha (b_{k+1} − b_k) / (2 h_k) + beta b_sample ≤ bound
                let (mut ck, mut ck1) = (-h.alpha * inv, h.alpha * inv);
                if end == 0 {
                    ck += h.beta;
                } else {
                    ck1 += h.beta;
                }
                asm.row(&[(b + k, ck), (b + k + 1, ck1)], h.bound);
            }
        }
    }
    let linear = asm.rhs.len() - first_linear;
    if linear > 0 {
        cones.push(SupportedConeT::NonnegativeConeT(linear));
    }

    // c_k ≤ √b_k: s = (b_k + 1, 2 c_k, b_k − 1) in the second-order cone.
    for k in 0..samples {
        asm.row(&[(b + k, -1.0)], 1.0);
        asm.row(&[(c + k, -2.0)], 0.0);
        asm.row(&[(b + k, -1.0)], -1.0);
        cones.push(SupportedConeT::SecondOrderConeT(3));
    }
    // d_k (c_k + c_{k+1}) ≥ 1: s = (d_k + c_k + c_{k+1}, 2, d_k − c_k − c_{k+1}).
    for k in 0..intervals {
        asm.row(&[(d + k, -1.0), (c + k, -1.0), (c + k + 1, -1.0)], 0.0);
        asm.row(&[], 2.0);
        asm.row(&[(d + k, -1.0), (c + k, 1.0), (c + k + 1, 1.0)], 0.0);
        cones.push(SupportedConeT::SecondOrderConeT(3));
    }

    let m = asm.rhs.len();
    let a = CscMatrix::new_from_triplets(m, n, asm.rows, asm.cols, asm.vals);
    let p = CscMatrix::<f64>::zeros((n, n));
    let mut q = vec![0.0; n];
    for (qk, hk) in q[d..].iter_mut().zip(&h) {
        *qk = 2.0 * hk;
    }
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(max_iterations)
        .build()
        .map_err(|e| TimingError::Solver(format!("solver settings: {e}")))?;
    let mut solver = DefaultSolver::new(&p, &q, &a, &asm.rhs, &cones, settings)
        .map_err(|e| TimingError::Solver(format!("problem setup: {e}")))?;
    solver.solve();
    let status = solver.solution.status;
    if !matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        return Ok(Solved::NotSolved(status));
    }
    let x = &solver.solution.x;
    if x.iter().any(|v| !v.is_finite()) {
        return Ok(Solved::NotSolved(SolverStatus::NumericalError));
    }
    Ok(Solved::Optimal(
        x[b..b + samples].iter().map(|v| v.max(0.0)).collect(),
    ))
}
