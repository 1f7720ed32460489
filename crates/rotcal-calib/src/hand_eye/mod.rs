//! Hand–eye calibration `AX = XB` for a camera on the gripper (eye-in-hand) or fixed in the
//! cell (eye-to-hand).
//!
//! Inputs are N >= 3 robot poses `Gᵢ` (base ← gripper) and the calibration target seen by the
//! camera, `Cᵢ` (camera ← target). With `Hᵢ = Gᵢ` (eye-in-hand) or `Hᵢ = Gᵢ⁻¹` (eye-to-hand)
//! both setups read `Hᵢ X Cᵢ = T` for a constant `T`:
//!
//! | setup | X | T |
//! |---|---|---|
//! | [`Setup::EyeInHand`] | gripper ← camera | base ← target |
//! | [`Setup::EyeToHand`] | base ← camera | gripper ← target |
//!
//! Every pair `i < j` gives a motion `A = Hᵢ⁻¹ Hⱼ`, `B = Cᵢ Cⱼ⁻¹` with `A X = X B`
//! ([`motions`]). Up to [`ALL_PAIRS_POSES`] poses every pair is used; above, each pose pairs
//! with the poses [`MOTION_STRIDES`] fixed offsets after it (offsets spread geometrically
//! from 1 to N/2), so the work and the memory grow linearly with N, and [`calibrate`] streams
//! the motions without storing them. The closed forms ([`Method`]: Tsai–Lenz, Park–Martin, Daniilidis, Horaud,
//! Andreff) solve that system; [`refine`] then minimises the pose residuals `T⁻¹ Hᵢ X Cᵢ`
//! (each pose used once) by damped Gauss–Newton on SE(3) × SE(3): first the rotations alone
//! (so the rotation residual never grows over the closed form's), then the translations with
//! the rotations fixed, whitened by the residual covariance under robot and camera pose noise
//! estimated per case; it reports the covariance of X ([`HandEyeUncertainty`]).
//! [`calibrate`] does both.
//!
//! The rotation axes of the motions must not all be parallel (then the translation of X along
//! them, and for a single axis even the rotation, is undetermined): that is an error.

mod closed_form;
mod refine;
mod uncertainty;

use nalgebra::{Isometry3, Matrix3, UnitQuaternion, Vector3};
use rotcal_core::spec::Named;

pub use refine::{refine, RefineOptions};
pub use uncertainty::{HandEyeUncertainty, Noise};

use crate::error::{CalibError, Result};

/// Where the camera sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setup {
    /// On the gripper: X is gripper ← camera.
    EyeInHand,
    /// Fixed in the cell, the target on the gripper: X is base ← camera.
    EyeToHand,
}

impl Named for Setup {
    const WHAT: &'static str = "setup";
    const NAMES: &'static [(&'static str, Self)] = &[
        ("eye_in_hand", Self::EyeInHand),
        ("eye_to_hand", Self::EyeToHand),
    ];
}

/// Closed-form solver for `AX = XB`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Tsai and Lenz (1989): modified Rodrigues vectors, rotation then translation.
    TsaiLenz,
    /// Park and Martin (1994): rotation from the Lie-algebra least squares `(MᵀM)^(-1/2) Mᵀ`.
    ParkMartin,
    /// Daniilidis (1999): rotation and translation together from unit dual quaternions.
    Daniilidis,
    /// Horaud and Dornaika (1995): rotation as the quaternion eigenvector, then translation
    /// (OpenCV's `CALIB_HAND_EYE_HORAUD`).
    Horaud,
    /// Andreff, Horaud and Espiau (1999): one linear Kronecker-product system for rotation and
    /// translation (OpenCV's `CALIB_HAND_EYE_ANDREFF`).
    Andreff,
}

impl Named for Method {
    const WHAT: &'static str = "method";
    const NAMES: &'static [(&'static str, Self)] = &[
        ("tsai_lenz", Self::TsaiLenz),
        ("park_martin", Self::ParkMartin),
        ("daniilidis", Self::Daniilidis),
        ("horaud", Self::Horaud),
        ("andreff", Self::Andreff),
    ];
}

impl Method {
    /// Every closed form.
    pub const ALL: [Method; 5] = [
        Method::TsaiLenz,
        Method::ParkMartin,
        Method::Daniilidis,
        Method::Horaud,
        Method::Andreff,
    ];
}

