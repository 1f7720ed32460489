//! Bindings of `rotcal_plan`: scenario files and point maps (2-D / 3-D), the RRT family and
//! the improved RRT, the Table 5 / 6 benchmark, the arm collision world with pose-to-pose
//! planning, and time-optimal time parameterization.
//!
//! The planners are generic over the state dimension; the bindings dispatch on the map's
//! dimension (2 or 3) and on the robot's number of joints (1 to 9). Obstacle dicts of point maps use the scenario-file format
//! and go through serde (`json.dumps` on the Python side, [`ObstacleSpec`] on the Rust side).

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedStr;
use pyo3::types::PyDict;
use rotcal_core::spec::{GeometrySpec, Named};
use rotcal_plan::bench_runner::{run_benchmark as bench, BenchOptions, BenchReport};
use rotcal_plan::collision::{
    load_scene, plan_batch, plan_between_poses as plan_poses, ArmModel, ArmPlan, ArmSpace,
    CollisionWorld, ModelOptions, MotionCheck, Obstacle, RobotCollisionModel,
};
use rotcal_plan::planner::{AnyPlanner, PlannerSpec};
use rotcal_plan::scenario::{ObstacleSpec, Scenario};
use rotcal_plan::timing::{
    time_optimal as topp, time_optimal_kinematic as topp_kinematic, JointPath, KinematicLimits,
    TimedTrajectory, TimingError, TimingOptions,
};
use rotcal_plan::{
    Bounds, ConfigurationSpace, ImprovedRrt, ImprovedRrtSettings, Limits, Map2, Map3, PlanResult,
    Planner, Problem, Pruning,
};

use crate::convert::{per_joint, pose, rows_to_py, shape_text, FloatArray};
use crate::robot::PyRobot;
use crate::spec::{from_py, to_py};
use crate::{plan_err, RotcalValueError};

/// Adds the planning bindings to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScenario>()?;
    m.add_class::<PyPointMap>()?;
    m.add_class::<PyPlanner>()?;
    m.add_class::<PyPlanResult>()?;
    m.add_class::<PyBenchReport>()?;
    m.add_class::<PyWorld>()?;
    m.add_class::<PyArmPlan>()?;
    m.add_class::<PyTrajectory>()?;
    m.add_function(wrap_pyfunction!(run_benchmark, m)?)?;
    m.add_function(wrap_pyfunction!(time_optimal, m)?)?;
    m.add_function(wrap_pyfunction!(time_optimal_kinematic, m)?)
}

fn timing_err(e: TimingError) -> PyErr {
    RotcalValueError::new_err(e.to_string())
}

/// A finite state of `N` coordinates.
fn state<const N: usize>(values: &[f64], what: &str) -> PyResult<[f64; N]> {
    let s: [f64; N] = values.try_into().map_err(|_| {
        RotcalValueError::new_err(format!("{what}: expected {N} values, got {}", values.len()))
    })?;
    match s.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(RotcalValueError::new_err(format!(
            "{what}: non-finite value at index {i}"
        ))),
        None => Ok(s),
    }
}

/// A `(N,)` array argument as a finite state.
fn vector_state<const N: usize>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; N]> {
    state(&FloatArray::vector(obj, what)?.values(), what)
}

/// A `(K, N)` array argument as finite states.
fn state_rows<const N: usize>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<[f64; N]>> {
    let a = FloatArray::rows(obj, what, N)?;
    let values = a.values();
    values
        .chunks_exact(N)
        .enumerate()
        .map(|(k, r)| state(r, &format!("{what} row {k}")))
        .collect()
}

/// Iteration and wall-clock limits; `max_time = None` means no time limit.
fn limits(max_iterations: usize, max_time: Option<f64>) -> PyResult<Limits> {
    let time = match max_time {
        None => Duration::MAX,
        Some(t) => Duration::try_from_secs_f64(t).map_err(|e| {
            RotcalValueError::new_err(format!("max_time must be >= 0 seconds, got {t} ({e})"))
        })?,
    };
    Ok(Limits::new(max_iterations, time))
}

// ---------------------------------------------------------------------------------------------
// Scenarios and point maps

/// A scenario file: bounds, obstacles, a start–goal query and the experiment settings.
#[pyclass(name = "Scenario", module = "rotcal.plan", frozen)]
pub struct PyScenario {
    inner: Scenario,
}

crate::pickling::pickle_inner!(PyScenario, "Scenario", Scenario);

#[pymethods]
impl PyScenario {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// Reads a scenario TOML file (the format of `data/scenarios/*.toml`).
    #[staticmethod]
    fn from_file(#[pyo3(from_py_with = crate::args::path)] path: PathBuf) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let inner = Scenario::from_file(path).map_err(plan_err)?;
            Ok(Self { inner })
        })
    }

    /// Parses scenario TOML text; `source_name` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, source_name=None))]
    #[pyo3(text_signature = "(text, source_name='<string>')")]
    fn from_toml(
        #[pyo3(from_py_with = crate::args::text)] text: pyo3::pybacked::PyBackedStr,
        #[pyo3(from_py_with = crate::args::opt_text)] source_name: Option<PyBackedStr>,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let source_name: &str = source_name.as_deref().unwrap_or("<string>");
            let text: &str = &text;
            let inner = Scenario::from_toml_str(text, source_name).map_err(plan_err)?;
            Ok(Self { inner })
        })
    }

    /// Short name.
    #[getter]
    fn name(&self) -> PyResult<&str> {
        crate::guard::guarded(|| Ok(self.inner.name.as_str()))
    }

    /// Free-text description.
    #[getter]
    fn description(&self) -> PyResult<&str> {
        crate::guard::guarded(|| Ok(self.inner.description.as_str()))
    }

    /// The map's dimension (2 or 3 for the shipped files).
    #[getter]
    fn dimension(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.dimension()))
    }

    /// Lower bounds, shape (d,).
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.inner.lower)))
    }

    /// Upper bounds, shape (d,).
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.inner.upper)))
    }

    /// Start state, shape (d,).
    #[getter]
    fn start<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.inner.start)))
    }

    /// Goal state, shape (d,).
    #[getter]
    fn goal<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.inner.goal)))
    }

    /// The experiment settings: a dict with `step`, `max_iterations`, `distance_gain`,
    /// `environment_gain` and `trials`.
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::guard::guarded(|| to_py(py, &self.inner.settings))
    }

    /// The obstacles as dicts in the file's format (`kind` plus its parameters).
    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::guard::guarded(|| to_py(py, &self.inner.obstacles))
    }

    /// The scenario's point map.
    fn map(&self) -> PyResult<PyPointMap> {
        crate::guard::guarded(|| {
            let inner = match self.inner.dimension() {
                2 => MapN::Two(self.inner.map2().map_err(plan_err)?.0),
                3 => MapN::Three(self.inner.map3().map_err(plan_err)?.0),
                d => return Err(dimension_err(d)),
            };
            Ok(PyPointMap { inner })
        })
    }

    /// `Scenario(name=..., dimension=..., obstacles=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "Scenario(name='{}', dimension={}, obstacles={})",
                self.inner.name,
                self.inner.dimension(),
                self.inner.obstacles.len()
            ))
        })
    }
}

fn dimension_err(d: usize) -> PyErr {
    RotcalValueError::new_err(format!("point maps are 2-D or 3-D, got dimension {d}"))
}

