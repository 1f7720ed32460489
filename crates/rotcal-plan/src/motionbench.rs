//! MotionBenchMaker problem sets (UR5, Panda) in the `mbm-json-v1` format of
//! `../shared/motionbenchmaker/` (see its README), and a runner reporting, per scenario, the
//! solved count, median / mean / 95th-percentile planning time, and path length before and after
//! post-processing.
//!
//! Robot model: the `*_spherized.urdf` sphere model (VAMP's), every sphere a collision body;
//! self-collision on, with the SRDF's `disable_collisions` pairs, adjacent links and pairs
//! already touching at the neutral configuration allowed. Problems whose start or goal is in
//! collision under this model are skipped (as VAMP does) and counted as invalid.
//!
//! Validity: the scenes are boxes and cylinders and the models spheres, so [`ArmSpace`] takes
//! its sphere fast path (closed-form tests, agreeing with the parry path).
//!
//! Planner: RRT-Connect (range `step`, default 1.0 rad as VAMP's Panda setting; with VAMP's
//! direct try, tree balancing and dynamic domain unless switched off) with
//! [`PostProcess::shortest`] (farthest-visible pruning, shortcuts, corner-cutting B-spline);
//! motions are sampled at `resolution` (default 1/32 rad, VAMP's for both robots) in bisection
//! order; by default every segment of a returned path is then certified (see
//! [`MotionCheck`]), so the samples only decide which motions the search keeps
//! (BENCHMARKS.md compares 0.02 rad).

use std::path::Path;
use std::time::Duration;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rotcal_core::model::urdf::{load_urdf_file, MissingMeshPolicy, UrdfOptions};
use rotcal_core::Robot;
use serde::{Deserialize, Serialize};

use crate::bench_runner::{median, quantile};
use crate::collision::{
    ArmSpace, CollisionWorld, ModelOptions, MotionCheck, Obstacle, RobotCollisionModel, Shape,
};
use crate::error::{PlanError, Result};
use crate::planner::{Limits, Planner, Problem, RrtConnect, RrtConnectSettings};
use crate::postprocess::PostProcess;
use crate::space::ConfigurationSpace;

/// An object pose in the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MbmPose {
    /// Position (m).
    pub position: [f64; 3],
    /// Orientation quaternion, x-y-z-w.
    pub orientation_xyzw: [f64; 4],
}

/// One obstacle in the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum MbmObstacle {
    /// A box with full side lengths.
    Box {
        /// Full side lengths.
        size: [f64; 3],
        /// Pose of the centre.
        pose: MbmPose,
    },
    /// A cylinder along local z, centred on its pose.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Full length.
        length: f64,
        /// Pose of the centre.
        pose: MbmPose,
    },
    /// A ball.
    Sphere {
        /// Radius.
        radius: f64,
        /// Pose of the centre.
        pose: MbmPose,
    },
}

/// One planning problem.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MbmProblem {
    /// Problem number.
    pub id: u32,
    /// Start configuration (rad), in the file's joint order.
    pub start: Vec<f64>,
    /// Goal configuration (rad).
    pub goal: Vec<f64>,
    /// The scene.
    pub obstacles: Vec<MbmObstacle>,
}

/// One scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MbmScenario {
    /// `mbm-json-v1`.
    pub format: String,
    /// `ur5` or `panda`.
    pub robot: String,
    /// Scenario name.
    pub scenario: String,
    /// Joint order of every start/goal vector.
    pub joint_names: Vec<String>,
    /// The problems.
    pub problems: Vec<MbmProblem>,
}

fn to_isometry(p: &MbmPose) -> Result<Isometry3<f64>> {
    let [x, y, z, w] = p.orientation_xyzw;
    let q = Quaternion::new(w, x, y, z);
    let n = q.norm();
    if n.is_nan() || n == 0.0 || p.position.iter().any(|v| !v.is_finite()) {
        return Err(PlanError::InvalidGeometry(format!(
            "bad obstacle pose {p:?}"
        )));
    }
    Ok(Isometry3::from_parts(
        Translation3::new(p.position[0], p.position[1], p.position[2]),
        UnitQuaternion::from_quaternion(q),
    ))
}

