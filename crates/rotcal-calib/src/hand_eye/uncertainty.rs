//! Noise levels and covariance of a refined hand–eye solution.
//!
//! Noise per case: `σ_r` from the rotation residuals (`3n − 6` degrees of freedom: 3n
//! equations, the rotations of X and T), `σ_t` from the whitened residuals (`6n − 12`: 6n
//! equations, X and T). The refinement's result minimises `Σ rᵢᵀ Σᵢ⁻¹ rᵢ + μ Σ |θᵢ|²`
//! (whitened residuals plus the extra rotation weight `μ` it settled on, `μ → ∞` being the
//! staged solution); linearised there, `δp = −H⁻¹ Σ Aᵢ εᵢ` with
//! `H = Σ Jᵢᵀ Σᵢ⁻¹ Jᵢ + μ J_θᵢᵀ J_θᵢ` and `Aᵢ = Jᵢᵀ Σᵢ⁻¹ + μ J_θᵢᵀ P_θ`, so the covariance of
//! the estimate is `H⁻¹ (Σ Aᵢ Σᵢ Aᵢᵀ) H⁻¹` (the plain `H⁻¹` for `μ = 0`).

use nalgebra::{Isometry3, Matrix3, Matrix6, SMatrix, Vector3};

use super::refine::{covariances, residual_jacobian, whitened_cost, whitening, At, Data, Residual};

/// Per-pose noise levels (per axis, robot and camera poses alike).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    /// Rotation noise, rad per axis.
    pub rotation: f64,
    /// Translation noise, m per axis.
    pub translation: f64,
}

/// The uncertainty of a refined X.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandEyeUncertainty {
    /// Covariance of `(φ, δt)`: the rotation error of X as a rotation vector in X's own frame
    /// (`R_X exp φ`, rad) and the error of its translation in the parent frame (m).
    pub covariance: Matrix6<f64>,
    /// Standard deviation of the rotation per axis of X's frame, rad.
    pub rotation_std: Vector3<f64>,
    /// Standard deviation of the translation per axis of the parent frame, m.
    pub translation_std: Vector3<f64>,
    /// `√tr` of the rotation block: the RMS rotation error to expect, rad.
    pub rotation_sigma: f64,
    /// `√tr` of the translation block: the RMS translation error to expect, m.
    pub translation_sigma: f64,
    /// The per-pose noise levels the covariance rests on (estimated, or the options' scaled by
    /// the variance factor).
    pub noise: Noise,
    /// Degrees of freedom of the rotation residuals, `3n − 6`.
    pub rotation_dof: usize,
    /// Degrees of freedom of all residuals, `6n − 12`.
    pub dof: usize,
}

/// Smallest noise level considered (rad or m): exact data would make the weights singular.
const NOISE_FLOOR: f64 = 1e-9;

/// `Σ rᵢᵀ Σᵢ⁻¹ rᵢ` for `Σᵢ = vr Aᵢ + vt Bᵢ` (infinite when a `Σᵢ` is not positive definite).
fn chi2(r: &[Residual], a: &[Matrix6<f64>], b: &[Matrix6<f64>], vr: f64, vt: f64) -> f64 {
    let mut sum = 0.0;
    for ((ri, ai), bi) in r.iter().zip(a).zip(b) {
        let Some(ch) = (ai * vr + bi * vt).cholesky() else {
            return f64::INFINITY;
        };
        sum += ri.dot(&ch.solve(ri));
    }
    sum
}