/// A point map of either dimension.
enum MapN {
    Two(Map2),
    Three(Map3),
}

/// Runs `$body` with `$m` the map and `$n` its dimension as a constant.
macro_rules! on_map {
    ($map:expr, |$m:ident, $n:ident| $body:expr) => {
        match $map {
            MapN::Two($m) => {
                #[allow(dead_code)]
                const $n: usize = 2;
                $body
            }
            MapN::Three($m) => {
                #[allow(dead_code)]
                const $n: usize = 3;
                $body
            }
        }
    };
}

/// Calls `$mac!` with its arguments followed by `; [Variant count] ...`, one pair per joint
/// count a `World` supports (the planners take their state size as a constant).
macro_rules! with_arm_counts {
    ($mac:ident!($($args:tt)*)) => {
        $mac! {
            $($args)* ; [One 1] [Two 2] [Three 3] [Four 4] [Five 5] [Six 6] [Seven 7]
            [Eight 8] [Nine 9]
        }
    };
}

/// The joint counts a `World` supports: 1 to this.
const MAX_WORLD_JOINTS: usize = 9;

/// Defines [`ArmN`] over the joint counts of [`with_arm_counts`].
macro_rules! define_arm_n {
    (; $([$v:ident $k:literal])+) => {
        /// The shared arm model of any supported joint count.
        enum ArmN {
            $(
                #[doc = concat!("A ", stringify!($k), "-joint arm.")]
                $v(Arc<ArmModel<$k>>),
            )+
        }

        impl ArmN {
            /// The shared model of `robot`, of its own joint count.
            fn new(
                robot: rotcal_core::Robot,
                model: RobotCollisionModel,
                world: CollisionWorld,
                resolution: f64,
            ) -> PyResult<Self> {
                Ok(match robot.dof() {
                    $($k => ArmN::$v(Arc::new(
                        ArmModel::new(robot, model, world, resolution).map_err(plan_err)?,
                    )),)+
                    d => {
                        return Err(RotcalValueError::new_err(format!(
                            "World supports robots with 1 to {MAX_WORLD_JOINTS} joints, got {d}"
                        )))
                    }
                })
            }
        }
    };
}
with_arm_counts!(define_arm_n!());

/// Runs `$body` with `$m` the shared arm model and `$n` its joint count as a constant.
macro_rules! on_model {
    ($arm:expr, |$m:ident, $n:ident| $body:expr) => {
        with_arm_counts!(on_model_arms!($arm, $m, $n, $body))
    };
}

/// The match of [`on_model`], one arm per joint count.
macro_rules! on_model_arms {
    ($arm:expr, $m:ident, $n:ident, $body:expr ; $([$v:ident $k:literal])+) => {
        match $arm {
            $(ArmN::$v($m) => {
                #[allow(dead_code)]
                const $n: usize = $k;
                $body
            })+
        }
    };
}

/// Runs `$body` with `$s` a fresh arm space (the shared model plus this call's scratch) and
/// `$n` its joint count as a constant.
macro_rules! on_arm {
    ($arm:expr, $check:expr, |$s:ident, $n:ident| $body:expr) => {
        on_model!($arm, |model, $n| {
            let mut space = ArmSpace::from_model(model.clone());
            space.set_motion_check($check);
            let $s = &space;
            $body
        })
    };
}

/// A 2-D or 3-D point map: a bounded box with exact obstacles (circles and convex polygons in
/// 2-D, spheres and vertical prisms in 3-D), the configuration space of the paper's §4.1.
#[pyclass(name = "PointMap", module = "rotcal.plan", frozen)]
pub struct PyPointMap {
    inner: MapN,
}

fn map_from<const N: usize, O>(
    lower: &[f64],
    upper: &[f64],
    specs: &[ObstacleSpec],
    convert: fn(&ObstacleSpec) -> rotcal_plan::Result<O>,
) -> PyResult<rotcal_plan::map::WorkspaceMap<N, O>>
where
    O: rotcal_plan::obstacles::Shape<N>,
{
    let bounds = Bounds::new(state(lower, "lower")?, state(upper, "upper")?).map_err(plan_err)?;
    let obstacles = specs
        .iter()
        .map(convert)
        .collect::<rotcal_plan::Result<_>>()
        .map_err(|e| RotcalValueError::new_err(format!("obstacles: {e}")))?;
    rotcal_plan::map::WorkspaceMap::new(bounds, obstacles).map_err(plan_err)
}

#[pymethods]
impl PyPointMap {
    /// A map from its bounds (d,) and obstacle dicts in the scenario-file format, e.g.
    /// `{"kind": "circle", "center": [x, y], "radius": r}`; the dimension d (2 or 3) is the
    /// length of `lower`.
    #[new]
    #[pyo3(signature = (lower, upper, obstacles=None))]
    fn new(
        lower: &Bound<'_, PyAny>,
        upper: &Bound<'_, PyAny>,
        obstacles: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let lower = FloatArray::vector(lower, "lower")?.values().into_owned();
            let upper = FloatArray::vector(upper, "upper")?.values().into_owned();
            let specs: Vec<ObstacleSpec> = match obstacles {
                Some(o) => from_py(o, "obstacles")?,
                None => Vec::new(),
            };
            let inner = match lower.len() {
                2 => MapN::Two(map_from(&lower, &upper, &specs, ObstacleSpec::to_2d)?),
                3 => MapN::Three(map_from(&lower, &upper, &specs, ObstacleSpec::to_3d)?),
                d => return Err(dimension_err(d)),
            };
            Ok(Self { inner })
        })
    }

    /// The dimension d (2 or 3).
    #[getter]
    fn dimension(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(on_map!(&self.inner, |_m, N| N)))
    }

    /// Lower bounds, shape (d,).
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| {
            Ok(on_map!(&self.inner, |m, N| PyArray1::from_slice(
                py,
                &ConfigurationSpace::<N>::bounds(m).lower
            )))
        })
    }

    /// Upper bounds, shape (d,).
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| {
            Ok(on_map!(&self.inner, |m, N| PyArray1::from_slice(
                py,
                &ConfigurationSpace::<N>::bounds(m).upper
            )))
        })
    }

    /// Number of obstacles.
    fn __len__(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(on_map!(&self.inner, |m, _N| m.obstacles().len())))
    }

    /// Whether the point `p` (d,) is outside every obstacle (bounds are not checked).
    fn is_valid(&self, p: &Bound<'_, PyAny>) -> PyResult<bool> {
        crate::guard::guarded(|| {
            on_map!(&self.inner, |m, N| Ok(
                m.is_valid(&vector_state::<N>(p, "point")?)
            ))
        })
    }

    /// Validity of many points (N, d): a bool array (N,). Runs without the GIL.
    fn is_valid_batch<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        crate::guard::guarded(|| {
            let valid = on_map!(&self.inner, |m, N| {
                let ps = state_rows::<N>(points, "points")?;
                py.detach(|| ps.iter().map(|p| m.is_valid(p)).collect::<Vec<bool>>())
            });
            Ok(PyArray1::from_vec(py, valid))
        })
    }

    /// Whether the straight segment from `a` to `b` (both (d,)) misses every obstacle (exact).
    fn motion_valid(&self, a: &Bound<'_, PyAny>, b: &Bound<'_, PyAny>) -> PyResult<bool> {
        crate::guard::guarded(|| {
            on_map!(&self.inner, |m, N| Ok(m.motion_valid(
                &vector_state::<N>(a, "segment start")?,
                &vector_state::<N>(b, "segment end")?
            )))
        })
    }

    /// Validity of every segment of a polyline (K, d): a bool array (K - 1,).
    fn segments_valid<'py>(
        &self,
        py: Python<'py>,
        path: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        crate::guard::guarded(|| {
            let valid = on_map!(&self.inner, |m, N| {
                let ps = state_rows::<N>(path, "path")?;
                py.detach(|| {
                    ps.windows(2)
                        .map(|w| m.motion_valid(&w[0], &w[1]))
                        .collect::<Vec<bool>>()
                })
            });
            Ok(PyArray1::from_vec(py, valid))
        })
    }

    /// Exact signed distance from `p` (d,) to the nearest obstacle (negative inside, inf
    /// without obstacles).
    fn clearance(&self, p: &Bound<'_, PyAny>) -> PyResult<f64> {
        crate::guard::guarded(|| {
            on_map!(&self.inner, |m, N| Ok(m.signed_clearance(&vector_state::<
                N,
            >(
                p, "point"
            )?)))
        })
    }

    /// `PointMap(dimension=..., obstacles=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "PointMap(dimension={}, obstacles={})",
                self.dimension()?,
                self.__len__()?
            ))
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Planners and results

