//! Bindings of the rigid-body dynamics of `rotcal_core` (Pinocchio-style free functions that
//! take the robot first): inverse dynamics, mass matrix, gravity, Coriolis, forward dynamics,
//! and their batch forms over `(N, n)` arrays.
//!
//! The payload, gravity, friction and TCP wrench are keyword arguments of each call, passed to
//! the core as a `DynamicsOptions` value. Single-sample calls use per-thread work buffers (no
//! lock); batch calls release the GIL and run in parallel in the core (`rotcal_core::batch`).

use std::cell::RefCell;

use nalgebra::{DMatrix, Matrix3, Vector3, Vector6};
use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedStr;
use pyo3::types::PyDict;
use rotcal_core::batch::ForwardMethod;
use rotcal_core::{DynamicsData, DynamicsOptions, Inertia, Robot};

use crate::convert::{fill_out, shape_text, vector3, vector_values, FloatArray};
use crate::robot::PyRobot;
use crate::{core_err, RotcalValueError};

/// Adds the dynamics functions to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(rnea, m)?)?;
    m.add_function(wrap_pyfunction!(mass_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(gravity_torque, m)?)?;
    m.add_function(wrap_pyfunction!(nonlinear_effects, m)?)?;
    m.add_function(wrap_pyfunction!(coriolis_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(mechanical_energy, m)?)?;
    m.add_function(wrap_pyfunction!(forward_dynamics, m)?)?;
    m.add_function(wrap_pyfunction!(rnea_batch, m)?)?;
    m.add_function(wrap_pyfunction!(gravity_batch, m)?)?;
    m.add_function(wrap_pyfunction!(mass_matrix_batch, m)?)?;
    m.add_function(wrap_pyfunction!(forward_dynamics_batch, m)?)
}

/// A payload from a dict `{"mass": m, "com": (3,), "inertia": (3, 3)}` (centre of mass and
/// inertia about it, in the TCP frame; `com` and `inertia` default to zero).
fn payload(obj: &Bound<'_, PyAny>) -> PyResult<Inertia> {
    let dict = obj.cast::<PyDict>().map_err(|_| {
        RotcalValueError::new_err("payload: expected a dict with 'mass', 'com', 'inertia'")
    })?;
    for key in dict.keys() {
        let k: String = key.extract()?;
        if !matches!(k.as_str(), "mass" | "com" | "inertia") {
            return Err(RotcalValueError::new_err(format!(
                "payload: unknown key '{k}' (mass, com, inertia)"
            )));
        }
    }
    let mass: f64 = dict
        .get_item("mass")?
        .ok_or_else(|| RotcalValueError::new_err("payload: 'mass' is required"))?
        .extract()
        .map_err(|_| RotcalValueError::new_err("payload: 'mass' must be a number"))?;
    let com = match dict.get_item("com")? {
        Some(c) => vector3(&c, "payload com")?,
        None => Vector3::zeros(),
    };
    let inertia = match dict.get_item("inertia")? {
        Some(i) => {
            let a = FloatArray::extract(&i, "payload inertia")?;
            if a.shape() != [3, 3] {
                return Err(RotcalValueError::new_err(format!(
                    "payload inertia: expected shape (3, 3), got {}",
                    shape_text(a.shape())
                )));
            }
            Matrix3::from_row_slice(&a.values())
        }
        None => Matrix3::zeros(),
    };
    Inertia::new(mass, com, inertia).map_err(core_err)
}

/// The settings of one call, from its keyword arguments: standard gravity, no payload, no
/// friction and no wrench unless given.
pub(crate) fn options(
    gravity: Option<&Bound<'_, PyAny>>,
    payload: Option<&Bound<'_, PyAny>>,
    friction: bool,
    tcp_wrench: Option<&Bound<'_, PyAny>>,
) -> PyResult<DynamicsOptions> {
    let mut o = DynamicsOptions::default();
    if let Some(g) = gravity {
        o.set_gravity(vector3(g, "gravity")?).map_err(core_err)?;
    }
    if let Some(p) = payload {
        o.set_payload(Some(self::payload(p)?)).map_err(core_err)?;
    }
    o.set_friction(friction);
    if let Some(w) = tcp_wrench {
        let a = FloatArray::vector(w, "TCP wrench")?;
        let v = a.values();
        if v.len() != 6 {
            return Err(RotcalValueError::new_err(format!(
                "TCP wrench: expected 6 values (fx fy fz mx my mz), got {}",
                v.len()
            )));
        }
        o.set_tcp_wrench(Some(Vector6::from_column_slice(&v)))
            .map_err(core_err)?;
    }
    Ok(o)
}

/// Work buffers of recently used models kept per thread.
const SCRATCH_MODELS: usize = 4;

thread_local! {
    /// Per-thread dynamics work buffers of the single-sample functions, one per recent model
    /// (no lock: each thread has its own).
    static SCRATCH: RefCell<Vec<DynamicsData>> = const { RefCell::new(Vec::new()) };
}

/// Runs `f` with this thread's work buffers for `robot` (fresh ones if the thread's are in
/// use, e.g. by a call re-entered from a finalizer).
fn with_data<R>(robot: &Robot, f: impl FnOnce(&mut DynamicsData) -> R) -> R {
    SCRATCH.with(|cell| match cell.try_borrow_mut() {
        Ok(mut cache) => {
            let k = match cache.iter().position(|d| d.is_for(robot)) {
                Some(k) => k,
                None => {
                    if cache.len() == SCRATCH_MODELS {
                        cache.remove(0);
                    }
                    cache.push(robot.dynamics_data());
                    cache.len() - 1
                }
            };
            f(&mut cache[k])
        }
        Err(_) => f(&mut robot.dynamics_data()),
    })
}

/// A square matrix as a new `(n, n)` array; `symmetric` ones are copied as they are stored.
#[allow(clippy::expect_used, reason = "a square matrix holds n * n values")]
fn square_to_py<'py>(
    py: Python<'py>,
    m: &DMatrix<f64>,
    symmetric: bool,
) -> Bound<'py, PyArray2<f64>> {
    let n = m.nrows();
    if symmetric {
        // Column-major storage of a symmetric matrix is its row-major one.
        let flat =
            numpy::ndarray::ArrayView2::from_shape((n, n), m.as_slice()).expect("n * n values");
        return PyArray2::from_array(py, &flat);
    }
    PyArray2::from_owned_array(py, Array2::from_shape_fn((n, n), |(r, c)| m[(r, c)]))
}

