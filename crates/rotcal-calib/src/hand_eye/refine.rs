//! Nonlinear refinement of a hand–eye solution over X and T on SE(3) × SE(3), in stages
//! that never end with a higher rotation residual than the closed-form start.
//!
//! Residual of pose i: `Eᵢ = T⁻¹ Hᵢ X Cᵢ`, as `rᵢ = (θᵢ, t_E) = (log R_E, t_E)`.
//!
//! 1. **Rotation.** `Σ |θᵢ|²` over `R_X` and `R_T` alone (the rotation residuals do not
//!    depend on any translation). Under the noise model of [`RefineOptions`] (every measured
//!    pose, robot and camera alike, off by a rotation of `σ_r` per axis about its own origin
//!    and a translation of `σ_t` per axis) the rotation residual has the isotropic covariance
//!    `2 σ_r² I`, so this unweighted least squares is the maximum-likelihood rotation from the
//!    rotations alone. Damped Gauss–Newton that accepts only steps that lower the cost: the
//!    rotation residual ends at most at the closed form's.
//! 2. **Translation with the rotations fixed.** The whitened residuals `Lᵢ⁻¹ rᵢ` (`Lᵢ` the
//!    Cholesky factor of the full 6 x 6 covariance `Σᵢ`) over `t_X` and `t_T`. A robot
//!    rotation error shifts the target by its lever arm, correlated with the rotation residual;
//!    the full `Σᵢ` uses the measured rotation residual to correct the translation residual.
//!    To first order, with `W = X Cᵢ` and `M = R_Tᵀ R_H`, a robot-side error `(δ_H, ε_H)`
//!    (right-hand rotation, translation) moves the residual by
//!    `(R_Wᵀ δ_H, −M [t_W]× δ_H + R_Tᵀ ε_H)` and a camera error `(δ_C, ε_C)` by
//!    `(δ_C, M R_X ε_C)`; eye-to-hand maps the gripper's error through `Hᵢ = Gᵢ⁻¹`:
//!    `δ_H = −R_Hᵀ δ_G`, `ε_H = [t_H]× δ_G − R_H ε_G`.
//! 3. **Noise of this case** ([`RefineOptions::estimate_noise`], default on): `σ_r` from the
//!    rotation residuals with their `3n − 6` degrees of freedom, then `σ_t` such that the
//!    whitened residuals have their expected `χ² = 6n − 12`; stage 2 again with these weights
//!    (two rounds).
//! 4. **Joint, within the rotation budget.** The translations carry rotation information too
//!    (a lever arm of 0.5 m turns 0.5 mm into 0.06°), so all of X and T are then fitted to
//!    `Σ rᵢᵀ Σᵢ⁻¹ rᵢ + μ Σ |θᵢ|²`. With `μ = 0` (the joint maximum likelihood) when its
//!    rotation residual stays at most the closed form's; else with the smallest extra rotation
//!    weight `μ` that keeps it there (predicted from the quadratic model of both costs at the
//!    staged solution, then bisection in log μ warm-started from the last solution within
//!    the budget; `μ → ∞` is the staged solution, which is within it). Rotation is
//!    thus only traded for translation as far as the closed form's rotation residual allows.
//!
//! Increments act on the right, `X ← (t_X + R_X ρ_X, R_X exp φ_X)` and likewise for T; the
//! Jacobian blocks are (with `W = Hᵢ X Cᵢ` and `J_r⁻¹ ≈ I + ½ [θ]×`):
//!
//! ```text
//! ∂ log R_E / ∂φ_X = J_r⁻¹ R_Cᵀ          ∂ log R_E / ∂φ_T = −J_r⁻¹ R_Eᵀ
//! ∂ t_E / ∂ρ_X = R_Tᵀ R_H R_X           ∂ t_E / ∂φ_X = −R_Tᵀ R_H R_X [t_C]×
//! ∂ t_E / ∂ρ_T = −I                      ∂ t_E / ∂φ_T = [t_E]×
//! ```
//!
//! The covariance of the result is in [`super::uncertainty`].

use nalgebra::{
    Isometry3, Matrix3, Matrix6, SMatrix, SVector, Translation3, UnitQuaternion, Vector3,
};
use rotcal_core::math::skew;

