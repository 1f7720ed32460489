//! The exact optimum of the discretised program from the reachability profile: a primal
//! log-barrier method whose Newton systems are tridiagonal.
//!
//! The greedy forward pass of TOPP-RA is optimal only where a higher speed at a sample never
//! lowers the largest reachable speed at the next one; on coarse grids with torque limits it
//! is not (a few 1e-4 of the duration on rotcal6 at 50 samples). The program itself,
//! `min Σ_k 2 h_k / (√b_k + √b_{k+1})` under linear constraints each coupling one interval's
//! `(b_k, b_{k+1})`, is convex and banded: the Hessian of the objective plus the barrier
//! `−Σ log(d − cx b_k − cy b_{k+1})` is tridiagonal, so each Newton step costs `O(K)`. It is
//! started at the greedy profile scaled by `1 − 1e-3` (strictly feasible whenever the boundary
//! speeds are zero and every sample can hold still; otherwise there is no such start and the
//! caller falls back to the cone program) and followed until the duality gap bound `m / t` is
//! below [`GAP`] of the duration.

use super::reachability::{Edge, Stages};

/// Relative duality gap at which the barrier method stops.
const GAP: f64 = 1e-9;

/// Growth of the barrier weight per outer iteration.
const MU: f64 = 40.0;

/// Newton steps per centring before giving up on it.
const MAX_NEWTON: usize = 60;

/// The time-optimal squared speeds from the feasible `greedy` profile (ends fixed), or `None`
/// when no strictly feasible start is found or the method fails.
pub(crate) fn polish(stages: &Stages, greedy: &[f64]) -> Option<Vec<f64>> {
    let n = greedy.len();
    if n < 3 {
        return Some(greedy.to_vec());
    }
    let mut b = greedy.to_vec();
    for v in &mut b[1..n - 1] {
        *v *= 1.0 - 1e-3;
    }
    if !strictly_feasible(stages, &b) {
        return None;
    }
    let m: usize = (0..stages.intervals())
        .map(|k| active(stages, k).count())
        .sum();
    let duration = travel_time(stages, &b);
    if !(duration.is_finite() && duration > 0.0) {
        return None;
    }
    // The greedy start is within a fraction of a per cent of the optimum.
    let mut t = m as f64 / (1e-3 * duration);
    let mut work = Work::new(n);
    loop {
        centre(stages, &mut b, t, &mut work)?;
        if m as f64 / t <= GAP * travel_time(stages, &b) {
            return Some(b);
        }
        t *= MU;
    }
}

/// Scratch vectors of the Newton steps.
struct Work {
    grad: Vec<f64>,
    diag: Vec<f64>,
    off: Vec<f64>,
    step: Vec<f64>,
    trial: Vec<f64>,
}

impl Work {
    fn new(n: usize) -> Self {
        Self {
            grad: vec![0.0; n],
            diag: vec![0.0; n],
            off: vec![0.0; n],
            step: vec![0.0; n],
            trial: vec![0.0; n],
        }
    }
}

/// The constraints of interval `k` that involve a free sample (the first sample and the last
/// are fixed, so a constraint on them alone is a constant, already met).
fn active(stages: &Stages, k: usize) -> impl Iterator<Item = &Edge> {
    let last = stages.intervals() - 1;
    stages
        .stage(k)
        .iter()
        .filter(move |e| !((k == 0 && e.cy == 0.0) || (k == last && e.cx == 0.0)))
}

/// Whether every constraint on a free sample holds strictly at `b`.
fn strictly_feasible(stages: &Stages, b: &[f64]) -> bool {
    (0..stages.intervals()).all(|k| active(stages, k).all(|e| slack(e, b[k], b[k + 1]) > 0.0))
}

/// `d − cx x − cy y`.
fn slack(e: &Edge, x: f64, y: f64) -> f64 {
    e.d - e.cx * x - e.cy * y
}

/// The travel time `Σ 2 h_k / (√b_k + √b_{k+1})`.
fn travel_time(stages: &Stages, b: &[f64]) -> f64 {
    stages
        .h
        .iter()
        .zip(b.windows(2))
        .map(|(h, w)| 2.0 * h / (w[0].sqrt() + w[1].sqrt()))
        .sum()
}