/// The forward-dynamics method named `method` (default `"cholesky"`).
fn forward_method(method: Option<&str>) -> PyResult<ForwardMethod> {
    method.map_or(Ok(ForwardMethod::default()), crate::args::named)
}

/// Inverse dynamics by recursive Newton–Euler: the joint torques (n,) that produce the joint
/// accelerations `a` at positions `q` and velocities `v`, with gravity (world frame, default
/// [0, 0, -9.81]), an optional payload at the TCP, optional viscous + Coulomb friction, and an
/// optional wrench (fx, fy, fz, mx, my, mz; world axes) applied to the robot at the TCP.
#[pyfunction]
#[pyo3(signature = (robot, q, v, a, *, gravity=None, payload=None, friction=false, tcp_wrench=None))]
#[allow(clippy::too_many_arguments)]
fn rnea<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = crate::args::class)] robot: PyRef<'_, PyRobot>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    a: &Bound<'py, PyAny>,
    gravity: Option<&Bound<'py, PyAny>>,
    payload: Option<&Bound<'py, PyAny>>,
    #[pyo3(from_py_with = crate::args::flag)] friction: bool,
    tcp_wrench: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    crate::guard::guarded(|| {
        let robot: &PyRobot = &robot;
        let o = options(gravity, payload, friction, tcp_wrench)?;
        let (q, v, a) = (
            vector_values(q, "q")?,
            vector_values(v, "v")?,
            vector_values(a, "a")?,
        );
        let r = &robot.inner;
        with_data(r, |data| {
            let tau = r.rnea(&q, &v, &a, &o, data);
            Ok(PyArray1::from_slice(py, tau.map_err(core_err)?))
        })
    })
}