use super::uncertainty::{uncertainty, Noise};
use super::{check_inputs, mean_pose, residual_rms, robot_side, HandEyeResult, Setup};
use crate::error::{CalibError, Result};

/// Settings of [`refine`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefineOptions {
    /// Expected rotation noise of each robot and camera pose, rad per axis (default 0.1°): the
    /// weights of the first translation pass, and of all of them without `estimate_noise`.
    pub rotation_sigma: f64,
    /// Expected translation noise of each robot and camera pose, m per axis (default 0.5 mm).
    pub translation_sigma: f64,
    /// Estimate both noise levels from the residuals of this case and weight with them
    /// (default true). Without it the covariance is scaled by the variance factor
    /// `χ² / (6n − 12)`.
    pub estimate_noise: bool,
    /// Iteration cap per stage (default 50).
    pub max_iterations: usize,
    /// Stop when the step is below this (rad / m, default 1e-12).
    pub step_tolerance: f64,
}

impl Default for RefineOptions {
    fn default() -> Self {
        Self {
            rotation_sigma: 0.1f64.to_radians(),
            translation_sigma: 0.5e-3,
            estimate_noise: true,
            max_iterations: 50,
            step_tolerance: 1e-12,
        }
    }
}

type M12 = SMatrix<f64, 12, 12>;
type V12 = SVector<f64, 12>;

/// Parameter columns: ρ_X (0..3), φ_X (3..6), ρ_T (6..9), φ_T (9..12).
pub(super) type Jacobian = SMatrix<f64, 6, 12>;
/// A pose residual `(log R_E, t_E)`.
pub(super) type Residual = SVector<f64, 6>;

/// Columns of the rotation stage (φ_X, φ_T) and of the translation stage (ρ_X, ρ_T).
pub(super) const ROTATION_COLUMNS: [usize; 6] = [3, 4, 5, 9, 10, 11];
pub(super) const TRANSLATION_COLUMNS: [usize; 6] = [0, 1, 2, 6, 7, 8];

/// The measured poses of a refinement: the robot side `Hᵢ`, the camera side `Cᵢ` and the
/// setup (which says how robot noise enters `Hᵢ`).
#[derive(Clone, Copy)]
pub(super) struct Data<'a> {
    pub(super) h: &'a [Isometry3<f64>],
    pub(super) c: &'a [Isometry3<f64>],
    pub(super) setup: Setup,
}

/// (X, T) with what every pose's residual needs of them.
pub(super) struct At {
    x: Isometry3<f64>,
    t_inv: Isometry3<f64>,
    rx: Matrix3<f64>,
    rt_t: Matrix3<f64>,
}

impl At {
    pub(super) fn new(x: &Isometry3<f64>, t: &Isometry3<f64>) -> Self {
        Self {
            x: *x,
            t_inv: t.inverse(),
            rx: x.rotation.to_rotation_matrix().into_inner(),
            rt_t: t.rotation.to_rotation_matrix().into_inner().transpose(),
        }
    }
}

/// Residual of one pose and (with `jacobian`) its Jacobian at (X, T).
pub(super) fn residual_jacobian(
    hi: &Isometry3<f64>,
    ci: &Isometry3<f64>,
    at: &At,
    jacobian: bool,
) -> (Residual, Jacobian) {
    let e = at.t_inv * hi * at.x * ci;
    let theta = e.rotation.scaled_axis();
    let te = e.translation.vector;
    let mut r = Residual::zeros();
    r.fixed_rows_mut::<3>(0).copy_from(&theta);
    r.fixed_rows_mut::<3>(3).copy_from(&te);
    let mut j = Jacobian::zeros();
    if !jacobian {
        return (r, j);
    }
    let (rx, rt_t) = (at.rx, at.rt_t);
    let jr_inv = Matrix3::identity() + skew(&theta) * 0.5;
    let rc = ci.rotation.to_rotation_matrix().into_inner();
    let re = e.rotation.to_rotation_matrix().into_inner();
    let rh = hi.rotation.to_rotation_matrix().into_inner();
    let thx = rt_t * rh * rx;
    j.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(jr_inv * rc.transpose()));
    j.fixed_view_mut::<3, 3>(0, 9)
        .copy_from(&(-jr_inv * re.transpose()));
    j.fixed_view_mut::<3, 3>(3, 0).copy_from(&thx);
    j.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(-thx * skew(&ci.translation.vector)));
    j.fixed_view_mut::<3, 3>(3, 6)
        .copy_from(&(-Matrix3::identity()));
    j.fixed_view_mut::<3, 3>(3, 9).copy_from(&skew(&te));
    (r, j)
}

