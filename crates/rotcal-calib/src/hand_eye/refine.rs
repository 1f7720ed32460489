//! Nonlinear refinement of a hand–eye solution: damped Gauss–Newton (Levenberg–Marquardt
//! damping) over X and T on SE(3) × SE(3).
//!
//! Residual of pose i: `Eᵢ = T⁻¹ Hᵢ X Cᵢ`, as `rᵢ = Lᵢ⁻¹ (log R_E, t_E)`, whitened by the
//! Cholesky factor `Lᵢ` of its covariance `Σᵢ` under the noise model of [`RefineOptions`]
//! (each measured pose, robot and camera alike, off by a rotation about its own origin of
//! `σ_r` per axis and a translation of `σ_t` per axis). To first order, with `W = X Cᵢ`
//! and `M = R_Tᵀ R_H`, a robot-side error `(δ_H, ε_H)` (right-hand rotation, translation)
//! moves the residual by `(R_Wᵀ δ_H, −M [t_W]× δ_H + R_Tᵀ ε_H)` and a camera error
//! `(δ_C, ε_C)` by `(δ_C, M R_X ε_C)`; eye-to-hand maps the gripper's error through
//! `Hᵢ = Gᵢ⁻¹`: `δ_H = −R_Hᵀ δ_G`, `ε_H = [t_H]× δ_G − R_H ε_G`. A robot rotation error
//! thus shifts the target by its lever arm `t_W` (tenths of a metre), correlated with the
//! rotation residual; weighting rotation and translation separately would ignore that and
//! lose accuracy to the closed forms. `Σᵢ` is evaluated at the closed-form start and again
//! at the first optimum, followed by a second pass. Increments act on
//! the right, `X ← (t_X + R_X ρ_X, R_X exp φ_X)` and likewise for T; the Jacobian blocks are
//! (with `W = Hᵢ X Cᵢ` and `J_r⁻¹ ≈ I + ½ [θ]×`):
//!
//! ```text
//! ∂ log R_E / ∂φ_X = J_r⁻¹ R_Cᵀ          ∂ log R_E / ∂φ_T = −J_r⁻¹ R_Eᵀ
//! ∂ t_E / ∂ρ_X = R_Tᵀ R_H R_X           ∂ t_E / ∂φ_X = −R_Tᵀ R_H R_X [t_C]×
//! ∂ t_E / ∂ρ_T = −I                      ∂ t_E / ∂φ_T = [t_E]×
//! ```

use nalgebra::{
    Isometry3, Matrix3, Matrix6, SMatrix, SVector, Translation3, UnitQuaternion, Vector3,
};
use rotcal_core::math::skew;

use super::{check_inputs, mean_pose, residual_rms, robot_side, HandEyeResult, Setup};
use crate::error::{CalibError, Result};

/// Settings of [`refine`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefineOptions {
    /// Expected rotation noise of each robot and camera pose, rad per axis (default 0.1°).
    pub rotation_sigma: f64,
    /// Expected translation noise of each robot and camera pose, m per axis (default 0.5 mm).
    pub translation_sigma: f64,
    /// Iteration cap (default 50).
    pub max_iterations: usize,
    /// Stop when the step is below this (rad / m, default 1e-12).
    pub step_tolerance: f64,
}

impl Default for RefineOptions {
    fn default() -> Self {
        Self {
            rotation_sigma: 0.1f64.to_radians(),
            translation_sigma: 0.5e-3,
            max_iterations: 50,
            step_tolerance: 1e-12,
        }
    }
}

type M12 = SMatrix<f64, 12, 12>;
type V12 = SVector<f64, 12>;

/// Normal equations and cost at (X, T).
fn normal_equations(
    h: &[Isometry3<f64>],
    c: &[Isometry3<f64>],
    x: &Isometry3<f64>,
    t: &Isometry3<f64>,
    whiten: &[Matrix6<f64>],
    with_jacobian: bool,
) -> (f64, M12, V12) {
    let t_inv = t.inverse();
    let rx = x.rotation.to_rotation_matrix().into_inner();
    let rt_t = t.rotation.to_rotation_matrix().into_inner().transpose();
    let (mut jtj, mut jtr) = (M12::zeros(), V12::zeros());
    let mut cost = 0.0;
    for ((hi, ci), w) in h.iter().zip(c).zip(whiten) {
        let e = t_inv * hi * x * ci;
        let theta = e.rotation.scaled_axis();
        let te = e.translation.vector;
        let mut r = SVector::<f64, 6>::zeros();
        r.fixed_rows_mut::<3>(0).copy_from(&theta);
        r.fixed_rows_mut::<3>(3).copy_from(&te);
        let r = w * r;
        cost += r.norm_squared();
        if !with_jacobian {
            continue;
        }
        let jr_inv = Matrix3::identity() + skew(&theta) * 0.5;
        let rc = ci.rotation.to_rotation_matrix().into_inner();
        let re = e.rotation.to_rotation_matrix().into_inner();
        let rh = hi.rotation.to_rotation_matrix().into_inner();
        let thx = rt_t * rh * rx;
        let mut j = SMatrix::<f64, 6, 12>::zeros();
        // columns: ρ_X (0..3), φ_X (3..6), ρ_T (6..9), φ_T (9..12)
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
        let j = w * j;
        jtj += j.transpose() * j;
        jtr += j.transpose() * r;
    }
    (cost, jtj, jtr)
}

