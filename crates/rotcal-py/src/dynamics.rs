//! Bindings of the rigid-body dynamics of `rotcal_core` (Pinocchio-style free functions that
//! take the robot first): inverse dynamics, mass matrix, gravity, Coriolis, forward dynamics.
//!
//! Every function builds its own work buffers, so calls are independent and thread-safe; the
//! payload, gravity, friction and TCP wrench are keyword arguments of each call.

use std::ops::{Deref, DerefMut};
use std::sync::MutexGuard;

use nalgebra::{DMatrix, Matrix3, Vector3, Vector6};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rotcal_core::{DynamicsData, Inertia};

use crate::convert::{shape_text, vector3, FloatArray};
use crate::robot::PyRobot;
use crate::{core_err, RotcalError};

/// Adds the dynamics functions to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(rnea, m)?)?;
    m.add_function(wrap_pyfunction!(mass_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(gravity_torque, m)?)?;
    m.add_function(wrap_pyfunction!(nonlinear_effects, m)?)?;
    m.add_function(wrap_pyfunction!(coriolis_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(forward_dynamics, m)?)
}

/// A payload from a dict `{"mass": m, "com": (3,), "inertia": (3, 3)}` (centre of mass and
/// inertia about it, in the TCP frame; `com` and `inertia` default to zero).
fn payload(obj: &Bound<'_, PyAny>) -> PyResult<Inertia> {
    let dict = obj.cast::<PyDict>().map_err(|_| {
        RotcalError::new_err("payload: expected a dict with 'mass', 'com', 'inertia'")
    })?;
    for key in dict.keys() {
        let k: String = key.extract()?;
        if !matches!(k.as_str(), "mass" | "com" | "inertia") {
            return Err(RotcalError::new_err(format!(
                "payload: unknown key '{k}' (mass, com, inertia)"
            )));
        }
    }
    let mass: f64 = dict
        .get_item("mass")?
        .ok_or_else(|| RotcalError::new_err("payload: 'mass' is required"))?
        .extract()
        .map_err(|_| RotcalError::new_err("payload: 'mass' must be a number"))?;
    let com = match dict.get_item("com")? {
        Some(c) => vector3(&c, "payload com")?,
        None => Vector3::zeros(),
    };
    let inertia = match dict.get_item("inertia")? {
        Some(i) => {
            let a = FloatArray::extract(&i, "payload inertia")?;
            if a.shape() != [3, 3] {
                return Err(RotcalError::new_err(format!(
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

/// The call's settings.
struct Settings<'a, 'py> {
    gravity: Option<&'a Bound<'py, PyAny>>,
    payload: Option<&'a Bound<'py, PyAny>>,
    friction: bool,
    tcp_wrench: Option<&'a Bound<'py, PyAny>>,
}

impl Settings<'_, '_> {
    /// Applies every setting to `data`, resetting the ones the call leaves out.
    fn apply(&self, data: &mut DynamicsData) -> PyResult<()> {
        let gravity = match self.gravity {
            Some(g) => vector3(g, "gravity")?,
            None => Vector3::from(rotcal_core::dynamics::STANDARD_GRAVITY),
        };
        data.set_gravity(gravity).map_err(core_err)?;
        let p = self.payload.map(payload).transpose()?;
        data.set_payload(p).map_err(core_err)?;
        data.set_friction(self.friction);
        let wrench = match self.tcp_wrench {
            Some(w) => {
                let a = FloatArray::vector(w, "TCP wrench")?;
                let v = a.values();
                if v.len() != 6 {
                    return Err(RotcalError::new_err(format!(
                        "TCP wrench: expected 6 values (fx fy fz mx my mz), got {}",
                        v.len()
                    )));
                }
                Some(Vector6::from_column_slice(&v))
            }
            None => None,
        };
        data.set_tcp_wrench(wrench).map_err(core_err)
    }
}

/// The robot's cached work buffers, or fresh ones when another thread holds them.
enum DataHandle<'a> {
    Cached(MutexGuard<'a, Option<DynamicsData>>),
    Fresh(Box<DynamicsData>),
}

impl Deref for DataHandle<'_> {
    type Target = DynamicsData;
    fn deref(&self) -> &DynamicsData {
        match self {
            Self::Cached(g) => g.as_ref().expect("filled when the handle is made"),
            Self::Fresh(d) => d,
        }
    }
}

impl DerefMut for DataHandle<'_> {
    fn deref_mut(&mut self) -> &mut DynamicsData {
        match self {
            Self::Cached(g) => g.as_mut().expect("filled when the handle is made"),
            Self::Fresh(d) => d,
        }
    }
}

/// New work buffers for `robot` with the given settings, owned by the caller (for work that
/// runs without the GIL).
pub(crate) fn fresh_data_for(
    robot: &PyRobot,
    gravity: Option<&Bound<'_, PyAny>>,
    payload: Option<&Bound<'_, PyAny>>,
) -> PyResult<DynamicsData> {
    let mut data = robot.inner.dynamics_data();
    let settings = Settings {
        gravity,
        payload,
        friction: false,
        tcp_wrench: None,
    };
    settings.apply(&mut data)?;
    Ok(data)
}

/// Work buffers for `robot` (reused across calls) with the call's settings applied.
fn data_for<'a>(
    robot: &'a PyRobot,
    gravity: Option<&Bound<'_, PyAny>>,
    payload: Option<&Bound<'_, PyAny>>,
    friction: bool,
    tcp_wrench: Option<&Bound<'_, PyAny>>,
) -> PyResult<DataHandle<'a>> {
    let mut handle = match robot.dynamics.try_lock() {
        Ok(mut guard) => {
            if guard.is_none() {
                *guard = Some(robot.inner.dynamics_data());
            }
            DataHandle::Cached(guard)
        }
        Err(_) => DataHandle::Fresh(Box::new(robot.inner.dynamics_data())),
    };
    let settings = Settings {
        gravity,
        payload,
        friction,
        tcp_wrench,
    };
    settings.apply(&mut handle)?;
    Ok(handle)
}

fn joint_vector(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    Ok(FloatArray::vector(obj, what)?.values().into_owned())
}

fn square_to_py<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = (0..m.nrows())
        .map(|r| m.row(r).iter().copied().collect())
        .collect();
    PyArray2::from_vec2(py, &rows).expect("rows of equal length")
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
    robot: &PyRobot,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    a: &Bound<'py, PyAny>,
    gravity: Option<&Bound<'py, PyAny>>,
    payload: Option<&Bound<'py, PyAny>>,
    friction: bool,
    tcp_wrench: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let mut data = data_for(robot, gravity, payload, friction, tcp_wrench)?;
    let (q, v, a) = (
        joint_vector(q, "q")?,
        joint_vector(v, "v")?,
        joint_vector(a, "a")?,
    );
    let tau = robot.inner.rnea(&q, &v, &a, &mut data).map_err(core_err)?;
    Ok(PyArray1::from_slice(py, tau))
}

/// Joint-space mass matrix M(q) (n, n) by the composite-rigid-body algorithm, payload included.
#[pyfunction]
#[pyo3(signature = (robot, q, *, payload=None))]
fn mass_matrix<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    q: &Bound<'py, PyAny>,
    payload: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mut data = data_for(robot, None, payload, false, None)?;
    let q = joint_vector(q, "q")?;
    let m = robot.inner.mass_matrix(&q, &mut data).map_err(core_err)?;
    Ok(square_to_py(py, m))
}

/// Gravity torque G(q) (n,).
#[pyfunction]
#[pyo3(signature = (robot, q, *, gravity=None, payload=None))]
fn gravity_torque<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    q: &Bound<'py, PyAny>,
    gravity: Option<&Bound<'py, PyAny>>,
    payload: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let mut data = data_for(robot, gravity, payload, false, None)?;
    let q = joint_vector(q, "q")?;
    let g = robot
        .inner
        .gravity_torque(&q, &mut data)
        .map_err(core_err)?;
    Ok(PyArray1::from_slice(py, g))
}

/// Nonlinear effects C(q, v) v + G(q) (n,).
#[pyfunction]
#[pyo3(signature = (robot, q, v, *, gravity=None, payload=None))]
fn nonlinear_effects<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    gravity: Option<&Bound<'py, PyAny>>,
    payload: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let mut data = data_for(robot, gravity, payload, false, None)?;
    let (q, v) = (joint_vector(q, "q")?, joint_vector(v, "v")?);
    let h = robot
        .inner
        .nonlinear_effects(&q, &v, &mut data)
        .map_err(core_err)?;
    Ok(PyArray1::from_slice(py, h))
}

