//! Time-optimal time parameterization of a joint path under joint velocity, acceleration and
//! torque limits (issue 3): the discretised program of Verscheure et al. (2009), "Time-optimal
//! path tracking for robots: a convex optimization approach", solved by reachability analysis
//! (TOPP-RA, the default) or as their second-order cone program with clarabel, then checked
//! densely on the exact motion (issue 15).
//!
//! | file | what it holds |
//! |---|---|
//! | `path.rs` | [`JointPath`]: natural cubic spline through waypoints, chord-length parameter |
//! | `constraints.rs` | the limits as linear constraints on `(s̈, ṡ²)` per grid sample, dynamics coefficients, per-sample feasibility |
//! | `reachability.rs` | the same program by controllable sets and a greedy forward pass (TOPP-RA) |
//! | `convex.rs` | the second-order cone program and its clarabel solve |
//! | `verify.rs` | the dense check of the exact motion and the local grid refinement |
//! | `trajectory.rs` | [`TimedTrajectory`]: time-stamped samples, exact sampling, fixed-rate resampling |
//!
//! Two modes, both the same program:
//! - [`time_optimal`] with torque limits through the robot's rigid-body dynamics
//!   `τ = m(s) s̈ + c(s) ṡ² + g(s)` (gravity and payload from the [`DynamicsOptions`]; friction
//!   and an external TCP wrench are not modelled);
//! - [`time_optimal_kinematic`], velocity and acceleration limits only (the same program
//!   without torque rows; no robot model needed).
//!
//! ```
//! use rotcal_plan::timing::{time_optimal_kinematic, JointPath, KinematicLimits, TimingOptions};
//! let path = JointPath::through_waypoints(&[0.0, 1.0], 1).unwrap();
//! let limits = KinematicLimits::new(vec![f64::INFINITY], vec![1.0]).unwrap();
//! let traj = time_optimal_kinematic(&path, &limits, &TimingOptions::default()).unwrap();
//! // Bang-bang rest to rest over 1 rad at 1 rad/s²: 2 s.
//! assert!((traj.duration() - 2.0).abs() < 1e-4);
//! ```

mod barrier;
mod constraints;
mod convex;
mod path;
mod reachability;
mod trajectory;
mod verify;

use clarabel::solver::SolverStatus;
use rotcal_core::spec::Named;
use rotcal_core::{CoreError, DynamicsData, DynamicsOptions, Robot};
use thiserror::Error;

use constraints::PathConstraints;
use convex::Solved;
pub use path::JointPath;
use reachability::{Reach, Stages};
pub use trajectory::TimedTrajectory;
pub use verify::{VERIFY_RATE, VERIFY_TOLERANCE};

/// Everything that can go wrong in a time parameterization.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum TimingError {
    /// A vector has the wrong number of elements.
    #[error("{what}: expected {expected} values, got {got}")]
    WrongLength {
        /// What was being checked.
        what: &'static str,
        /// The expected length.
        expected: usize,
        /// The given length.
        got: usize,
    },
    /// An input contains NaN (or an infinity where none is allowed).
    #[error("non-finite {what} at index {index}")]
    NonFinite {
        /// What was being checked.
        what: &'static str,
        /// The offending index.
        index: usize,
    },
    /// A limit is not positive (limits may be `+∞`, meaning none).
    #[error("{what} limit of joint {joint} must be positive, got {value}")]
    InvalidLimit {
        /// "velocity", "acceleration" or "torque".
        what: &'static str,
        /// The joint.
        joint: usize,
        /// The given value.
        value: f64,
    },
    /// Another malformed argument (path shape, grid size, boundary speed, rate).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// No motion meets the limits at this grid sample, whatever happens elsewhere.
    #[error(
        "the limits cannot be met at path sample {sample} of {samples} (s = {s:.6}): {reason}"
    )]
    InfeasibleSample {
        /// Index of the first infeasible grid sample.
        sample: usize,
        /// Number of grid samples.
        samples: usize,
        /// Its path parameter.
        s: f64,
        /// What fails there.
        reason: String,
    },
    /// Every sample is feasible on its own, but no motion along the whole path meets the
    /// limits (for example the boundary speeds cannot be reached or left in time).
    #[error("no motion along the path meets the limits: {0}")]
    Infeasible(String),
    /// The conic solver failed.
    #[error("the conic solver failed: {0}")]
    Solver(String),
    /// The robot model rejected an input (from the dynamics of the core).
    #[error(transparent)]
    Core(#[from] CoreError),
}