/// `Lᵢ⁻¹` of every pose's residual covariance at (X, T) (see the module docs); `None` when a
/// covariance is not positive definite.
fn whitening(
    h: &[Isometry3<f64>],
    c: &[Isometry3<f64>],
    x: &Isometry3<f64>,
    t: &Isometry3<f64>,
    setup: Setup,
    o: &RefineOptions,
) -> Option<Vec<Matrix6<f64>>> {
    let (vr, vt) = (o.rotation_sigma.powi(2), o.translation_sigma.powi(2));
    let rx = x.rotation.to_rotation_matrix().into_inner();
    let rt_t = t.rotation.to_rotation_matrix().into_inner().transpose();
    let noise = |m: &SMatrix<f64, 6, 6>| {
        let mut d = *m;
        for k in 0..6 {
            let v = if k < 3 { vr } else { vt };
            d.column_mut(k).scale_mut(v);
        }
        d * m.transpose()
    };
    h.iter()
        .zip(c)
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
            let sigma = noise(&jh) + noise(&jc);
            let l = sigma.cholesky()?.l();
            l.try_inverse()
        })
        .collect()
}

fn retract(p: &Isometry3<f64>, rho: Vector3<f64>, phi: Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(p.translation.vector + p.rotation * rho),
        p.rotation * UnitQuaternion::from_scaled_axis(phi),
    )
}

/// Refines `x0` by minimising the weighted pose residuals over X and T (see the module
/// docs). Input checks as [`super::motions`] (without the axis check, which the closed form
/// that produced `x0` made).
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
    let h = robot_side(robot_poses, setup);
    let c = target_poses;
    let mut x = *x0;
    let ts: Vec<_> = h.iter().zip(c).map(|(h, c)| h * x * c).collect();
    let mut t = mean_pose(&ts);
    let mut iterations = 0;
    for _pass in 0..2 {
        let Some(w) = whitening(&h, c, &x, &t, setup, o) else {
            return Err(CalibError::Degenerate {
                what: "hand-eye refinement",
                reason: "a residual covariance is not positive definite".into(),
            });
        };
        let (xn, tn, it) = minimise(&h, c, x, t, &w, o);
        (x, t) = (xn, tn);
        iterations += it;
    }
    let ts: Vec<_> = h.iter().zip(c).map(|(h, c)| h * x * c).collect();
    let (rotation_rms, translation_rms) = residual_rms(&ts, &t);
    Ok(HandEyeResult {
        x,
        target: t,
        rotation_rms,
        translation_rms,
        iterations,
    })
}

/// Damped Gauss–Newton from (X, T) with fixed whitening: the optimum and the iterations.
fn minimise(
    h: &[Isometry3<f64>],
    c: &[Isometry3<f64>],
    mut x: Isometry3<f64>,
    mut t: Isometry3<f64>,
    w: &[Matrix6<f64>],
    o: &RefineOptions,
) -> (Isometry3<f64>, Isometry3<f64>, usize) {
    let mut lambda = 1e-6;
    let mut iterations = 0;
    let (mut cost, mut jtj, mut jtr) = normal_equations(h, c, &x, &t, w, true);
    while iterations < o.max_iterations {
        iterations += 1;
        let mut a = jtj;
        for k in 0..12 {
            a[(k, k)] += lambda * jtj[(k, k)].max(1e-12);
        }
        let Some(ch) = a.cholesky() else {
            lambda *= 10.0;
            continue;
        };
        let d = -ch.solve(&jtr);
        let rho_x = d.fixed_rows::<3>(0).into_owned();
        let phi_x = d.fixed_rows::<3>(3).into_owned();
        let rho_t = d.fixed_rows::<3>(6).into_owned();
        let phi_t = d.fixed_rows::<3>(9).into_owned();
        let xn = retract(&x, rho_x, phi_x);
        let tn = retract(&t, rho_t, phi_t);
        let (cn, _, _) = normal_equations(h, c, &xn, &tn, w, false);
        if cn <= cost {
            x = xn;
            t = tn;
            let done = d.norm() < o.step_tolerance || cost - cn <= 1e-15 * cost;
            (cost, jtj, jtr) = normal_equations(h, c, &x, &t, w, true);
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