impl MbmProblem {
    /// The problem's obstacles for a [`CollisionWorld`].
    pub fn obstacles(&self) -> Result<Vec<Obstacle>> {
        self.obstacles
            .iter()
            .map(|o| {
                Ok(match o {
                    MbmObstacle::Box { size, pose } => Obstacle::new(
                        Shape::Box {
                            size: Vector3::from(*size),
                        },
                        to_isometry(pose)?,
                    ),
                    MbmObstacle::Cylinder {
                        radius,
                        length,
                        pose,
                    } => Obstacle::new(
                        Shape::Cylinder {
                            radius: *radius,
                            length: *length,
                        },
                        to_isometry(pose)?,
                    ),
                    MbmObstacle::Sphere { radius, pose } => {
                        Obstacle::new(Shape::Sphere { radius: *radius }, to_isometry(pose)?)
                    }
                })
            })
            .collect()
    }
}

impl MbmScenario {
    /// Read a scenario file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let text = crate::error::read_text(path)?;
        let sc: Self = serde_json::from_str(&text).map_err(|e| PlanError::File {
            source_name: name.clone(),
            message: e.to_string(),
        })?;
        if sc.format != "mbm-json-v1" {
            return Err(PlanError::File {
                source_name: name,
                message: format!("unknown format '{}'", sc.format),
            });
        }
        Ok(sc)
    }
}

/// `disable_collisions` pairs of an SRDF text.
pub fn srdf_disabled_pairs(srdf: &str) -> Vec<(String, String)> {
    let attr = |tag: &str, key: &str| {
        let k = format!("{key}=\"");
        tag.find(&k)
            .and_then(|i| tag[i + k.len()..].split('"').next().map(str::to_string))
    };
    srdf.split("<disable_collisions")
        .skip(1)
        .filter_map(|rest| {
            let tag = rest.split('>').next()?;
            Some((attr(tag, "link1")?, attr(tag, "link2")?))
        })
        .collect()
}

/// A MotionBenchMaker robot: the sphere model, its collision model and the file joint order.
#[derive(Debug, Clone)]
pub struct MbmRobot {
    /// The robot (sphere collision geometry).
    pub robot: Robot,
    /// Its collision model.
    pub model: RobotCollisionModel,
}

/// Load `<dir>/<robot>/robot/<robot>_spherized.urdf` and `<robot>.srdf`.
pub fn load_robot(dir: &Path, robot: &str) -> Result<MbmRobot> {
    let base = dir.join(robot).join("robot");
    MbmRobot::from_urdf(
        &base.join(format!("{robot}_spherized.urdf")),
        Some(&base.join(format!("{robot}.srdf"))),
    )
}

impl MbmRobot {
    /// Any robot from its URDF (collision geometry as the model; missing meshes skipped), with
    /// the `disable_collisions` pairs of an optional SRDF allowed.
    pub fn from_urdf(urdf: &Path, srdf: Option<&Path>) -> Result<Self> {
        let options = UrdfOptions {
            missing_meshes: MissingMeshPolicy::Skip,
            ..UrdfOptions::default()
        };
        let robot_model = load_urdf_file(urdf, &options)?.robot;
        let disabled = match srdf {
            Some(path) => srdf_disabled_pairs(&crate::error::read_text(path)?),
            None => Vec::new(),
        };
        Self::with_disabled_pairs(robot_model, disabled)
    }

    fn with_disabled_pairs(robot_model: Robot, disabled: Vec<(String, String)>) -> Result<Self> {
        let known: std::collections::HashSet<&str> = robot_model
            .frames()
            .iter()
            .map(|f| f.name.as_str())
            .collect();
        let allowed_pairs = disabled
            .into_iter()
            .filter(|(a, b)| known.contains(a.as_str()) && known.contains(b.as_str()))
            .collect();
        let opts = ModelOptions {
            self_collision: true,
            allowed_pairs,
            ignore_pairs_colliding_at_neutral: true,
            ..ModelOptions::default()
        };
        let model = RobotCollisionModel::from_robot(&robot_model, &opts)?;
        Ok(MbmRobot {
            robot: robot_model,
            model,
        })
    }
}