/// Shorthand for results of this module.
pub type Result<T, E = TimingError> = std::result::Result<T, E>;

/// Per-joint velocity and acceleration limits, symmetric (`|q̇_i| ≤ velocity[i]`,
/// `|q̈_i| ≤ acceleration[i]`); `f64::INFINITY` means no limit.
#[derive(Debug, Clone, PartialEq)]
pub struct KinematicLimits {
    velocity: Vec<f64>,
    acceleration: Vec<f64>,
}

impl KinematicLimits {
    /// Validated limits: same length, each positive or `+∞`.
    pub fn new(velocity: Vec<f64>, acceleration: Vec<f64>) -> Result<Self> {
        if velocity.len() != acceleration.len() {
            return Err(TimingError::WrongLength {
                what: "acceleration limits (one per joint, as the velocity limits)",
                expected: velocity.len(),
                got: acceleration.len(),
            });
        }
        check_limits("velocity", &velocity)?;
        check_limits("acceleration", &acceleration)?;
        Ok(Self {
            velocity,
            acceleration,
        })
    }

    /// The robot's velocity limits per coordinate ([`Robot::velocity_limits`]) with the given
    /// acceleration limits (the model has none).
    pub fn from_robot(robot: &Robot, acceleration: Vec<f64>) -> Result<Self> {
        Self::new(robot.velocity_limits(), acceleration)
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.velocity.len()
    }

    /// Velocity limits per joint.
    pub fn velocity(&self) -> &[f64] {
        &self.velocity
    }

    /// Acceleration limits per joint.
    pub fn acceleration(&self) -> &[f64] {
        &self.acceleration
    }
}

/// How the discretised program is solved; both give the same optimum on the same grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimingMethod {
    /// Reachability analysis (TOPP-RA, Pham and Pham 2018): controllable sets backward through
    /// per-interval 2-variable linear programs, then a greedy forward pass. The default: linear
    /// in the number of samples and scale-free.
    #[default]
    Reachability,
    /// The second-order cone program of Verscheure et al. (2009) solved with clarabel
    /// (kept for comparison; slower, and its solver tolerances are absolute).
    Socp,
}

impl Named for TimingMethod {
    const WHAT: &'static str = "method";
    const NAMES: &'static [(&'static str, Self)] =
        &[("reachability", Self::Reachability), ("socp", Self::Socp)];
}

/// Most grid samples [`TimingOptions::samples`] may ask for: 20,000 (about a second of work;
/// the cost grows a little faster than linearly, ~16 s at 100,000). A grid refinement adds
/// samples only where the dense check needs them.
pub const MAX_TIMING_SAMPLES: usize = 20_000;

/// Options of a time parameterization.
#[derive(Debug, Clone, PartialEq)]
pub struct TimingOptions {
    /// Number of uniformly spaced grid samples along the path (3 to [`MAX_TIMING_SAMPLES`];
    /// default 100).
    pub samples: usize,
    /// Path speed `ṡ` at the start (default 0: start at rest). The joint velocity there is
    /// `q'(0) ṡ`, with `s` the chord-length parameter of [`JointPath`].
    pub start_speed: f64,
    /// Path speed `ṡ` at the end (default 0: stop at rest).
    pub end_speed: f64,
    /// Iteration limit of the interior-point solver of [`TimingMethod::Socp`] (default 200).
    pub max_iterations: u32,
    /// The solver of the discretised program (default [`TimingMethod::Reachability`]).
    pub method: TimingMethod,
    /// Dense verification (default on): the exact motion is evaluated at
    /// [`VERIFY_RATE`] and every grid interval where a velocity, acceleration or torque limit
    /// (torque by `rnea`) is exceeded by more than [`VERIFY_TOLERANCE`] is split in two, and
    /// the program solved again, until every limit holds to that tolerance. The limits hold
    /// exactly only at the grid samples otherwise (between them the motion can overshoot by a
    /// few per cent on a coarse grid). Refined grids are no longer uniform.
    pub refine: bool,
}

impl Default for TimingOptions {
    fn default() -> Self {
        Self {
            samples: 100,
            start_speed: 0.0,
            end_speed: 0.0,
            max_iterations: 200,
            method: TimingMethod::default(),
            refine: true,
        }
    }
}

