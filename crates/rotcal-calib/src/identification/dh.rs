//! Kinematic parameter identification of a modified-D-H arm from measured TCP positions
//! (laser-tracker style): Levenberg–Marquardt on the modified-D-H parameters, the base pose and the tool offset, with
//! an identifiability report.
//!
//! Model: `p(q) = B · T₁(q₁) ··· Tₙ(qₙ) · t` ([`MdhArm`]), with B the base pose (tracker ←
//! link_0) and t the TCP offset in the flange frame (the translation of the arm's tool). The
//! parameters are, per joint i, `a_{i-1}, alpha_{i-1}, d_i, theta_i`, then six base
//! increments and three tool components ([`Parameter`]).
//!
//! Position Jacobian columns (world frame, p the TCP, oₖ and xₖ, zₖ origin and axes of frame
//! k): `∂p/∂alpha_{i-1} = x_{i-1} × (p − o_{i-1})`, `∂p/∂a_{i-1} = x_{i-1}`,
//! `∂p/∂theta_i = z_i × (p − o_i)`, `∂p/∂d_i = z_i`; base increments `(ρ, φ)` on the right of
//! B: `R_B` and `−R_B [p₀]×`; tool: `R_flange`.
//!
//! Not every parameter is identifiable: with the base free, joint 1's `a₀, alpha₀, d₁, theta₁`
//! merge with the base; d₆ merges with the tool z offset and theta₆ with the tool x/y offset;
//! with axes 2 and 3 parallel, d₂ and d₃ move along the same line; with the TCP on axis 6,
//! theta₆ has no effect and a₅, alpha₅ act like theta₅, d₅. [`identifiability`] finds
//! these from the column-scaled identification Jacobian (Gram–Schmidt in the order base,
//! tool, joints; a column that adds less than `rank_tolerance` of new direction is fixed at
//! its nominal value and reported with the parameters it merges with).

use std::fmt;

use nalgebra::{DMatrix, DVector, Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use super::checks::{self, IdentificationWarning};
use super::columns;
use super::solver::{self, StopReason};
use rotcal_core::math::skew;

use crate::error::{CalibError, Result};
use crate::mdh::MdhArm;

/// One identification parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Parameter {
    /// `a_{i-1}` of row `i` (index `i - 1`).
    A(usize),
    /// `alpha_{i-1}` of row `i`.
    Alpha(usize),
    /// `d_i` of row `i`.
    D(usize),
    /// theta offset of row `i`.
    Theta(usize),
    /// Base translation increment along axis 0..3 (link_0 frame).
    BaseTranslation(usize),
    /// Base rotation increment about axis 0..3 (link_0 frame).
    BaseRotation(usize),
    /// Tool offset component 0..3 (flange frame).
    Tool(usize),
}

impl fmt::Display for Parameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const AX: [&str; 3] = ["x", "y", "z"];
        match *self {
            Parameter::A(k) => write!(f, "a{k}"),
            Parameter::Alpha(k) => write!(f, "alpha{k}"),
            Parameter::D(k) => write!(f, "d{}", k + 1),
            Parameter::Theta(k) => write!(f, "theta{}", k + 1),
            Parameter::BaseTranslation(a) => write!(f, "base {}", AX[a]),
            Parameter::BaseRotation(a) => write!(f, "base r{}", AX[a]),
            Parameter::Tool(a) => write!(f, "tool {}", AX[a]),
        }
    }
}

/// All parameters of an n-joint arm in elimination order: base, tool, then joints.
fn all_parameters(n: usize) -> Vec<Parameter> {
    let mut v: Vec<Parameter> = (0..3)
        .map(Parameter::BaseTranslation)
        .chain((0..3).map(Parameter::BaseRotation))
        .chain((0..3).map(Parameter::Tool))
        .collect();
    for k in 0..n {
        v.extend([
            Parameter::A(k),
            Parameter::Alpha(k),
            Parameter::D(k),
            Parameter::Theta(k),
        ]);
    }
    v
}

/// One measurement: joint values and the measured TCP position (tracker frame, m).
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// Joint values.
    pub q: Vec<f64>,
    /// Measured TCP position.
    pub position: Point3<f64>,
}

/// A fixed D-H parameter (see [`columns::FixedParameter`]).
pub type FixedParameter = columns::FixedParameter<Parameter>;

/// The D-H identifiability report (see [`columns::Identifiability`]).
pub type Identifiability = columns::Identifiability<Parameter>;

