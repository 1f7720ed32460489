//! Bindings of `rotcal_core::Robot`: loading models (URDF, modified / standard D-H, TOML,
//! built-ins), the model's properties, forward kinematics and Jacobians.
//!
//! Each kinematic query is one method of [`PyRobot`] that converts its arguments with
//! [`crate::convert`], calls the core and converts the result back; further queries of the
//! core (inverse kinematics, dynamics) are added here the same way, one method each.

use std::path::PathBuf;

use nalgebra::Isometry3;
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rotcal_core::model::dh::{DhConvention, DhRow, DhTable};
use rotcal_core::model::urdf::{load_urdf_file, MissingMeshPolicy, UrdfOptions};
use rotcal_core::{JacobianFrame, JointKind, JointLimits, Robot};

use crate::convert::{
    homogeneous_to_py, matrix6x_to_py, pose, pose_to_py, push_homogeneous, shape_text, FloatArray,
};
use crate::{core_err, RotcalError};

/// Adds the robot bindings to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    m.add_function(wrap_pyfunction!(rotcal6, m)?)
}

/// The default arm rotcal6 (paper Table 1, modified D-H): 6 revolute joints, d1 = 0.400,
/// a1 = 0.150, a2 = 0.450, a3 = 0.035, d4 = 0.420, d6 = 0.080 m.
#[pyfunction]
fn rotcal6() -> PyRobot {
    PyRobot {
        inner: rotcal_core::robots::rotcal6(),
    }
}

/// An immutable robot model (a kinematic tree with a base pose, a tip frame and a tool).
///
/// Poses are (4, 4) float64 homogeneous matrices, joint vectors (n,) arrays in the order of
/// `joint_names`, batches (N, n) arrays; SI units (m, rad).
#[pyclass(name = "Robot", module = "rotcal", frozen)]
pub struct PyRobot {
    inner: Robot,
}

impl PyRobot {
    fn wrap(inner: rotcal_core::Result<Robot>) -> PyResult<Self> {
        inner.map(|inner| Self { inner }).map_err(core_err)
    }

    fn frame(&self, name: &str) -> PyResult<usize> {
        self.inner.frame_index(name).map_err(core_err)
    }
}