/// Time-optimal parameterization of `path` under velocity and acceleration limits only.
pub fn time_optimal_kinematic(
    path: &JointPath,
    limits: &KinematicLimits,
    options: &TimingOptions,
) -> Result<TimedTrajectory> {
    parameterize(path, limits, None, options)
}

/// Time-optimal parameterization of `path` under velocity, acceleration and torque limits
/// (`|τ_i| ≤ torque[i]`, positive or `+∞`), with `τ` from the rigid-body dynamics of `robot`
/// (gravity and payload as set in `dynamics`).
pub fn time_optimal(
    path: &JointPath,
    limits: &KinematicLimits,
    torque: &[f64],
    robot: &Robot,
    dynamics: &DynamicsOptions,
    options: &TimingOptions,
) -> Result<TimedTrajectory> {
    if robot.dof() != path.dof() {
        return Err(TimingError::WrongLength {
            what: "path joints (one per robot joint)",
            expected: robot.dof(),
            got: path.dof(),
        });
    }
    if torque.len() != path.dof() {
        return Err(TimingError::WrongLength {
            what: "torque limits (one per joint)",
            expected: path.dof(),
            got: torque.len(),
        });
    }
    check_limits("torque", torque)?;
    parameterize(
        path,
        limits,
        Some(TorqueModel {
            torque,
            robot,
            dynamics,
            data: robot.dynamics_data(),
        }),
        options,
    )
}

/// Torque limits with the dynamics that turn a motion into torques.
pub(crate) struct TorqueModel<'a> {
    /// `|τ_i| ≤ torque[i]`.
    pub torque: &'a [f64],
    /// The rigid-body model.
    pub robot: &'a Robot,
    /// Gravity and payload.
    pub dynamics: &'a DynamicsOptions,
    /// The dynamics workspace of `robot`.
    pub data: DynamicsData,
}

/// Validates, solves on the uniform grid and, with [`TimingOptions::refine`], refines the grid
/// until the dense check passes.
fn parameterize(
    path: &JointPath,
    limits: &KinematicLimits,
    mut torque: Option<TorqueModel<'_>>,
    options: &TimingOptions,
) -> Result<TimedTrajectory> {
    check_options(path, limits, options)?;
    let finite = |v: &[f64]| v.iter().any(|x| x.is_finite());
    if !finite(&limits.velocity)
        && !finite(&limits.acceleration)
        && !torque.as_ref().is_some_and(|t| finite(t.torque))
    {
        return Err(TimingError::InvalidArgument(
            "every velocity, acceleration and torque limit is infinite: nothing bounds the \
             path speed, so there is no time-optimal motion"
                .to_string(),
        ));
    }
    let mut grid = constraints::uniform_grid(path, options.samples);
    let mut round = 0;
    loop {
        let mut constraints =
            PathConstraints::kinematic(path, grid, &limits.velocity, &limits.acceleration);
        if let Some(t) = torque.as_mut() {
            constraints.add_torque(t.robot, t.dynamics, t.torque)?;
        }
        let trajectory = solve(path, &constraints, options)?;
        if !options.refine {
            return Ok(trajectory);
        }
        let check = verify::check(&trajectory, limits, torque.as_mut())?;
        let Some(worst) = check.worst else {
            return Ok(trajectory);
        };
        if round == verify::MAX_ROUNDS {
            return Err(TimingError::Infeasible(format!(
                "the dense check still finds {worst} after {round} grid refinements \
                 ({} samples)",
                constraints.samples()
            )));
        }
        grid = verify::split(&constraints.s, &check.intervals);
        round += 1;
    }
}

/// Validates the options and limits against `path`.
fn check_options(
    path: &JointPath,
    limits: &KinematicLimits,
    options: &TimingOptions,
) -> Result<()> {
    if limits.dof() != path.dof() {
        return Err(TimingError::WrongLength {
            what: "kinematic limits (one per path joint)",
            expected: path.dof(),
            got: limits.dof(),
        });
    }
    if !(3..=MAX_TIMING_SAMPLES).contains(&options.samples) {
        return Err(TimingError::InvalidArgument(format!(
            "the grid needs 3 to {MAX_TIMING_SAMPLES} samples (the limit of `samples`), got {}",
            options.samples
        )));
    }
    for (what, v) in [
        ("start speed", options.start_speed),
        ("end speed", options.end_speed),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(TimingError::InvalidArgument(format!(
                "the {what} must be finite and non-negative, got {v}"
            )));
        }
    }
    Ok(())
}

