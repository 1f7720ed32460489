//! Identification of the complete model ([`super::model`]) of any serial [`Robot`] from
//! positions, poses or distances, with optional gravity compliance
//! ([`super::compliance`]), and its honesty report ([`super::checks`]).
//!
//! Residuals (measured − predicted) are whitened by the measurement noise
//! ([`MeasurementNoise`]) and the square root of each measurement's weight; orientation
//! residuals are the world-frame rotation vector `log(R_measured · R_predictedᵀ)`. Without a
//! stated noise, positions and distances count in metres and, when poses are mixed with them,
//! the orientation rows are re-weighted once by the ratio of the two residual RMS values
//! after a first fit (a one-step variance-component estimate).

use nalgebra::{DMatrix, DVector, Point3, Vector3, Vector6};
use rotcal_core::math::{rotation_log, to_matrix_isometry};
use rotcal_core::{JointKind, Robot};

use super::checks::{self, IdentificationWarning};
use super::columns;
use super::measurement::{self, Measured, Observation};
use super::model::{Chain, ChainFrames, ModelParameter};
use super::solver::{self, StopReason};
use crate::error::{CalibError, Result};

const WHAT: &str = "kinematic identification";

/// Standard deviations of the measurement noise.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeasurementNoise {
    /// Per coordinate of a position and per distance, m.
    pub position: f64,
    /// Per component of an orientation (rotation vector), rad.
    pub orientation: f64,
}

/// Settings of [`identify_robot`].
#[derive(Debug, Clone, PartialEq)]
pub struct RobotIdentificationOptions {
    /// Iteration cap (default 100; at most [`solver::MAX_ITERATIONS`]). 0 fits nothing and
    /// reports `converged = false`.
    pub max_iterations: usize,
    /// Stop when an accepted step lowers the cost by less than this fraction (default 1e-14).
    pub tolerance: f64,
    /// A scaled Jacobian column that adds less new direction than this is fixed (default
    /// 1e-6); in (0, 1).
    pub rank_tolerance: f64,
    /// The measurement noise, if known: the residuals are whitened by it and a fit far above
    /// it is reported ([`IdentificationWarning::ResidualAboveNoise`]).
    pub noise: Option<MeasurementNoise>,
    /// Identify a gravity compliance per joint (`dq = C · τ_g(q)`, see
    /// [`super::compliance`]); default off.
    pub compliance: bool,
    /// Gravity in the robot's world frame (the measuring frame), m/s²; default −9.81 z.
    pub gravity: Vector3<f64>,
    /// Fraction of each joint's range the configurations must span (default 0.1); in [0, 1).
    pub min_coverage: f64,
    /// Condition number above which the data are reported as ill-conditioned (default 1e4).
    pub max_condition_number: f64,
    /// Turn every warning into an error ([`CalibError::Degenerate`]).
    pub strict: bool,
}

impl Default for RobotIdentificationOptions {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            tolerance: 1e-14,
            rank_tolerance: 1e-6,
            noise: None,
            compliance: false,
            gravity: Vector3::from(rotcal_core::STANDARD_GRAVITY),
            min_coverage: checks::DEFAULT_MIN_COVERAGE,
            max_condition_number: checks::DEFAULT_MAX_CONDITION,
            strict: false,
        }
    }
}

impl RobotIdentificationOptions {
    fn validate(&self) -> Result<()> {
        solver::check_settings(self.max_iterations, self.tolerance)?;
        columns::check_rank_tolerance(self.rank_tolerance)?;
        if let Some(n) = self.noise {
            for (what, v) in [
                ("position noise", n.position),
                ("orientation noise", n.orientation),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(CalibError::InvalidArgument(format!(
                        "{what} must be finite and positive, got {v}"
                    )));
                }
            }
        }
        if self.gravity.iter().any(|v| !v.is_finite()) {
            return Err(CalibError::NonFinite {
                what: "gravity",
                index: 0,
            });
        }
        if !(0.0..1.0).contains(&self.min_coverage) {
            return Err(CalibError::InvalidArgument(format!(
                "min_coverage must lie in [0, 1), got {}",
                self.min_coverage
            )));
        }
        checks::check_open(
            "max_condition_number",
            self.max_condition_number,
            1.0,
            f64::INFINITY,
        )
    }
}