/// A planner with its settings: `"rrt"`, `"rrt_star"`, `"rrt_connect"` or `"improved_rrt"`.
#[pyclass(name = "Planner", module = "rotcal.plan", frozen)]
pub struct PyPlanner {
    spec: PlannerSpec,
    choice: AnyPlanner,
}

impl PyPlanner {
    fn from_spec(spec: PlannerSpec) -> PyResult<Self> {
        let choice = spec.build().map_err(plan_err)?;
        Ok(Self { spec, choice })
    }
}

#[pymethods]
impl PyPlanner {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// A planner by name with extension step `step` (state units). Every other setting
    /// defaults to the Rust default of that planner: RRT, RRT* and RRT-Connect return the raw
    /// tree path (goal bias 0.05), the improved RRT uses the paper's configuration (goal bias
    /// 0.2, virtual goal, adaptive step with safety radius = step and growth 1, near selection
    /// over 8 candidates with gains 1 and 3, two-way pruning and B-spline smoothing).
    /// `shortcuts` and `corner_cut` (a corner-cutting spline) set the post-processing;
    /// `vamp_options` gives RRT-Connect VAMP's options. Settings that the chosen planner does
    /// not have raise RotcalError.
    #[new]
    #[pyo3(signature = (name, step, *, goal_bias=None, pruning=None, smoothing=None,
                        shortcuts=None, corner_cut=None, vamp_options=None, rewire_factor=None,
                        stop_at_first_solution=None, virtual_goal=None,
                        adaptive_step=None, safety_radius=None, growth=None, near_selection=None,
                        distance_gain=None, environment_gain=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        #[pyo3(from_py_with = crate::args::text)] name: pyo3::pybacked::PyBackedStr,
        #[pyo3(from_py_with = crate::args::real)] step: f64,
        #[pyo3(from_py_with = crate::args::opt_real)] goal_bias: Option<f64>,
        #[pyo3(from_py_with = crate::args::opt_text)] pruning: Option<pyo3::pybacked::PyBackedStr>,
        #[pyo3(from_py_with = crate::args::opt_flag)] smoothing: Option<bool>,
        #[pyo3(from_py_with = crate::args::opt_int::<usize>)] shortcuts: Option<usize>,
        #[pyo3(from_py_with = crate::args::opt_real)] corner_cut: Option<f64>,
        #[pyo3(from_py_with = crate::args::opt_flag)] vamp_options: Option<bool>,
        #[pyo3(from_py_with = crate::args::opt_real)] rewire_factor: Option<f64>,
        #[pyo3(from_py_with = crate::args::opt_flag)] stop_at_first_solution: Option<bool>,
        #[pyo3(from_py_with = crate::args::opt_flag)] virtual_goal: Option<bool>,
        #[pyo3(from_py_with = crate::args::opt_flag)] adaptive_step: Option<bool>,
        #[pyo3(from_py_with = crate::args::opt_real)] safety_radius: Option<f64>,
        #[pyo3(from_py_with = crate::args::opt_real)] growth: Option<f64>,
        #[pyo3(from_py_with = crate::args::opt_flag)] near_selection: Option<bool>,
        #[pyo3(from_py_with = crate::args::opt_real)] distance_gain: Option<f64>,
        #[pyo3(from_py_with = crate::args::opt_real)] environment_gain: Option<f64>,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let name: &str = &name;
            let pruning: Option<&str> = pruning.as_deref();
            let spec = PlannerSpec {
                planner: name.parse().map_err(plan_err)?,
                step,
                goal_bias,
                pruning: pruning
                    .map(str::parse::<Pruning>)
                    .transpose()
                    .map_err(plan_err)?,
                smoothing,
                shortcuts,
                corner_cut,
                vamp_options,
                rewire_factor,
                stop_at_first_solution,
                virtual_goal,
                adaptive_step,
                safety_radius,
                growth,
                near_selection,
                distance_gain,
                environment_gain,
            };
            Self::from_spec(spec)
        })
    }

    /// A planner from its spec dict, the schema of planner files:
    /// `{"planner": "rrt_star", "step": 0.5, "rewire_factor": 2.0}` (keys as the constructor's
    /// arguments, `planner` for the name).
    #[staticmethod]
    #[pyo3(name = "from_spec")]
    fn from_spec_dict(spec: &Bound<'_, PyAny>) -> PyResult<Self> {
        crate::guard::guarded(|| Self::from_spec(from_py(spec, "planner spec")?))
    }

    /// The planner's spec as a dict (the settings given; the rest take their defaults).
    #[getter]
    fn spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::guard::guarded(|| to_py(py, &self.spec))
    }

    /// The planner's display name ("RRT", "RRT*", "RRT-Connect", "Improved RRT" ...).
    #[getter]
    fn name(&self) -> PyResult<&'static str> {
        crate::guard::guarded(|| Ok(Planner::<2>::name(&self.choice)))
    }

    /// Plans from `start` to `goal` in `space` (a `PointMap`, states (d,), or a `World`, joint
    /// vectors (n,)) with the given seed, iteration limit and time limit in seconds (None: no
    /// time limit). An unsolved query returns `solved = False`; a start or goal that is
    /// out of bounds or in collision raises RotcalError. Runs without the GIL.
    #[pyo3(signature = (space, start, goal, *, seed=0, max_iterations=1000, max_time=None))]
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &self,
        py: Python<'_>,
        space: &Bound<'_, PyAny>,
        start: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = crate::args::int)] seed: u64,
        #[pyo3(from_py_with = crate::args::int)] max_iterations: usize,
        #[pyo3(from_py_with = crate::args::opt_real)] max_time: Option<f64>,
    ) -> PyResult<PyPlanResult> {
        crate::guard::guarded(|| {
            let limits = limits(max_iterations, max_time)?;
            let choice = &self.choice;
            if let Ok(map) = space.cast::<PyPointMap>() {
                return on_map!(&map.get().inner, |m, N| {
                    let problem = Problem {
                        start: vector_state::<N>(start, "start")?,
                        goal: vector_state::<N>(goal, "goal")?,
                    };
                    let r = py
                        .detach(|| Planner::<N>::solve(choice, m, &problem, &limits, seed))
                        .map_err(plan_err)?;
                    Ok(PyPlanResult::new(&r))
                });
            }
            if let Ok(world) = space.cast::<PyWorld>() {
                let start = FloatArray::vector(start, "start")?.values().into_owned();
                let goal = FloatArray::vector(goal, "goal")?.values().into_owned();
                let world = world.get();
                return py.detach(|| {
                    on_arm!(&world.space, world.motion_check, |s, N| {
                        let problem = Problem {
                            start: state::<N>(&start, "start")?,
                            goal: state::<N>(&goal, "goal")?,
                        };
                        Planner::<N>::solve(choice, s, &problem, &limits, seed)
                            .map(|r| PyPlanResult::new(&r))
                            .map_err(plan_err)
                    })
                });
            }
            Err(RotcalValueError::new_err(format!(
                "space must be a PointMap or a World, got {}",
                space.get_type().name()?
            )))
        })
    }

    /// `Planner(name=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| Ok(format!("Planner(name='{}')", self.name()?)))
    }
}