/// VAMP's motion-check resolution for the UR5 and the Panda (32 states per radian).
pub const VAMP_RESOLUTION: f64 = 1.0 / 32.0;

/// Runner options.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MbmOptions {
    /// RRT-Connect range (rad).
    pub step: f64,
    /// Largest joint-space step between the sampled states of a motion (rad; default
    /// [`VAMP_RESOLUTION`]).
    pub resolution: f64,
    /// Time limit per problem.
    pub max_time: Duration,
    /// Iteration limit per problem.
    pub max_iterations: usize,
    /// Problems per scenario (`None`: all).
    pub max_problems: Option<usize>,
    /// Seed (problem `k` uses `seed + k`).
    pub seed: u64,
    /// Post-processing of every solved path.
    pub post: PostProcess,
    /// Runs per problem (same seed); the run with the median time is reported.
    pub repetitions: usize,
    /// RRT-Connect with VAMP's options ([`RrtConnectSettings::vamp`]: direct try, balanced
    /// trees, dynamic domain); `false`: plain RRT-Connect.
    pub vamp_options: bool,
    /// How motions are checked (default: returned paths certified).
    #[serde(default)]
    pub motion_check: MotionCheck,
    /// Keep each valid problem's outcome (path, time, clearance) for
    /// [`run_scenario_problems`].
    #[serde(default)]
    pub per_problem: bool,
}

impl Default for MbmOptions {
    fn default() -> Self {
        Self {
            step: 1.0,
            resolution: VAMP_RESOLUTION,
            max_time: Duration::from_secs(2),
            max_iterations: 200_000,
            max_problems: None,
            seed: 0,
            post: PostProcess::shortest(),
            repetitions: 1,
            vamp_options: true,
            motion_check: MotionCheck::default(),
            per_problem: false,
        }
    }
}

/// Per-scenario results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MbmReport {
    /// Robot.
    pub robot: String,
    /// Scenario.
    pub scenario: String,
    /// Problems run.
    pub problems: usize,
    /// Problems whose start and goal are collision-free under the sphere model.
    pub valid: usize,
    /// Valid problems solved.
    pub solved: usize,
    /// Median planning time over solved problems, post-processing included (s).
    pub median_time_s: f64,
    /// Mean planning time (s).
    pub mean_time_s: f64,
    /// 95th-percentile planning time (s).
    pub p95_time_s: f64,
    /// Median search time (planning time minus post-processing) (s).
    pub median_search_time_s: f64,
    /// Median post-processing time (s), part of the planning time.
    pub median_post_time_s: f64,
    /// Mean joint-space path length before post-processing (rad).
    pub mean_length_raw: f64,
    /// Mean length after pruning and shortcutting, before smoothing (rad).
    pub mean_length_pruned: f64,
    /// Mean joint-space path length after smoothing (rad).
    pub mean_length_smoothed: f64,
    /// Solved problems whose smoothed path is longer than the pruned one (by more than 1e-9).
    pub lengthened: usize,
}

/// The outcome of one problem of a scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MbmProblemResult {
    /// The problem's `id` in the file.
    pub id: u32,
    /// Whether its start and goal are collision-free under the robot model (invalid problems
    /// are skipped).
    pub valid: bool,
    /// Whether a path was found (and, with a certified motion check, certified).
    pub solved: bool,
    /// Planning time, post-processing included (s); the median run's.
    pub time_s: f64,
    /// Joint-space length of the returned path (rad; inf when not solved).
    pub length: f64,
    /// The returned path, in the file's joint order (empty when not solved).
    pub path: Vec<Vec<f64>>,
    /// The smallest robot–obstacle distance along the path, sampled every
    /// [`CLEARANCE_SAMPLING`] rad (m; self-distance not included; inf without obstacles or
    /// path): how far the certified path stays from touching.
    pub clearance_m: f64,
}

