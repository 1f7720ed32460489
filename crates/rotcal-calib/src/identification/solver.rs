//! The damped Gauss–Newton (Levenberg–Marquardt, Marquardt's diagonal scaling) loop shared by
//! the identification models, its stopping rule and the parameter standard deviations.

use nalgebra::{DMatrix, DVector};

use crate::error::{CalibError, Result};

/// Why an identification stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum StopReason {
    /// An accepted step lowered the cost by less than the relative tolerance: converged.
    CostConverged,
    /// No step lowers the cost any more and the gradient vanishes (to 1e-8 of its scale), or
    /// the residual vanished: converged.
    Stationary,
    /// No step lowers the cost, but the gradient does not vanish: not converged.
    Stalled,
    /// The iteration cap was reached first: not converged.
    MaxIterations,
    /// `max_iterations` was 0: nothing was fitted, the result is the nominal model.
    NotRun,
}

impl StopReason {
    /// Whether the reason means the optimum was reached.
    pub fn converged(self) -> bool {
        matches!(self, StopReason::CostConverged | StopReason::Stationary)
    }
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StopReason::CostConverged => "the cost converged",
            StopReason::Stationary => "stationary point (no step lowers the cost, zero gradient)",
            StopReason::Stalled => "stalled (no step lowers the cost, the gradient is not zero)",
            StopReason::MaxIterations => "the iteration cap was reached",
            StopReason::NotRun => "max_iterations is 0: nothing was fitted",
        })
    }
}

/// Settings of [`levenberg_marquardt`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Settings {
    /// Iteration cap.
    pub max_iterations: usize,
    /// Relative cost decrease below which an accepted step ends the loop.
    pub tolerance: f64,
}

/// Largest accepted iteration cap.
pub const MAX_ITERATIONS: usize = 100_000;

/// Checks an iteration cap (at most [`MAX_ITERATIONS`]) and a relative tolerance in [0, 1).
pub(crate) fn check_settings(max_iterations: usize, tolerance: f64) -> Result<()> {
    if max_iterations > MAX_ITERATIONS {
        return Err(CalibError::InvalidArgument(format!(
            "max_iterations must be at most {MAX_ITERATIONS}, got {max_iterations}"
        )));
    }
    if !(0.0..1.0).contains(&tolerance) {
        return Err(CalibError::InvalidArgument(format!(
            "tolerance must lie in [0, 1), got {tolerance}"
        )));
    }
    Ok(())
}

/// What [`levenberg_marquardt`] returns.
#[derive(Debug, Clone)]
pub(crate) struct Outcome<M> {
    /// The final model.
    pub model: M,
    /// Residual vector at the start.
    pub residual_before: DVector<f64>,
    /// Residual vector at the final model.
    pub residual: DVector<f64>,
    /// Jacobian of the predictions at the final model (columns: the estimated parameters).
    pub jacobian: DMatrix<f64>,
    /// Iterations spent.
    pub iterations: usize,
    /// Why the loop stopped.
    pub reason: StopReason,
}

/// Largest cosine between the residual and a Jacobian column (MINPACK's gradient test).
fn gradient_cosine(j: &DMatrix<f64>, r: &DVector<f64>) -> f64 {
    let rn = r.norm();
    if rn == 0.0 {
        return 0.0;
    }
    j.column_iter()
        .map(|c| {
            let n = c.norm();
            if n == 0.0 {
                0.0
            } else {
                c.dot(r).abs() / (n * rn)
            }
        })
        .fold(0.0, f64::max)
}