/// The outcome of one planning query.
#[pyclass(name = "PlanResult", module = "rotcal.plan", frozen)]
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct PyPlanResult {
    solved: bool,
    path: Vec<f64>,
    dim: usize,
    cost: f64,
    raw_cost: f64,
    raw_path_states: usize,
    tree_nodes: usize,
    iterations: usize,
    collision_checks: u64,
    time: f64,
}

impl PyPlanResult {
    fn new<const N: usize>(r: &PlanResult<N>) -> Self {
        Self {
            solved: r.solved,
            path: r.path.concat(),
            dim: N,
            cost: r.cost,
            raw_cost: r.raw_cost,
            raw_path_states: r.raw_path_states,
            tree_nodes: r.tree_nodes,
            iterations: r.iterations,
            collision_checks: r.collision_checks,
            time: r.time.as_secs_f64(),
        }
    }
}

#[pymethods]
impl PyPlanResult {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// Whether a path was found.
    #[getter]
    fn solved(&self) -> PyResult<bool> {
        crate::guard::guarded(|| Ok(self.solved))
    }

    /// The post-processed path (K, d) from start to goal ((0, d) when not solved).
    #[getter]
    fn path<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| Ok(rows_to_py(py, self.path.clone(), self.dim)))
    }

    /// Euclidean length of `path` (inf when not solved).
    #[getter]
    fn cost(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.cost))
    }

    /// Length of the raw tree path before post-processing (inf when not solved).
    #[getter]
    fn raw_cost(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.raw_cost))
    }

    /// Number of raw-path states before post-processing (0 when not solved).
    #[getter]
    fn raw_path_states(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.raw_path_states))
    }

    /// Nodes in the tree(s), roots included.
    #[getter]
    fn tree_nodes(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.tree_nodes))
    }

    /// Iterations performed.
    #[getter]
    fn iterations(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.iterations))
    }

    /// Collision queries made (state, motion and clearance checks, post-processing included).
    #[getter]
    fn collision_checks(&self) -> PyResult<u64> {
        crate::guard::guarded(|| Ok(self.collision_checks))
    }

    /// Wall-clock time of the call (s), post-processing included.
    #[getter]
    fn time(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.time))
    }

    /// `PlanResult(solved=..., cost=..., states=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "PlanResult(solved={}, cost={:.6}, states={}, tree_nodes={}, time={:.3e})",
                if self.solved { "True" } else { "False" },
                self.cost,
                self.path.len() / self.dim.max(1),
                self.tree_nodes,
                self.time
            ))
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Benchmark

/// The Table 5 / Table 6 benchmark report of one scenario.
#[pyclass(name = "BenchReport", module = "rotcal.plan", frozen)]
pub struct PyBenchReport {
    inner: BenchReport,
}

crate::pickling::pickle_inner!(PyBenchReport, "BenchReport", BenchReport);

#[pymethods]
impl PyBenchReport {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// Scenario name.
    #[getter]
    fn scenario(&self) -> PyResult<&str> {
        crate::guard::guarded(|| Ok(self.inner.scenario.as_str()))
    }

    /// Map dimension.
    #[getter]
    fn dimension(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.dimension))
    }

    /// Straight-line start–goal distance (a lower bound on every path cost).
    #[getter]
    fn straight_line(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.inner.straight_line))
    }

    /// Iteration limit per trial.
    #[getter]
    fn max_iterations(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.max_iterations))
    }

    /// One dict per planner: `planner`, `trials`, `solved`, `mean_cost`, `mean_raw_cost`,
    /// `mean_time_s`, `median_time_s`, `mean_nodes`, `mean_collision_checks` and `paper`
    /// (the paper's `{cost, time_s, nodes}` or None); means over no solved trial are None.
    #[getter]
    fn rows<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::guard::guarded(|| to_py(py, &self.inner.rows))
    }

    /// The whole report as a dict (`scenario`, `dimension`, `straight_line`,
    /// `max_iterations`, `rows`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::guard::guarded(|| to_py(py, &self.inner))
    }

    /// CSV with a header line, one line per row.
    fn to_csv(&self) -> PyResult<String> {
        crate::guard::guarded(|| Ok(self.inner.to_csv()))
    }

    /// A markdown table with the paper's numbers beside ours.
    fn to_markdown(&self) -> PyResult<String> {
        crate::guard::guarded(|| Ok(self.inner.to_markdown()))
    }

    /// `BenchReport(scenario=..., rows=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "BenchReport(scenario='{}', rows={})",
                self.inner.scenario,
                self.inner.rows.len()
            ))
        })
    }
}

/// The paper's planning benchmark (§4.1) on a scenario (a `Scenario` or a path to a scenario
/// file): RRT, RRT*, RRT-Connect, the improved RRT and (with `ablations`) one row per
/// improvement switched off, `trials` runs each (default: the scenario's) with seeds `seed,
/// seed + 1, ...` and `max_time` seconds per trial. Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (scenario, *, trials=None, seed=0, max_time=10.0, ablations=true))]
fn run_benchmark(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    #[pyo3(from_py_with = crate::args::opt_int)] trials: Option<usize>,
    #[pyo3(from_py_with = crate::args::int)] seed: u64,
    #[pyo3(from_py_with = crate::args::real)] max_time: f64,
    #[pyo3(from_py_with = crate::args::flag)] ablations: bool,
) -> PyResult<PyBenchReport> {
    crate::guard::guarded(|| {
        let owned;
        let sc = match scenario.cast::<PyScenario>() {
            Ok(s) => &s.get().inner,
            Err(_) => {
                let path: PathBuf = scenario.extract().map_err(|_| {
                    RotcalValueError::new_err(
                        "scenario must be a Scenario or a path to a scenario file",
                    )
                })?;
                owned = Scenario::from_file(path).map_err(plan_err)?;
                &owned
            }
        };
        let options = BenchOptions {
            trials,
            seed,
            max_time: limits(0, Some(max_time))?.max_time,
            ablations,
        };
        let inner = py.detach(|| bench(sc, &options)).map_err(plan_err)?;
        Ok(PyBenchReport { inner })
    })
}

// ---------------------------------------------------------------------------------------------
// Arm collision world