/// Parses a Jacobian reference frame name.
fn jacobian_frame(name: &str) -> PyResult<JacobianFrame> {
    match name {
        "world" => Ok(JacobianFrame::World),
        "local" => Ok(JacobianFrame::Local),
        other => Err(RotcalError::new_err(format!(
            "Jacobian frame must be 'world' or 'local', got '{other}'"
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
            return Err(RotcalError::new_err(format!(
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

/// One D-H row from a dict with keys `a`, `alpha`, `d` (required), `theta_offset`, `name`,
/// `type`, `lower`, `upper`, `velocity`, `effort`.
fn dh_row_from_dict(i: usize, dict: &Bound<'_, PyDict>) -> PyResult<DhRow> {
    let bad = |detail: String| RotcalError::new_err(format!("D-H row {}: {detail}", i + 1));
    let number = |key: &str, v: &Bound<'_, PyAny>| {
        v.extract::<f64>()
            .map_err(|_| bad(format!("'{key}' must be a number, got {v:?}")))
    };
    let (mut a, mut alpha, mut d) = (None, None, None);
    let mut row = DhRow::revolute(
        format!("joint_{}", i + 1),
        0.0,
        0.0,
        0.0,
        0.0,
        JointLimits::unbounded(),
    );
    for (k, v) in dict.iter() {
        let key: String = k
            .extract()
            .map_err(|_| bad(format!("keys must be strings, got {k:?}")))?;
        match key.as_str() {
            "a" => a = Some(number(&key, &v)?),
            "alpha" => alpha = Some(number(&key, &v)?),
            "d" => d = Some(number(&key, &v)?),
            "theta_offset" => row.theta_offset = number(&key, &v)?,
            "lower" => row.limits.lower = number(&key, &v)?,
            "upper" => row.limits.upper = number(&key, &v)?,
            "velocity" => row.limits.velocity = number(&key, &v)?,
            "effort" => row.limits.effort = number(&key, &v)?,
            "name" => {
                row.name = v
                    .extract()
                    .map_err(|_| bad(format!("'name' must be a string, got {v:?}")))?
            }
            "type" => {
                row.kind = match v.extract::<String>().ok().as_deref() {
                    Some("revolute") => JointKind::Revolute,
                    Some("prismatic") => JointKind::Prismatic,
                    _ => {
                        return Err(bad(format!(
                            "'type' must be 'revolute' or 'prismatic', got {v:?}"
                        )))
                    }
                }
            }
            other => {
                return Err(bad(format!(
                    "unknown key '{other}' (expected a, alpha, d, theta_offset, name, type, \
                     lower, upper, velocity, effort)"
                )))
            }
        }
    }
    let missing = |key: &str| bad(format!("missing key '{key}'"));
    row.a = a.ok_or_else(|| missing("a"))?;
    row.alpha = alpha.ok_or_else(|| missing("alpha"))?;
    row.d = d.ok_or_else(|| missing("d"))?;
    Ok(row)
}

/// A robot from a D-H table given from Python.
fn from_table(
    convention: DhConvention,
    rows: &Bound<'_, PyAny>,
    name: &str,
    tool: Option<&Bound<'_, PyAny>>,
    base: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyRobot> {
    let table = DhTable {
        name: name.to_string(),
        convention,
        rows: dh_rows(rows)?,
        base: pose_or_identity(base, "base")?,
        tool: pose_or_identity(tool, "tool")?,
        base_inertia: None,
        base_collision: Vec::new(),
    };
    PyRobot::wrap(table.to_robot())
}

#[pymethods]
impl PyRobot {
    /// Loads a URDF file. `package_dirs` are the search roots of `package://` paths; with
    /// `skip_missing_meshes` a mesh that cannot be found is dropped instead of failing; `tip`
    /// names the frame the tool is mounted on (default: the end of the longest chain).
    #[staticmethod]
    #[pyo3(signature = (path, package_dirs=None, skip_missing_meshes=false, tip=None))]
    fn from_urdf(
        path: PathBuf,
        package_dirs: Option<Vec<PathBuf>>,
        skip_missing_meshes: bool,
        tip: Option<String>,
    ) -> PyResult<Self> {
        let options = UrdfOptions {
            package_dirs: package_dirs.unwrap_or_default(),
            missing_meshes: if skip_missing_meshes {
                MissingMeshPolicy::Skip
            } else {
                MissingMeshPolicy::Error
            },
            tip,
        };
        Self::wrap(load_urdf_file(path, &options).map(|load| load.robot))
    }

    /// A robot from a modified (Craig) D-H table: row i is
    /// RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i).
    #[staticmethod]
    #[pyo3(signature = (rows, name="robot", tool=None, base=None))]
    fn from_mdh(
        rows: &Bound<'_, PyAny>,
        name: &str,
        tool: Option<&Bound<'_, PyAny>>,
        base: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        from_table(DhConvention::Modified, rows, name, tool, base)
    }

    /// A robot from a standard (distal) D-H table: row i is
    /// RotZ(theta_i) TransZ(d_i) TransX(a_i) RotX(alpha_i).
    #[staticmethod]
    #[pyo3(signature = (rows, name="robot", tool=None, base=None))]
    fn from_dh(
        rows: &Bound<'_, PyAny>,
        name: &str,
        tool: Option<&Bound<'_, PyAny>>,
        base: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        from_table(DhConvention::Standard, rows, name, tool, base)
    }

    /// Loads a D-H description from a TOML file (the format of `data/rotcal6.toml`).
    #[staticmethod]
    fn from_toml(path: PathBuf) -> PyResult<Self> {
        Self::wrap(DhTable::from_toml_file(path).and_then(|t| t.to_robot()))
    }

    /// The robot's name.
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// Number of movable joints (length of a joint vector).
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Joint names in joint-vector order.
    #[getter]
    fn joint_names(&self) -> Vec<&str> {
        self.inner.joint_names()
    }

    /// Names of every link frame.
    #[getter]
    fn frame_names(&self) -> Vec<&str> {
        self.inner
            .frames()
            .iter()
            .map(|f| f.name.as_str())
            .collect()
    }

    /// Name of the tip frame (the flange the tool is mounted on).
    #[getter]
    fn tip(&self) -> &str {
        &self.inner.frames()[self.inner.tip()].name
    }

    /// Lower position limits, shape (n,) (-inf where unbounded).
    #[getter]
    fn lower_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.position_limits().0)
    }

    /// Upper position limits, shape (n,) (inf where unbounded).
    #[getter]
    fn upper_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.position_limits().1)
    }

    /// The tool transform (pose of the TCP in the tip frame), shape (4, 4).
    #[getter]
    fn tool<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        pose_to_py(py, self.inner.tool())
    }

    /// The base pose (pose of the root link in the world), shape (4, 4).
    #[getter]
    fn base<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        pose_to_py(py, self.inner.base())
    }

    /// A copy with another tool transform (tip <- TCP, (4, 4)).
    fn with_tool(&self, tool: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::wrap(self.inner.with_tool(pose(tool, "tool")?))
    }

    /// A copy with another base pose (world <- root link, (4, 4)).
    fn with_base(&self, base: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::wrap(self.inner.with_base(pose(base, "base")?))
    }

    /// A copy whose tip (the frame the tool is mounted on) is the frame called `name`.
    fn with_tip(&self, name: &str) -> PyResult<Self> {
        Self::wrap(self.inner.with_tip(name))
    }

    /// The model as a URDF document.
    fn to_urdf(&self) -> String {
        self.inner.to_urdf_string()
    }

    /// World pose of the TCP (tip frame times tool), shape (4, 4).
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = FloatArray::vector(q, "joint vector")?;
        let pose = self.inner.fk(&q.values()).map_err(core_err)?;
        Ok(pose_to_py(py, &pose))
    }

    /// World poses of the TCP for a batch of configurations (N, n), shape (N, 4, 4). Runs
    /// without the GIL.
    fn fk_batch<'py>(
        &self,
        py: Python<'py>,
        qs: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let qs = FloatArray::rows(qs, "joint batch", self.inner.dof())?;
        let values = qs.values();
        let robot = &self.inner;
        let flat = py
            .detach(|| {
                robot.fk_batch(&values).map(|poses| {
                    let mut flat = Vec::with_capacity(16 * poses.len());
                    poses.iter().for_each(|p| push_homogeneous(p, &mut flat));
                    flat
                })
            })
            .map_err(core_err)?;
        Ok(homogeneous_to_py(py, flat))
    }

    /// World poses of every link frame: a dict frame name -> (4, 4).
    fn link_poses<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let q = FloatArray::vector(q, "joint vector")?;
        let poses = self.inner.link_poses(&q.values()).map_err(core_err)?;
        let dict = PyDict::new(py);
        for (frame, pose) in self.inner.frames().iter().zip(&poses) {
            dict.set_item(&frame.name, pose_to_py(py, pose))?;
        }
        Ok(dict)
    }

    /// World pose of the link frame called `name`, shape (4, 4).
    fn fk_frame<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        name: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let frame = self.frame(name)?;
        let q = FloatArray::vector(q, "joint vector")?;
        let pose = self.inner.fk_frame(&q.values(), frame).map_err(core_err)?;
        Ok(pose_to_py(py, &pose))
    }

    /// Geometric Jacobian of the TCP, shape (6, n), rows (vx, vy, vz, wx, wy, wz), about the
    /// TCP; `frame` chooses world-aligned ("world") or TCP ("local") axes.
    #[pyo3(signature = (q, frame="world"))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let reference = jacobian_frame(frame)?;
        let q = FloatArray::vector(q, "joint vector")?;
        let j = self
            .inner
            .jacobian(&q.values(), reference)
            .map_err(core_err)?;
        Ok(matrix6x_to_py(py, &j))
    }

    /// Geometric Jacobian of the link frame called `name`, shape (6, n), about that frame's
    /// origin, in world-aligned ("world") or that frame's ("local") axes.
    #[pyo3(signature = (q, name, frame="world"))]
    fn frame_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        name: &str,
        frame: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let reference = jacobian_frame(frame)?;
        let index = self.frame(name)?;
        let q = FloatArray::vector(q, "joint vector")?;
        let j = self
            .inner
            .frame_jacobian(&q.values(), index, reference)
            .map_err(core_err)?;
        Ok(matrix6x_to_py(py, &j))
    }

    /// Yoshikawa manipulability sqrt(det(J J^T)) of the TCP.
    fn manipulability(&self, q: &Bound<'_, PyAny>) -> PyResult<f64> {
        let q = FloatArray::vector(q, "joint vector")?;
        self.inner.manipulability(&q.values()).map_err(core_err)
    }

    /// Whether every joint value of `q` lies within its position limits.
    fn within_limits(&self, q: &Bound<'_, PyAny>) -> PyResult<bool> {
        let q = FloatArray::vector(q, "joint vector")?;
        let q = q.values();
        self.inner.check_q(&q).map_err(core_err)?;
        Ok(self.inner.within_limits(&q))
    }

    /// A uniformly random configuration within the joints' sampling ranges, shape (n,); the
    /// same seed gives the same configuration.
    fn random_configuration<'py>(&self, py: Python<'py>, seed: u64) -> Bound<'py, PyArray1<f64>> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        PyArray1::from_vec(py, self.inner.random_configuration(&mut rng))
    }

    /// The configuration in the middle of every joint's limits (0 where unbounded), shape (n,).
    fn neutral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.neutral())
    }

    /// `Robot(name=..., dof=..., tip=...)`.
    fn __repr__(&self) -> String {
        format!(
            "Robot(name='{}', dof={}, tip='{}')",
            self.inner.name(),
            self.inner.dof(),
            self.tip()
        )
    }
}