/// A fixed parameter of the complete model.
pub type FixedModelParameter = columns::FixedParameter<ModelParameter>;

/// Rank and conditioning of a complete-model identification.
pub type ModelIdentifiability = columns::Identifiability<ModelParameter>;

/// Residual statistics of one kind of measurement.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GroupStats {
    /// Number of measurements.
    pub count: usize,
    /// RMS of the error magnitude (position error length in m, rotation angle in rad,
    /// distance error in m).
    pub rms: f64,
    /// Largest error magnitude.
    pub max: f64,
}

/// Residual statistics by kind (`None` where there is no measurement of the kind).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ResidualStats {
    /// Positions (of position and pose measurements).
    pub position: Option<GroupStats>,
    /// Orientations (of pose measurements).
    pub orientation: Option<GroupStats>,
    /// Distances.
    pub distance: Option<GroupStats>,
}

/// The outcome of [`identify_robot`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RobotIdentification {
    /// The identified robot: the nominal one with its placements, base and tool replaced.
    pub robot: Robot,
    /// The identifiability report.
    pub identifiability: ModelIdentifiability,
    /// Value of each estimated parameter relative to the nominal model (increment components
    /// in m or rad, compliances in rad/(N·m)), in `identifiability.estimated` order.
    pub values: Vec<f64>,
    /// Their standard deviations (same order and units).
    pub std: Vec<f64>,
    /// Identified compliance of every joint (joint-vector order; 0 when not identified).
    pub compliance: Vec<f64>,
    /// Residuals with the nominal model.
    pub before: ResidualStats,
    /// Residuals with the identified model.
    pub after: ResidualStats,
    /// RMS of the noise-whitened residual per degree of freedom (≈ 1 when the model fits and
    /// the stated noise is right; `None` without a stated noise).
    pub noise_ratio: Option<f64>,
    /// Iterations spent (both passes of a re-weighted fit).
    pub iterations: usize,
    /// Whether the fit reached its optimum.
    pub converged: bool,
    /// Why the iteration stopped.
    pub stop_reason: StopReason,
    /// What looks wrong with the data, by name.
    pub warnings: Vec<IdentificationWarning>,
}

impl RobotIdentification {
    /// The TCP pose the identified model predicts at the joint readings `q`, gravity
    /// deflection included (`gravity_torque` from [`super::compliance::gravity_torques`];
    /// zeros when no compliance was identified).
    pub fn predict(&self, q: &[f64], gravity_torque: &[f64]) -> Result<nalgebra::Isometry3<f64>> {
        let mut chain = Chain::new(&self.robot)?;
        chain.compliance.clone_from(&self.compliance);
        if gravity_torque.len() != q.len() {
            return Err(CalibError::WrongLength {
                what: "gravity torque",
                expected: q.len(),
                got: gravity_torque.len(),
            });
        }
        chain.tcp(&chain.deflected(q, gravity_torque))
    }
}

/// The problem data: observations, their gravity torques, the row weights.
struct Problem<'a> {
    obs: &'a [Observation],
    /// Gravity torque at `q` and at the distance partner.
    tau: Vec<(Vec<f64>, Vec<f64>)>,
    params: Vec<ModelParameter>,
    /// Whitening factors of position-like and orientation rows.
    scale_p: f64,
    scale_r: f64,
    rows: usize,
}

/// Unwhitened residual of one observation (position part, rotation part, distance).
enum Raw {
    Position(Vector3<f64>),
    Pose(Vector3<f64>, Vector3<f64>),
    Distance(f64),
}

