//! Bindings of `rotcal_core::Robot`: loading models (URDF, modified / standard D-H, TOML,
//! built-ins), the model's properties, forward kinematics and Jacobians.
//!
//! Each kinematic query is one method of [`PyRobot`] that converts its arguments with
//! [`crate::convert`], calls the core and converts the result back; further queries of the
//! core (inverse kinematics, dynamics) are added here the same way, one method each.

use std::cell::RefCell;
use std::path::PathBuf;
use std::sync::OnceLock;

use nalgebra::{Isometry3, Matrix6xX};
use numpy::ndarray::Array2;
use numpy::prelude::*;
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedStr;
use pyo3::types::{PyDict, PyList, PyTuple};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rotcal_core::kinematics::cartesian::{self, CartesianOptions};
use rotcal_core::kinematics::{
    BatchStart, ClosedFormIk, IkOptions, IkStatus, KinematicsData, NumericIkOptions,
    NumericIkResult, MAX_SOLUTIONS,
};
use rotcal_core::model::dh::{DhConvention, DhRow, DhTable};
use rotcal_core::model::urdf::{
    load_urdf_file, load_urdf_str, InertiaPolicy, MimicPolicy, MissingMeshPolicy, UrdfOptions,
};
use rotcal_core::spec::DhRowSpec;
use rotcal_core::{JointKind, JointLimits, Robot};

use crate::convert::{
    fill_out, matrix6x_to_py, matrix_pose, matrix_pose_to_py, pose, pose_to_py, poses_to_py,
    rows_to_py, shape_text, vector_values, FloatArray,
};
use crate::spec::from_py;
use crate::{core_err, RotcalValueError};

/// Adds the robot bindings to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    m.add_class::<PyIkResult>()?;
    m.add_function(wrap_pyfunction!(rotcal6, m)?)
}

/// The default arm rotcal6 (paper Table 1, modified D-H): 6 revolute joints, d1 = 0.400,
/// a1 = 0.150, a2 = 0.450, a3 = 0.035, d4 = 0.420, d6 = 0.080 m.
#[pyfunction]
#[allow(
    clippy::expect_used,
    reason = "the shipped description is checked by the tests"
)]
fn rotcal6() -> PyResult<PyRobot> {
    crate::guard::guarded(|| {
        Ok(PyRobot::from_table(rotcal_core::robots::rotcal6_table())
            .expect("the shipped rotcal6 description is valid"))
    })
}

/// An immutable robot model (a kinematic tree with a base pose, a tip frame and a tool).
///
/// Poses are (4, 4) float64 homogeneous matrices, joint vectors (n,) arrays in the order of
/// `joint_names`, batches (N, n) arrays; SI units (m, rad).
#[pyclass(name = "Robot", module = "rotcal", frozen)]
pub struct PyRobot {
    pub(crate) inner: Robot,
    /// The closed-form IK solver, built on first use (or why the robot has none).
    analytic: OnceLock<rotcal_core::Result<ClosedFormIk>>,
    /// The D-H table the robot was compiled from, if any (kinematic identification needs it).
    pub(crate) table: Option<DhTable>,
}

impl crate::pickling::Pickle for PyRobot {
    const CLASS: &'static str = "Robot";
    /// The state TOML and the D-H table.
    type State = (String, Option<DhTable>);
    fn state(&self, _py: Python<'_>) -> PyResult<Self::State> {
        Ok((self.inner.to_state_toml(), self.table.clone()))
    }
    fn from_state(_py: Python<'_>, (state, table): Self::State) -> PyResult<Self> {
        let robot = Robot::from_state_toml(&state).map_err(core_err)?;
        Ok(Self::new(robot, table))
    }
}

impl PyRobot {
    fn new(inner: Robot, table: Option<DhTable>) -> Self {
        Self {
            inner,
            analytic: OnceLock::new(),
            table,
        }
    }

    fn wrap(inner: rotcal_core::Result<Robot>) -> PyResult<Self> {
        inner.map(|r| Self::new(r, None)).map_err(core_err)
    }

    /// A robot compiled from `table`, remembering the table.
    pub(crate) fn from_table(table: DhTable) -> PyResult<Self> {
        let robot = table.to_robot().map_err(core_err)?;
        Ok(Self::new(robot, Some(table)))
    }

    /// A copy with the same D-H table (if any) changed by `edit`.
    fn derived(
        &self,
        robot: rotcal_core::Result<Robot>,
        edit: impl FnOnce(&mut DhTable),
    ) -> PyResult<Self> {
        let table = self.table.clone().map(|mut t| {
            edit(&mut t);
            t
        });
        Ok(Self::new(robot.map_err(core_err)?, table))
    }

    fn analytic(&self) -> PyResult<&ClosedFormIk> {
        self.analytic
            .get_or_init(|| ClosedFormIk::new(&self.inner))
            .as_ref()
            .map_err(|e| core_err(e.clone()))
    }

    /// Start vectors of a batch: the neutral configuration, one vector (n,) or one per target
    /// (N, n), checked; and whether there is one per target.
    fn batch_starts(
        &self,
        q: Option<&Bound<'_, PyAny>>,
        rows: usize,
        what: &str,
    ) -> PyResult<(Vec<f64>, bool)> {
        let n = self.inner.dof();
        let Some(q) = q else {
            return Ok((self.inner.neutral(), false));
        };
        let a = FloatArray::extract(q, what)?;
        let per_target = match *a.shape() {
            [m] if m == n => false,
            [r, m] if r == rows && m == n => true,
            _ => {
                return Err(RotcalValueError::new_err(format!(
                    "{what}: expected shape ({n},) or ({rows}, {n}), got {}",
                    shape_text(a.shape())
                )))
            }
        };
        let values = a.values().into_owned();
        for row in values.chunks_exact(n.max(1)) {
            crate::error_check(self.inner.check_q(row))?;
        }
        Ok((values, per_target))
    }