/// Solves the program and turns its result into a trajectory, or diagnoses why it has none.
fn solve(
    path: &JointPath,
    constraints: &PathConstraints,
    options: &TimingOptions,
) -> Result<TimedTrajectory> {
    let b_start = options.start_speed * options.start_speed;
    let b_end = options.end_speed * options.end_speed;
    let samples = constraints.samples();
    let stages = Stages::new(constraints);
    let mut b = match options.method {
        TimingMethod::Reachability => match stages.solve(b_start, b_end) {
            Reach::Optimal(greedy) => match barrier::polish(&stages, &greedy) {
                Some(b) => b,
                None => cone(constraints, &stages, b_start, b_end, options)?,
            },
            Reach::Infeasible => return Err(diagnose(constraints, &stages, b_start, b_end)),
            Reach::Unbounded(k) => {
                return Err(TimingError::InfeasibleSample {
                    sample: k + 1,
                    samples,
                    s: constraints.s[k + 1],
                    reason: "no finite limit bounds the path speed here (no limited joint \
                             moves), so there is no time-optimal motion"
                        .to_string(),
                })
            }
        },
        TimingMethod::Socp => cone(constraints, &stages, b_start, b_end, options)?,
    };
    b[0] = b_start;
    b[samples - 1] = b_end;
    TimedTrajectory::new(
        path,
        &constraints.s,
        (&constraints.q, &constraints.dq, &constraints.ddq),
        &b,
    )
}

/// The squared speeds of the cone program's optimum, or why there is none.
fn cone(
    constraints: &PathConstraints,
    stages: &Stages,
    b_start: f64,
    b_end: f64,
    options: &TimingOptions,
) -> Result<Vec<f64>> {
    match convex::solve(constraints, b_start, b_end, options.max_iterations)? {
        Solved::Optimal(b) => Ok(b),
        Solved::NotSolved(status) if is_infeasible(status) => {
            Err(diagnose(constraints, stages, b_start, b_end))
        }
        Solved::NotSolved(status) => Err(TimingError::Solver(format!(
            "clarabel stopped with status {status:?}"
        ))),
    }
}

/// Why the program on `constraints` is infeasible: the first sample that admits no motion on
/// its own; else the first sample that no motion leaving the start as required can reach
/// (the first empty forward reachable set with a free end); else the end speed.
fn diagnose(
    constraints: &PathConstraints,
    stages: &Stages,
    b_start: f64,
    b_end: f64,
) -> TimingError {
    let samples = constraints.samples();
    let at = |sample: usize, reason: String| TimingError::InfeasibleSample {
        sample,
        samples,
        s: constraints.s[sample],
        reason,
    };
    for k in 0..samples {
        let (lo, hi) = match k {
            0 => (b_start, b_start),
            k if k == samples - 1 => (b_end, b_end),
            _ => (0.0, f64::INFINITY),
        };
        if let Some(reason) = constraints.infeasibility(k, lo, hi) {
            return at(k, reason);
        }
    }
    match stages.first_unreachable_sample(b_start) {
        Some(k) => at(
            k,
            "each sample admits some motion on its own, but no motion that leaves the start as \
             required reaches this one within the limits (typically a torque limit that only a \
             particular acceleration can meet, which the samples before cannot sustain)"
                .to_string(),
        ),
        None => TimingError::Infeasible(format!(
            "the path can be followed, but not so as to end at path speed {:.6}",
            b_end.sqrt()
        )),
    }
}

/// Whether the solver proved the problem infeasible.
fn is_infeasible(status: SolverStatus) -> bool {
    matches!(
        status,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible
    )
}

/// Checks that every limit is positive (`+∞` allowed).
fn check_limits(what: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| v.is_nan() || *v <= 0.0) {
        Some(joint) => Err(TimingError::InvalidLimit {
            what,
            joint,
            value: values[joint],
        }),
        None => Ok(()),
    }
}

/// Checks that every value is finite.
fn check_finite(what: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(TimingError::NonFinite { what, index }),
        None => Ok(()),
    }
}