/// What a stage minimises: the rotation rows unweighted over the rotations, all rows whitened
/// over the translations, or all rows whitened plus `μ Σ |θᵢ|²` over everything.
#[derive(Clone, Copy)]
enum Stage<'a> {
    Rotation,
    Translation(&'a [Matrix6<f64>]),
    Joint(&'a [Matrix6<f64>], f64),
}

/// All twelve columns.
const ALL_COLUMNS: [usize; 12] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11];

impl Stage<'_> {
    fn columns(&self) -> &'static [usize] {
        match self {
            Stage::Rotation => &ROTATION_COLUMNS,
            Stage::Translation(_) => &TRANSLATION_COLUMNS,
            Stage::Joint(..) => &ALL_COLUMNS,
        }
    }

    /// The residual and Jacobian rows this stage sees for pose `i`.
    fn rows(&self, i: usize, r: Residual, j: Jacobian) -> (Residual, Jacobian) {
        match self {
            Stage::Rotation => {
                let (mut r, mut j) = (r, j);
                r.fixed_rows_mut::<3>(3).fill(0.0);
                j.fixed_rows_mut::<3>(3).fill(0.0);
                (r, j)
            }
            Stage::Translation(w) | Stage::Joint(w, _) => (w[i] * r, w[i] * j),
        }
    }
}

/// Cost and (with `jacobian`) the normal equations of a stage over its six columns.
fn normal_equations(
    d: Data<'_>,
    x: &Isometry3<f64>,
    t: &Isometry3<f64>,
    stage: Stage<'_>,
    jacobian: bool,
) -> (f64, M12, V12) {
    let cols = stage.columns();
    let (mut jtj, mut jtr) = (M12::zeros(), V12::zeros());
    let mut cost = 0.0;
    let mu = match stage {
        Stage::Joint(_, mu) => mu,
        _ => 0.0,
    };
    let at = At::new(x, t);
    for (i, (hi, ci)) in d.h.iter().zip(d.c).enumerate() {
        let (r0, j0) = residual_jacobian(hi, ci, &at, jacobian);
        let (r, mut j) = stage.rows(i, r0, j0);
        let theta = r0.fixed_rows::<3>(0);
        cost += r.norm_squared() + mu * theta.norm_squared();
        if jacobian {
            // Columns outside the stage are held fixed.
            for k in (0..12).filter(|k| !cols.contains(k)) {
                j.column_mut(k).fill(0.0);
            }
            // jtj += jᵀ j, jtr += jᵀ r in place (no 12 x 12 temporaries).
            jtj.gemm_tr(1.0, &j, &j, 1.0);
            jtr.gemv_tr(1.0, &j, &r, 1.0);
            if mu > 0.0 {
                let jt = j0.fixed_rows::<3>(0);
                jtj.gemm_tr(mu, &jt, &jt, 1.0);
                jtr.gemv_tr(mu, &jt, &theta, 1.0);
            }
        }
    }
    // Unit diagonal on the fixed columns keeps the system regular (their step is zero).
    for k in (0..12).filter(|k| !cols.contains(k)) {
        jtj[(k, k)] = 1.0;
    }
    (cost, jtj, jtr)
}

/// `Lᵢ⁻¹` of every pose's residual covariance at (X, T) under `noise` (see the module docs);
/// `None` when a covariance is not positive definite.
pub(super) fn whitening(
    d: Data<'_>,
    x: &Isometry3<f64>,
    t: &Isometry3<f64>,
    noise: Noise,
) -> Option<Vec<Matrix6<f64>>> {
    covariances(d, x, t, noise)
        .iter()
        .map(|sigma| sigma.cholesky()?.l().try_inverse())
        .collect()
}