    /// A full joint vector: `q` if given (checked), else the neutral configuration.
    fn joint_vector_or_neutral(
        &self,
        q: Option<&Bound<'_, PyAny>>,
        what: &str,
    ) -> PyResult<Vec<f64>> {
        match q {
            Some(q) => {
                let q = FloatArray::vector(q, what)?.values().into_owned();
                crate::error_check(self.inner.check_q(&q))?;
                Ok(q)
            }
            None => Ok(self.inner.neutral()),
        }
    }

    /// `f` of each coordinate's joint (the independent joints: mimic joints left out).
    fn per_coordinate<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&rotcal_core::Joint) -> f64,
    ) -> Bound<'py, PyArray1<f64>> {
        let joints = self.inner.joints();
        let values = self
            .inner
            .coordinate_joints()
            .iter()
            .map(|&j| f(&joints[j]));
        PyArray1::from_vec(py, values.collect())
    }

    /// `f` of every movable joint of the tree, mimic joints included.
    fn per_tree_joint<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&rotcal_core::Joint) -> f64,
    ) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.joints().iter().map(f).collect())
    }

    fn frame(&self, name: &str) -> PyResult<usize> {
        self.inner.frame_index(name).map_err(core_err)
    }
}

thread_local! {
    /// Per-thread buffers of the single-sample Jacobian calls (no lock: each thread has its
    /// own), sized for the last robot used.
    static JACOBIAN_SCRATCH: RefCell<Option<(KinematicsData, Matrix6xX<f64>)>> =
        const { RefCell::new(None) };
}

/// Runs `f` with this thread's Jacobian buffers sized for `robot` (fresh ones if the thread's
/// are in use, e.g. by a call re-entered from a finalizer).
fn with_jacobian_buffers<R>(
    robot: &Robot,
    f: impl FnOnce(&mut KinematicsData, &mut Matrix6xX<f64>) -> R,
) -> R {
    let fresh = || (robot.kinematics_data(), Matrix6xX::zeros(robot.dof()));
    JACOBIAN_SCRATCH.with(|cell| match cell.try_borrow_mut() {
        Ok(mut slot) => {
            let fits = slot
                .as_ref()
                .is_some_and(|(d, j)| d.is_for(robot) && j.ncols() == robot.dof());
            let (data, jac) = match &mut *slot {
                Some(buffers) if fits => buffers,
                other => other.insert(fresh()),
            };
            f(data, jac)
        }
        Err(_) => {
            let (mut data, mut jac) = fresh();
            f(&mut data, &mut jac)
        }
    })
}

/// URDF loading options from the Python arguments.
fn urdf_options(
    package_dirs: Option<Vec<PathBuf>>,
    skip_missing_meshes: bool,
    tip: Option<PyBackedStr>,
    strict: bool,
    balance_inertia: bool,
    mimic: bool,
) -> PyResult<UrdfOptions> {
    if strict && balance_inertia {
        return Err(RotcalValueError::new_err(
            "strict and balance_inertia exclude each other (strict refuses what balancing repairs)",
        ));
    }
    Ok(UrdfOptions {
        package_dirs: package_dirs.unwrap_or_default(),
        missing_meshes: if skip_missing_meshes && !strict {
            MissingMeshPolicy::Skip
        } else {
            MissingMeshPolicy::Error
        },
        inertia: if strict {
            InertiaPolicy::Strict
        } else if balance_inertia {
            InertiaPolicy::Balance
        } else {
            InertiaPolicy::Warn
        },
        tip: tip.as_deref().map(str::to_owned),
        mimic: if mimic {
            MimicPolicy::Follow
        } else {
            MimicPolicy::Independent
        },
    })
}

/// The robot of a URDF load, its warnings issued as Python `UserWarning`s.
fn finish_urdf_load(
    py: Python<'_>,
    load: rotcal_core::Result<rotcal_core::model::urdf::UrdfLoad>,
) -> PyResult<PyRobot> {
    let load = load.map_err(core_err)?;
    if !load.warnings.is_empty() {
        let warnings = py.import("warnings")?;
        let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
        for w in &load.warnings {
            warnings.call_method1("warn", (w.as_str(), &category, 3))?;
        }
    }
    Ok(PyRobot::new(load.robot, None))
}

/// A batch result with one integer per sample (solution counts, status codes).
type ArrayAndCodes<'py, T> = (Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArray1<T>>);

/// Reads a batch of poses: an (N, 4, 4) array (the values are checked by the core).
fn pose_batch<'py>(targets: &Bound<'py, PyAny>) -> PyResult<FloatArray<'py>> {
    let t = FloatArray::extract(targets, "IK targets")?;
    match *t.shape() {
        [_, 4, 4] => Ok(t),
        _ => Err(RotcalValueError::new_err(format!(
            "IK targets: expected shape (N, 4, 4), got {}",
            shape_text(t.shape())
        ))),
    }
}

/// An optional `(4, 4)` pose argument; identity when absent.
fn pose_or_identity(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Isometry3<f64>> {
    obj.map_or(Ok(Isometry3::identity()), |o| pose(o, what))
}

/// D-H rows from a list of dicts or from an `(n, 4)` / `(n, 6)` array.
fn dh_rows(rows: &Bound<'_, PyAny>) -> PyResult<Vec<DhRow>> {
    let items: Option<Vec<Bound<'_, PyAny>>> = if let Ok(list) = rows.cast::<PyList>() {
        Some(list.iter().collect())
    } else if let Ok(tuple) = rows.cast::<PyTuple>() {
        Some(tuple.iter().collect())
    } else {
        None
    };
    if let Some(items) =
        items.filter(|i| !i.is_empty() && i.iter().all(|r| r.is_instance_of::<PyDict>()))
    {
        return items
            .iter()
            .enumerate()
            .map(|(i, r)| dh_row_from_dict(i, r.cast::<PyDict>()?))
            .collect();
    }
    let array = FloatArray::extract(rows, "D-H rows")?;
    let cols = match *array.shape() {
        [_, c @ (4 | 6)] => c,
        _ => {
            return Err(RotcalValueError::new_err(format!(
                "D-H rows: expected a list of dicts or an (n, 4) array of (a, alpha, d, \
                 theta_offset) or (n, 6) with (lower, upper) limits, got shape {}",
                shape_text(array.shape())
            )))
        }
    };
    let values = array.values();
    Ok(values
        .chunks_exact(cols)
        .enumerate()
        .map(|(i, r)| {
            let mut limits = JointLimits::unbounded();
            if cols == 6 {
                limits.lower = r[4];
                limits.upper = r[5];
            }
            DhRow::revolute(format!("joint_{}", i + 1), r[0], r[1], r[2], r[3], limits)
        })
        .collect())
}