/// One relative motion: `A X = X B`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// Motion of the robot side (`Hᵢ⁻¹ Hⱼ`).
    pub a: Isometry3<f64>,
    /// Motion of the camera side (`Cᵢ Cⱼ⁻¹`).
    pub b: Isometry3<f64>,
}

/// A hand–eye solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandEyeResult {
    /// The unknown X (see the module table).
    pub x: Isometry3<f64>,
    /// The constant T (see the module table).
    pub target: Isometry3<f64>,
    /// RMS rotation angle of the residuals `T⁻¹ Hᵢ X Cᵢ`, rad.
    pub rotation_rms: f64,
    /// RMS translation of the residuals, m.
    pub translation_rms: f64,
    /// Gauss–Newton iterations spent (0 for a closed form alone).
    pub iterations: usize,
    /// Covariance and standard deviations of X (after [`refine`]; `None` for a closed form
    /// alone).
    pub uncertainty: Option<HandEyeUncertainty>,
}

/// Smallest ratio of the second to the first eigenvalue of `Σ ωᵢ ωᵢᵀ` (motion rotation
/// vectors): tan²(0.5°), i.e. the axes spread by about one degree.
const AXIS_SPREAD_TOL: f64 = 7.6e-5;

/// `Hᵢ` of the module docs.
fn robot_side(robot_poses: &[Isometry3<f64>], setup: Setup) -> Vec<Isometry3<f64>> {
    match setup {
        Setup::EyeInHand => robot_poses.to_vec(),
        Setup::EyeToHand => robot_poses.iter().map(|g| g.inverse()).collect(),
    }
}

fn check_inputs(robot_poses: &[Isometry3<f64>], target_poses: &[Isometry3<f64>]) -> Result<()> {
    if robot_poses.len() != target_poses.len() {
        return Err(CalibError::WrongLength {
            what: "target poses (one per robot pose)",
            expected: robot_poses.len(),
            got: target_poses.len(),
        });
    }
    if robot_poses.len() < 3 {
        return Err(CalibError::TooFew {
            what: "hand-eye calibration",
            unit: "poses",
            needed: 3,
            got: robot_poses.len(),
        });
    }
    crate::error::check_poses("robot pose", robot_poses)?;
    crate::error::check_poses("target pose", target_poses)
}

/// Up to this many poses every pair `i < j` is a motion (2,016 motions at the bound).
pub const ALL_PAIRS_POSES: usize = 64;

/// Above [`ALL_PAIRS_POSES`] poses, the number of pair offsets per pose: at most
/// `MOTION_STRIDES · N` motions.
pub const MOTION_STRIDES: usize = 32;

/// The pair offsets `j − i` for `n` poses: all of `1..n` up to [`ALL_PAIRS_POSES`], else
/// [`MOTION_STRIDES`] offsets spread geometrically over `1..=n/2`.
fn strides(n: usize) -> Vec<usize> {
    if n <= ALL_PAIRS_POSES {
        return (1..n).collect();
    }
    let top = (n / 2) as f64;
    let mut out: Vec<usize> = (0..MOTION_STRIDES)
        .map(|k| top.powf(k as f64 / (MOTION_STRIDES - 1) as f64).round() as usize)
        .collect();
    out.dedup();
    out
}

/// The motions of the pairs of [`strides`] from the robot side `h` and the target poses `c`,
/// computed as they are read.
fn pair_motions<'a>(
    h: &'a [Isometry3<f64>],
    c: &'a [Isometry3<f64>],
) -> impl Iterator<Item = Motion> + Clone + 'a {
    let n = h.len().min(c.len());
    strides(n).into_iter().flat_map(move |s| {
        (0..n - s).map(move |i| Motion {
            a: h[i].inverse() * h[i + s],
            b: c[i] * c[i + s].inverse(),
        })
    })
}

/// The motions from the poses (all pairs `i < j` up to [`ALL_PAIRS_POSES`] poses, else the
/// pairs at [`MOTION_STRIDES`] offsets; see the module docs), after checking them: equal
/// lengths, at least three poses, finite values, rotation axes not all parallel.
pub fn motions(
    robot_poses: &[Isometry3<f64>],
    target_poses: &[Isometry3<f64>],
    setup: Setup,
) -> Result<Vec<Motion>> {
    check_inputs(robot_poses, target_poses)?;
    let h = robot_side(robot_poses, setup);
    let out: Vec<Motion> = pair_motions(&h, target_poses).collect();
    check_axes(out.iter().copied())?;
    Ok(out)
}