/// The joint-space spacing (rad) at which [`MbmProblemResult::clearance_m`] samples a path.
pub const CLEARANCE_SAMPLING: f64 = 0.005;

/// The smallest distance from the robot to the obstacles along `path`, sampled every
/// [`CLEARANCE_SAMPLING`] rad.
fn path_clearance<const N: usize>(space: &ArmSpace<N>, path: &[[f64; N]]) -> f64 {
    let mut least = f64::INFINITY;
    for pair in path.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let steps = (crate::space::distance(a, b) / CLEARANCE_SAMPLING)
            .ceil()
            .max(1.0) as usize;
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            let q: [f64; N] = std::array::from_fn(|i| a[i] + t * (b[i] - a[i]));
            least = least.min(space.distance(&q));
        }
    }
    least
}

fn run_n<const N: usize>(
    robot: &MbmRobot,
    sc: &MbmScenario,
    options: &MbmOptions,
) -> Result<(MbmReport, Vec<MbmProblemResult>)> {
    let order: Vec<usize> = sc
        .joint_names
        .iter()
        .map(|n| robot.robot.joint_index(n))
        .collect::<rotcal_core::Result<_>>()?;
    let to_q = |v: &[f64]| -> Result<[f64; N]> {
        if v.len() != N {
            return Err(PlanError::WrongLength {
                what: "MotionBenchMaker configuration",
                expected: N,
                got: v.len(),
            });
        }
        let mut q = [0.0; N];
        for (k, &j) in order.iter().enumerate() {
            q[j] = v[k];
        }
        Ok(q)
    };
    let planner = RrtConnect {
        settings: if options.vamp_options {
            RrtConnectSettings::vamp(options.step, options.post)
        } else {
            RrtConnectSettings {
                post: options.post,
                ..RrtConnectSettings::new(options.step)
            }
        },
    };
    let limits = Limits::new(options.max_iterations, options.max_time);
    let n = options
        .max_problems
        .unwrap_or(sc.problems.len())
        .min(sc.problems.len());
    let mut valid = 0;
    let mut results = Vec::with_capacity(n);
    let (mut times, mut search, mut post) = (Vec::new(), Vec::new(), Vec::new());
    let (mut raw, mut pruned, mut smooth) = (Vec::new(), Vec::new(), Vec::new());
    for (k, p) in sc.problems.iter().take(n).enumerate() {
        let world = CollisionWorld::new(&p.obstacles()?)?;
        let mut space = ArmSpace::<N>::new(
            robot.robot.clone(),
            robot.model.clone(),
            world,
            options.resolution,
        )?;
        space.set_motion_check(options.motion_check);
        let problem = Problem {
            start: to_q(&p.start)?,
            goal: to_q(&p.goal)?,
        };
        if !space.is_valid(&problem.start) || !space.is_valid(&problem.goal) {
            results.push(MbmProblemResult {
                id: p.id,
                valid: false,
                solved: false,
                time_s: 0.0,
                length: f64::INFINITY,
                path: Vec::new(),
                clearance_m: f64::INFINITY,
            });
            continue;
        }
        valid += 1;
        // The same seed each repetition (the search is deterministic); keep the run with the
        // median time.
        let mut runs = (0..options.repetitions.max(1))
            .map(|_| planner.solve(&space, &problem, &limits, options.seed + k as u64))
            .collect::<Result<Vec<_>>>()?;
        runs.sort_by_key(|r| r.time);
        let r = runs.swap_remove(runs.len() / 2);
        if options.per_problem {
            results.push(MbmProblemResult {
                id: p.id,
                valid: true,
                solved: r.solved,
                time_s: r.time.as_secs_f64(),
                length: r.cost,
                path: r
                    .path
                    .iter()
                    .map(|q| order.iter().map(|&j| q[j]).collect())
                    .collect(),
                clearance_m: if r.solved {
                    path_clearance(&space, &r.path)
                } else {
                    f64::INFINITY
                },
            });
        }
        if r.solved {
            times.push(r.time.as_secs_f64());
            search.push((r.time - r.post_time).as_secs_f64());
            post.push(r.post_time.as_secs_f64());
            raw.push(r.raw_cost);
            pruned.push(r.pruned_cost);
            smooth.push(r.cost);
        }
    }
    let mean = |v: &[f64]| {
        if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    };
    let report = MbmReport {
        robot: sc.robot.clone(),
        scenario: sc.scenario.clone(),
        problems: n,
        valid,
        solved: times.len(),
        median_time_s: median(&times),
        mean_time_s: mean(&times),
        p95_time_s: quantile(&times, 0.95),
        median_search_time_s: median(&search),
        median_post_time_s: median(&post),
        mean_length_raw: mean(&raw),
        mean_length_pruned: mean(&pruned),
        mean_length_smoothed: mean(&smooth),
        lengthened: pruned
            .iter()
            .zip(&smooth)
            .filter(|(p, s)| **s > **p + 1e-9)
            .count(),
    };
    Ok((report, results))
}