/// Joint-space mass matrix M(q) (n, n) by the composite-rigid-body algorithm, payload included.
#[pyfunction]
#[pyo3(signature = (robot, q, *, payload=None))]
fn mass_matrix<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = crate::args::class)] robot: PyRef<'_, PyRobot>,
    q: &Bound<'py, PyAny>,
    payload: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    crate::guard::guarded(|| {
        let robot: &PyRobot = &robot;
        let o = options(None, payload, false, None)?;
        let q = vector_values(q, "q")?;
        let r = &robot.inner;
        with_data(r, |data| {
            let m = r.mass_matrix(&q, &o, data).map_err(core_err)?;
            Ok(square_to_py(py, m, true))
        })
    })
}

/// Gravity torque G(q) (n,).
#[pyfunction]
#[pyo3(signature = (robot, q, *, gravity=None, payload=None))]
fn gravity_torque<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = crate::args::class)] robot: PyRef<'_, PyRobot>,
    q: &Bound<'py, PyAny>,
    gravity: Option<&Bound<'py, PyAny>>,
    payload: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    crate::guard::guarded(|| {
        let robot: &PyRobot = &robot;
        let o = options(gravity, payload, false, None)?;
        let q = vector_values(q, "q")?;
        let r = &robot.inner;
        with_data(r, |data| {
            let g = r.gravity_torque(&q, &o, data).map_err(core_err)?;
            Ok(PyArray1::from_slice(py, g))
        })
    })
}

/// The mechanical energy at `(q, v)`: `(kinetic, potential)` in J, the kinetic energy
/// `½ vᵀ M(q) v` and the gravitational potential energy `−Σ mᵢ g·cᵢ` (zero at the world
/// origin), payload included (Pinocchio's `computeKineticEnergy` and
/// `computePotentialEnergy`).
#[pyfunction]
#[pyo3(signature = (robot, q, v, *, gravity=None, payload=None))]
fn mechanical_energy<'py>(
    #[pyo3(from_py_with = crate::args::class)] robot: PyRef<'_, PyRobot>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    gravity: Option<&Bound<'py, PyAny>>,
    payload: Option<&Bound<'py, PyAny>>,
) -> PyResult<(f64, f64)> {
    crate::guard::guarded(|| {
        let robot: &PyRobot = &robot;
        let o = options(gravity, payload, false, None)?;
        let (q, v) = (vector_values(q, "q")?, vector_values(v, "v")?);
        let r = &robot.inner;
        with_data(r, |data| {
            let e = r.mechanical_energy(&q, &v, &o, data).map_err(core_err)?;
            Ok((e.kinetic, e.potential))
        })
    })
}

/// Nonlinear effects C(q, v) v + G(q) (n,).
#[pyfunction]
#[pyo3(signature = (robot, q, v, *, gravity=None, payload=None))]
fn nonlinear_effects<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = crate::args::class)] robot: PyRef<'_, PyRobot>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    gravity: Option<&Bound<'py, PyAny>>,
    payload: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    crate::guard::guarded(|| {
        let robot: &PyRobot = &robot;
        let o = options(gravity, payload, false, None)?;
        let (q, v) = (vector_values(q, "q")?, vector_values(v, "v")?);
        let r = &robot.inner;
        with_data(r, |data| {
            let h = r.nonlinear_effects(&q, &v, &o, data).map_err(core_err)?;
            Ok(PyArray1::from_slice(py, h))
        })
    })
}

