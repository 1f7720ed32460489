//! Numeric inverse kinematics for any chain: Levenberg–Marquardt on the TCP pose error with
//! joint limits (projection) and seeded random restarts.

use nalgebra::{Isometry3, IsometryMatrix3, Matrix6, Matrix6xX, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::KinematicsData;
use crate::error::{CoreError, Result};
use crate::math::to_matrix_isometry;
use crate::model::{JointKind, Robot};

/// Settings of [`NumericIk`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NumericIkOptions {
    /// Position tolerance (m).
    pub position_tolerance: f64,
    /// Orientation tolerance (rad).
    pub orientation_tolerance: f64,
    /// Iterations per attempt (one attempt per start configuration).
    pub max_iterations: usize,
    /// Random restarts after the first attempt.
    pub max_restarts: usize,
    /// Seed of the restart sampler.
    pub seed: u64,
    /// Keep joints within their position limits (default true).
    pub respect_limits: bool,
}

impl Default for NumericIkOptions {
    fn default() -> Self {
        Self {
            position_tolerance: 1e-9,
            orientation_tolerance: 1e-9,
            max_iterations: 60,
            max_restarts: 100,
            seed: 0,
            respect_limits: true,
        }
    }
}

/// Outcome of a numeric IK solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum IkStatus {
    /// Converged within the tolerances (and the limits, if asked).
    Solved,
    /// The target lies beyond the chain's reach.
    Unreachable,
    /// The pose can be reached only outside the joint limits.
    JointLimits,
    /// No convergence within the iteration and restart budget.
    IterationLimit,
}

/// Result of [`NumericIk::solve`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NumericIkResult {
    /// Best configuration found (full joint vector, in coordinates; joints off the TCP chain
    /// unchanged).
    pub q: Vec<f64>,
    /// Whether and why not it was solved.
    pub status: IkStatus,
    /// Remaining position error (m).
    pub position_error: f64,
    /// Remaining orientation error (rad).
    pub orientation_error: f64,
    /// Iterations over all attempts.
    pub iterations: usize,
    /// Restarts used.
    pub restarts: usize,
}

impl NumericIkResult {
    /// Whether the solve succeeded.
    pub fn solved(&self) -> bool {
        self.status == IkStatus::Solved
    }
}

/// Largest joint step of one iteration (rad or m).
const MAX_STEP: f64 = 1.0;

/// Iterations over which an attempt must halve its cost to go on.
const STALL: usize = 10;

/// What one solve found (the configuration stays in the solver's buffer).
#[derive(Debug, Clone, Copy)]
struct Outcome {
    status: IkStatus,
    position_error: f64,
    orientation_error: f64,
    iterations: usize,
    restarts: usize,
}

/// A reusable numeric IK solver for one robot (holds the work buffers).
#[derive(Debug, Clone)]
pub struct NumericIk {
    data: KinematicsData,
    jacobian: Matrix6xX<f64>,
    q: Vec<f64>,
    trial: Vec<f64>,
    best: Vec<f64>,
    reach: f64,
}