/// Run one scenario file for a loaded robot (1 to 9 joints).
pub fn run_scenario(robot: &MbmRobot, sc: &MbmScenario, options: &MbmOptions) -> Result<MbmReport> {
    run_scenario_problems(robot, sc, options).map(|(report, _)| report)
}

/// [`run_scenario`], with each problem's outcome when [`MbmOptions::per_problem`] is set (an
/// invalid problem's outcome is always kept).
pub fn run_scenario_problems(
    robot: &MbmRobot,
    sc: &MbmScenario,
    options: &MbmOptions,
) -> Result<(MbmReport, Vec<MbmProblemResult>)> {
    if sc.joint_names.len() != robot.robot.dof() {
        return Err(PlanError::WrongLength {
            what: "MotionBenchMaker joint names (the robot's joints)",
            expected: robot.robot.dof(),
            got: sc.joint_names.len(),
        });
    }
    match robot.robot.dof() {
        1 => run_n::<1>(robot, sc, options),
        2 => run_n::<2>(robot, sc, options),
        3 => run_n::<3>(robot, sc, options),
        4 => run_n::<4>(robot, sc, options),
        5 => run_n::<5>(robot, sc, options),
        6 => run_n::<6>(robot, sc, options),
        7 => run_n::<7>(robot, sc, options),
        8 => run_n::<8>(robot, sc, options),
        9 => run_n::<9>(robot, sc, options),
        d => Err(PlanError::InvalidSetting {
            name: "robot",
            message: format!("the MotionBenchMaker runner takes robots of 1 to 9 joints, got {d}"),
        }),
    }
}

/// The five scenarios of MotionBenchMaker.
pub const SCENARIOS: [&str; 5] = [
    "table_pick",
    "box",
    "bookshelf_small",
    "bookshelf_tall",
    "bookshelf_thin",
];

/// Run every scenario of `robot` (`"ur5"` or `"panda"`) found under `dir`
/// (`../shared/motionbenchmaker`).
pub fn run_motionbenchmaker(
    dir: &Path,
    robot: &str,
    options: &MbmOptions,
) -> Result<Vec<MbmReport>> {
    let r = load_robot(dir, robot)?;
    SCENARIOS
        .iter()
        .map(|s| {
            run_scenario(
                &r,
                &MbmScenario::from_file(dir.join(robot).join(format!("{s}.json")))?,
                options,
            )
        })
        .collect()
}

/// A markdown table of reports.
pub fn reports_to_markdown(reports: &[MbmReport]) -> String {
    let mut s = String::from(
        "| robot | scenario | valid/problems | solved | median (ms) | mean (ms) | p95 (ms) | post median (ms) | length raw (rad) | pruned (rad) | smoothed (rad) | lengthened |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in reports {
        s.push_str(&format!(
            "| {} | {} | {}/{} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {} |\n",
            r.robot,
            r.scenario,
            r.valid,
            r.problems,
            r.solved,
            r.median_time_s * 1e3,
            r.mean_time_s * 1e3,
            r.p95_time_s * 1e3,
            r.median_post_time_s * 1e3,
            r.mean_length_raw,
            r.mean_length_pruned,
            r.mean_length_smoothed,
            r.lengthened
        ));
    }
    s
}