/// One D-H row from a dict in the schema of [`DhRowSpec`] (the D-H TOML `[[joints]]` table).
fn dh_row_from_dict(i: usize, dict: &Bound<'_, PyDict>) -> PyResult<DhRow> {
    let what = format!("D-H row {}", i + 1);
    from_py::<DhRowSpec>(dict.as_any(), &what)?
        .to_row(i)
        .map_err(|e| RotcalValueError::new_err(format!("{what}: {}", e.message)))
}

/// A robot from a D-H table given from Python, named `name` (default `"robot"`).
fn from_table(
    convention: DhConvention,
    rows: &Bound<'_, PyAny>,
    name: Option<&str>,
    tool: Option<&Bound<'_, PyAny>>,
    base: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyRobot> {
    let table = DhTable {
        name: name.unwrap_or("robot").to_string(),
        convention,
        rows: dh_rows(rows)?,
        base: pose_or_identity(base, "base")?,
        tool: pose_or_identity(tool, "tool")?,
        base_inertia: None,
        base_collision: Vec::new(),
    };
    PyRobot::from_table(table)
}

#[pymethods]
impl PyRobot {
    /// Loads a URDF file as shipped. `package_dirs` are the search roots of `package://`
    /// paths (then `ROS_PACKAGE_PATH` and `AMENT_PREFIX_PATH`). A missing visual mesh, a
    /// missing collision mesh (unless `skip_missing_meshes=False`) and an inconsistent inertia
    /// each give a Python warning naming it; `strict=True` makes missing collision meshes and
    /// inconsistent inertias errors, `balance_inertia=True` repairs such inertias (MuJoCo's
    /// balanceinertia). `tip` names the frame the tool is mounted on (default: the end of the
    /// longest chain). Mimic joints follow their leader (`mimic=True`, the default; as
    /// Pinocchio's `buildModelFromUrdf(path, mimic=True)`): `dof` counts the independent joints
    /// and every joint vector is in those coordinates. `mimic=False` (Pinocchio's default)
    /// loads them as independent joints, with a warning naming each.
    #[staticmethod]
    #[pyo3(signature = (path, package_dirs=None, skip_missing_meshes=true, tip=None, strict=false,
                        balance_inertia=false, mimic=true))]
    #[allow(clippy::too_many_arguments)]
    fn from_urdf(
        py: Python<'_>,
        #[pyo3(from_py_with = crate::args::path)] path: PathBuf,
        #[pyo3(from_py_with = crate::args::opt_path_list)] package_dirs: Option<Vec<PathBuf>>,
        #[pyo3(from_py_with = crate::args::flag)] skip_missing_meshes: bool,
        #[pyo3(from_py_with = crate::args::opt_text)] tip: Option<PyBackedStr>,
        #[pyo3(from_py_with = crate::args::flag)] strict: bool,
        #[pyo3(from_py_with = crate::args::flag)] balance_inertia: bool,
        #[pyo3(from_py_with = crate::args::flag)] mimic: bool,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let options = urdf_options(
                package_dirs,
                skip_missing_meshes,
                tip,
                strict,
                balance_inertia,
                mimic,
            )?;
            finish_urdf_load(py, load_urdf_file(path, &options))
        })
    }

    /// Loads URDF text; options as `from_urdf`. Relative mesh paths resolve against
    /// `base_dir` (default: the current folder).
    #[staticmethod]
    #[pyo3(signature = (text, package_dirs=None, base_dir=None, skip_missing_meshes=true, tip=None,
                        strict=false, balance_inertia=false, mimic=true))]
    #[allow(clippy::too_many_arguments)]
    fn from_urdf_string(
        py: Python<'_>,
        #[pyo3(from_py_with = crate::args::text)] text: PyBackedStr,
        #[pyo3(from_py_with = crate::args::opt_path_list)] package_dirs: Option<Vec<PathBuf>>,
        #[pyo3(from_py_with = crate::args::opt_path)] base_dir: Option<PathBuf>,
        #[pyo3(from_py_with = crate::args::flag)] skip_missing_meshes: bool,
        #[pyo3(from_py_with = crate::args::opt_text)] tip: Option<PyBackedStr>,
        #[pyo3(from_py_with = crate::args::flag)] strict: bool,
        #[pyo3(from_py_with = crate::args::flag)] balance_inertia: bool,
        #[pyo3(from_py_with = crate::args::flag)] mimic: bool,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let options = urdf_options(
                package_dirs,
                skip_missing_meshes,
                tip,
                strict,
                balance_inertia,
                mimic,
            )?;
            finish_urdf_load(
                py,
                load_urdf_str(&text, "<URDF string>", base_dir.as_deref(), &options),
            )
        })
    }

    /// A robot from a modified (Craig) D-H table: row i is
    /// RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i).
    #[staticmethod]
    #[pyo3(signature = (rows, name=None, tool=None, base=None))]
    #[pyo3(text_signature = "(rows, name='robot', tool=None, base=None)")]
    fn from_mdh(
        rows: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = crate::args::opt_text)] name: Option<PyBackedStr>,
        tool: Option<&Bound<'_, PyAny>>,
        base: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            from_table(DhConvention::Modified, rows, name.as_deref(), tool, base)
        })
    }

    /// A robot from a standard (distal) D-H table: row i is
    /// RotZ(theta_i) TransZ(d_i) TransX(a_i) RotX(alpha_i).
    #[staticmethod]
    #[pyo3(signature = (rows, name=None, tool=None, base=None))]
    #[pyo3(text_signature = "(rows, name='robot', tool=None, base=None)")]
    fn from_dh(
        rows: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = crate::args::opt_text)] name: Option<PyBackedStr>,
        tool: Option<&Bound<'_, PyAny>>,
        base: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            from_table(DhConvention::Standard, rows, name.as_deref(), tool, base)
        })
    }

    /// Loads a D-H description from a TOML file (the format of `data/rotcal6.toml`).
    #[staticmethod]
    fn from_toml(#[pyo3(from_py_with = crate::args::path)] path: PathBuf) -> PyResult<Self> {
        crate::guard::guarded(|| Self::from_table(DhTable::from_toml_file(path).map_err(core_err)?))
    }

    /// The robot's name.
    #[getter]
    fn name(&self) -> PyResult<&str> {
        crate::guard::guarded(|| Ok(self.inner.name()))
    }

    /// Number of coordinates (length of a joint vector): the movable joints less the mimic
    /// joints that follow a leader.
    #[getter]
    fn dof(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.dof()))
    }

    /// Joint names in joint-vector order (mimic joints that follow a leader left out).
    #[getter]
    fn joint_names(&self) -> PyResult<Vec<&str>> {
        crate::guard::guarded(|| Ok(self.inner.joint_names()))
    }

    /// Names of every movable joint of the tree, mimic joints included, in the order of
    /// `parents`, `joint_placements` and `link_masses`.
    #[getter]
    fn tree_joint_names(&self) -> PyResult<Vec<&str>> {
        crate::guard::guarded(|| {
            Ok(self
                .inner
                .joints()
                .iter()
                .map(|j| j.name.as_str())
                .collect())
        })
    }

    /// The mimic joints that follow a leader, as declared: `(joint, leader, multiplier,
    /// offset)` with `q_joint = multiplier * q_leader + offset` (a mimic of a mimic names its
    /// direct leader). Empty without mimic joints.
    #[getter]
    fn mimic_joints(&self) -> PyResult<Vec<(String, String, f64, f64)>> {
        crate::guard::guarded(|| {
            Ok(self
                .inner
                .mimics()
                .iter()
                .map(|m| (m.joint.clone(), m.leader.clone(), m.multiplier, m.offset))
                .collect())
        })
    }

    /// Names of every link frame.
    #[getter]
    fn frame_names(&self) -> PyResult<Vec<&str>> {
        crate::guard::guarded(|| {
            Ok(self
                .inner
                .frames()
                .iter()
                .map(|f| f.name.as_str())
                .collect())
        })
    }

    /// Name of the tip frame (the flange the tool is mounted on).
    #[getter]
    fn tip(&self) -> PyResult<&str> {
        crate::guard::guarded(|| Ok(self.inner.frames()[self.inner.tip()].name.as_str()))
    }

    /// Lower position limits, shape (n,) (-inf where unbounded); with mimic joints, a
    /// coordinate's range is narrowed by its mimic joints' own (mapped back through their
    /// multiplier and offset).
    #[getter]
    fn lower_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_vec(py, self.inner.position_limits().0)))
    }

    /// Upper position limits, shape (n,) (inf where unbounded).
    #[getter]
    fn upper_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_vec(py, self.inner.position_limits().1)))
    }

    /// Velocity limits, shape (n,) (rad/s or m/s; inf where unknown). With mimic joints, each
    /// coordinate's is also bounded by its mimic joints' own (over their multiplier).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_vec(py, self.inner.velocity_limits())))
    }

    /// Effort (torque or force) limits, shape (n,) (N·m or N; inf where unknown).
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_vec(py, self.inner.effort_limits())))
    }

    /// Viscous friction coefficients, shape (n,) (N·m·s/rad; 0 when absent), of each
    /// coordinate's own joint.
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(self.per_coordinate(py, |j| j.damping)))
    }

    /// Coulomb friction, shape (n,) (N·m; 0 when absent), of each coordinate's own joint.
    #[getter]
    fn coulomb_friction<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(self.per_coordinate(py, |j| j.friction)))
    }

    /// Joint types in joint-vector order: "revolute" or "prismatic".
    #[getter]
    fn joint_types(&self) -> PyResult<Vec<&'static str>> {
        crate::guard::guarded(|| {
            let joints = self.inner.joints();
            Ok(self
                .inner
                .coordinate_joints()
                .iter()
                .map(|&j| match joints[j].kind {
                    JointKind::Revolute => "revolute",
                    JointKind::Prismatic => "prismatic",
                })
                .collect())
        })
    }

    /// Whether each joint is continuous (no position limits), shape (n,). A coordinate with
    /// mimic joints is continuous only if they are too.
    #[getter]
    fn continuous<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<bool>>> {
        crate::guard::guarded(|| {
            let r = &self.inner;
            let c: Vec<bool> = (0..r.dof())
                .map(|k| r.coordinate_joint(k).continuous && !r.coordinate_limits()[k].is_bounded())
                .collect();
            Ok(PyArray1::from_vec(py, c))
        })
    }

    /// Joint placements at q = 0 (pose of each joint frame in its parent joint's frame, or in
    /// the root link's), shape (J, 4, 4) (Pinocchio's `model.jointPlacements`), one per movable
    /// joint of the tree (`tree_joint_names`; J = dof without mimic joints).
    #[getter]
    fn joint_placements<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        crate::guard::guarded(|| {
            let placements = self.inner.joints().iter().map(|j| j.placement);
            Ok(poses_to_py(py, placements.map(|p| p.to_homogeneous())))
        })
    }

    /// Parent joint index of each joint (-1 when it hangs from the root link), shape (J,), over
    /// the movable joints of the tree (`tree_joint_names`; J = dof without mimic joints).
    #[getter]
    fn parents<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<i64>>> {
        crate::guard::guarded(|| {
            let p: Vec<i64> = self
                .inner
                .joints()
                .iter()
                .map(|j| j.parent.map_or(-1, |p| p as i64))
                .collect();
            Ok(PyArray1::from_vec(py, p))
        })
    }

    /// Mass of what each joint moves rigidly (its child link and links fixed to it), shape
    /// (J,) in kg, over the movable joints of the tree (`tree_joint_names`).
    #[getter]
    fn link_masses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(self.per_tree_joint(py, |j| j.inertia.mass)))
    }

    /// Total mass of the moving links plus the root link, kg.
    #[getter]
    fn mass(&self) -> PyResult<f64> {
        crate::guard::guarded(|| {
            Ok(self.inner.root_inertia().mass
                + self
                    .inner
                    .joints()
                    .iter()
                    .map(|j| j.inertia.mass)
                    .sum::<f64>())
        })
    }

    /// Number of position coordinates (Pinocchio's `nq`; equals `dof`, mimic joints left out
    /// as in Pinocchio's `mimic=True` models).
    #[getter]
    fn nq(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.dof()))
    }

    /// Number of velocity coordinates (Pinocchio's `nv`; equals `dof`).
    #[getter]
    fn nv(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.dof()))
    }

    /// The modified / standard D-H parameters `(a, alpha, d, theta_offset)` per row, shape
    /// (n, 4), for robots built from a D-H table (`from_mdh`, `from_dh`, `from_toml`,
    /// `rotcal6`); None for URDF models.
    #[getter]
    fn dh_parameters<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        crate::guard::guarded(|| {
            Ok(self.table.as_ref().map(|t| {
                let rows: Vec<f64> = t
                    .rows
                    .iter()
                    .flat_map(|r| [r.a, r.alpha, r.d, r.theta_offset])
                    .collect();
                crate::convert::rows_to_py(py, rows, 4)
            }))
        })
    }

    /// A copy with other position limits `lower`, `upper` (n,).
    fn with_position_limits(
        &self,
        lower: &Bound<'_, PyAny>,
        upper: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let lo = FloatArray::vector(lower, "lower limits")?
                .values()
                .into_owned();
            let hi = FloatArray::vector(upper, "upper limits")?
                .values()
                .into_owned();
            let robot = self.inner.with_position_limits(&lo, &hi);
            self.derived(robot, |t| {
                for (row, (l, u)) in t.rows.iter_mut().zip(lo.iter().zip(&hi)) {
                    row.limits.lower = *l;
                    row.limits.upper = *u;
                }
            })
        })
    }

    /// The tool transform (pose of the TCP in the tip frame), shape (4, 4).
    #[getter]
    fn tool<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| Ok(pose_to_py(py, self.inner.tool())))
    }

    /// The base pose (pose of the root link in the world), shape (4, 4).
    #[getter]
    fn base<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| Ok(pose_to_py(py, self.inner.base())))
    }

    /// A copy with another tool transform (tip <- TCP, (4, 4)).
    fn with_tool(&self, tool: &Bound<'_, PyAny>) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let tool = pose(tool, "tool")?;
            self.derived(self.inner.with_tool(tool), |t| t.tool = tool)
        })
    }

    /// A copy with another base pose (world <- root link, (4, 4)).
    fn with_base(&self, base: &Bound<'_, PyAny>) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let base = pose(base, "base")?;
            self.derived(self.inner.with_base(base), |t| t.base = base)
        })
    }

    /// A copy whose tip (the frame the tool is mounted on) is the frame called `name`.
    fn with_tip(
        &self,
        #[pyo3(from_py_with = crate::args::text)] name: PyBackedStr,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| Self::wrap(self.inner.with_tip(&name)))
    }

    /// The position of every joint of `tree_joint_names` (mimic joints included) at the
    /// joint vector `q`, shape (J,): `q` itself without mimic joints.
    fn tree_positions<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| {
            let q = vector_values(q, "joint vector")?;
            let full = self.inner.tree_positions(&q).map_err(core_err)?;
            Ok(PyArray1::from_vec(py, full))
        })
    }

    /// The constant matrix G, shape (J, n), with joint velocities `G @ v` over
    /// `tree_joint_names` (the identity without mimic joints).
    #[getter]
    fn coupling_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| {
            let g = self.inner.coupling_matrix();
            let array = Array2::from_shape_fn(g.shape(), |(r, c)| g[(r, c)]);
            Ok(PyArray2::from_owned_array(py, array))
        })
    }

    /// The model as a URDF document.
    fn to_urdf(&self) -> PyResult<String> {
        crate::guard::guarded(|| Ok(self.inner.to_urdf_string()))
    }

    /// The compiled model as text (TOML) that `Robot.from_state` reads back exactly: the same
    /// kinematics and dynamics bit for bit. Pickling uses it. (A D-H table the robot was made
    /// from is not kept: kinematic identification needs the original robot.)
    fn to_state(&self) -> PyResult<String> {
        crate::guard::guarded(|| Ok(self.inner.to_state_toml()))
    }

    /// A robot from the text `to_state` wrote.
    #[staticmethod]
    fn from_state(#[pyo3(from_py_with = crate::args::text)] text: PyBackedStr) -> PyResult<Self> {
        crate::guard::guarded(|| Self::wrap(Robot::from_state_toml(&text)))
    }

    /// Pickle support: the robot's state (`to_state()`) and the D-H table it was compiled
    /// from, if any (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// World pose of the TCP (tip frame times tool), shape (4, 4).
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| {
            let q = vector_values(q, "joint vector")?;
            let pose = self.inner.fk_matrix(&q).map_err(core_err)?;
            Ok(matrix_pose_to_py(py, &pose))
        })
    }

    /// World poses of the TCP for a batch of configurations (N, n), shape (N, 4, 4), written
    /// straight into one new array (or into `out`, a writeable C-contiguous float64 (N, 4, 4)
    /// array, which is returned). Runs without the GIL; large batches use several cores
    /// (bounded by RAYON_NUM_THREADS). Each pose equals `fk` of its row bit for bit.
    #[pyo3(signature = (qs, out=None))]
    fn fk_batch<'py>(
        &self,
        py: Python<'py>,
        qs: &Bound<'py, PyAny>,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        crate::guard::guarded(|| {
            let qs = FloatArray::rows(qs, "joint batch", self.inner.dof())?;
            let (values, rows) = (qs.values(), qs.shape()[0]);
            let robot = &self.inner;
            fill_out(py, out, &[rows, 4, 4], |flat| {
                robot.fk_batch_homogeneous_into(&values, flat)
            })
        })
    }

    /// TCP Jacobians for a batch of configurations (N, n), shape (N, 6, n), each as `jacobian`
    /// gives it (bit for bit); `frame` as in `jacobian`. Written into one new array or into
    /// `out` (writeable, C-ordered float64 (N, 6, n), returned). Runs without the GIL, in
    /// parallel (bounded by RAYON_NUM_THREADS).
    #[pyo3(signature = (qs, frame=None, out=None))]
    #[pyo3(text_signature = "($self, qs, frame='world', out=None)")]
    fn jacobian_batch<'py>(
        &self,
        py: Python<'py>,
        qs: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = crate::args::opt_text)] frame: Option<PyBackedStr>,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        crate::guard::guarded(|| {
            let frame: &str = frame.as_deref().unwrap_or("world");
            let reference = crate::args::named(frame)?;
            let n = self.inner.dof();
            let qs = FloatArray::rows(qs, "joint batch", n)?;
            let (values, rows) = (qs.values(), qs.shape()[0]);
            let robot = &self.inner;
            fill_out(py, out, &[rows, 6, n], |flat| {
                robot.jacobian_batch(&values, reference, flat)
            })
        })
    }

    /// Jacobians of the link frame called `name` for a batch of configurations (N, n), shape
    /// (N, 6, n), each as `frame_jacobian` gives it (bit for bit); `out` and threads as in
    /// `jacobian_batch`.
    #[pyo3(signature = (qs, name, frame=None, out=None))]
    #[pyo3(text_signature = "($self, qs, name, frame='world', out=None)")]
    fn frame_jacobian_batch<'py>(
        &self,
        py: Python<'py>,
        qs: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = crate::args::text)] name: PyBackedStr,
        #[pyo3(from_py_with = crate::args::opt_text)] frame: Option<PyBackedStr>,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        crate::guard::guarded(|| {
            let name: &str = &name;
            let frame: &str = frame.as_deref().unwrap_or("world");
            let reference = crate::args::named(frame)?;
            let index = self.frame(name)?;
            let n = self.inner.dof();
            let qs = FloatArray::rows(qs, "joint batch", n)?;
            let (values, rows) = (qs.values(), qs.shape()[0]);
            let robot = &self.inner;
            fill_out(py, out, &[rows, 6, n], |flat| {
                robot.frame_jacobian_batch(&values, index, reference, flat)
            })
        })
    }

    /// World poses of every link frame: a dict frame name -> (4, 4).
    fn link_poses<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        crate::guard::guarded(|| {
            let q = FloatArray::vector(q, "joint vector")?;
            let poses = self.inner.link_poses(&q.values()).map_err(core_err)?;
            let dict = PyDict::new(py);
            for (frame, pose) in self.inner.frames().iter().zip(&poses) {
                dict.set_item(&frame.name, pose_to_py(py, pose))?;
            }
            Ok(dict)
        })
    }

    /// World pose of the link frame called `name`, shape (4, 4).
    fn fk_frame<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = crate::args::text)] name: PyBackedStr,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| {
            let name: &str = &name;
            let frame = self.frame(name)?;
            let q = FloatArray::vector(q, "joint vector")?;
            let pose = self.inner.fk_frame(&q.values(), frame).map_err(core_err)?;
            Ok(pose_to_py(py, &pose))
        })
    }

    /// Geometric Jacobian of the TCP, shape (6, n), rows (vx, vy, vz, wx, wy, wz), about the
    /// TCP; `frame` chooses world-aligned ("world") or TCP ("local") axes. Fortran-ordered (as
    /// Pinocchio's Jacobians).
    #[pyo3(signature = (q, frame=None))]
    #[pyo3(text_signature = "($self, q, frame='world')")]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = crate::args::opt_text)] frame: Option<PyBackedStr>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| {
            let frame: &str = frame.as_deref().unwrap_or("world");
            let reference = crate::args::named(frame)?;
            let q = vector_values(q, "joint vector")?;
            with_jacobian_buffers(&self.inner, |data, j| {
                self.inner
                    .jacobian_into(&q, reference, data, j)
                    .map_err(core_err)?;
                Ok(matrix6x_to_py(py, j))
            })
        })
    }

    /// Geometric Jacobian of the link frame called `name`, shape (6, n), about that frame's
    /// origin, in world-aligned ("world") or that frame's ("local") axes. Fortran-ordered.
    #[pyo3(signature = (q, name, frame=None))]
    #[pyo3(text_signature = "($self, q, name, frame='world')")]
    fn frame_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = crate::args::text)] name: PyBackedStr,
        #[pyo3(from_py_with = crate::args::opt_text)] frame: Option<PyBackedStr>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| {
            let name: &str = &name;
            let frame: &str = frame.as_deref().unwrap_or("world");
            let reference = crate::args::named(frame)?;
            let index = self.frame(name)?;
            let q = vector_values(q, "joint vector")?;
            with_jacobian_buffers(&self.inner, |data, j| {
                self.inner
                    .frame_jacobian_into(&q, index, reference, data, j)
                    .map_err(core_err)?;
                Ok(matrix6x_to_py(py, j))
            })
        })
    }

    /// Yoshikawa manipulability sqrt(det(J J^T)) of the TCP.
    fn manipulability(&self, q: &Bound<'_, PyAny>) -> PyResult<f64> {
        crate::guard::guarded(|| {
            let q = FloatArray::vector(q, "joint vector")?;
            self.inner.manipulability(&q.values()).map_err(core_err)
        })
    }

    /// Whether every joint value of `q` lies within its position limits.
    fn within_limits(&self, q: &Bound<'_, PyAny>) -> PyResult<bool> {
        crate::guard::guarded(|| {
            let q = FloatArray::vector(q, "joint vector")?;
            let q = q.values();
            self.inner.check_q(&q).map_err(core_err)?;
            Ok(self.inner.within_limits(&q))
        })
    }

    /// A uniformly random configuration within the joints' sampling ranges, shape (n,); the
    /// same seed gives the same configuration.
    fn random_configuration<'py>(
        &self,
        py: Python<'py>,
        #[pyo3(from_py_with = crate::args::int)] seed: u64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            Ok(PyArray1::from_vec(
                py,
                self.inner.random_configuration(&mut rng),
            ))
        })
    }

    /// The configuration in the middle of every joint's limits (0 where unbounded), shape (n,).
    fn neutral<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_vec(py, self.inner.neutral())))
    }

    /// All closed-form inverse-kinematics solutions for the TCP pose `target` (4, 4), as a
    /// (k, n) array, nearest to `seed` first when a seed is given. Joints off the TCP chain keep
    /// the seed's values (or the neutral ones). The solver (see `ik_family`) is built on first
    /// use and cached. Raises RotcalError when the chain fits no closed-form family (use
    /// `ik_numeric`), naming the condition each family fails. An unreachable pose gives an
    /// empty (0, n) array.
    #[pyo3(signature = (target, seed=None, respect_limits=true, all_turns=false))]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        target: &Bound<'py, PyAny>,
        seed: Option<&Bound<'py, PyAny>>,
        #[pyo3(from_py_with = crate::args::flag)] respect_limits: bool,
        #[pyo3(from_py_with = crate::args::flag)] all_turns: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| {
            let solver = self.analytic()?;
            let target = matrix_pose(target, "IK target pose")?;
            let chain = *solver.chain();
            let n = self.inner.dof();
            // The values of the joints off the chain (none on a six-joint arm without a seed).
            let base = if seed.is_some() || n != chain.len() {
                self.joint_vector_or_neutral(seed, "IK seed")?
            } else {
                Vec::new()
            };
            let chain_seed: [f64; 6] =
                std::array::from_fn(|k| base.get(chain[k]).map_or(0.0, |v| *v));
            let options = IkOptions {
                seed: seed.map(|_| &chain_seed),
                respect_limits,
                all_turns,
            };
            let mut sols = Vec::with_capacity(MAX_SOLUTIONS);
            solver
                .solve_matrix_into(&target, &options, &mut sols)
                .map_err(core_err)?;
            let mut rows = Vec::with_capacity(sols.len() * n);
            for sol in &sols {
                let start = rows.len();
                if base.is_empty() {
                    rows.resize(start + n, 0.0);
                } else {
                    rows.extend_from_slice(&base);
                }
                for (k, &j) in chain.iter().enumerate() {
                    rows[start + j] = sol.q[k];
                }
            }
            Ok(rows_to_py(py, rows, n))
        })
    }

    /// The closed-form IK family of the TCP chain, e.g. "axes 2 ∥ 3 ∥ 4 parallel; axes 5 and
    /// 6 meet", or None when the robot has none (`ik` then raises with the reason).
    #[getter]
    fn ik_family(&self) -> PyResult<Option<String>> {
        crate::guard::guarded(|| Ok(self.analytic().ok().map(ClosedFormIk::family_name)))
    }

    /// Closed-form IK for a batch of TCP poses `targets` (N, 4, 4), in parallel with the GIL
    /// released. Returns `(solutions, counts)`: solutions (N, 8, n) with the `counts[i]`
    /// solutions of target i first (nearest to the seed first when seeded) and NaN rows after
    /// them; counts (N,) uint32. `seed` is one joint vector (n,) or one per target (N, n);
    /// joints off the TCP chain keep its (or the neutral) values. `out`: an optional (N, 8, n)
    /// C-contiguous float64 array to write the solutions into.
    #[pyo3(signature = (targets, seed=None, respect_limits=true, out=None))]
    fn ik_batch<'py>(
        &self,
        py: Python<'py>,
        targets: &Bound<'py, PyAny>,
        seed: Option<&Bound<'py, PyAny>>,
        #[pyo3(from_py_with = crate::args::flag)] respect_limits: bool,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<ArrayAndCodes<'py, u32>> {
        crate::guard::guarded(|| {
            let solver = self.analytic()?;
            let targets = pose_batch(targets)?;
            let rows = targets.shape()[0];
            let n = self.inner.dof();
            let (start, per_target) = self.batch_starts(seed, rows, "IK seed")?;
            let mut counts = vec![0u32; rows];
            let options = IkOptions {
                respect_limits,
                ..IkOptions::default()
            };
            let start = BatchStart {
                values: &start,
                per_target,
                seeded: seed.is_some(),
            };
            let values = targets.values();
            let array = fill_out(py, out, &[rows, MAX_SOLUTIONS, n], |flat| {
                solver.solve_batch_into(&values, start, &options, flat, &mut counts)
            })?;
            let counts = PyArray1::from_vec(py, counts);
            Ok((array, counts))
        })
    }

    /// Numeric IK for a batch of TCP poses `targets` (N, 4, 4), in parallel with the GIL
    /// released; options as `ik_numeric`, `q0` one start (n,) or one per target (N, n). Target
    /// i restarts from the sampler seeded with `seed + i` (results do not depend on the thread
    /// count). Returns `(q, status)`: q (N, n) and status (N,) uint8 codes: 0 solved,
    /// 1 unreachable, 2 joint_limits, 3 iteration_limit. `out`: an optional (N, n)
    /// C-contiguous float64 array for q.
    #[pyo3(signature = (targets, q0=None, seed=0, max_iterations=60, max_restarts=100,
                        position_tolerance=1e-9, orientation_tolerance=1e-9, respect_limits=true,
                        out=None))]
    #[allow(clippy::too_many_arguments)]
    fn ik_numeric_batch<'py>(
        &self,
        py: Python<'py>,
        targets: &Bound<'py, PyAny>,
        q0: Option<&Bound<'py, PyAny>>,
        #[pyo3(from_py_with = crate::args::int)] seed: u64,
        #[pyo3(from_py_with = crate::args::int)] max_iterations: usize,
        #[pyo3(from_py_with = crate::args::int)] max_restarts: usize,
        #[pyo3(from_py_with = crate::args::real)] position_tolerance: f64,
        #[pyo3(from_py_with = crate::args::real)] orientation_tolerance: f64,
        #[pyo3(from_py_with = crate::args::flag)] respect_limits: bool,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<ArrayAndCodes<'py, u8>> {
        crate::guard::guarded(|| {
            let targets = pose_batch(targets)?;
            let rows = targets.shape()[0];
            let n = self.inner.dof();
            let (starts, _) = self.batch_starts(q0, rows, "IK start configuration")?;
            let options = NumericIkOptions {
                position_tolerance,
                orientation_tolerance,
                max_iterations,
                max_restarts,
                seed,
                respect_limits,
            };
            let mut status = vec![IkStatus::IterationLimit; rows];
            let values = targets.values();
            let robot = &self.inner;
            let array = fill_out(py, out, &[rows, n], |flat| {
                robot.ik_numeric_batch_into(&values, &starts, &options, flat, &mut status)
            })?;
            let codes: Vec<u8> = status.iter().map(|s| *s as u8).collect();
            Ok((array, PyArray1::from_vec(py, codes)))
        })
    }

    /// Numeric inverse kinematics (Levenberg–Marquardt with joint limits and seeded random
    /// restarts) for the TCP pose `target` (4, 4), from `q0` (default: the neutral pose).
    /// Returns an `IkResult`; it says whether it solved and, if not, why ("unreachable",
    /// "joint_limits", "iteration_limit").
    #[pyo3(signature = (target, q0=None, seed=0, max_iterations=60, max_restarts=100,
                        position_tolerance=1e-9, orientation_tolerance=1e-9, respect_limits=true))]
    #[allow(clippy::too_many_arguments)]
    fn ik_numeric(
        &self,
        py: Python<'_>,
        target: &Bound<'_, PyAny>,
        q0: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = crate::args::int)] seed: u64,
        #[pyo3(from_py_with = crate::args::int)] max_iterations: usize,
        #[pyo3(from_py_with = crate::args::int)] max_restarts: usize,
        #[pyo3(from_py_with = crate::args::real)] position_tolerance: f64,
        #[pyo3(from_py_with = crate::args::real)] orientation_tolerance: f64,
        #[pyo3(from_py_with = crate::args::flag)] respect_limits: bool,
    ) -> PyResult<PyIkResult> {
        crate::guard::guarded(|| {
            let target = pose(target, "IK target pose")?;
            let start = self.joint_vector_or_neutral(q0, "IK start configuration")?;
            let options = NumericIkOptions {
                position_tolerance,
                orientation_tolerance,
                max_iterations,
                max_restarts,
                seed,
                respect_limits,
            };
            let robot = &self.inner;
            let result = py
                .detach(|| robot.ik_numeric(&target, &start, &options))
                .map_err(core_err)?;
            Ok(PyIkResult { inner: result })
        })
    }

    /// A straight-line Cartesian path (linear position, SLERP orientation) from the TCP pose
    /// at `q_start` to `goal` (4, 4), sampled at most `max_translation` m and `max_rotation` rad
    /// apart and mapped to joint space on the start's solution branch: an (N, n) array. Raises
    /// RotcalError at the first sample that is unreachable or would jump branches (more than
    /// `max_joint_step` in one sample).
    #[pyo3(signature = (q_start, goal, max_translation=0.005, max_rotation=0.01, max_joint_step=0.25))]
    fn cartesian_path<'py>(
        &self,
        py: Python<'py>,
        q_start: &Bound<'py, PyAny>,
        goal: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = crate::args::real)] max_translation: f64,
        #[pyo3(from_py_with = crate::args::real)] max_rotation: f64,
        #[pyo3(from_py_with = crate::args::real)] max_joint_step: f64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| {
            let start = self.joint_vector_or_neutral(Some(q_start), "path start configuration")?;
            let goal = pose(goal, "path goal pose")?;
            let robot = &self.inner;
            let qs = py
                .detach(|| {
                    let from = robot.fk(&start)?;
                    let poses = cartesian::linear_path_with_resolution(
                        &from,
                        &goal,
                        max_translation,
                        max_rotation,
                    )?;
                    let options = CartesianOptions {
                        max_joint_step,
                        ..CartesianOptions::default()
                    };
                    cartesian::joint_path(robot, &poses, &start, &options)
                })
                .map_err(core_err)?;
            let n = robot.dof();
            let flat: Vec<f64> = qs.concat();
            Ok(Array2::from_shape_vec((qs.len(), n), flat)
                .map_err(|e| RotcalValueError::new_err(e.to_string()))?
                .into_pyarray(py))
        })
    }

    /// `Robot(name=..., dof=..., tip=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "Robot(name='{}', dof={}, tip='{}')",
                self.inner.name(),
                self.inner.dof(),
                self.tip()?
            ))
        })
    }
}