/// Every pose's 6 x 6 residual covariance `Σᵢ` at (X, T) under `noise`.
pub(super) fn covariances(
    d: Data<'_>,
    x: &Isometry3<f64>,
    t: &Isometry3<f64>,
    noise: Noise,
) -> Vec<Matrix6<f64>> {
    let setup = d.setup;
    let (vr, vt) = (noise.rotation.powi(2), noise.translation.powi(2));
    let rx = x.rotation.to_rotation_matrix().into_inner();
    let rt_t = t.rotation.to_rotation_matrix().into_inner().transpose();
    let spread = |m: &Matrix6<f64>| {
        let mut d = *m;
        for k in 0..6 {
            let v = if k < 3 { vr } else { vt };
            d.column_mut(k).scale_mut(v);
        }
        d * m.transpose()
    };
    d.h.iter()
        .zip(d.c)
        .map(|(hi, ci)| {
            let rh = hi.rotation.to_rotation_matrix().into_inner();
            let w = x * ci;
            let rw = w.rotation.to_rotation_matrix().into_inner();
            let m = rt_t * rh;
            // Residual response to the robot side's (δ_H, ε_H) and the camera's (δ_C, ε_C).
            let mut jh = Matrix6::zeros();
            jh.fixed_view_mut::<3, 3>(0, 0).copy_from(&rw.transpose());
            jh.fixed_view_mut::<3, 3>(3, 0)
                .copy_from(&(-m * skew(&w.translation.vector)));
            jh.fixed_view_mut::<3, 3>(3, 3).copy_from(&rt_t);
            if setup == Setup::EyeToHand {
                let mut k = Matrix6::zeros();
                k.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-rh.transpose()));
                k.fixed_view_mut::<3, 3>(3, 0)
                    .copy_from(&skew(&hi.translation.vector));
                k.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-rh));
                jh *= k;
            }
            let mut jc = Matrix6::zeros();
            jc.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&Matrix3::identity());
            jc.fixed_view_mut::<3, 3>(3, 3).copy_from(&(m * rx));
            spread(&jh) + spread(&jc)
        })
        .collect()
}

fn retract(p: &Isometry3<f64>, rho: Vector3<f64>, phi: Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(p.translation.vector + p.rotation * rho),
        p.rotation * UnitQuaternion::from_scaled_axis(phi),
    )
}

/// The sum of squared whitened residuals at (X, T).
pub(super) fn whitened_cost(
    d: Data<'_>,
    x: &Isometry3<f64>,
    t: &Isometry3<f64>,
    w: &[Matrix6<f64>],
) -> f64 {
    normal_equations(d, x, t, Stage::Translation(w), false).0
}

/// Refines `x0` in the stages of the module docs. Input checks as [`super::motions`] (without
/// the axis check, which the closed form that produced `x0` made). The result carries its
/// [`super::HandEyeUncertainty`].
pub fn refine(
    robot_poses: &[Isometry3<f64>],
    target_poses: &[Isometry3<f64>],
    setup: Setup,
    x0: &Isometry3<f64>,
    options: &RefineOptions,
) -> Result<HandEyeResult> {
    check_inputs(robot_poses, target_poses)?;
    crate::error::check_poses("initial X", std::slice::from_ref(x0))?;
    let o = options;
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !(positive(o.rotation_sigma) && positive(o.translation_sigma)) {
        return Err(CalibError::InvalidArgument(format!(
            "refinement noise levels must be positive, got {} rad and {} m",
            o.rotation_sigma, o.translation_sigma
        )));
    }
    let not_positive_definite = || CalibError::Degenerate {
        what: "hand-eye refinement",
        reason: "a residual covariance is not positive definite".into(),
    };
    let h = robot_side(robot_poses, setup);
    let c = target_poses;
    let d = Data { h: &h, c, setup };
    let ts: Vec<_> = h.iter().zip(c).map(|(h, c)| h * x0 * c).collect();
    let (x, t, mut iterations) = minimise(d, *x0, mean_pose(&ts), Stage::Rotation, o);
    let prior = Noise {
        rotation: o.rotation_sigma,
        translation: o.translation_sigma,
    };
    let w = whitening(d, &x, &t, prior).ok_or_else(not_positive_definite)?;
    let (mut x, mut t, it) = minimise(d, x, t, Stage::Translation(&w), o);
    iterations += it;
    let mut noise = prior;
    if o.estimate_noise {
        for _ in 0..NOISE_ROUNDS {
            noise = super::uncertainty::estimate_noise(d, &x, &t);
            let w = whitening(d, &x, &t, noise).ok_or_else(not_positive_definite)?;
            let (xn, tn, it) = minimise(d, x, t, Stage::Translation(&w), o);
            (x, t) = (xn, tn);
            iterations += it;
        }
    }
    // Stage 4: the joint optimum with the least extra rotation weight that keeps the rotation
    // residual at or below the closed form's.
    let w = whitening(d, &x, &t, noise).ok_or_else(not_positive_definite)?;
    let start_cost = {
        let ts: Vec<_> = h.iter().zip(c).map(|(h, c)| h * x0 * c).collect();
        let (rot, _) = residual_rms(&ts, &mean_pose(&ts));
        rot * rot * h.len() as f64
    };
    let (xj, tj, mu, it) = joint(d, (x, t), &w, noise.rotation, start_cost, o);
    (x, t) = (xj, tj);
    iterations += it;
    let ts: Vec<_> = h.iter().zip(c).map(|(h, c)| h * x * c).collect();
    let (rotation_rms, translation_rms) = residual_rms(&ts, &t);
    let uncertainty = uncertainty(d, &x, &t, noise, mu, !o.estimate_noise).ok_or_else(|| {
        CalibError::Degenerate {
            what: "hand-eye refinement",
            reason: "the information matrix of X and T is singular".into(),
        }
    })?;
    Ok(HandEyeResult {
        x,
        target: t,
        rotation_rms,
        translation_rms,
        iterations,
        uncertainty: Some(uncertainty),
    })
}

