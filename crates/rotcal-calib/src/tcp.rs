//! Tool length and TCP calibration (paper §3.1.2): the closed form for d6 (eq. 35, corrected)
//! and the general least-squares pivot calibration.
//!
//! # The closed form for d6, derived for modified D-H
//!
//! The paper multiplies `⁰T₆ = ⁰T₁ ¹T₂ ²T₃ ³T₄ ⁴T₅ ⁵T₆` by `[⁰T₁]⁻¹` on the left and `[⁵T₆]⁻¹` on
//! the right (eq. 33) and equates the (2,4) elements (eq. 34). For a modified-D-H arm of the
//! paper's Table 1 type (rotcal6) the elements are:
//!
//! * Right side: `⁵T₆ = RotX(α₅) RotZ(θ₆) TransZ(d₆)` (a₅ = 0), so the frame-5 origin is
//!   `o₅ = p − d₆ a`, with `p` the TCP (tool tip on the z₆ axis, d₆ its distance from the wrist
//!   centre) and `a` the z₆ axis (`a_x, a_y, a_z` of eq. 2; it does not depend on d₆). With
//!   `⁰T₁ = RotZ(θ₁) TransZ(d₁)` (a₀ = α₀ = 0) the (2,4) element of the left side is the y₁
//!   coordinate of o₅: `y₁ = −s₁ x + c₁ y`, i.e.
//!   `c₁ p_y − s₁ p_x − d₆ (c₁ a_y − s₁ a_x)`.
//! * Left side of eq. 33's equality, `¹T₂ ²T₃ ³T₄ ⁴T₅`: the y₁ coordinate of o₅ built link by
//!   link. With α₁ = ∓90° the axis z₂ is `±y₁` (its y₁ component is `σ = −sin α₁`); α₂ = 0
//!   keeps z₃ ∥ z₂; every `a` step runs along an x axis, which is perpendicular to z₂ for
//!   links 2 and 3; α₃ = ±90° turns z₄ perpendicular to z₃, and a₄ = d₅ = 0. Only d₂ and d₃
//!   move along y₁: the element is `σ (d₂ + d₃)` whatever θ₂ … θ₅ are.
//!
//! Hence the corrected eq. (34) and (35):
//!
//! ```text
//! c₁ p_y − s₁ p_x − d₆ (c₁ a_y − s₁ a_x) = σ (d₂ + d₃)
//! d₆ = (c₁ p_y − s₁ p_x − σ (d₂ + d₃)) / (c₁ a_y − s₁ a_x)
//! ```
//!
//! The paper prints the denominator as `a_y c₁ + a_x s₁`: that is not the y₁ component of `a`
//! (its own numerator projects `p` with `−s₁`), so its sign of the `a_x s₁` term is wrong; its
//! right side `d₃` is the PUMA name of the offset (for rotcal6 σ (d₂ + d₃) = 0). The
//! denominator is the component of the tool axis normal to the arm plane: a tool pointing
//! within the arm plane (e.g. straight down with θ₄ = 0) does not reveal d₆ through this
//! equation, so the touches must tilt the tool sideways. [`d6_closed_form`] combines several
//! touches in the least-squares sense, `d₆ = Σ nᵢ mᵢ / Σ mᵢ²`.
//!
//! # Pivot calibration
//!
//! The TCP is touched to one fixed point `p` from N >= 4 flange poses `(Rᵢ, pᵢ)`:
//! `Rᵢ t + pᵢ = p` for the tool offset `t` (flange frame), i.e. the stacked system
//! `[Rᵢ  −I] (t; p) = −pᵢ`, solved through its closed-form normal equations; see
//! [`pivot_calibration`].

use nalgebra::{
    Isometry3, Matrix3, Matrix6, Point3, SymmetricEigen, UnitQuaternion, Vector3, Vector6,
};

use crate::error::{CalibError, Result};
use crate::mdh::MdhArm;

/// Condition number of the stacked pivot system above which it counts as rank deficient.
const MAX_CONDITION: f64 = 1e4;