/// Settings of [`identify`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdentificationOptions {
    /// Iteration cap (default 50).
    pub max_iterations: usize,
    /// A scaled Jacobian column that adds less new direction than this is fixed (default
    /// 1e-6); must lie in (0, 1).
    pub rank_tolerance: f64,
    /// Stop when the relative cost decrease falls below this (default 1e-14).
    pub tolerance: f64,
}

impl Default for IdentificationOptions {
    fn default() -> Self {
        Self {
            max_iterations: 50,
            rank_tolerance: 1e-6,
            tolerance: 1e-14,
        }
    }
}

/// Result of [`identify`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IdentificationResult {
    /// The identified arm (D-H rows, base and tool translation).
    pub arm: MdhArm,
    /// The identifiability report.
    pub identifiability: Identifiability,
    /// Standard deviations of the estimated parameters (m or rad), in the order of
    /// `identifiability.estimated`.
    pub std: Vec<f64>,
    /// RMS position residual per coordinate with the nominal arm, m.
    pub rms_before: f64,
    /// RMS position residual per coordinate with the identified arm, m.
    pub rms_after: f64,
    /// Iterations spent.
    pub iterations: usize,
    /// Whether the fit reached its optimum (see [`StopReason::converged`]); `false` with
    /// `max_iterations = 0`.
    pub converged: bool,
    /// Why the iteration stopped.
    pub stop_reason: StopReason,
    /// What looks wrong with the data (joints spanning less than a tenth of a turn,
    /// ill-conditioning) or the model (parallel consecutive axes), by name.
    pub warnings: Vec<IdentificationWarning>,
}

/// Predicted TCP positions and the full Jacobian (3M x P).
fn predict(
    arm: &MdhArm,
    qs: &[&[f64]],
    params: &[Parameter],
    with_jacobian: bool,
) -> Result<(Vec<Point3<f64>>, DMatrix<f64>)> {
    let mut frames = Vec::with_capacity(arm.dof() + 1);
    let tool = arm.tool.translation.vector;
    let rb = arm.base.rotation.to_rotation_matrix().into_inner();
    let base_inv = arm.base.inverse();
    let mut out = Vec::with_capacity(qs.len());
    let mut jac = DMatrix::zeros(if with_jacobian { 3 * qs.len() } else { 0 }, params.len());
    for (m, q) in qs.iter().enumerate() {
        arm.frames_into(q, &mut frames)?;
        let flange = frames[arm.dof()];
        let p = flange * Point3::from(tool);
        out.push(p);
        if !with_jacobian {
            continue;
        }
        let p0 = base_inv * p;
        for (c, par) in params.iter().enumerate() {
            let col: Vector3<f64> = match *par {
                Parameter::A(k) => frames[k].rotation * Vector3::x(),
                Parameter::Alpha(k) => (frames[k].rotation * Vector3::x())
                    .cross(&(p - frames[k].translation.vector).coords),
                Parameter::D(k) => frames[k + 1].rotation * Vector3::z(),
                Parameter::Theta(k) => (frames[k + 1].rotation * Vector3::z())
                    .cross(&(p.coords - frames[k + 1].translation.vector)),
                Parameter::BaseTranslation(a) => rb.column(a).into_owned(),
                Parameter::BaseRotation(a) => -rb * skew(&p0.coords).column(a),
                Parameter::Tool(a) => flange.rotation.matrix().column(a).into_owned(),
            };
            jac.fixed_view_mut::<3, 1>(3 * m, c).copy_from(&col);
        }
    }
    Ok((out, jac))
}

/// Applies an increment to the parameters.
fn apply(arm: &mut MdhArm, params: &[Parameter], delta: &DVector<f64>) {
    let (mut rho, mut phi) = (Vector3::zeros(), Vector3::zeros());
    let mut tool = arm.tool.translation.vector;
    for (par, &d) in params.iter().zip(delta.iter()) {
        match *par {
            Parameter::A(k) => arm.rows[k].a += d,
            Parameter::Alpha(k) => arm.rows[k].alpha += d,
            Parameter::D(k) => arm.rows[k].d += d,
            Parameter::Theta(k) => arm.rows[k].theta_offset += d,
            Parameter::BaseTranslation(a) => rho[a] = d,
            Parameter::BaseRotation(a) => phi[a] = d,
            Parameter::Tool(a) => tool[a] += d,
        }
    }
    let b = arm.base;
    arm.base = Isometry3::from_parts(
        Translation3::from(b.translation.vector + b.rotation * rho),
        b.rotation * UnitQuaternion::from_scaled_axis(phi),
    );
    arm.tool.translation.vector = tool;
}