/// VAMP's reference timing of one scenario (`vamp_reference_timing.json`, see the README of
/// `../shared/motionbenchmaker`): `rrtc` with its defaults, per problem the median of 5 runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VampReference {
    /// Robot.
    pub robot: String,
    /// Scenario.
    pub scenario: String,
    /// Problems valid under VAMP's sphere model.
    pub valid: usize,
    /// Valid problems solved.
    pub solved: usize,
    /// Median search time over solved problems (s).
    pub median_plan_s: f64,
    /// Mean search time (s).
    pub mean_plan_s: f64,
    /// 95th-percentile search time (s).
    pub p95_plan_s: f64,
    /// Median simplification time (s).
    pub median_simplify_s: f64,
    /// Median of search + simplification per problem (s).
    pub median_total_s: f64,
}

/// One problem of the reference file (invalid problems carry only `valid`).
#[derive(Deserialize)]
struct VampProblem {
    valid: bool,
    #[serde(default)]
    solved: bool,
    #[serde(default)]
    plan_us: f64,
    #[serde(default)]
    simp_us: f64,
}

#[derive(Deserialize)]
struct VampFile {
    robots:
        std::collections::BTreeMap<String, std::collections::BTreeMap<String, Vec<VampProblem>>>,
}

/// Per-scenario statistics of `vamp_reference_timing.json` for `robot`, in [`SCENARIOS`] order.
pub fn vamp_reference(path: impl AsRef<Path>, robot: &str) -> Result<Vec<VampReference>> {
    let path = path.as_ref();
    let err = |message: String| PlanError::File {
        source_name: path.display().to_string(),
        message,
    };
    let text = crate::error::read_text(path)?;
    let file: VampFile = serde_json::from_str(&text).map_err(|e| err(e.to_string()))?;
    let scenarios = file
        .robots
        .get(robot)
        .ok_or_else(|| err(format!("no robot '{robot}'")))?;
    SCENARIOS
        .iter()
        .map(|&sc| {
            let problems = scenarios
                .get(sc)
                .ok_or_else(|| err(format!("no scenario '{robot}/{sc}'")))?;
            let ok: Vec<&VampProblem> = problems.iter().filter(|p| p.valid && p.solved).collect();
            let us = |f: &dyn Fn(&VampProblem) -> f64| {
                ok.iter().map(|p| f(p) * 1e-6).collect::<Vec<_>>()
            };
            let plan = us(&|p| p.plan_us);
            Ok(VampReference {
                robot: robot.to_string(),
                scenario: sc.to_string(),
                valid: problems.iter().filter(|p| p.valid).count(),
                solved: ok.len(),
                median_plan_s: median(&plan),
                mean_plan_s: plan.iter().sum::<f64>() / plan.len().max(1) as f64,
                p95_plan_s: quantile(&plan, 0.95),
                median_simplify_s: median(&us(&|p| p.simp_us)),
                median_total_s: median(&us(&|p| p.plan_us + p.simp_us)),
            })
        })
        .collect()
}

/// A markdown table of our reports beside VAMP's reference, matched by robot and scenario.
pub fn comparison_to_markdown(ours: &[MbmReport], vamp: &[VampReference]) -> String {
    let mut s = String::from(
        "| robot | scenario | solved (ours / VAMP) | ours search median (ms) | VAMP plan median (ms) | ours total median (ms) | VAMP plan + simplify median (ms) | total ratio |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in ours {
        let Some(v) = vamp
            .iter()
            .find(|v| v.robot == r.robot && v.scenario == r.scenario)
        else {
            continue;
        };
        s.push_str(&format!(
            "| {} | {} | {}/{} / {}/{} | {:.3} | {:.3} | {:.3} | {:.3} | {:.0}x |\n",
            r.robot,
            r.scenario,
            r.solved,
            r.valid,
            v.solved,
            v.valid,
            r.median_search_time_s * 1e3,
            v.median_plan_s * 1e3,
            r.median_time_s * 1e3,
            v.median_total_s * 1e3,
            r.median_time_s / v.median_total_s
        ));
    }
    s
}