/// Refuses motion sets whose rotation axes are (nearly) parallel.
fn check_axes(motions: impl Iterator<Item = Motion>) -> Result<()> {
    let mut m = Matrix3::zeros();
    for mo in motions {
        let w = mo.a.rotation.scaled_axis();
        m += w * w.transpose();
    }
    let e = m.symmetric_eigenvalues();
    let mut v = [e[0], e[1], e[2]];
    v.sort_by(|a, b| b.total_cmp(a));
    if v[0].is_nan() || v[0] <= 1e-20 || v[1] <= AXIS_SPREAD_TOL * v[0] {
        return Err(CalibError::Degenerate {
            what: "hand-eye calibration",
            reason: "the robot motions rotate about parallel axes (or not at all); \
                     rotate about at least two different axes"
                .into(),
        });
    }
    Ok(())
}

/// Solves `AX = XB` in closed form from checked motions.
pub fn solve_closed_form(motions: &[Motion], method: Method) -> Result<Isometry3<f64>> {
    if motions.len() < 3 {
        return Err(CalibError::TooFew {
            what: "hand-eye calibration",
            unit: "motions",
            needed: 3,
            got: motions.len(),
        });
    }
    check_axes(motions.iter().copied())?;
    solve_streamed(motions.iter().copied(), method)
}

/// The closed form `method` over checked motions.
fn solve_streamed(motions: impl closed_form::Motions, method: Method) -> Result<Isometry3<f64>> {
    match method {
        Method::TsaiLenz => closed_form::tsai_lenz(motions),
        Method::ParkMartin => closed_form::park_martin(motions),
        Method::Daniilidis => closed_form::daniilidis(motions),
        Method::Horaud => closed_form::horaud(motions),
        Method::Andreff => closed_form::andreff(motions),
    }
}

/// The constant T implied by X (mean of `Hᵢ X Cᵢ`) and the residual statistics.
fn evaluate(
    h: &[Isometry3<f64>],
    target_poses: &[Isometry3<f64>],
    x: &Isometry3<f64>,
) -> HandEyeResult {
    let ts: Vec<Isometry3<f64>> = h.iter().zip(target_poses).map(|(h, c)| h * x * c).collect();
    let target = mean_pose(&ts);
    let (rot, trans) = residual_rms(&ts, &target);
    HandEyeResult {
        x: *x,
        target,
        rotation_rms: rot,
        translation_rms: trans,
        iterations: 0,
        uncertainty: None,
    }
}

/// RMS angle and translation of `T⁻¹ Tᵢ`.
fn residual_rms(ts: &[Isometry3<f64>], target: &Isometry3<f64>) -> (f64, f64) {
    let inv = target.inverse();
    let (mut r2, mut t2) = (0.0, 0.0);
    for t in ts {
        let e = inv * t;
        r2 += e.rotation.angle().powi(2);
        t2 += e.translation.vector.norm_squared();
    }
    let n = ts.len().max(1) as f64;
    ((r2 / n).sqrt(), (t2 / n).sqrt())
}

/// Mean pose: translation average and normalised quaternion sum (signs aligned to the first).
fn mean_pose(ts: &[Isometry3<f64>]) -> Isometry3<f64> {
    let q0 = ts[0].rotation.coords;
    let mut q = nalgebra::Vector4::zeros();
    let mut t = Vector3::zeros();
    for p in ts {
        let c = p.rotation.coords;
        q += if c.dot(&q0) < 0.0 { -c } else { c };
        t += p.translation.vector;
    }
    Isometry3::from_parts(
        (t / ts.len() as f64).into(),
        UnitQuaternion::new_normalize(nalgebra::Quaternion::from(q)),
    )
}

/// Closed form (and, with `refine_options`, the refinement) from robot and target poses.
pub fn calibrate(
    robot_poses: &[Isometry3<f64>],
    target_poses: &[Isometry3<f64>],
    setup: Setup,
    method: Method,
    refine_options: Option<&RefineOptions>,
) -> Result<HandEyeResult> {
    check_inputs(robot_poses, target_poses)?;
    let h = robot_side(robot_poses, setup);
    check_axes(pair_motions(&h, target_poses))?;
    let x0 = solve_streamed(pair_motions(&h, target_poses), method)?;
    match refine_options {
        Some(o) => refine(robot_poses, target_poses, setup, &x0, o),
        None => Ok(evaluate(&h, target_poses, &x0)),
    }
}