fn check_measurements(arm: &MdhArm, measurements: &[Measurement]) -> Result<()> {
    for (i, m) in measurements.iter().enumerate() {
        if m.q.len() != arm.dof() {
            return Err(CalibError::WrongLength {
                what: "measurement joint vector",
                expected: arm.dof(),
                got: m.q.len(),
            });
        }
        if m.q
            .iter()
            .chain(m.position.coords.iter())
            .any(|v| !v.is_finite())
        {
            return Err(CalibError::NonFinite {
                what: "measurement",
                index: i,
            });
        }
    }
    Ok(())
}

/// Which parameters the configurations `qs` can identify on `arm` (see the module docs).
pub fn identifiability(
    arm: &MdhArm,
    qs: &[&[f64]],
    rank_tolerance: f64,
) -> Result<Identifiability> {
    if qs.is_empty() {
        return Err(CalibError::TooFew {
            what: "kinematic identification",
            unit: "measurements",
            needed: 1,
            got: 0,
        });
    }
    let params = all_parameters(arm.dof());
    let (_, jac) = predict(arm, qs, &params, true)?;
    Ok(columns::analyse("kinematic identification", &jac, rank_tolerance)?.report(&params))
}

/// Identifies the arm's parameters from measured TCP positions, starting at `nominal`
/// (whose tool translation is the nominal TCP offset and whose base is the nominal tracker ←
/// link_0 pose). Needs at least as many coordinates as identifiable parameters.
pub fn identify(
    nominal: &MdhArm,
    measurements: &[Measurement],
    options: &IdentificationOptions,
) -> Result<IdentificationResult> {
    const WHAT: &str = "kinematic identification";
    check_measurements(nominal, measurements)?;
    solver::check_settings(options.max_iterations, options.tolerance)?;
    columns::check_rank_tolerance(options.rank_tolerance)?;
    // More coordinates than the full parameter set, whatever the data turn out to identify.
    let needed = all_parameters(nominal.dof()).len() / 3 + 1;
    if measurements.len() < needed {
        return Err(CalibError::TooFew {
            what: WHAT,
            unit: "measurements",
            needed,
            got: measurements.len(),
        });
    }
    let qs: Vec<&[f64]> = measurements.iter().map(|m| m.q.as_slice()).collect();
    let report = identifiability(nominal, &qs, options.rank_tolerance)?;
    let params = report.estimated.clone();
    let n_obs = 3 * measurements.len();
    let residual = |arm: &MdhArm, jac: bool| -> Result<(DVector<f64>, DMatrix<f64>)> {
        let (pred, j) = predict(arm, &qs, &params, jac)?;
        let mut r = DVector::zeros(n_obs);
        for (m, (p, meas)) in pred.iter().zip(measurements).enumerate() {
            r.fixed_rows_mut::<3>(3 * m).copy_from(&(meas.position - p));
        }
        Ok((r, j))
    };
    let (nominal_pred, _) = predict(nominal, &qs, &params, false)?;
    let measured: Vec<Point3<f64>> = measurements.iter().map(|m| m.position).collect();
    checks::units(WHAT, &measured, &nominal_pred)?;
    let settings = solver::Settings {
        max_iterations: options.max_iterations,
        tolerance: options.tolerance,
    };
    let out = solver::levenberg_marquardt(WHAT, nominal.clone(), settings, residual, |arm, d| {
        let mut trial = arm.clone();
        apply(&mut trial, &params, d);
        trial
    })?;
    let cost = out.residual.norm_squared();
    let std = solver::parameter_std(&out.jacobian, cost);
    let rms_before = (out.residual_before.norm_squared() / n_obs as f64).sqrt();
    let arm = out.model;
    let iterations = out.iterations;
    // The arm carries no joint limits: coverage is measured against a full turn.
    let ranges: Vec<(usize, String, f64)> = (0..nominal.dof())
        .map(|k| (k, format!("joint {}", k + 1), std::f64::consts::TAU))
        .collect();
    let mut warnings = checks::coverage(&qs, &ranges, checks::DEFAULT_MIN_COVERAGE);
    warnings.extend(checks::condition(report.condition_number));
    // Twists within 1° of 0 or π: parallel consecutive axes (rows k and k + 1 share alpha_k).
    for (k, row) in nominal.rows.iter().enumerate().skip(1) {
        if row.alpha.sin().abs() < 1f64.to_radians().sin() {
            warnings.push(IdentificationWarning::ParallelAxes { joint: k });
        }
    }
    Ok(IdentificationResult {
        arm,
        identifiability: report,
        std,
        rms_before,
        rms_after: (cost / n_obs as f64).sqrt(),
        iterations,
        converged: out.reason.converged(),
        stop_reason: out.reason,
        warnings,
    })
}