/// Obstacles as dicts of the scene-file schema.
fn specs<'py>(py: Python<'py>, obstacles: &[Obstacle]) -> PyResult<Bound<'py, PyAny>> {
    let specs: Vec<GeometrySpec> = obstacles.iter().cloned().map(GeometrySpec).collect();
    to_py(py, &specs)
}

/// Obstacles from a list of dicts or a scene-file path.
fn obstacles(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<Obstacle>> {
    let Some(obj) = obj else {
        return Ok(Vec::new());
    };
    if let Ok(path) = obj.extract::<PathBuf>() {
        return load_scene(path).map_err(plan_err);
    }
    let items = obj.try_iter().map_err(|_| {
        RotcalValueError::new_err("obstacles must be a list of dicts or a path to a scene file")
    })?;
    items
        .enumerate()
        .map(|(i, item)| obstacle(i, &item?))
        .collect()
}

/// One obstacle dict in the schema of `rotcal_core::spec::geometry`; its `pose`, when given,
/// is a `(4, 4)` array read like every pose argument.
fn obstacle(i: usize, item: &Bound<'_, PyAny>) -> PyResult<Obstacle> {
    let dict = item.cast::<PyDict>().map_err(|_| {
        RotcalValueError::new_err(format!("obstacle {i}: expected a dict, got {item:?}"))
    })?;
    let dict = dict.copy()?;
    if let Some(p) = dict.get_item("pose")? {
        let m = pose(&p, &format!("obstacle {i} pose"))?.to_homogeneous();
        let rows: [[f64; 4]; 4] = std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]));
        dict.set_item("pose", rows)?;
    }
    from_py::<GeometrySpec>(dict.as_any(), &format!("obstacle {i}")).map(|g| g.0)
}

/// A world's constructor arguments: `(robot, obstacle specs)` and the keyword options.
type WorldArgs<'py> = ((Py<PyRobot>, Bound<'py, PyAny>), Bound<'py, PyDict>);

/// The collision world of an arm: scene obstacles, the robot's collision model and its joint
/// space. Queries take joint vectors (n,) or batches (N, n).
///
/// The world is immutable and shared: every call works on its own scratch, so threads can
/// plan and query one world at the same time, without a lock (heavy calls release the GIL).
#[pyclass(name = "World", module = "rotcal.plan", frozen)]
pub struct PyWorld {
    space: ArmN,
    /// The constructor's arguments, for pickling.
    robot: Py<PyRobot>,
    capsule_radius: Option<f64>,
    options: ModelOptions,
    dof: usize,
    obstacles: usize,
    bodies: usize,
    self_pairs: usize,
    resolution: f64,
    motion_check: MotionCheck,
}

impl PyWorld {
    /// A joint vector argument, converted while holding the GIL.
    fn joints(&self, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
        let q = FloatArray::vector(obj, what)?.values().into_owned();
        if q.len() != self.dof {
            return Err(RotcalValueError::new_err(format!(
                "{what}: expected {} values, got {}",
                self.dof,
                q.len()
            )));
        }
        Ok(q)
    }
}