/// The Coriolis matrix C(q, v) (n, n), with `Ṁ − 2C` skew-symmetric.
#[pyfunction]
#[pyo3(signature = (robot, q, v, *, payload=None))]
fn coriolis_matrix<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    payload: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mut data = data_for(robot, None, payload, false, None)?;
    let (q, v) = (joint_vector(q, "q")?, joint_vector(v, "v")?);
    let c = robot
        .inner
        .coriolis_matrix(&q, &v, &mut data)
        .map_err(core_err)?;
    Ok(square_to_py(py, c))
}

/// Forward dynamics: joint accelerations (n,) under torques `tau`, by Cholesky of M
/// (`method="cholesky"`, eq. 25 of the paper) or the articulated-body algorithm (`"aba"`).
#[pyfunction]
#[pyo3(signature = (robot, q, v, tau, *, method="cholesky", gravity=None, payload=None, friction=false, tcp_wrench=None))]
#[allow(clippy::too_many_arguments)]
fn forward_dynamics<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    tau: &Bound<'py, PyAny>,
    method: &str,
    gravity: Option<&Bound<'py, PyAny>>,
    payload: Option<&Bound<'py, PyAny>>,
    friction: bool,
    tcp_wrench: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let mut data = data_for(robot, gravity, payload, friction, tcp_wrench)?;
    let (q, v, tau) = (
        joint_vector(q, "q")?,
        joint_vector(v, "v")?,
        joint_vector(tau, "tau")?,
    );
    let qdd = match method {
        "cholesky" => robot.inner.forward_dynamics(&q, &v, &tau, &mut data),
        "aba" => robot.inner.aba(&q, &v, &tau, &mut data),
        other => {
            return Err(RotcalError::new_err(format!(
                "method must be 'cholesky' or 'aba', got '{other}'"
            )))
        }
    }
    .map_err(core_err)?;
    Ok(PyArray1::from_slice(py, qdd))
}