/// Rotation cost `Σ |θᵢ|²` at (X, T).
fn rotation_cost(d: Data<'_>, x: &Isometry3<f64>, t: &Isometry3<f64>) -> f64 {
    normal_equations(d, x, t, Stage::Rotation, false).0
}

/// Rounds of noise estimation and reweighted translation stage.
const NOISE_ROUNDS: usize = 2;

/// A stage has converged when a step lowers its cost by less than this fraction.
const RELATIVE_DECREASE: f64 = 1e-10;

/// Largest extra rotation weight tried, relative to the rotation rows' own `1 / (2 σ_r²)`: at
/// this weight the joint optimum is the staged one to within its noise.
const MAX_ROTATION_WEIGHT: f64 = 1e6;

/// Stage 4 of the module docs from the staged solution (whose rotation cost is at most
/// `start_cost`): the joint whitened optimum if its rotation cost stays at most `start_cost`,
/// else the one with the smallest extra weight `μ` on `Σ |θᵢ|²` that does (bisection in
/// log μ; the staged solution is within the budget). Returns X, T, μ and the iterations.
fn joint(
    d: Data<'_>,
    staged: (Isometry3<f64>, Isometry3<f64>),
    w: &[Matrix6<f64>],
    sigma_r: f64,
    start_cost: f64,
    o: &RefineOptions,
) -> (Isometry3<f64>, Isometry3<f64>, f64, usize) {
    let unit = 1.0 / (2.0 * sigma_r * sigma_r);
    let allowed = start_cost * (1.0 + 1e-12) + 1e-300;
    let mut iterations = 0;
    let (x0, t0, it) = minimise(d, staged.0, staged.1, Stage::Joint(w, 0.0), o);
    iterations += it;
    if rotation_cost(d, &x0, &t0) <= allowed {
        return (x0, t0, 0.0, iterations);
    }
    let mut feasible = staged;
    let mut best_mu = MAX_ROTATION_WEIGHT * unit;
    let (mut lo, mut hi) = ((1e-3f64).ln(), MAX_ROTATION_WEIGHT.ln());
    // Predict the weight from the quadratic model of both costs at the staged solution, and
    // try it (a little heavier, to land within the budget) before bisecting.
    if let Some(s_pred) = predicted_weight(d, staged, w, unit, allowed, (lo, hi)) {
        let s_try = (s_pred + PREDICTION_MARGIN).min(hi);
        let mu = s_try.exp() * unit;
        let (xm, tm, it) = minimise(d, staged.0, staged.1, Stage::Joint(w, mu), o);
        iterations += it;
        if rotation_cost(d, &xm, &tm) <= allowed {
            feasible = (xm, tm);
            best_mu = mu;
            hi = s_try;
            lo = lo.max(s_pred - 2.0 * PREDICTION_MARGIN);
        } else {
            lo = s_try;
        }
    }
    // Bisection in ln(μ / unit), warm-started from the last solution within the budget.
    let steps = if hi - lo < 1.0 { 2 } else { JOINT_SEARCH_STEPS };
    for _ in 0..steps {
        let mid = 0.5 * (lo + hi);
        let mu = mid.exp() * unit;
        let (xm, tm, it) = minimise(d, feasible.0, feasible.1, Stage::Joint(w, mu), o);
        iterations += it;
        if rotation_cost(d, &xm, &tm) <= allowed {
            feasible = (xm, tm);
            best_mu = mu;
            hi = mid;
        } else {
            lo = mid;
        }
    }
    (feasible.0, feasible.1, best_mu, iterations)
}