impl Problem<'_> {
    fn raw(&self, chain: &Chain, f: &mut ChainFrames, g: &mut ChainFrames) -> Vec<Raw> {
        self.obs
            .iter()
            .zip(&self.tau)
            .map(|(o, (ta, tb))| {
                chain.frames_into(&chain.deflected(&o.q, ta), f);
                let p = f.tcp.translation.vector;
                match &o.measured {
                    Measured::Position(m) => Raw::Position(m.coords - p),
                    Measured::Pose(m) => {
                        let rm = to_matrix_isometry(m);
                        let dr = rotation_log(&(rm.rotation * f.tcp.rotation.inverse()));
                        Raw::Pose(m.translation.vector - p, dr)
                    }
                    Measured::Distance { other, distance } => {
                        chain.frames_into(&chain.deflected(other, tb), g);
                        Raw::Distance(distance - (p - g.tcp.translation.vector).norm())
                    }
                }
            })
            .collect()
    }

    fn eval(&self, chain: &Chain, with_jacobian: bool) -> (DVector<f64>, DMatrix<f64>) {
        let mut r = DVector::zeros(self.rows);
        let cols = if with_jacobian { self.params.len() } else { 0 };
        let mut j = DMatrix::zeros(if with_jacobian { self.rows } else { 0 }, cols);
        let (mut f, mut g) = (ChainFrames::default(), ChainFrames::default());
        let mut row = 0;
        for (o, (ta, tb)) in self.obs.iter().zip(&self.tau) {
            let w = o.weight.sqrt();
            let (sp, sr) = (w * self.scale_p, w * self.scale_r);
            chain.frames_into(&chain.deflected(&o.q, ta), &mut f);
            let p = f.tcp.translation.vector;
            match &o.measured {
                Measured::Position(m) => {
                    r.fixed_rows_mut::<3>(row).copy_from(&((m.coords - p) * sp));
                    if with_jacobian {
                        for (c, par) in self.params.iter().enumerate() {
                            let col = chain.column(*par, &f, ta);
                            j.fixed_view_mut::<3, 1>(row, c)
                                .copy_from(&(col.fixed_rows::<3>(0) * sp));
                        }
                    }
                    row += 3;
                }
                Measured::Pose(m) => {
                    let rm = to_matrix_isometry(m);
                    let dr = rotation_log(&(rm.rotation * f.tcp.rotation.inverse()));
                    r.fixed_rows_mut::<3>(row)
                        .copy_from(&((m.translation.vector - p) * sp));
                    r.fixed_rows_mut::<3>(row + 3).copy_from(&(dr * sr));
                    if with_jacobian {
                        for (c, par) in self.params.iter().enumerate() {
                            let col = chain.column(*par, &f, ta);
                            j.fixed_view_mut::<3, 1>(row, c)
                                .copy_from(&(col.fixed_rows::<3>(0) * sp));
                            j.fixed_view_mut::<3, 1>(row + 3, c)
                                .copy_from(&(col.fixed_rows::<3>(3) * sr));
                        }
                    }
                    row += 6;
                }
                Measured::Distance { other, distance } => {
                    chain.frames_into(&chain.deflected(other, tb), &mut g);
                    let d = p - g.tcp.translation.vector;
                    let n = d.norm();
                    r[row] = (distance - n) * sp;
                    if with_jacobian && n > 0.0 {
                        let u = d / n;
                        for (c, par) in self.params.iter().enumerate() {
                            let a: Vector6<f64> = chain.column(*par, &f, ta);
                            let b: Vector6<f64> = chain.column(*par, &g, tb);
                            j[(row, c)] =
                                u.dot(&(a.fixed_rows::<3>(0) - b.fixed_rows::<3>(0))) * sp;
                        }
                    }
                    row += 1;
                }
            }
        }
        (r, j)
    }

    fn stats(&self, chain: &Chain) -> ResidualStats {
        let (mut f, mut g) = (ChainFrames::default(), ChainFrames::default());
        let (mut pos, mut rot, mut dist) = (Vec::new(), Vec::new(), Vec::new());
        for raw in self.raw(chain, &mut f, &mut g) {
            match raw {
                Raw::Position(p) => pos.push(p.norm()),
                Raw::Pose(p, r) => {
                    pos.push(p.norm());
                    rot.push(r.norm());
                }
                Raw::Distance(d) => dist.push(d.abs()),
            }
        }
        let group = |v: &[f64]| {
            (!v.is_empty()).then(|| GroupStats {
                count: v.len(),
                rms: (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt(),
                max: v.iter().cloned().fold(0.0, f64::max),
            })
        };
        ResidualStats {
            position: group(&pos),
            orientation: group(&rot),
            distance: group(&dist),
        }
    }
}

/// The ranges of the chain joints that the coverage check compares with (name, range).
fn joint_ranges(robot: &Robot, chain: &Chain) -> Vec<(usize, String, f64)> {
    chain
        .chain_joints()
        .iter()
        .map(|&j| {
            let joint = &robot.joints()[j];
            let (lo, hi) = joint.limits.sampling_range(joint.kind);
            let mut range = hi - lo;
            if joint.kind == JointKind::Revolute {
                range = range.min(std::f64::consts::TAU);
            }
            (j, joint.name.clone(), range)
        })
        .collect()
}