/// The Coriolis matrix C(q, v) (n, n), with `Ṁ − 2C` skew-symmetric.
#[pyfunction]
#[pyo3(signature = (robot, q, v, *, payload=None))]
fn coriolis_matrix<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = crate::args::class)] robot: PyRef<'_, PyRobot>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    payload: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    crate::guard::guarded(|| {
        let robot: &PyRobot = &robot;
        let o = options(None, payload, false, None)?;
        let (q, v) = (vector_values(q, "q")?, vector_values(v, "v")?);
        let r = &robot.inner;
        with_data(r, |data| {
            let c = r.coriolis_matrix(&q, &v, &o, data).map_err(core_err)?;
            Ok(square_to_py(py, c, false))
        })
    })
}

/// Forward dynamics: joint accelerations (n,) under torques `tau`, by Cholesky of M
/// (`method="cholesky"`, eq. 25 of the paper) or the articulated-body algorithm (`"aba"`,
/// refused for a robot with mimic joints).
#[pyfunction]
#[pyo3(signature = (robot, q, v, tau, *, method=None, gravity=None, payload=None, friction=false, tcp_wrench=None))]
#[pyo3(
    text_signature = "(robot, q, v, tau, *, method='cholesky', gravity=None, payload=None, friction=False, tcp_wrench=None)"
)]
#[allow(clippy::too_many_arguments)]
fn forward_dynamics<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = crate::args::class)] robot: PyRef<'_, PyRobot>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    tau: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = crate::args::opt_text)] method: Option<PyBackedStr>,
    gravity: Option<&Bound<'py, PyAny>>,
    payload: Option<&Bound<'py, PyAny>>,
    #[pyo3(from_py_with = crate::args::flag)] friction: bool,
    tcp_wrench: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    crate::guard::guarded(|| {
        let robot: &PyRobot = &robot;
        let method = forward_method(method.as_deref())?;
        let o = options(gravity, payload, friction, tcp_wrench)?;
        let (q, v, tau) = (
            vector_values(q, "q")?,
            vector_values(v, "v")?,
            vector_values(tau, "tau")?,
        );
        let r = &robot.inner;
        with_data(r, |data| {
            let qdd = match method {
                ForwardMethod::Cholesky => r.forward_dynamics(&q, &v, &tau, &o, data),
                ForwardMethod::Aba => r.aba(&q, &v, &tau, &o, data),
            };
            Ok(PyArray1::from_slice(py, qdd.map_err(core_err)?))
        })
    })
}

/// A batch argument `(N, n)`; with `rows`, it must have that many rows (those of `q`).
pub(crate) fn batch<'py>(
    obj: &Bound<'py, PyAny>,
    what: &str,
    n: usize,
    rows: Option<usize>,
) -> PyResult<FloatArray<'py>> {
    let a = FloatArray::rows(obj, what, n)?;
    match rows {
        Some(r) if a.shape()[0] != r => Err(RotcalValueError::new_err(format!(
            "{what}: expected shape ({r}, {n}) like q, got {}",
            shape_text(a.shape())
        ))),
        _ => Ok(a),
    }
}

/// Inverse dynamics for a batch: torques (N, n) for rows of `q`, `v`, `a` (N, n), with the
/// settings of `rnea`. Written into one new array, or into `out` (a writeable, C-ordered
/// float64 (N, n) array, which is returned). Runs without the GIL, in parallel (bounded by
/// RAYON_NUM_THREADS); each row equals `rnea` on that row bit for bit.
#[pyfunction]
#[pyo3(signature = (robot, q, v, a, *, gravity=None, payload=None, friction=false, tcp_wrench=None, out=None))]
#[allow(clippy::too_many_arguments)]
fn rnea_batch<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = crate::args::class)] robot: PyRef<'_, PyRobot>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    a: &Bound<'py, PyAny>,
    gravity: Option<&Bound<'py, PyAny>>,
    payload: Option<&Bound<'py, PyAny>>,
    #[pyo3(from_py_with = crate::args::flag)] friction: bool,
    tcp_wrench: Option<&Bound<'py, PyAny>>,
    out: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    crate::guard::guarded(|| {
        let robot: &PyRobot = &robot;
        let o = options(gravity, payload, friction, tcp_wrench)?;
        let (r, n) = (&robot.inner, robot.inner.dof());
        let q = batch(q, "q", n, None)?;
        let rows = Some(q.shape()[0]);
        let (v, a) = (batch(v, "v", n, rows)?, batch(a, "a", n, rows)?);
        let (q, v, a) = (q.values(), v.values(), a.values());
        fill_out(py, out, &[q.len() / n, n], |out| {
            r.rnea_batch(&q, &v, &a, &o, out)
        })
    })
}