/// Pose error `[p_target - p; log(R_target Rᵀ)]` in world axes.
fn pose_error(target: &IsometryMatrix3<f64>, current: &IsometryMatrix3<f64>) -> Vector6<f64> {
    let dp = target.translation.vector - current.translation.vector;
    let dr = crate::math::rotation_log(&(target.rotation * current.rotation.inverse()));
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

impl NumericIk {
    /// Buffers for `robot`.
    pub fn new(robot: &Robot) -> Self {
        let n = robot.dof();
        let mut data = robot.kinematics_data();
        // Upper bound of the reach: the sum of distances along the chain at q = 0, or infinite
        // with a prismatic joint.
        let zero = vec![0.0; n];
        let tcp = robot.fk_chain_unchecked(&zero, &mut data);
        let mut reach = 0.0;
        let mut prev: Option<nalgebra::Vector3<f64>> = None;
        for &j in robot.chain() {
            if robot.joints()[j].kind == JointKind::Prismatic {
                reach = f64::INFINITY;
            }
            let p = data.joints[j].translation.vector;
            if let Some(pp) = prev {
                reach += (p - pp).norm();
            }
            prev = Some(p);
        }
        if let Some(pp) = prev {
            reach += (tcp.translation.vector - pp).norm();
        }
        Self {
            data,
            jacobian: Matrix6xX::zeros(n),
            q: zero.clone(),
            trial: zero.clone(),
            best: zero,
            reach,
        }
    }

    /// Solves for the TCP pose `target` starting from `q0` (full joint vector).
    pub fn solve(
        &mut self,
        robot: &Robot,
        target: &Isometry3<f64>,
        q0: &[f64],
        options: &NumericIkOptions,
    ) -> Result<NumericIkResult> {
        robot.check_q(q0)?;
        robot.check_data(&self.data)?;
        crate::math::check_pose("IK target pose", target)?;
        check_options(options)?;
        let outcome = self.solve_unchecked(robot, &to_matrix_isometry(target), q0, options);
        Ok(NumericIkResult {
            q: self.best.clone(),
            status: outcome.status,
            position_error: outcome.position_error,
            orientation_error: outcome.orientation_error,
            iterations: outcome.iterations,
            restarts: outcome.restarts,
        })
    }

    /// [`NumericIk::solve`] without checks or allocation: the configuration is left in
    /// `self.best`.
    fn solve_unchecked(
        &mut self,
        robot: &Robot,
        target_m: &IsometryMatrix3<f64>,
        q0: &[f64],
        options: &NumericIkOptions,
    ) -> Outcome {
        let mut result = Outcome {
            status: IkStatus::IterationLimit,
            position_error: f64::INFINITY,
            orientation_error: f64::INFINITY,
            iterations: 0,
            restarts: 0,
        };
        self.best.copy_from_slice(q0);
        if let Some(&first) = robot.chain().first() {
            let base_joint = self.first_joint_position(robot, q0, first);
            if (target_m.translation.vector - base_joint).norm()
                > self.reach * (1.0 + 1e-9) + options.position_tolerance
            {
                let (pe, oe) = self.errors_at(robot, q0, target_m);
                result.status = IkStatus::Unreachable;
                result.position_error = pe;
                result.orientation_error = oe;
                return result;
            }
        }
        let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
        let mut best_cost = f64::INFINITY;
        for attempt in 0..=options.max_restarts {
            self.q.copy_from_slice(q0);
            if attempt > 0 {
                self.sample_chain(robot, &mut rng);
            }
            if options.respect_limits {
                clamp_to_limits(robot, &mut self.q);
            }
            let (solved, iterations, cost) =
                self.attempt(robot, target_m, options, options.respect_limits);
            result.iterations += iterations;
            result.restarts = attempt;
            if cost < best_cost {
                best_cost = cost;
                self.best.copy_from_slice(&self.q);
            }
            if solved {
                break;
            }
        }
        let (pe, oe) = {
            let tcp = robot.fk_chain_unchecked(&self.best, &mut self.data);
            let e = pose_error(target_m, &tcp);
            (e.fixed_rows::<3>(0).norm(), e.fixed_rows::<3>(3).norm())
        };
        result.position_error = pe;
        result.orientation_error = oe;
        if pe <= options.position_tolerance && oe <= options.orientation_tolerance {
            result.status = IkStatus::Solved;
        } else if options.respect_limits {
            // Would it converge without limits? Then the limits are what prevents a solution.
            // Tried from the best configuration, then from as many restarts as allowed.
            let unlimited = NumericIkOptions {
                respect_limits: false,
                ..*options
            };
            for attempt in 0..=options.max_restarts {
                if attempt == 0 {
                    self.q.copy_from_slice(&self.best);
                } else {
                    self.q.copy_from_slice(q0);
                    self.sample_chain(robot, &mut rng);
                }
                let (solved, iterations, _) = self.attempt(robot, target_m, &unlimited, false);
                result.iterations += iterations;
                if solved {
                    result.status = IkStatus::JointLimits;
                    break;
                }
            }
        }
        result
    }

    /// A restart: the chain coordinates of `self.q` drawn uniformly within their sampling
    /// ranges.
    fn sample_chain(&mut self, robot: &Robot, rng: &mut ChaCha8Rng) {
        for &k in robot.chain_coordinates() {
            let kind = robot.coordinate_joint(k).kind;
            let (lo, hi) = robot.coordinate_limits()[k].sampling_range(kind);
            self.q[k] = lo + (hi - lo) * rng.random::<f64>();
        }
    }

    fn first_joint_position(
        &mut self,
        robot: &Robot,
        q: &[f64],
        first: usize,
    ) -> nalgebra::Vector3<f64> {
        robot.fk_chain_unchecked(q, &mut self.data);
        self.data.joints[first].translation.vector
    }

    fn errors_at(&mut self, robot: &Robot, q: &[f64], target: &IsometryMatrix3<f64>) -> (f64, f64) {
        let tcp = robot.fk_chain_unchecked(q, &mut self.data);
        let e = pose_error(target, &tcp);
        (e.fixed_rows::<3>(0).norm(), e.fixed_rows::<3>(3).norm())
    }

    /// One Levenberg–Marquardt run from `self.q`; returns (solved, iterations, final cost).
    /// A run that stalls gives up early (a restart is cheaper).
    fn attempt(
        &mut self,
        robot: &Robot,
        target: &IsometryMatrix3<f64>,
        options: &NumericIkOptions,
        limits: bool,
    ) -> (bool, usize, f64) {
        let chain = robot.chain_coordinates();
        let mut tcp = robot.fk_chain_unchecked(&self.q, &mut self.data);
        let mut e = pose_error(target, &tcp);
        let mut cost = e.norm_squared();
        let mut lambda = 1e-4;
        let mut checkpoint = cost;
        for it in 0..options.max_iterations {
            let converged = e.fixed_rows::<3>(0).norm() <= options.position_tolerance
                && e.fixed_rows::<3>(3).norm() <= options.orientation_tolerance;
            if converged {
                return (true, it, cost);
            }
            // A run that has not halved its cost over the last STALL iterations is creeping
            // along a valley or sits in a local minimum: a restart is cheaper.
            if it > 0 && it % STALL == 0 {
                if cost > 0.5 * checkpoint {
                    return (false, it, cost);
                }
                checkpoint = cost;
            }
            // Jacobian of the chain (world axes, about the TCP), from the current joint poses.
            robot.chain_jacobian_world(&self.data, &tcp, &mut self.jacobian);
            let mut a = Matrix6::zeros();
            for &j in chain {
                let c = self.jacobian.column(j);
                a += c * c.transpose();
            }
            loop {
                let mut damped = a;
                for k in 0..6 {
                    damped[(k, k)] += lambda;
                }
                let Some(chol) = damped.cholesky() else {
                    lambda *= 10.0;
                    continue;
                };
                let y = chol.solve(&e);
                // Far from the target, Gauss–Newton steps through near-singular poses are
                // huge and get rejected one damping increase after another: cap the largest
                // joint step instead (a trust region in joint space).
                let largest = chain
                    .iter()
                    .map(|&j| self.jacobian.column(j).dot(&y).abs())
                    .fold(0.0, f64::max);
                let shrink = if largest > MAX_STEP {
                    MAX_STEP / largest
                } else {
                    1.0
                };
                self.trial.copy_from_slice(&self.q);
                for &j in chain {
                    self.trial[j] += shrink * self.jacobian.column(j).dot(&y);
                }
                if limits {
                    clamp_to_limits(robot, &mut self.trial);
                }
                let trial_tcp = robot.fk_chain_unchecked(&self.trial, &mut self.data);
                let trial_e = pose_error(target, &trial_tcp);
                let trial_cost = trial_e.norm_squared();
                if trial_cost < cost {
                    std::mem::swap(&mut self.q, &mut self.trial);
                    tcp = trial_tcp;
                    e = trial_e;
                    cost = trial_cost;
                    lambda = (lambda * 0.2).max(1e-12);
                    break;
                }
                lambda *= 8.0;
                if lambda > 1e6 {
                    // Stuck in a local minimum (often against a limit): give up this attempt.
                    robot.fk_chain_unchecked(&self.q, &mut self.data);
                    return (false, it + 1, cost);
                }
            }
        }
        let converged = e.fixed_rows::<3>(0).norm() <= options.position_tolerance
            && e.fixed_rows::<3>(3).norm() <= options.orientation_tolerance;
        (converged, options.max_iterations, cost)
    }
}

fn clamp_to_limits(robot: &Robot, q: &mut [f64]) {
    for (v, l) in q.iter_mut().zip(robot.coordinate_limits()) {
        *v = v.clamp(l.lower, l.upper);
    }
}

fn check_options(o: &NumericIkOptions) -> Result<()> {
    if !(o.position_tolerance > 0.0 && o.orientation_tolerance > 0.0) {
        return Err(CoreError::InvalidArgument(
            "IK tolerances must be positive".into(),
        ));
    }
    if o.max_iterations == 0 {
        return Err(CoreError::InvalidArgument(
            "IK needs at least one iteration".into(),
        ));
    }
    Ok(())
}

impl Robot {
    /// Numeric IK for a batch: `targets` holds N row-major 4x4 homogeneous matrices (16 values
    /// each), `starts` one start configuration (n values) or one per target (N · n). Writes
    /// the configurations into `out` (N · n) and the outcomes into `status` (N), in parallel
    /// over the batch (rayon). Target i restarts from the sampler seeded with
    /// `options.seed + i`, so the result does not depend on the thread count. Targets are
    /// validated before any is solved; an invalid one is an error naming its index.
    pub fn ik_numeric_batch_into(
        &self,
        targets: &[f64],
        starts: &[f64],
        options: &NumericIkOptions,
        out: &mut [f64],
        status: &mut [IkStatus],
    ) -> Result<()> {
        use rayon::prelude::*;
        let n = self.dof();
        check_options(options)?;
        if !targets.len().is_multiple_of(16) {
            return Err(CoreError::InvalidArgument(format!(
                "IK targets: {} values is not a whole number of 4x4 matrices",
                targets.len()
            )));
        }
        let rows = targets.len() / 16;
        let per_target = starts.len() == rows * n && rows != 1;
        if !(per_target || starts.len() == n) {
            return Err(CoreError::WrongLength {
                what: "IK batch starts (n or N x n values)",
                expected: rows * n,
                got: starts.len(),
            });
        }
        for (what, len, expected) in [
            ("IK batch output (N x n)", out.len(), rows * n),
            ("IK batch status (N)", status.len(), rows),
        ] {
            if len != expected {
                return Err(CoreError::WrongLength {
                    what,
                    expected,
                    got: len,
                });
            }
        }
        for q in starts.chunks_exact(n.max(1)) {
            self.check_q(q)?;
        }
        let mut poses = Vec::with_capacity(rows);
        for (i, m) in targets.chunks_exact(16).enumerate() {
            let pose = crate::math::pose_from_row_major(
                m,
                super::closed_form::ROTATION_TOLERANCE,
                "IK target",
            )
            .map_err(|e| CoreError::InvalidArgument(format!("target {i}: {e}")))?;
            poses.push(to_matrix_isometry(&pose));
        }
        poses
            .par_iter()
            .zip(out.par_chunks_mut(n.max(1)).zip(status.par_iter_mut()))
            .enumerate()
            .with_min_len(8)
            .for_each_init(
                || NumericIk::new(self),
                |solver, (i, (target, (row, st)))| {
                    let q0 = if per_target {
                        &starts[i * n..(i + 1) * n]
                    } else {
                        starts
                    };
                    let opts = NumericIkOptions {
                        seed: options.seed.wrapping_add(i as u64),
                        ..*options
                    };
                    *st = solver.solve_unchecked(self, target, q0, &opts).status;
                    row.copy_from_slice(&solver.best);
                },
            );
        Ok(())
    }

    /// Numeric IK of the TCP from `q0` with fresh buffers; see [`NumericIk`] to reuse them.
    pub fn ik_numeric(
        &self,
        target: &Isometry3<f64>,
        q0: &[f64],
        options: &NumericIkOptions,
    ) -> Result<NumericIkResult> {
        NumericIk::new(self).solve(self, target, q0, options)
    }
}