/// Every configuration the observations use (distance partners included).
fn configurations(obs: &[Observation]) -> Vec<&[f64]> {
    let mut v = Vec::with_capacity(obs.len());
    for o in obs {
        v.push(o.q.as_slice());
        if let Measured::Distance { other, .. } = &o.measured {
            v.push(other.as_slice());
        }
    }
    v
}

/// The units check: measured positions and distances against the nominal predictions.
fn check_units(problem: &Problem<'_>, chain: &Chain) -> Result<()> {
    let (mut f, mut g) = (ChainFrames::default(), ChainFrames::default());
    let (mut measured, mut predicted) = (Vec::new(), Vec::new());
    let mut ratios = Vec::new();
    for (o, (ta, tb)) in problem.obs.iter().zip(&problem.tau) {
        chain.frames_into(&chain.deflected(&o.q, ta), &mut f);
        let p = Point3::from(f.tcp.translation.vector);
        match &o.measured {
            Measured::Position(m) => {
                measured.push(*m);
                predicted.push(p);
            }
            Measured::Pose(m) => {
                measured.push(Point3::from(m.translation.vector));
                predicted.push(p);
            }
            Measured::Distance { other, distance } => {
                chain.frames_into(&chain.deflected(other, tb), &mut g);
                let d = (p.coords - g.tcp.translation.vector).norm();
                if d > 1e-3 {
                    ratios.push(distance / d);
                }
            }
        }
    }
    checks::units(WHAT, &measured, &predicted)?;
    if !ratios.is_empty() {
        ratios.sort_by(f64::total_cmp);
        checks::scale(WHAT, "distances", ratios[ratios.len() / 2])?;
    }
    Ok(())
}

/// The identifiability report of `chain` for `problem` (all parameters listed there).
fn report(
    problem: &Problem<'_>,
    chain: &Chain,
    rank_tolerance: f64,
) -> Result<ModelIdentifiability> {
    let (_, jac) = problem.eval(chain, true);
    Ok(columns::analyse(WHAT, &jac, rank_tolerance)?.report(&problem.params))
}

/// Gravity torques of every observation (zeros without compliance).
fn torques(
    robot: &Robot,
    obs: &[Observation],
    options: &RobotIdentificationOptions,
) -> Result<Vec<(Vec<f64>, Vec<f64>)>> {
    let zero = vec![0.0; robot.dof()];
    if !options.compliance {
        return Ok(obs.iter().map(|_| (zero.clone(), zero.clone())).collect());
    }
    let mut t = super::compliance::GravityTorques::new(robot, options.gravity)?;
    obs.iter()
        .map(|o| {
            let a = t.at(&o.q)?;
            let b = match &o.measured {
                Measured::Distance { other, .. } => t.at(other)?,
                _ => zero.clone(),
            };
            Ok((a, b))
        })
        .collect()
}

/// Which parameters of `robot`'s complete model the observations can identify (the report
/// [`identify_robot`] starts from).
pub fn model_identifiability(
    robot: &Robot,
    observations: &[Observation],
    options: &RobotIdentificationOptions,
) -> Result<ModelIdentifiability> {
    options.validate()?;
    let (chain, problem) = setup(robot, observations, options)?;
    report(&problem, &chain, options.rank_tolerance)
}

fn setup<'a>(
    robot: &Robot,
    observations: &'a [Observation],
    options: &RobotIdentificationOptions,
) -> Result<(Chain, Problem<'a>)> {
    if observations.is_empty() {
        return Err(CalibError::TooFew {
            what: WHAT,
            unit: "measurements",
            needed: 1,
            got: 0,
        });
    }
    measurement::check(observations, robot.dof())?;
    let chain = Chain::new(robot)?;
    let (scale_p, scale_r) = match options.noise {
        Some(n) => (1.0 / n.position, 1.0 / n.orientation),
        None => (1.0, 1.0),
    };
    let problem = Problem {
        obs: observations,
        tau: torques(robot, observations, options)?,
        params: chain.parameters(options.compliance),
        scale_p,
        scale_r,
        rows: observations.iter().map(|o| o.measured.rows()).sum(),
    };
    Ok((chain, problem))
}