#[pymethods]
impl PyWorld {
    /// A world for `robot` (1 to 9 joints, finite position limits) among `obstacles`: a list
    /// of dicts `{"shape": "box", "size": (3,)}`, `{"shape": "sphere", "radius": r}`,
    /// `{"shape": "capsule" | "cylinder", "radius": r, "length": l}` (along local z),
    /// `{"shape": "hexagonal_prism", "circumradius": r, "height": h}`,
    /// `{"shape": "convex_hull", "points": (N, 3)}` or `{"shape": "stl", "path": ..., "scale":
    /// (3,)}`, each with an optional `"pose"` (4, 4) in the world; or the path of a scene TOML
    /// file (`data/scenes/`).
    ///
    /// The robot's collision model is its links' collision geometry, or with `capsule_radius`
    /// one capsule per chain link. `padding` (m) inflates every link, `link_padding` maps link
    /// names to their own padding; `self_collision` also checks non-adjacent link pairs except
    /// `allowed_pairs` (and, with `ignore_pairs_colliding_at_neutral`, the pairs already in
    /// contact at the neutral configuration). Motions are sampled every `resolution` rad;
    /// `motion_check` says what is proven: "certified_path" (default: every returned path is
    /// certified collision-free, re-planned or reported unsolved when it cannot be, and
    /// `motion_valid` is certified), "certified" (every motion a planner accepts is certified)
    /// or "discrete" (samples only, the earlier behaviour).
    #[new]
    #[pyo3(signature = (robot, obstacles=None, *, capsule_radius=None, padding=0.0,
                        link_padding=None, self_collision=false, allowed_pairs=None,
                        ignore_pairs_colliding_at_neutral=false, resolution=0.02,
                        motion_check=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        #[pyo3(from_py_with = crate::args::typed)] robot: Bound<'_, PyRobot>,
        obstacles: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = crate::args::opt_real)] capsule_radius: Option<f64>,
        #[pyo3(from_py_with = crate::args::real)] padding: f64,
        #[pyo3(from_py_with = crate::args::typed)] link_padding: Option<HashMap<String, f64>>,
        #[pyo3(from_py_with = crate::args::flag)] self_collision: bool,
        #[pyo3(from_py_with = crate::args::typed)] allowed_pairs: Option<Vec<(String, String)>>,
        #[pyo3(from_py_with = crate::args::flag)] ignore_pairs_colliding_at_neutral: bool,
        #[pyo3(from_py_with = crate::args::real)] resolution: f64,
        #[pyo3(from_py_with = crate::args::opt_text)] motion_check: Option<
            pyo3::pybacked::PyBackedStr,
        >,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let motion_check = match motion_check {
                Some(name) => crate::args::named(&name)?,
                None => MotionCheck::default(),
            };
            let scene = self::obstacles(obstacles)?;
            let robot_object = robot.clone().unbind();
            let robot = robot.get().inner.clone();
            let options = ModelOptions {
                padding,
                link_padding: link_padding.unwrap_or_default(),
                self_collision,
                allowed_pairs: allowed_pairs.unwrap_or_default(),
                ignore_pairs_colliding_at_neutral,
            };
            let model = match capsule_radius {
                Some(r) => RobotCollisionModel::capsules(&robot, r, &options),
                None => RobotCollisionModel::from_robot(&robot, &options),
            }
            .map_err(plan_err)?;
            let (bodies, self_pairs) = (model.len(), model.self_pair_count());
            let world = CollisionWorld::new(&scene).map_err(plan_err)?;
            let dof = robot.dof();
            let space = ArmN::new(robot, model, world, resolution)?;
            Ok(Self {
                space,
                robot: robot_object,
                capsule_radius,
                options,
                dof,
                obstacles: scene.len(),
                bodies,
                self_pairs,
                resolution,
                motion_check,
            })
        })
    }

    /// Number of robot joints (length of a joint vector).
    #[getter]
    fn dof(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.dof))
    }

    /// Pickle support: a world pickles as its constructor's arguments (the robot, the
    /// obstacles as specs, the options). Mesh obstacles keep their paths, so the files must
    /// exist where the world is unpickled.
    fn __getnewargs_ex__<'py>(&self, py: Python<'py>) -> PyResult<WorldArgs<'py>> {
        crate::guard::guarded(|| {
            let kwargs = PyDict::new(py);
            kwargs.set_item("capsule_radius", self.capsule_radius)?;
            kwargs.set_item("padding", self.options.padding)?;
            kwargs.set_item("link_padding", self.options.link_padding.clone())?;
            kwargs.set_item("self_collision", self.options.self_collision)?;
            kwargs.set_item("allowed_pairs", self.options.allowed_pairs.clone())?;
            kwargs.set_item(
                "ignore_pairs_colliding_at_neutral",
                self.options.ignore_pairs_colliding_at_neutral,
            )?;
            kwargs.set_item("resolution", self.resolution)?;
            kwargs.set_item("motion_check", self.motion_check_name()?)?;
            Ok(((self.robot.clone_ref(py), self.obstacle_specs(py)?), kwargs))
        })
    }

    /// Number of collision bodies of the robot model.
    #[getter]
    fn body_count(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.bodies))
    }

    /// Number of body pairs checked for self-collision.
    #[getter]
    fn self_pair_count(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.self_pairs))
    }

    /// Largest joint-space step (rad) between checked states of a motion.
    #[getter]
    fn resolution(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.resolution))
    }

    /// The motion check: "certified_path", "certified" or "discrete" (see the constructor).
    #[getter(motion_check)]
    fn motion_check_name(&self) -> PyResult<&'static str> {
        crate::guard::guarded(|| Ok(self.motion_check.name()))
    }

    /// Number of obstacles.
    fn __len__(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.obstacles))
    }

    /// The obstacles as dicts of the scene-file schema (`shape`, its parameters, `xyz` and
    /// `quat_xyzw`), which `World` accepts back.
    #[getter(obstacles)]
    fn obstacle_specs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::guard::guarded(|| on_model!(&self.space, |m, N| specs(py, m.world().obstacles())))
    }

    /// Whether the robot at `q` (n,) is free of the obstacles (and of itself when
    /// self-collision is on). Joint limits are not checked.
    fn is_valid(&self, q: &Bound<'_, PyAny>) -> PyResult<bool> {
        crate::guard::guarded(|| {
            let q = self.joints(q, "joint vector")?;
            on_arm!(&self.space, self.motion_check, |s, N| Ok(
                s.is_valid(&state::<N>(&q, "joint vector")?)
            ))
        })
    }

    /// Validity of many configurations (N, n): a bool array (N,). Runs without the GIL.
    fn is_valid_batch<'py>(
        &self,
        py: Python<'py>,
        qs: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        crate::guard::guarded(|| {
            let a = FloatArray::rows(qs, "joint batch", self.dof)?;
            let values = a.values();
            let valid = py.detach(|| {
                on_arm!(&self.space, self.motion_check, |s, N| {
                    let rows = values
                        .chunks_exact(N)
                        .enumerate()
                        .map(|(k, r)| state::<N>(r, &format!("joint batch row {k}")))
                        .collect::<PyResult<Vec<_>>>()?;
                    PyResult::Ok(s.batch_valid(&rows))
                })
            })?;
            Ok(PyArray1::from_vec(py, valid))
        })
    }

    /// Minimum distance (m) between the robot at `q` (n,) and the obstacles (0 in contact, inf
    /// without obstacles); self-distance is not included.
    fn distance(&self, q: &Bound<'_, PyAny>) -> PyResult<f64> {
        crate::guard::guarded(|| {
            let q = self.joints(q, "joint vector")?;
            on_arm!(&self.space, self.motion_check, |s, N| Ok(
                s.distance(&state::<N>(&q, "joint vector")?)
            ))
        })
    }

    /// Whether the straight joint-space motion from `qa` to `qb` (both (n,)) is collision-free:
    /// proven by the certified check, or with `motion_check="discrete"` sampled every
    /// `resolution` rad.
    fn motion_valid(&self, qa: &Bound<'_, PyAny>, qb: &Bound<'_, PyAny>) -> PyResult<bool> {
        crate::guard::guarded(|| {
            let (a, b) = (
                self.joints(qa, "motion start")?,
                self.joints(qb, "motion end")?,
            );
            on_arm!(&self.space, self.motion_check, |s, N| {
                let (a, b) = (
                    state::<N>(&a, "motion start")?,
                    state::<N>(&b, "motion end")?,
                );
                Ok(s.certify_motion(&a, &b)
                    .unwrap_or_else(|| s.motion_valid(&a, &b)))
            })
        })
    }

    /// Plans from each row of `starts` to the same row of `goals` ((K, n) each) with `planner`,
    /// in parallel over the problems without the GIL (bounded by `RAYON_NUM_THREADS`): problem
    /// `k` uses seed `seed + k`, and its result equals `planner.solve(self, starts[k],
    /// goals[k], seed=seed + k)` for any thread count (unless `max_time` cuts a search short).
    /// A problem whose start or goal is invalid raises RotcalError naming the problem.
    #[pyo3(signature = (planner, starts, goals, *, seed=0, max_iterations=1000, max_time=None))]
    #[allow(clippy::too_many_arguments)]
    fn plan_many(
        &self,
        py: Python<'_>,
        #[pyo3(from_py_with = crate::args::class)] planner: PyRef<'_, PyPlanner>,
        starts: &Bound<'_, PyAny>,
        goals: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = crate::args::int)] seed: u64,
        #[pyo3(from_py_with = crate::args::int)] max_iterations: usize,
        #[pyo3(from_py_with = crate::args::opt_real)] max_time: Option<f64>,
    ) -> PyResult<Vec<PyPlanResult>> {
        crate::guard::guarded(|| {
            let limits = limits(max_iterations, max_time)?;
            let starts = FloatArray::rows(starts, "starts", self.dof)?;
            let goals = FloatArray::rows(goals, "goals", self.dof)?;
            let (starts, goals) = (starts.values(), goals.values());
            if starts.len() != goals.len() {
                return Err(RotcalValueError::new_err(format!(
                    "starts and goals: {} against {} problems",
                    starts.len() / self.dof.max(1),
                    goals.len() / self.dof.max(1)
                )));
            }
            let choice = &planner.choice;
            py.detach(|| {
                on_model!(&self.space, |model, N| {
                    let problems = starts
                        .chunks_exact(N)
                        .zip(goals.chunks_exact(N))
                        .enumerate()
                        .map(|(k, (a, b))| {
                            Ok(Problem {
                                start: state::<N>(a, &format!("problem {k} start"))?,
                                goal: state::<N>(b, &format!("problem {k} goal"))?,
                            })
                        })
                        .collect::<PyResult<Vec<_>>>()?;
                    plan_batch(choice, model, self.motion_check, &problems, &limits, seed)
                        .into_iter()
                        .enumerate()
                        .map(|(k, r)| {
                            r.map(|r| PyPlanResult::new(&r))
                                .map_err(|e| RotcalValueError::new_err(format!("problem {k}: {e}")))
                        })
                        .collect()
                })
            })
        })
    }

    /// Plans between two TCP poses (4, 4): every collision-free IK solution of both poses is
    /// paired, pairs are tried nearest first, and the first pair `planner` solves is returned
    /// (default planner: `Planner("improved_rrt", 0.3)`). A pose without a collision-free IK
    /// solution raises RotcalError; when no pair is solved the last unsolved plan is returned.
    /// Runs without the GIL.
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (start, goal, *, planner=None, seed=0, max_iterations=20000, max_time=None))]
    fn plan_between_poses(
        &self,
        py: Python<'_>,
        start: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = crate::args::opt_class)] planner: Option<PyRef<'_, PyPlanner>>,
        #[pyo3(from_py_with = crate::args::int)] seed: u64,
        #[pyo3(from_py_with = crate::args::int)] max_iterations: usize,
        #[pyo3(from_py_with = crate::args::opt_real)] max_time: Option<f64>,
    ) -> PyResult<PyArmPlan> {
        crate::guard::guarded(|| {
            let planner: Option<&PyPlanner> = planner.as_deref();
            let (start, goal) = (pose(start, "start pose")?, pose(goal, "goal pose")?);
            let limits = limits(max_iterations, max_time)?;
            let choice = planner.map_or_else(
                || {
                    AnyPlanner::Improved(ImprovedRrt {
                        settings: ImprovedRrtSettings::paper(0.3),
                    })
                },
                |p| p.choice.clone(),
            );
            py.detach(|| {
                on_arm!(&self.space, self.motion_check, |s, N| plan_poses(
                    s, &choice, &start, &goal, &limits, seed
                )
                .map(|p| PyArmPlan::new(&p))
                .map_err(plan_err))
            })
        })
    }

    /// `World(dof=..., obstacles=..., bodies=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "World(dof={}, obstacles={}, bodies={}, self_pairs={})",
                self.dof, self.obstacles, self.bodies, self.self_pairs
            ))
        })
    }
}