/// Structural tolerance of [`d6_closed_form`]'s checks on the D-H table.
const STRUCTURE_TOL: f64 = 1e-12;

/// One touch for [`d6_closed_form`]: joint values and the tip position they reach.
#[derive(Debug, Clone, PartialEq)]
pub struct D6Touch {
    /// Measured joint values (six).
    pub q: Vec<f64>,
    /// The known tool-tip position in the world frame (e.g. a measured calibration-rod tip).
    pub tip: Point3<f64>,
}

/// Result of [`d6_closed_form`].
#[derive(Debug, Clone, PartialEq)]
pub struct D6Estimate {
    /// Distance from the wrist centre (frame-5 origin) to the tool tip along z₆, m: d₆ of the
    /// paper "after installing the end effector".
    pub d6: f64,
    /// Per-touch residual of the corrected eq. (34), m.
    pub residuals: Vec<f64>,
    /// Per-touch denominator `c₁ a_y − s₁ a_x` (the tool-axis component normal to the arm plane).
    pub sensitivity: Vec<f64>,
}

/// The corrected closed form of eq. (35) (see the module docs) for arms of the paper's Table 1
/// structure; least squares over all touches. The arm's own d₆ and tool are not used (only the
/// joint angles, θ₁ and the z₆ axis enter), so the nominal model serves.
///
/// Errors: a table of another structure, no touches, non-finite values, or touches whose tool
/// axes all lie within 0.06° of the arm plane (denominators below 1e-3).
pub fn d6_closed_form(arm: &MdhArm, touches: &[D6Touch]) -> Result<D6Estimate> {
    const WHAT: &str = "closed-form d6";
    let r = &arm.rows;
    if r.len() != 6 {
        return Err(CalibError::InvalidArgument(format!(
            "{WHAT} needs a six-joint arm, got {} joints",
            r.len()
        )));
    }
    let right = |x: f64| (x.abs() - std::f64::consts::FRAC_PI_2).abs() < STRUCTURE_TOL;
    let zero = |x: f64| x.abs() < STRUCTURE_TOL;
    let checks = [
        (zero(r[0].a) && zero(r[0].alpha), "a0 = alpha0 = 0"),
        (right(r[1].alpha), "alpha1 = ±90°"),
        (zero(r[2].alpha), "alpha2 = 0 (axes 2 and 3 parallel)"),
        (right(r[3].alpha), "alpha3 = ±90°"),
        (
            zero(r[4].a) && zero(r[4].d) && right(r[4].alpha),
            "a4 = d5 = 0, alpha4 = ±90°",
        ),
        (zero(r[5].a) && right(r[5].alpha), "a5 = 0, alpha5 = ±90°"),
    ];
    if let Some((_, rule)) = checks.iter().find(|(ok, _)| !ok) {
        return Err(CalibError::InvalidArgument(format!(
            "{WHAT} applies to arms of the paper's Table 1 structure; this one breaks {rule}"
        )));
    }
    if touches.is_empty() {
        return Err(CalibError::TooFew {
            what: WHAT,
            unit: "touches",
            needed: 1,
            got: 0,
        });
    }
    let sigma = -r[1].alpha.sin();
    let rhs = sigma * (r[1].d + r[2].d);
    let base_inv = arm.base.inverse();
    let mut frames = Vec::with_capacity(7);
    let (mut num, mut den) = (Vec::new(), Vec::new());
    for (i, t) in touches.iter().enumerate() {
        crate::error::check_finite("touch tip", t.tip.coords.as_slice(), 3).map_err(|_| {
            CalibError::NonFinite {
                what: "touch tip",
                index: i,
            }
        })?;
        arm.frames_into(&t.q, &mut frames)?;
        // Everything in link_0 coordinates.
        let p = base_inv * t.tip;
        let a = base_inv.rotation * (frames[6].rotation * Vector3::z());
        let (s1, c1) = (r[0].theta_offset + t.q[0]).sin_cos();
        num.push(c1 * p.y - s1 * p.x - rhs);
        den.push(c1 * a.y - s1 * a.x);
    }
    let mm: f64 = den.iter().map(|m| m * m).sum();
    if mm < 1e-6 * den.len() as f64 {
        return Err(CalibError::Degenerate {
            what: WHAT,
            reason: "the tool axis lies in the arm plane in every touch; tilt the tool sideways"
                .into(),
        });
    }
    let d6 = num.iter().zip(&den).map(|(n, m)| n * m).sum::<f64>() / mm;
    Ok(D6Estimate {
        d6,
        residuals: num.iter().zip(&den).map(|(n, m)| n - d6 * m).collect(),
        sensitivity: den,
    })
}