/// Gravity torques (N, n) for rows of `q` (N, n); `out` and threads as in `rnea_batch`.
#[pyfunction]
#[pyo3(signature = (robot, q, *, gravity=None, payload=None, out=None))]
fn gravity_batch<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = crate::args::class)] robot: PyRef<'_, PyRobot>,
    q: &Bound<'py, PyAny>,
    gravity: Option<&Bound<'py, PyAny>>,
    payload: Option<&Bound<'py, PyAny>>,
    out: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    crate::guard::guarded(|| {
        let robot: &PyRobot = &robot;
        let o = options(gravity, payload, false, None)?;
        let (r, n) = (&robot.inner, robot.inner.dof());
        let q = batch(q, "q", n, None)?;
        let q = q.values();
        fill_out(py, out, &[q.len() / n, n], |out| {
            r.gravity_batch(&q, &o, out)
        })
    })
}

/// Mass matrices (N, n, n) for rows of `q` (N, n); `out` and threads as in `rnea_batch`.
#[pyfunction]
#[pyo3(signature = (robot, q, *, payload=None, out=None))]
fn mass_matrix_batch<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = crate::args::class)] robot: PyRef<'_, PyRobot>,
    q: &Bound<'py, PyAny>,
    payload: Option<&Bound<'py, PyAny>>,
    out: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    crate::guard::guarded(|| {
        let robot: &PyRobot = &robot;
        let o = options(None, payload, false, None)?;
        let (r, n) = (&robot.inner, robot.inner.dof());
        let q = batch(q, "q", n, None)?;
        let q = q.values();
        fill_out(py, out, &[q.len() / n, n, n], |out| {
            r.mass_matrix_batch(&q, &o, out)
        })
    })
}

/// Forward dynamics for a batch: accelerations (N, n) for rows of `q`, `v`, `tau` (N, n), with
/// the method and settings of `forward_dynamics`; `out` and threads as in `rnea_batch`.
#[pyfunction]
#[pyo3(signature = (robot, q, v, tau, *, method=None, gravity=None, payload=None, friction=false, tcp_wrench=None, out=None))]
#[pyo3(
    text_signature = "(robot, q, v, tau, *, method='cholesky', gravity=None, payload=None, friction=False, tcp_wrench=None, out=None)"
)]
#[allow(clippy::too_many_arguments)]
fn forward_dynamics_batch<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = crate::args::class)] robot: PyRef<'_, PyRobot>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    tau: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = crate::args::opt_text)] method: Option<PyBackedStr>,
    gravity: Option<&Bound<'py, PyAny>>,
    payload: Option<&Bound<'py, PyAny>>,
    #[pyo3(from_py_with = crate::args::flag)] friction: bool,
    tcp_wrench: Option<&Bound<'py, PyAny>>,
    out: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    crate::guard::guarded(|| {
        let robot: &PyRobot = &robot;
        let method = forward_method(method.as_deref())?;
        let o = options(gravity, payload, friction, tcp_wrench)?;
        let (r, n) = (&robot.inner, robot.inner.dof());
        let q = batch(q, "q", n, None)?;
        let rows = Some(q.shape()[0]);
        let (v, tau) = (batch(v, "v", n, rows)?, batch(tau, "tau", n, rows)?);
        let (q, v, tau) = (q.values(), v.values(), tau.values());
        fill_out(py, out, &[q.len() / n, n], |out| {
            r.forward_dynamics_batch(&q, &v, &tau, method, &o, out)
        })
    })
}