/// A planned arm motion between two poses.
#[pyclass(name = "ArmPlan", module = "rotcal.plan", frozen)]
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct PyArmPlan {
    result: PyPlanResult,
    start_q: Vec<f64>,
    goal_q: Vec<f64>,
    pairs_tried: usize,
}

impl PyArmPlan {
    fn new<const N: usize>(p: &ArmPlan<N>) -> Self {
        Self {
            result: PyPlanResult::new(&p.result),
            start_q: p.start_q.to_vec(),
            goal_q: p.goal_q.to_vec(),
            pairs_tried: p.pairs_tried,
        }
    }
}

#[pymethods]
impl PyArmPlan {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// Whether a path was found.
    #[getter]
    fn solved(&self) -> PyResult<bool> {
        crate::guard::guarded(|| Ok(self.result.solved))
    }

    /// The joint path (K, n) from `start_q` to `goal_q` ((0, n) when not solved).
    #[getter]
    fn path<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| self.result.path(py))
    }

    /// The planner's full result.
    #[getter]
    fn result(&self) -> PyResult<PyPlanResult> {
        crate::guard::guarded(|| Ok(self.result.clone()))
    }

    /// The IK solution used for the start pose, shape (n,).
    #[getter]
    fn start_q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.start_q)))
    }

    /// The IK solution used for the goal pose, shape (n,).
    #[getter]
    fn goal_q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.goal_q)))
    }

    /// Start/goal IK pairs tried (the last one solved when `solved`).
    #[getter]
    fn pairs_tried(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.pairs_tried))
    }

    /// `ArmPlan(solved=..., pairs_tried=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "ArmPlan(solved={}, pairs_tried={}, cost={:.6})",
                if self.result.solved { "True" } else { "False" },
                self.pairs_tried,
                self.result.cost
            ))
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Time parameterization

/// A time-parameterized joint path (the result of `time_optimal`).
#[pyclass(name = "Trajectory", module = "rotcal.plan", frozen)]
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct PyTrajectory {
    inner: TimedTrajectory,
    velocity_limits: Vec<f64>,
    acceleration_limits: Vec<f64>,
    torque_limits: Option<Vec<f64>>,
}

impl PyTrajectory {
    /// The clamped cubic spline through the grid samples (for closed-loop simulation).
    pub(crate) fn joint_trajectory(&self) -> PyResult<rotcal_core::simulation::JointTrajectory> {
        rotcal_core::simulation::JointTrajectory::from_samples(
            self.inner.times(),
            self.inner.positions(),
            self.inner.dof(),
        )
        .map_err(crate::core_err)
    }
}

#[pymethods]
impl PyTrajectory {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// Total duration (s).
    #[getter]
    fn duration(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.inner.duration()))
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.dof()))
    }

    /// Sample times (K,) from 0 to the duration (the grid samples).
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, self.inner.times())))
    }

    /// Joint positions (K, n) at the samples.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| {
            Ok(rows_to_py(
                py,
                self.inner.positions().to_vec(),
                self.inner.dof(),
            ))
        })
    }

    /// Joint velocities (K, n) at the samples.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| {
            Ok(rows_to_py(
                py,
                self.inner.velocities().to_vec(),
                self.inner.dof(),
            ))
        })
    }

    /// Joint accelerations (K, n); sample k uses the interval after it (the last sample the
    /// last interval). The limits hold on both sides of every sample.
    #[getter]
    fn accelerations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| {
            Ok(rows_to_py(
                py,
                self.inner.accelerations().to_vec(),
                self.inner.dof(),
            ))
        })
    }

    /// Path parameters s_k (K,) of the samples (cumulative joint-space chord length).
    #[getter]
    fn path_parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, self.inner.path_parameters())))
    }

    /// Path speeds ds/dt (K,) at the samples.
    #[getter]
    fn path_speeds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, self.inner.path_speeds())))
    }

    /// The velocity limits used (n,) (inf: none).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.velocity_limits)))
    }

    /// The acceleration limits used (n,) (inf: none).
    #[getter]
    fn acceleration_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.acceleration_limits)))
    }

    /// The torque limits used (n,), or None for a kinematic parameterization.
    #[getter]
    fn torque_limits<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        crate::guard::guarded(|| {
            Ok(self
                .torque_limits
                .as_ref()
                .map(|t| PyArray1::from_slice(py, t)))
        })
    }

    /// Positions, velocities and accelerations (each (n,)) of the exact motion at time `t`
    /// (s); times outside [0, duration] give the first or last sample, NaN is an error.
    #[allow(clippy::type_complexity)]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        #[pyo3(from_py_with = crate::args::real)] t: f64,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        crate::guard::guarded(|| {
            if t.is_nan() {
                return Err(RotcalValueError::new_err(
                    "trajectory sample time: got NaN, expected a time in seconds",
                ));
            }
            let n = self.inner.dof();
            let (mut q, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            self.inner.sample(t, &mut q, &mut v, &mut a);
            Ok((
                PyArray1::from_vec(py, q),
                PyArray1::from_vec(py, v),
                PyArray1::from_vec(py, a),
            ))
        })
    }

    /// Positions sampled at a fixed `rate` (Hz) from 0 to the duration (the last sample at
    /// exactly the duration): `(times (M,), positions (M, n))`.
    #[allow(clippy::type_complexity)]
    fn resample<'py>(
        &self,
        py: Python<'py>,
        #[pyo3(from_py_with = crate::args::real)] rate: f64,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>)> {
        crate::guard::guarded(|| {
            let (times, positions) = self.inner.resample(rate).map_err(timing_err)?;
            Ok((
                PyArray1::from_vec(py, times),
                rows_to_py(py, positions, self.inner.dof()),
            ))
        })
    }

    /// `Trajectory(duration=..., samples=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "Trajectory(duration={:.6}, samples={}, dof={})",
                self.inner.duration(),
                self.inner.len(),
                self.inner.dof()
            ))
        })
    }
}