/// Settings of [`pivot_calibration`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PivotOptions {
    /// Below this spread of flange orientations the calibration is refused (rad, default 5°):
    /// first the largest pairwise rotation angle, then the tilt spread of the tool axis (see
    /// [`PivotResult::rotation_spread`]).
    pub min_rotation_spread: f64,
    /// Below this tilt spread a [`PivotWarning::SmallRotationSpread`] is attached (default 30°).
    pub warn_rotation_spread: f64,
    /// Above this condition number of the stacked system a [`PivotWarning::IllConditioned`]
    /// is attached (default 1e3).
    pub warn_condition: f64,
    /// With fewer poses than this a [`PivotWarning::FewPoses`] is attached (default 6).
    pub warn_poses: usize,
    /// The stated noise of the touch positions per axis (m, default 0.5 mm): a residual sigma
    /// above [`RESIDUAL_NOISE_FACTOR`] times it attaches a [`PivotWarning::LargeResidual`]
    /// (the poses did not all touch one point, or the noise is larger than stated).
    pub noise: f64,
}

/// How many times the stated noise the residual sigma of a pivot calibration may reach
/// before [`PivotWarning::LargeResidual`].
pub const RESIDUAL_NOISE_FACTOR: f64 = 3.0;

impl Default for PivotOptions {
    fn default() -> Self {
        Self {
            min_rotation_spread: 5f64.to_radians(),
            warn_rotation_spread: 30f64.to_radians(),
            warn_condition: 1e3,
            warn_poses: 6,
            noise: 5e-4,
        }
    }
}

/// Conditions that weaken a pivot calibration without invalidating it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PivotWarning {
    /// The tool axis tilts little between the poses (spin about the tool axis does not count):
    /// the tool length is noise sensitive.
    SmallRotationSpread {
        /// The tilt spread found, rad.
        spread: f64,
    },
    /// The stacked system is badly conditioned (rotations nearly about one axis).
    IllConditioned {
        /// Its condition number.
        condition: f64,
    },
    /// Few poses: the noise level rests on `3n − 6` degrees of freedom only, so the standard
    /// deviations carry a large Student-t factor ([`PivotResult::coverage_factor`]).
    FewPoses {
        /// The number of poses.
        poses: usize,
    },
    /// The residuals are far above the stated noise ([`PivotOptions::noise`]): the poses do
    /// not all touch one point, or the noise is larger than stated.
    LargeResidual {
        /// The residual sigma per axis, m.
        sigma: f64,
        /// The stated noise, m.
        noise: f64,
    },
}

impl std::fmt::Display for PivotWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PivotWarning::SmallRotationSpread { spread } => write!(
                f,
                "small tilt spread of the tool axis ({:.1}°): the estimate is noise sensitive",
                spread.to_degrees()
            ),
            PivotWarning::IllConditioned { condition } => {
                write!(
                    f,
                    "ill-conditioned system (condition number {condition:.0})"
                )
            }
            PivotWarning::FewPoses { poses } => write!(
                f,
                "only {poses} poses: the noise estimate has {} degrees of freedom",
                3 * poses - 6
            ),
            PivotWarning::LargeResidual { sigma, noise } => write!(
                f,
                "residual sigma {:.3} mm is {:.0} times the stated noise {:.3} mm: the poses \
                 do not all touch one point, or the noise is larger than stated",
                sigma * 1e3,
                sigma / noise,
                noise * 1e3
            ),
        }
    }
}