/// The noise levels of this case at (X, T): `σ_r² = Σ |θᵢ|² / (2 (3n − 6))` (the rotation
/// residual's covariance is `2 σ_r² I`), then `σ_t` such that the whitened residuals have
/// `χ² = 6n − 12` (bisection in log σ_t; the bounds 1e-9 m and 1 m when none fits).
pub(super) fn estimate_noise(d: Data<'_>, x: &Isometry3<f64>, t: &Isometry3<f64>) -> Noise {
    let n = d.h.len();
    let at = At::new(x, t);
    let r: Vec<Residual> =
        d.h.iter()
            .zip(d.c)
            .map(|(hi, ci)| residual_jacobian(hi, ci, &at, false).0)
            .collect();
    let rot2: f64 = r
        .iter()
        .map(|ri| ri.fixed_rows::<3>(0).norm_squared())
        .sum();
    let sr = (rot2 / (2.0 * (3 * n - 6) as f64)).sqrt().max(NOISE_FLOOR);
    let unit = |rotation, translation| Noise {
        rotation,
        translation,
    };
    let a = covariances(d, x, t, unit(1.0, 0.0));
    let b = covariances(d, x, t, unit(0.0, 1.0));
    let target = (6 * n - 12) as f64;
    let vr = sr * sr;
    let f = |log_s: f64| chi2(&r, &a, &b, vr, (2.0 * log_s).exp()) - target;
    let (mut lo, mut hi) = (NOISE_FLOOR.ln(), 0.0);
    let st = if f(lo) <= 0.0 {
        NOISE_FLOOR
    } else if f(hi) >= 0.0 {
        1.0
    } else {
        // χ² falls as σ_t grows; 12 halvings of the log range: 0.5 % in σ_t.
        for _ in 0..12 {
            let mid = 0.5 * (lo + hi);
            if f(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        (0.5 * (lo + hi)).exp()
    };
    unit(sr, st)
}

/// The covariance of the estimate at (X, T) under `noise` (see the module docs), for the
/// joint optimum with the extra rotation weight `mu`; with `scale`, `noise` is first scaled by
/// the variance factor `χ² / (6n − 12)`. `None` when the information matrix is singular.
pub(super) fn uncertainty(
    d: Data<'_>,
    x: &Isometry3<f64>,
    t: &Isometry3<f64>,
    noise: Noise,
    mu: f64,
    scale: bool,
) -> Option<HandEyeUncertainty> {
    let n = d.h.len();
    let dof = 6 * n - 12;
    let noise = if scale {
        let w = whitening(d, x, t, noise)?;
        let f = (whitened_cost(d, x, t, &w) / dof as f64).sqrt();
        Noise {
            rotation: noise.rotation * f,
            translation: noise.translation * f,
        }
    } else {
        noise
    };
    let sigma = covariances(d, x, t, noise);
    type M12 = SMatrix<f64, 12, 12>;
    let mut info = M12::zeros();
    let mut gains = Vec::with_capacity(n);
    let at = At::new(x, t);
    for ((hi, ci), s) in d.h.iter().zip(d.c).zip(&sigma) {
        let (_, j) = residual_jacobian(hi, ci, &at, true);
        let w = s.cholesky()?.inverse();
        // δp = −H⁻¹ Σ Aᵢ εᵢ with Aᵢ = Jᵢᵀ Wᵢ + μ Jᵢᵀ P_θ (P_θ: the rotation rows).
        let mut a = j.transpose() * w;
        let mut jt = j;
        jt.fixed_rows_mut::<3>(3).fill(0.0);
        a += jt.transpose() * mu;
        let wj = w * j;
        info.gemm_tr(1.0, &j, &wj, 1.0);
        info.gemm_tr(mu, &jt, &jt, 1.0);
        gains.push(a);
    }
    let info_inv = info.try_inverse()?;
    let mut middle = M12::zeros();
    for (a, s) in gains.iter().zip(&sigma) {
        middle += a * s * a.transpose();
    }
    // Covariance of (ρ_X, φ_X, ρ_T, φ_T).
    let cov = info_inv * middle * info_inv.transpose();
    let rx: Matrix3<f64> = x.rotation.to_rotation_matrix().into_inner();
    let c_rr = cov.fixed_view::<3, 3>(0, 0).into_owned();
    let c_pp = cov.fixed_view::<3, 3>(3, 3).into_owned();
    let c_pr = cov.fixed_view::<3, 3>(3, 0).into_owned();
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&c_pp);
    out.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(c_pr * rx.transpose()));
    out.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(rx * c_pr.transpose()));
    out.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(rx * c_rr * rx.transpose()));
    let diag = |k: usize| out[(k, k)].max(0.0).sqrt();
    Some(HandEyeUncertainty {
        covariance: out,
        rotation_std: Vector3::new(diag(0), diag(1), diag(2)),
        translation_std: Vector3::new(diag(3), diag(4), diag(5)),
        rotation_sigma: (out[(0, 0)] + out[(1, 1)] + out[(2, 2)]).max(0.0).sqrt(),
        translation_sigma: (out[(3, 3)] + out[(4, 4)] + out[(5, 5)]).max(0.0).sqrt(),
        noise,
        rotation_dof: 3 * n - 6,
        dof,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hand_eye::Setup;
    use nalgebra::{Translation3, UnitQuaternion};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// True X and T, robot and camera poses.
    type Scene = (
        Isometry3<f64>,
        Isometry3<f64>,
        Vec<Isometry3<f64>>,
        Vec<Isometry3<f64>>,
    );

    /// Eye-in-hand poses as `scripts/compare/hand_eye_vs_opencv.py` draws them: 15 gripper
    /// poses 0.4 m from the target, 15-40° tilts, any yaw; the exact camera poses.
    fn scene(rng: &mut ChaCha8Rng) -> Scene {
        let x = Isometry3::from_parts(
            Translation3::new(0.02, -0.03, 0.1),
            UnitQuaternion::from_scaled_axis(Vector3::new(0.2, -0.1, 0.3)),
        );
        let t = Isometry3::from_parts(
            Translation3::new(0.6, 0.1, 0.0),
            UnitQuaternion::from_scaled_axis(Vector3::z()),
        );
        let (mut h, mut c) = (Vec::new(), Vec::new());
        for _ in 0..15 {
            let axis = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                0.0,
            )
            .normalize();
            let tilt = rng.random_range(15.0f64..40.0).to_radians();
            let yaw = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            let r = UnitQuaternion::from_scaled_axis(axis * tilt)
                * UnitQuaternion::from_scaled_axis(Vector3::z() * yaw)
                * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
            let g = Isometry3::from_parts(
                Translation3::from(t.translation.vector - r * Vector3::z() * 0.4),
                r,
            );
            c.push(x.inverse() * g.inverse() * t);
            h.push(g);
        }
        (x, t, h, c)
    }

    #[test]
    fn joint_covariance_bounds_the_staged_one() {
        // At the truth, the joint maximum likelihood (μ = 0: the Cramér–Rao bound of the
        // noise model) can only be tighter than the staged estimate (μ → ∞), and both are
        // positive definite. The medians over 200 eye-in-hand scenes at 0.3° / 0.75 mm show
        // how little room the translation leaves (printed).
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let noise = Noise {
            rotation: 0.3f64.to_radians(),
            translation: 0.75e-3,
        };
        let unit = 1.0 / (2.0 * noise.rotation * noise.rotation);
        let (mut joint_t, mut staged_t, mut joint_r, mut staged_r) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for _ in 0..200 {
            let (x, t, h, c) = scene(&mut rng);
            let d = Data {
                h: &h,
                c: &c,
                setup: Setup::EyeInHand,
            };
            let joint = uncertainty(d, &x, &t, noise, 0.0, false).unwrap();
            let staged = uncertainty(d, &x, &t, noise, 1e6 * unit, false).unwrap();
            let gap = staged.covariance - joint.covariance;
            let e = gap.symmetric_eigenvalues();
            let scale = staged.covariance.norm();
            assert!(e.min() > -1e-6 * scale, "staged − joint not PSD: {e}");
            assert!(joint.covariance.cholesky().is_some());
            joint_t.push(joint.translation_sigma);
            staged_t.push(staged.translation_sigma);
            joint_r.push(joint.rotation_sigma);
            staged_r.push(staged.rotation_sigma);
        }
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        eprintln!(
            "median √tr σ: translation joint {:.3} / staged {:.3} mm, rotation joint {:.4}° / staged {:.4}°",
            1e3 * median(&mut joint_t),
            1e3 * median(&mut staged_t),
            median(&mut joint_r).to_degrees(),
            median(&mut staged_r).to_degrees()
        );
    }
}