/// `t · travel time − Σ log slack`, or `+∞` outside the domain.
fn merit(stages: &Stages, b: &[f64], t: f64) -> f64 {
    let mut value = t * travel_time(stages, b);
    for k in 0..stages.intervals() {
        for e in active(stages, k) {
            let s = slack(e, b[k], b[k + 1]);
            if s <= 0.0 {
                return f64::INFINITY;
            }
            value -= s.ln();
        }
    }
    value
}

/// Damped Newton on `t · time + barrier` over the interior samples; `None` on failure.
fn centre(stages: &Stages, b: &mut [f64], t: f64, w: &mut Work) -> Option<()> {
    let n = b.len();
    for _ in 0..MAX_NEWTON {
        w.grad.fill(0.0);
        w.diag.fill(0.0);
        w.off.fill(0.0);
        for k in 0..n - 1 {
            let (x, y) = (b[k], b[k + 1]);
            let h = stages.h[k];
            let (rx, ry) = (x.sqrt(), y.sqrt());
            let sum = rx + ry;
            let (s2, s3) = (sum * sum, sum * sum * sum);
            // f = 2h / (√x + √y) and its derivatives (x > 0 where they are used).
            let mut gx = 0.0;
            let mut hxx = 0.0;
            let mut hxy = 0.0;
            if x > 0.0 {
                gx = -h / (s2 * rx);
                hxx = h * (1.0 / (s3 * x) + 0.5 / (s2 * x * rx));
            }
            let (mut gy, mut hyy) = (0.0, 0.0);
            if y > 0.0 {
                gy = -h / (s2 * ry);
                hyy = h * (1.0 / (s3 * y) + 0.5 / (s2 * y * ry));
            }
            if x > 0.0 && y > 0.0 {
                hxy = h / (s3 * rx * ry);
            }
            let (mut g0, mut g1) = (t * gx, t * gy);
            let (mut d0, mut d1, mut o) = (t * hxx, t * hyy, t * hxy);
            for e in active(stages, k) {
                let s = slack(e, x, y);
                let inv = 1.0 / s;
                g0 += e.cx * inv;
                g1 += e.cy * inv;
                let inv2 = inv * inv;
                d0 += e.cx * e.cx * inv2;
                d1 += e.cy * e.cy * inv2;
                o += e.cx * e.cy * inv2;
            }
            w.grad[k] += g0;
            w.grad[k + 1] += g1;
            w.diag[k] += d0;
            w.diag[k + 1] += d1;
            w.off[k] += o;
        }
        // Solve H step = −grad on the interior samples 1..n−1 (tridiagonal, Thomas).
        let (lo, hi) = (1, n - 1);
        let mut c_prime = vec![0.0; n];
        for i in lo..hi {
            let sub = if i > lo { w.off[i - 1] } else { 0.0 };
            let denom = w.diag[i] - if i > lo { sub * c_prime[i - 1] } else { 0.0 };
            if denom.is_nan() || denom <= 0.0 {
                return None;
            }
            c_prime[i] = w.off[i] / denom;
            let prev = if i > lo { w.step[i - 1] } else { 0.0 };
            w.step[i] = (-w.grad[i] - sub * prev) / denom;
        }
        for i in (lo..hi - 1).rev() {
            w.step[i] -= c_prime[i] * w.step[i + 1];
        }
        w.step[0] = 0.0;
        w.step[n - 1] = 0.0;
        let decrement: f64 = -(lo..hi).map(|i| w.grad[i] * w.step[i]).sum::<f64>();
        if !decrement.is_finite() {
            return None;
        }
        let current = merit(stages, b, t);
        // Centred to the Newton decrement's own rounding level (the merit is `O(t T)`).
        if decrement < 1e-9 || decrement < 1e-14 * current.abs() {
            return Some(());
        }
        // Backtracking line search from 0.99 of the step to the domain's boundary.
        let mut alpha: f64 = 1.0;
        for k in 0..n - 1 {
            for e in active(stages, k) {
                let rate = e.cx * w.step[k] + e.cy * w.step[k + 1];
                if rate > 0.0 {
                    alpha = alpha.min(0.99 * slack(e, b[k], b[k + 1]) / rate);
                }
            }
        }
        loop {
            for i in 0..n {
                w.trial[i] = b[i] + alpha * w.step[i];
            }
            let value = merit(stages, &w.trial, t);
            if value <= current - 0.25 * alpha * decrement {
                break;
            }
            alpha *= 0.5;
            if alpha < 1e-6 {
                // No progress at rounding level: centred as far as it goes.
                return Some(());
            }
        }
        b.copy_from_slice(&w.trial);
    }
    None
}