/// The natural cubic spline through waypoints (K, n).
fn joint_path(waypoints: &Bound<'_, PyAny>, n: usize) -> PyResult<JointPath> {
    let w = FloatArray::rows(waypoints, "waypoints", n)?;
    JointPath::through_waypoints(&w.values(), n).map_err(timing_err)
}

/// Time-optimal parameterization (the program of Verscheure et al. 2009) of the natural cubic
/// spline through `waypoints` (K, n) for `robot` under joint velocity limits (default: the
/// robot's), `acceleration` limits (required) and torque limits through the rigid-body
/// dynamics (default: the robot's effort limits; gravity and payload as in
/// `rotcal.dynamics.rnea`). Limits are scalars or (n,) arrays, inf meaning none. Rest to rest
/// unless `start_speed` / `end_speed` (path speed) are given; `samples` grid points.
/// `method`: "reachability" (TOPP-RA, default) or "socp" (clarabel, `max_iterations`);
/// `refine`: dense check at 1 kHz with local grid refinement until every limit holds to
/// 0.1 % (default on). Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (robot, waypoints, velocity=None, *, acceleration, torque=None, samples=100,
                    start_speed=0.0, end_speed=0.0, gravity=None, payload=None, max_iterations=200,
                    method=None, refine=true))]
#[pyo3(
    text_signature = "(robot, waypoints, velocity=None, *, acceleration, torque=None, samples=100, start_speed=0.0, end_speed=0.0, gravity=None, payload=None, max_iterations=200, method='reachability', refine=True)"
)]
#[allow(clippy::too_many_arguments)]
fn time_optimal(
    py: Python<'_>,
    #[pyo3(from_py_with = crate::args::class)] robot: PyRef<'_, PyRobot>,
    waypoints: &Bound<'_, PyAny>,
    velocity: Option<&Bound<'_, PyAny>>,
    acceleration: &Bound<'_, PyAny>,
    torque: Option<&Bound<'_, PyAny>>,
    #[pyo3(from_py_with = crate::args::int)] samples: usize,
    #[pyo3(from_py_with = crate::args::real)] start_speed: f64,
    #[pyo3(from_py_with = crate::args::real)] end_speed: f64,
    gravity: Option<&Bound<'_, PyAny>>,
    payload: Option<&Bound<'_, PyAny>>,
    #[pyo3(from_py_with = crate::args::int)] max_iterations: u32,
    #[pyo3(from_py_with = crate::args::opt_text)] method: Option<PyBackedStr>,
    #[pyo3(from_py_with = crate::args::flag)] refine: bool,
) -> PyResult<PyTrajectory> {
    crate::guard::guarded(|| {
        let method: &str = method.as_deref().unwrap_or("reachability");
        let robot: &PyRobot = &robot;
        let r = &robot.inner;
        let n = r.dof();
        let path = joint_path(waypoints, n)?;
        let acceleration = per_joint(acceleration, "acceleration limits", n)?;
        let kinematic = match velocity {
            None => KinematicLimits::from_robot(r, acceleration),
            Some(v) => KinematicLimits::new(per_joint(v, "velocity limits", n)?, acceleration),
        }
        .map_err(timing_err)?;
        let torque = match torque {
            None => r.effort_limits(),
            Some(t) => per_joint(t, "torque limits", n)?,
        };
        let dynamics = crate::dynamics::options(gravity, payload, false, None)?;
        let options = TimingOptions {
            samples,
            start_speed,
            end_speed,
            max_iterations,
            method: crate::args::named(method)?,
            refine,
        };
        let inner = py
            .detach(|| topp(&path, &kinematic, &torque, r, &dynamics, &options))
            .map_err(timing_err)?;
        Ok(PyTrajectory {
            inner,
            velocity_limits: kinematic.velocity().to_vec(),
            acceleration_limits: kinematic.acceleration().to_vec(),
            torque_limits: Some(torque),
        })
    })
}

/// Time-optimal parameterization of the natural cubic spline through `waypoints` (K, n) under
/// velocity and acceleration limits only (scalars or (n,) arrays, inf meaning none); no robot
/// model needed. Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (waypoints, velocity, acceleration, *, samples=100, start_speed=0.0,
                    end_speed=0.0, max_iterations=200, method=None, refine=true))]
#[pyo3(
    text_signature = "(waypoints, velocity, acceleration, *, samples=100, start_speed=0.0, end_speed=0.0, max_iterations=200, method='reachability', refine=True)"
)]
#[allow(clippy::too_many_arguments)]
fn time_optimal_kinematic(
    py: Python<'_>,
    waypoints: &Bound<'_, PyAny>,
    velocity: &Bound<'_, PyAny>,
    acceleration: &Bound<'_, PyAny>,
    #[pyo3(from_py_with = crate::args::int)] samples: usize,
    #[pyo3(from_py_with = crate::args::real)] start_speed: f64,
    #[pyo3(from_py_with = crate::args::real)] end_speed: f64,
    #[pyo3(from_py_with = crate::args::int)] max_iterations: u32,
    #[pyo3(from_py_with = crate::args::opt_text)] method: Option<PyBackedStr>,
    #[pyo3(from_py_with = crate::args::flag)] refine: bool,
) -> PyResult<PyTrajectory> {
    crate::guard::guarded(|| {
        let method: &str = method.as_deref().unwrap_or("reachability");
        let n = match *FloatArray::extract(waypoints, "waypoints")?.shape() {
            [_, n] => n,
            ref other => {
                return Err(RotcalValueError::new_err(format!(
                    "waypoints: expected shape (K, n), got {}",
                    shape_text(other)
                )))
            }
        };
        let path = joint_path(waypoints, n)?;
        let kinematic = KinematicLimits::new(
            per_joint(velocity, "velocity limits", n)?,
            per_joint(acceleration, "acceleration limits", n)?,
        )
        .map_err(timing_err)?;
        let options = TimingOptions {
            samples,
            start_speed,
            end_speed,
            max_iterations,
            method: crate::args::named(method)?,
            refine,
        };
        let inner = py
            .detach(|| topp_kinematic(&path, &kinematic, &options))
            .map_err(timing_err)?;
        Ok(PyTrajectory {
            inner,
            velocity_limits: kinematic.velocity().to_vec(),
            acceleration_limits: kinematic.acceleration().to_vec(),
            torque_limits: None,
        })
    })
}

/// Implements [`crate::pickling::Pickle`] for a class that is its own serializable state.
macro_rules! pickle_self {
    ($class:ty, $name:literal) => {
        impl crate::pickling::Pickle for $class {
            const CLASS: &'static str = $name;
            type State = Self;
            fn state(&self, _py: Python<'_>) -> PyResult<Self> {
                Ok(self.clone())
            }
            fn from_state(_py: Python<'_>, state: Self) -> PyResult<Self> {
                Ok(state)
            }
        }
    };
}
pickle_self!(PyPlanResult, "PlanResult");
pickle_self!(PyArmPlan, "ArmPlan");
pickle_self!(PyTrajectory, "Trajectory");

impl crate::pickling::Pickle for PyPlanner {
    const CLASS: &'static str = "Planner";
    type State = PlannerSpec;
    fn state(&self, _py: Python<'_>) -> PyResult<PlannerSpec> {
        Ok(self.spec.clone())
    }
    fn from_state(_py: Python<'_>, spec: PlannerSpec) -> PyResult<Self> {
        Self::from_spec(spec)
    }
}