/// The predicted `ln(μ / unit)` is tried this much heavier (a factor 1.35 in μ).
const PREDICTION_MARGIN: f64 = 0.3;

/// `ln(μ / unit)` at which the quadratic model at the staged solution (Gauss–Newton step of
/// `Σ rᵢᵀ Σᵢ⁻¹ rᵢ + μ Σ |θᵢ|²`, rotation cost to second order) reaches the budget `allowed`,
/// by bisection on the model within `range`; `None` when the model has no crossing there.
fn predicted_weight(
    d: Data<'_>,
    staged: (Isometry3<f64>, Isometry3<f64>),
    w: &[Matrix6<f64>],
    unit: f64,
    allowed: f64,
    range: (f64, f64),
) -> Option<f64> {
    let (x, t) = (&staged.0, &staged.1);
    let (_, h0, g0) = normal_equations(d, x, t, Stage::Joint(w, 0.0), true);
    let (_, h1, g1) = normal_equations(d, x, t, Stage::Joint(w, 1.0), true);
    let (h_rot, g_rot) = (h1 - h0, g1 - g0);
    let base = rotation_cost(d, x, t);
    let model = |s: f64| -> Option<f64> {
        let mu = s.exp() * unit;
        let step = -(h0 + h_rot * mu).cholesky()?.solve(&(g0 + g_rot * mu));
        Some(base + 2.0 * g_rot.dot(&step) + step.dot(&(h_rot * step)))
    };
    let (mut lo, mut hi) = range;
    if model(lo)? <= allowed || model(hi)? > allowed {
        return None;
    }
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if model(mid)? <= allowed {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// Bisection steps of the search for the extra rotation weight without a usable prediction.
const JOINT_SEARCH_STEPS: usize = 6;

/// Damped Gauss–Newton of one stage from (X, T): the optimum and the iterations. Only steps
/// that do not raise the stage's cost are taken.
fn minimise(
    d: Data<'_>,
    mut x: Isometry3<f64>,
    mut t: Isometry3<f64>,
    stage: Stage<'_>,
    o: &RefineOptions,
) -> (Isometry3<f64>, Isometry3<f64>, usize) {
    let mut lambda = 1e-6;
    let mut iterations = 0;
    let (mut cost, mut jtj, mut jtr) = normal_equations(d, &x, &t, stage, true);
    while iterations < o.max_iterations {
        iterations += 1;
        let mut a = jtj;
        for k in 0..12 {
            a[(k, k)] += lambda * jtj[(k, k)].max(1e-12);
        }
        let Some(ch) = a.cholesky() else {
            lambda *= 10.0;
            if lambda > 1e12 {
                break;
            }
            continue;
        };
        let step = -ch.solve(&jtr);
        let xn = retract(
            &x,
            step.fixed_rows::<3>(0).into_owned(),
            step.fixed_rows::<3>(3).into_owned(),
        );
        let tn = retract(
            &t,
            step.fixed_rows::<3>(6).into_owned(),
            step.fixed_rows::<3>(9).into_owned(),
        );
        let (cn, jtj_n, jtr_n) = normal_equations(d, &xn, &tn, stage, true);
        if cn <= cost {
            x = xn;
            t = tn;
            let done = step.norm() < o.step_tolerance || cost - cn <= RELATIVE_DECREASE * cost;
            (cost, jtj, jtr) = (cn, jtj_n, jtr_n);
            lambda = (lambda * 0.1).max(1e-12);
            if done {
                break;
            }
        } else {
            lambda *= 10.0;
            if lambda > 1e12 {
                break;
            }
        }
    }
    (x, t, iterations)
}