/// The outcome of `Robot.ik_numeric`.
#[pyclass(name = "IkResult", module = "rotcal", frozen)]
pub struct PyIkResult {
    inner: NumericIkResult,
}

crate::pickling::pickle_inner!(PyIkResult, "IkResult", NumericIkResult);

#[pymethods]
impl PyIkResult {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// The best configuration found, shape (n,).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.inner.q)))
    }

    /// Whether the pose was reached within the tolerances (and limits).
    #[getter]
    fn solved(&self) -> PyResult<bool> {
        crate::guard::guarded(|| Ok(self.inner.solved()))
    }

    /// "solved", "unreachable", "joint_limits" or "iteration_limit".
    #[getter]
    fn status(&self) -> PyResult<&'static str> {
        crate::guard::guarded(|| {
            Ok(match self.inner.status {
                IkStatus::Solved => "solved",
                IkStatus::Unreachable => "unreachable",
                IkStatus::JointLimits => "joint_limits",
                IkStatus::IterationLimit => "iteration_limit",
            })
        })
    }

    /// Remaining position error (m).
    #[getter]
    fn position_error(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.inner.position_error))
    }

    /// Remaining orientation error (rad).
    #[getter]
    fn orientation_error(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.inner.orientation_error))
    }

    /// Iterations over all attempts.
    #[getter]
    fn iterations(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.iterations))
    }

    /// Random restarts used.
    #[getter]
    fn restarts(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.restarts))
    }

    /// `IkResult(status=..., position_error=..., orientation_error=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "IkResult(status='{}', position_error={:.3e}, orientation_error={:.3e})",
                self.status()?,
                self.inner.position_error,
                self.inner.orientation_error
            ))
        })
    }
}