/// Result of [`pivot_calibration`].
#[derive(Debug, Clone, PartialEq)]
pub struct PivotResult {
    /// TCP offset in the flange frame, m.
    pub tool_offset: Vector3<f64>,
    /// The fixed point in the world (base) frame, m.
    pub pivot_point: Point3<f64>,
    /// Per pose `|Rᵢ t + pᵢ − p|`, m.
    pub residuals: Vec<f64>,
    /// RMS of the residuals.
    pub rms: f64,
    /// Ratio of the largest to the smallest singular value of `[Rᵢ  −I]`.
    pub condition_number: f64,
    /// Degrees of freedom of the residuals: `3n − 6` (3n equations, 6 unknowns).
    pub dof: usize,
    /// Noise per axis estimated from the residuals, `σ̂ = √(Σ rᵢ² / (3n − 6))`, m.
    pub residual_sigma: f64,
    /// Student-t factor applied to the standard deviations below,
    /// [`crate::stats::three_sigma_factor`] of [`PivotResult::dof`]: ±3σ then covers 99.73 %
    /// under Gaussian noise however few the poses (1.63 for 4 poses, 1.04 for 20).
    pub coverage_factor: f64,
    /// Standard deviations of the tool offset components, `k σ̂ √((AᵀA)⁻¹)ₖₖ` with `k` the
    /// [`PivotResult::coverage_factor`], m.
    pub tool_offset_std: Vector3<f64>,
    /// Standard deviations of the pivot point components (same construction), m.
    pub pivot_point_std: Vector3<f64>,
    /// Largest pairwise angle between the tool axes `Rᵢ â` in the world, rad: the rotation
    /// spread about the two informative axes (normal to the tool axis `â`, the direction of
    /// the tool offset, or the flange z axis for an offset under 1 mm). Spin about the tool
    /// axis does not move the tip and does not count. Above [`EXACT_SPREAD_POSES`] poses it
    /// comes from farthest-point sweeps (O(N), at least half the exact value and usually
    /// equal to it) instead of all pairs.
    pub rotation_spread: f64,
    /// What weakens the result (weak poses: few, little tilt, ill-conditioned; residuals far
    /// above the stated noise).
    pub warnings: Vec<PivotWarning>,
}

impl PivotResult {
    /// Whether any [`PivotWarning`] applies.
    pub fn is_weak(&self) -> bool {
        !self.warnings.is_empty()
    }
}