/// Identifies the complete model of `nominal` (any serial robot: D-H or URDF) from
/// `observations`: base (measuring frame ← root link), every joint placement (axis
/// positions, directions and offsets), the tool and optionally joint compliances. The result
/// is a [`Robot`] whose forward kinematics reproduces the fit, with σ per parameter,
/// residual statistics, a converged flag and warnings about the data.
///
/// Errors: invalid options, observations of the wrong length or non-finite, fewer residual
/// rows than identifiable parameters, measurements on another scale than the model (e.g.
/// millimetres), and with `strict` any warning.
pub fn identify_robot(
    nominal: &Robot,
    observations: &[Observation],
    options: &RobotIdentificationOptions,
) -> Result<RobotIdentification> {
    options.validate()?;
    let (chain0, mut problem) = setup(nominal, observations, options)?;
    check_units(&problem, &chain0)?;
    let ident = report(&problem, &chain0, options.rank_tolerance)?;
    if problem.rows <= ident.rank {
        return Err(CalibError::TooFew {
            what: WHAT,
            unit: "measured coordinates (more than the identifiable parameters)",
            needed: ident.rank + 1,
            got: problem.rows,
        });
    }
    let before = problem.stats(&chain0);
    problem.params = ident.estimated.clone();
    let settings = solver::Settings {
        max_iterations: options.max_iterations,
        tolerance: options.tolerance,
    };
    let run = |problem: &Problem<'_>, start: Chain| {
        let params = problem.params.clone();
        solver::levenberg_marquardt(
            WHAT,
            start,
            settings,
            |c: &Chain, jac| Ok(problem.eval(c, jac)),
            |c: &Chain, d: &DVector<f64>| c.applied(&params, d.as_slice()),
        )
    };
    let mut out = run(&problem, chain0.clone())?;
    let mut iterations = out.iterations;
    let mixed =
        before.orientation.is_some() && (before.position.is_some() || before.distance.is_some());
    if options.noise.is_none() && mixed && options.max_iterations > 0 {
        // One variance-component step: weight each kind by its own residual RMS.
        let after = problem.stats(&out.model);
        let rms = |g: Option<GroupStats>, dims: f64| g.map_or(0.0, |g| g.rms / dims.sqrt());
        let sp = rms(after.position, 3.0)
            .max(rms(after.distance, 1.0))
            .max(1e-15);
        let sr = rms(after.orientation, 3.0).max(1e-15);
        problem.scale_p = 1.0 / sp;
        problem.scale_r = 1.0 / sr;
        out = run(&problem, out.model)?;
        iterations += out.iterations;
    }
    let cost = out.residual.norm_squared();
    let dof = problem.rows - ident.rank;
    let std = solver::parameter_std(&out.jacobian, cost);
    let chain = out.model;
    let mut warnings = checks::coverage(
        &configurations(observations),
        &joint_ranges(nominal, &chain),
        options.min_coverage,
    );
    warnings.extend(checks::condition_with(
        ident.condition_number,
        options.max_condition_number,
    ));
    let noise_ratio = options.noise.map(|_| (cost / dof as f64).sqrt());
    if let Some(ratio) = noise_ratio {
        warnings.extend(checks::noise(ratio, dof));
    }
    if options.strict && !warnings.is_empty() {
        let list: Vec<String> = warnings.iter().map(ToString::to_string).collect();
        return Err(CalibError::Degenerate {
            what: WHAT,
            reason: list.join("; "),
        });
    }
    Ok(RobotIdentification {
        robot: chain.to_robot(nominal)?,
        values: chain.values(&chain0, &ident.estimated),
        std,
        compliance: chain.compliance.clone(),
        before,
        after: problem.stats(&chain),
        noise_ratio,
        iterations,
        converged: out.reason.converged(),
        stop_reason: out.reason,
        warnings,
        identifiability: ident,
    })
}

/// The whitened Jacobian of every parameter of `robot`'s complete model at the nominal
/// model, for `observations` (the measured values are not used), with the parameter list.
pub(crate) fn nominal_jacobian(
    robot: &Robot,
    observations: &[Observation],
    options: &RobotIdentificationOptions,
) -> Result<(DMatrix<f64>, Vec<ModelParameter>)> {
    options.validate()?;
    let (chain, problem) = setup(robot, observations, options)?;
    let (_, j) = problem.eval(&chain, true);
    Ok((j, problem.params))
}