/// Minimises `|r|²` over the parameter increments. `eval(model, with_jacobian)` returns the
/// residual (measured − predicted) and, when asked, the Jacobian of the *predictions*
/// (so that a step `δ` solves `J δ ≈ r`); `apply(model, δ)` returns the model moved by `δ`.
pub(crate) fn levenberg_marquardt<M: Clone>(
    what: &'static str,
    model: M,
    settings: Settings,
    mut eval: impl FnMut(&M, bool) -> Result<(DVector<f64>, DMatrix<f64>)>,
    apply: impl Fn(&M, &DVector<f64>) -> M,
) -> Result<Outcome<M>> {
    let mut model = model;
    let (mut r, mut j) = eval(&model, true)?;
    let residual_before = r.clone();
    let cost_before = r.norm_squared();
    if !cost_before.is_finite() {
        return Err(CalibError::NonFinite {
            what: "residual of the nominal model",
            index: r.iter().position(|v| !v.is_finite()).unwrap_or(0),
        });
    }
    let mut cost = cost_before;
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let p = j.ncols();
    let mut reason = if settings.max_iterations == 0 {
        StopReason::NotRun
    } else {
        StopReason::MaxIterations
    };
    while iterations < settings.max_iterations {
        iterations += 1;
        let jtj = j.transpose() * &j;
        let jtr = j.transpose() * &r;
        let mut a = jtj.clone();
        for k in 0..p {
            a[(k, k)] += lambda * jtj[(k, k)];
        }
        let Some(ch) = a.cholesky() else {
            lambda *= 10.0;
            if lambda > 1e10 {
                reason = StopReason::Stalled;
                break;
            }
            continue;
        };
        let delta = ch.solve(&jtr);
        let trial = apply(&model, &delta);
        let (rn, _) = eval(&trial, false)?;
        let cn = rn.norm_squared();
        if cn <= cost {
            let done = cost - cn <= settings.tolerance * cost;
            model = trial;
            cost = cn;
            (r, j) = eval(&model, true)?;
            lambda = (lambda * 0.1).max(1e-12);
            if done {
                reason = StopReason::CostConverged;
                break;
            }
        } else {
            lambda *= 10.0;
            if lambda > 1e10 {
                reason = if gradient_cosine(&j, &r) <= 1e-8 || cost <= 1e-24 * cost_before {
                    StopReason::Stationary
                } else {
                    StopReason::Stalled
                };
                break;
            }
        }
    }
    if !cost.is_finite() {
        return Err(CalibError::NoConvergence {
            what,
            iterations,
            detail: "the cost is not finite".into(),
        });
    }
    Ok(Outcome {
        model,
        residual_before,
        residual: r,
        jacobian: j,
        iterations,
        reason,
    })
}

/// Standard deviations of the parameters from the Jacobian at the optimum and the residual
/// cost: `σ̂² (JᵀJ)⁻¹` with `σ̂² = cost / (m − p)` (NaN when JᵀJ is singular or m ≤ p).
pub(crate) fn parameter_std(j: &DMatrix<f64>, cost: f64) -> Vec<f64> {
    let (m, p) = (j.nrows(), j.ncols());
    if m <= p {
        return vec![f64::NAN; p];
    }
    let sigma2 = cost / (m - p) as f64;
    let jtj = j.transpose() * j;
    match jtj.try_inverse() {
        Some(inv) => (0..p).map(|k| (sigma2 * inv[(k, k)]).sqrt()).collect(),
        None => vec![f64::NAN; p],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Fits y = a·exp(b·x) to exact data: converges; with no iterations it says so.
    #[test]
    fn exponential_fit_converges_and_reports_why() {
        let xs: Vec<f64> = (0..20).map(|i| i as f64 * 0.1).collect();
        let ys: Vec<f64> = xs.iter().map(|x| 2.0 * (0.7 * x).exp()).collect();
        let eval = |m: &[f64; 2], _: bool| {
            let r = DVector::from_iterator(
                xs.len(),
                xs.iter().zip(&ys).map(|(x, y)| y - m[0] * (m[1] * x).exp()),
            );
            let j = DMatrix::from_fn(xs.len(), 2, |i, c| {
                let e = (m[1] * xs[i]).exp();
                if c == 0 {
                    e
                } else {
                    m[0] * xs[i] * e
                }
            });
            Ok((r, j))
        };
        let apply = |m: &[f64; 2], d: &DVector<f64>| [m[0] + d[0], m[1] + d[1]];
        let s = Settings {
            max_iterations: 100,
            tolerance: 1e-14,
        };
        let out = levenberg_marquardt("test", [1.0, 0.0], s, eval, apply).unwrap();
        assert!(out.reason.converged(), "{:?}", out.reason);
        assert!((out.model[0] - 2.0).abs() < 1e-9 && (out.model[1] - 0.7).abs() < 1e-9);
        let s0 = Settings {
            max_iterations: 0,
            ..s
        };
        let out = levenberg_marquardt("test", [1.0, 0.0], s0, eval, apply).unwrap();
        assert_eq!(out.reason, StopReason::NotRun);
        assert!(!out.reason.converged());
        assert_eq!(out.model, [1.0, 0.0]);
        let s1 = Settings {
            max_iterations: 1,
            ..s
        };
        let out = levenberg_marquardt("test", [1.0, 0.0], s1, eval, apply).unwrap();
        assert_eq!(out.reason, StopReason::MaxIterations);
    }
}