/// Least-squares pivot calibration from N >= 4 flange poses (world ← flange) that all touch
/// one fixed point with the TCP.
///
/// Errors: fewer than four poses, non-finite poses, a rotation spread below
/// `options.min_rotation_spread` (first of the whole rotations, then of the tool-axis tilt),
/// or rotations about (nearly) a single axis: condition number above 1e4 (the offset along
/// that axis is unobservable: rank 5).
pub fn pivot_calibration(
    flange_poses: &[Isometry3<f64>],
    options: &PivotOptions,
) -> Result<PivotResult> {
    const WHAT: &str = "pivot calibration";
    let n = flange_poses.len();
    if n < 4 {
        return Err(CalibError::TooFew {
            what: WHAT,
            unit: "poses",
            needed: 4,
            got: n,
        });
    }
    crate::error::check_poses("flange pose", flange_poses)?;
    if !(options.noise.is_finite() && options.noise > 0.0) {
        return Err(CalibError::InvalidArgument(format!(
            "{WHAT}: the stated noise must be finite and > 0 m, got {}",
            options.noise
        )));
    }
    let too_similar = |kind: &str, spread: f64| CalibError::Degenerate {
        what: WHAT,
        reason: format!(
            "the poses are too similar: {kind} spread {:.2}° < {:.2}°",
            spread.to_degrees(),
            options.min_rotation_spread.to_degrees()
        ),
    };
    let rotations: Vec<UnitQuaternion<f64>> = flange_poses.iter().map(|p| p.rotation).collect();
    let full_spread = max_pairwise(&rotations, |a, b| a.angle_to(b));
    if full_spread < options.min_rotation_spread {
        return Err(too_similar("rotation", full_spread));
    }
    // Normal equations in closed form: RᵢᵀRᵢ = I gives AᵀA = [[N I, −ΣRᵢᵀ], [−ΣRᵢ, N I]] and
    // Aᵀb = (−ΣRᵢᵀpᵢ, Σpᵢ). A is scaled by construction (its blocks are rotations and
    // identities), and the condition number is capped below, so the squared conditioning of
    // AᵀA costs at most eight digits.
    let nf = n as f64;
    let mut sum_r = Matrix3::zeros();
    let mut atb = Vector6::zeros();
    for pose in flange_poses {
        let r = pose.rotation.to_rotation_matrix().into_inner();
        let p = pose.translation.vector;
        sum_r += r;
        let top = -(r.transpose() * p);
        atb[0] += top.x;
        atb[1] += top.y;
        atb[2] += top.z;
        atb[3] += p.x;
        atb[4] += p.y;
        atb[5] += p.z;
    }
    let mut ata = Matrix6::identity() * nf;
    ata.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-sum_r.transpose()));
    ata.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-sum_r));
    let eig = SymmetricEigen::new(ata);
    let (lmax, lmin) = (eig.eigenvalues.max(), eig.eigenvalues.min());
    // κ(A) = sqrt(λmax / λmin)
    if lmin.is_nan() || lmin <= lmax / (MAX_CONDITION * MAX_CONDITION) {
        return Err(CalibError::Degenerate {
            what: WHAT,
            reason: "all rotations share one axis: the offset along it is unobservable".into(),
        });
    }
    let v = &eig.eigenvectors;
    let inv = v * Matrix6::from_diagonal(&eig.eigenvalues.map(|l| 1.0 / l)) * v.transpose();
    let x = inv * atb;
    let t = Vector3::new(x[0], x[1], x[2]);
    let pivot = Vector3::new(x[3], x[4], x[5]);
    let spread = tilt_spread(flange_poses, &t);
    if spread < options.min_rotation_spread {
        return Err(too_similar("tool-axis tilt", spread));
    }
    let residuals: Vec<f64> = flange_poses
        .iter()
        .map(|pose| (pose.rotation * t + pose.translation.vector - pivot).norm())
        .collect();
    let sse: f64 = residuals.iter().map(|r| r * r).sum();
    let dof = 3 * n - 6;
    let sigma = (sse / dof as f64).sqrt();
    let k = crate::stats::three_sigma_factor(dof);
    let std: Vec<f64> = (0..6).map(|i| k * sigma * inv[(i, i)].sqrt()).collect();
    let (smax, smin) = (lmax.sqrt(), lmin.sqrt());
    let condition = smax / smin;
    let mut warnings = Vec::new();
    if n < options.warn_poses {
        warnings.push(PivotWarning::FewPoses { poses: n });
    }
    if spread < options.warn_rotation_spread {
        warnings.push(PivotWarning::SmallRotationSpread { spread });
    }
    if condition > options.warn_condition {
        warnings.push(PivotWarning::IllConditioned { condition });
    }
    if sigma > RESIDUAL_NOISE_FACTOR * options.noise {
        warnings.push(PivotWarning::LargeResidual {
            sigma,
            noise: options.noise,
        });
    }
    Ok(PivotResult {
        tool_offset: t,
        pivot_point: Point3::from(pivot),
        rms: (sse / nf).sqrt(),
        residuals,
        condition_number: condition,
        dof,
        residual_sigma: sigma,
        coverage_factor: k,
        tool_offset_std: Vector3::new(std[0], std[1], std[2]),
        pivot_point_std: Vector3::new(std[3], std[4], std[5]),
        rotation_spread: spread,
        warnings,
    })
}

/// Offsets shorter than this (m) have no direction of their own: the flange z axis stands in
/// as the tool axis.
const SHORT_TOOL: f64 = 1e-3;

/// Largest pairwise angle between the tool axes `Rᵢ â` (see [`PivotResult::rotation_spread`]).
fn tilt_spread(poses: &[Isometry3<f64>], offset: &Vector3<f64>) -> f64 {
    let axis = if offset.norm() > SHORT_TOOL {
        offset.normalize()
    } else {
        Vector3::z()
    };
    let dirs: Vec<Vector3<f64>> = poses.iter().map(|p| p.rotation * axis).collect();
    max_pairwise(&dirs, |a, b| a.angle(b))
}

/// Up to this many poses the spreads are exact maxima over all pairs (about two million angles
/// at the bound); above it [`max_pairwise`] sweeps, in O(N).
pub const EXACT_SPREAD_POSES: usize = 2048;

/// Farthest-point sweeps of [`max_pairwise`] above [`EXACT_SPREAD_POSES`].
const SPREAD_SWEEPS: usize = 4;

/// Largest value of `angle` (a metric: rotation or direction angles) over all pairs of
/// `items`: exact up to [`EXACT_SPREAD_POSES`] items; above, the best pair of a few
/// farthest-point sweeps (start at the first item, move to the item farthest from it, and so
/// on). That is a lower bound of the true maximum and, by the triangle inequality, at least
/// half of it (any pair `u, v` has `d(u, v) <= d(u, a) + d(a, v) <= 2 max d(a, ·)`); on pose
/// sets spread around their mean it is the maximum itself or close to it.
fn max_pairwise<T>(items: &[T], angle: impl Fn(&T, &T) -> f64) -> f64 {
    let mut best: f64 = 0.0;
    if items.len() <= EXACT_SPREAD_POSES {
        for (i, a) in items.iter().enumerate() {
            for b in &items[i + 1..] {
                best = best.max(angle(a, b));
            }
        }
        return best;
    }
    let mut from = 0;
    for _ in 0..SPREAD_SWEEPS {
        let (far, d) = items
            .iter()
            .enumerate()
            .map(|(j, b)| (j, angle(&items[from], b)))
            .fold((from, 0.0), |acc, x| if x.1 > acc.1 { x } else { acc });
        best = best.max(d);
        if far == from {
            break;
        }
        from = far;
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sweep_finds_the_spread_of_a_large_pose_set_and_never_exceeds_it() {
        // Directions within a cone of half-angle 20° about z, plus one pair at 35° and -35°.
        let n = EXACT_SPREAD_POSES + 500;
        let mut dirs: Vec<Vector3<f64>> = (0..n)
            .map(|i| {
                let t = i as f64 * 2.399_963;
                let r = 20f64.to_radians() * ((i % 97) as f64 / 97.0);
                Vector3::new(r.sin() * t.cos(), r.sin() * t.sin(), r.cos())
            })
            .collect();
        let tilt = |a: f64| Vector3::new(a.to_radians().sin(), 0.0, a.to_radians().cos());
        dirs[n / 3] = tilt(35.0);
        dirs[2 * n / 3] = tilt(-35.0);
        let angle = |a: &Vector3<f64>, b: &Vector3<f64>| a.angle(b);
        let swept = max_pairwise(&dirs, angle);
        let exact = {
            let mut best: f64 = 0.0;
            for (i, a) in dirs.iter().enumerate() {
                for b in &dirs[i + 1..] {
                    best = best.max(a.angle(b));
                }
            }
            best
        };
        assert!((exact - 70f64.to_radians()).abs() < 1e-9, "{exact}");
        assert!(
            swept <= exact + 1e-12 && swept >= 0.5 * exact,
            "{swept} vs {exact}"
        );
        assert!((swept - exact).abs() < 1e-9, "{swept} vs {exact}");
    }
}
