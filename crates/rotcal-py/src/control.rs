//! Bindings of `rotcal_core::control` and `rotcal_core::simulation`: PID and computed-torque
//! controllers, joint trajectories through time-stamped samples, closed-loop simulation with
//! model mismatch and sensor noise, Table-7 summaries and the paper's CTC-versus-PID
//! experiment.
//!
//! Controllers keep their integrator state behind a mutex so a (frozen) Python object can be
//! stepped by hand with `torque(...)` or handed to `simulate`, which runs without the GIL.

use std::sync::{Mutex, MutexGuard, TryLockError};

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedStr;
use rotcal_core::control::{ComputedTorque, Controller, JointReference, Pid};
use rotcal_core::simulation::{
    simulate as run_simulation, Integrator, JointTrajectory, SensorNoise, SimulationOptions,
    SimulationResult, TrackingComparison, TrackingExperiment, TrackingSummary,
};

use crate::convert::{per_joint, rows_to_py, shape_text, FloatArray};
use crate::plan::PyTrajectory;
use crate::robot::PyRobot;
use crate::{core_err, RotcalValueError};

/// Adds the control and simulation bindings to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPid>()?;
    m.add_class::<PyComputedTorque>()?;
    m.add_class::<PyJointTrajectory>()?;
    m.add_class::<PySimulationResult>()?;
    m.add_class::<PyTrackingSummary>()?;
    m.add_class::<PyTrackingComparison>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(compare_tracking, m)?)?;
    m.add_function(wrap_pyfunction!(tracking_experiment, m)?)
}

impl crate::pickling::Pickle for PyPid {
    const CLASS: &'static str = "Pid";
    /// The gains, limits and integrator state.
    type State = Pid;
    fn state(&self, py: Python<'_>) -> PyResult<Pid> {
        Ok(self.lock(py).clone())
    }
    fn from_state(_py: Python<'_>, pid: Pid) -> PyResult<Self> {
        Ok(Self {
            inner: Mutex::new(pid),
        })
    }
}

/// Locks `mutex` without holding the GIL while it waits: while `simulate` runs a controller
/// (without the GIL), a call on that controller from another thread waits with the GIL
/// released, so every other Python thread keeps running.
fn lock_detached<'a, T>(py: Python<'_>, mutex: &'a Mutex<T>) -> MutexGuard<'a, T> {
    loop {
        match mutex.try_lock() {
            Ok(guard) => return guard,
            Err(TryLockError::Poisoned(e)) => return e.into_inner(),
            Err(TryLockError::WouldBlock) => {
                py.detach(|| std::thread::sleep(std::time::Duration::from_micros(100)));
            }
        }
    }
}

/// The number of joints of a controller built from per-joint arguments: `dof` if given, else
/// the length of the first `(n,)` array among them.
fn joints_of(dof: Option<usize>, args: &[Option<&Bound<'_, PyAny>>]) -> PyResult<usize> {
    if let Some(n) = dof {
        return Ok(n);
    }
    for a in args.iter().flatten() {
        let array = FloatArray::extract(a, "gain")?;
        if let [n] = *array.shape() {
            return Ok(n);
        }
    }
    Err(RotcalValueError::new_err(
        "cannot tell the number of joints: give dof=n or one gain as an (n,) array",
    ))
}

/// Per-joint values, or `fill` for every joint when absent.
fn per_joint_or(
    obj: Option<&Bound<'_, PyAny>>,
    what: &str,
    n: usize,
    fill: f64,
) -> PyResult<Vec<f64>> {
    obj.map_or(Ok(vec![fill; n]), |o| per_joint(o, what, n))
}

/// A joint vector of exactly `n` values.
fn joint_values(obj: &Bound<'_, PyAny>, what: &str, n: usize) -> PyResult<Vec<f64>> {
    let v = FloatArray::vector(obj, what)?.values().into_owned();
    if v.len() != n {
        return Err(RotcalValueError::new_err(format!(
            "{what}: expected {n} values, got {}",
            v.len()
        )));
    }
    Ok(v)
}

/// One control step of `controller` for the measured state and the reference.
#[allow(clippy::too_many_arguments)]
fn step_torque<'py>(
    py: Python<'py>,
    controller: &mut dyn Controller,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    q_ref: &Bound<'py, PyAny>,
    v_ref: Option<&Bound<'py, PyAny>>,
    a_ref: Option<&Bound<'py, PyAny>>,
    dt: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let n = controller.dof();
    let q = joint_values(q, "q", n)?;
    let v = joint_values(v, "v", n)?;
    let qd = joint_values(q_ref, "q_ref", n)?;
    let vd = v_ref.map_or(Ok(vec![0.0; n]), |x| joint_values(x, "v_ref", n))?;
    let ad = a_ref.map_or(Ok(vec![0.0; n]), |x| joint_values(x, "a_ref", n))?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(RotcalValueError::new_err(format!(
            "dt must be finite and positive, got {dt}"
        )));
    }
    let mut tau = vec![0.0; n];
    let reference = JointReference {
        q: &qd,
        v: &vd,
        a: &ad,
    };
    controller
        .torque(&q, &v, &reference, dt, &mut tau)
        .map_err(core_err)?;
    Ok(PyArray1::from_vec(py, tau))
}

/// Per-joint PID control `tau = Kp e + Ki ∫e + Kd ė` (`e = q_ref − q`), clamped to
/// `±torque_limit`, with conditional-integration anti-windup and an optional bound on the
/// error integral.
#[pyclass(name = "Pid", module = "rotcal.control", frozen)]
pub struct PyPid {
    inner: Mutex<Pid>,
}

#[pymethods]
impl PyPid {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// Gains and limits are scalars (the same for every joint) or `(n,)` arrays; `n` is `dof`
    /// or the length of the array arguments. `torque_limit` defaults to none (inf),
    /// `integral_limit` (rad·s) to none.
    #[new]
    #[pyo3(signature = (kp, ki, kd, *, torque_limit=None, integral_limit=None, dof=None))]
    fn new(
        kp: &Bound<'_, PyAny>,
        ki: &Bound<'_, PyAny>,
        kd: &Bound<'_, PyAny>,
        torque_limit: Option<&Bound<'_, PyAny>>,
        integral_limit: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = crate::args::opt_int)] dof: Option<usize>,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let n = joints_of(
                dof,
                &[Some(kp), Some(ki), Some(kd), torque_limit, integral_limit],
            )?;
            let mut pid = Pid::new(
                per_joint(kp, "proportional gains", n)?,
                per_joint(ki, "integral gains", n)?,
                per_joint(kd, "derivative gains", n)?,
                per_joint_or(torque_limit, "torque limits", n, f64::INFINITY)?,
            )
            .map_err(core_err)?;
            if let Some(limit) = integral_limit {
                pid = pid
                    .with_integral_limit(per_joint(limit, "integral limits", n)?)
                    .map_err(core_err)?;
            }
            Ok(Self {
                inner: Mutex::new(pid),
            })
        })
    }

    /// Number of joints.
    #[getter]
    fn dof(&self, py: Python<'_>) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.lock(py).dof()))
    }

    /// "PID".
    #[getter]
    fn name(&self, py: Python<'_>) -> PyResult<String> {
        crate::guard::guarded(|| Ok(self.lock(py).name().to_string()))
    }

    /// The current error integrals (n,).
    #[getter]
    fn integral<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, self.lock(py).integral())))
    }

    /// Clears the integrators.
    fn reset(&self, py: Python<'_>) -> PyResult<()> {
        crate::guard::guarded(|| {
            self.lock(py).reset();

            Ok(())
        })
    }

    /// One control step: the torques (n,) for the measured `q`, `v` and the reference
    /// (`v_ref`, `a_ref` default to zero) over a control period `dt` (s). Advances the
    /// integrator.
    #[pyo3(signature = (q, v, q_ref, v_ref=None, a_ref=None, dt=1e-3))]
    #[allow(clippy::too_many_arguments)]
    fn torque<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        q_ref: &Bound<'py, PyAny>,
        v_ref: Option<&Bound<'py, PyAny>>,
        a_ref: Option<&Bound<'py, PyAny>>,
        #[pyo3(from_py_with = crate::args::real)] dt: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| {
            step_torque(py, &mut *self.lock(py), q, v, q_ref, v_ref, a_ref, dt)
        })
    }

    /// `Pid(dof=...)`.
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        crate::guard::guarded(|| Ok(format!("Pid(dof={})", self.lock(py).dof())))
    }
}

impl PyPid {
    /// The controller, locked without holding the GIL while it waits (see [`lock_detached`]).
    fn lock(&self, py: Python<'_>) -> MutexGuard<'_, Pid> {
        lock_detached(py, &self.inner)
    }
}

/// Computed-torque control `tau = M(q) (a_ref + Kd ė + Kp e + Ki ∫e) + C(q, q̇) q̇ + G(q)` on the
/// controller's own model, which may differ from the simulated robot (model mismatch).
#[pyclass(name = "ComputedTorque", module = "rotcal.control", frozen)]
pub struct PyComputedTorque {
    inner: Mutex<ComputedTorque>,
}

#[pymethods]
impl PyComputedTorque {
    /// A controller on `model` (a `Robot`: the controller's belief) with gains `kp`, `kd`,
    /// optional `ki` (scalars or (n,) arrays; `Kp = ω²`, `Kd = 2ζω` give each joint's error a
    /// second-order response), torque limits (default: the model's effort limits), and the
    /// payload / gravity / friction the controller assumes (as in `rotcal.dynamics.rnea`).
    #[new]
    #[pyo3(signature = (model, kp, kd, ki=None, *, torque_limit=None, payload=None, gravity=None, friction=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        #[pyo3(from_py_with = crate::args::class)] model: PyRef<'_, PyRobot>,
        kp: &Bound<'_, PyAny>,
        kd: &Bound<'_, PyAny>,
        ki: Option<&Bound<'_, PyAny>>,
        torque_limit: Option<&Bound<'_, PyAny>>,
        payload: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = crate::args::flag)] friction: bool,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let model: &PyRobot = &model;
            let robot = &model.inner;
            let n = robot.dof();
            let limits = match torque_limit {
                Some(t) => per_joint(t, "torque limits", n)?,
                None => robot.effort_limits(),
            };
            let mut ctc = ComputedTorque::new(
                robot.clone(),
                per_joint(kp, "proportional gains", n)?,
                per_joint(kd, "derivative gains", n)?,
                limits,
            )
            .map_err(core_err)?;
            if let Some(ki) = ki {
                ctc = ctc
                    .with_integral_gain(per_joint(ki, "integral gains", n)?)
                    .map_err(core_err)?;
            }
            *ctc.options_mut() = crate::dynamics::options(gravity, payload, friction, None)?;
            Ok(Self {
                inner: Mutex::new(ctc),
            })
        })
    }

    /// Number of joints.
    #[getter]
    fn dof(&self, py: Python<'_>) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.lock(py).dof()))
    }

    /// "CTC".
    #[getter]
    fn name(&self, py: Python<'_>) -> PyResult<String> {
        crate::guard::guarded(|| Ok(self.lock(py).name().to_string()))
    }

    /// Clears the integrator.
    fn reset(&self, py: Python<'_>) -> PyResult<()> {
        crate::guard::guarded(|| {
            self.lock(py).reset();

            Ok(())
        })
    }

    /// One control step: the torques (n,) for the measured `q`, `v` and the reference
    /// (`v_ref`, `a_ref` default to zero) over a control period `dt` (s).
    #[pyo3(signature = (q, v, q_ref, v_ref=None, a_ref=None, dt=1e-3))]
    #[allow(clippy::too_many_arguments)]
    fn torque<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        q_ref: &Bound<'py, PyAny>,
        v_ref: Option<&Bound<'py, PyAny>>,
        a_ref: Option<&Bound<'py, PyAny>>,
        #[pyo3(from_py_with = crate::args::real)] dt: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| {
            step_torque(py, &mut *self.lock(py), q, v, q_ref, v_ref, a_ref, dt)
        })
    }

    /// `ComputedTorque(model=..., dof=...)`.
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        crate::guard::guarded(|| {
            let c = self.lock(py);
            Ok(format!(
                "ComputedTorque(model='{}', dof={})",
                c.model().name(),
                c.dof()
            ))
        })
    }
}

impl PyComputedTorque {
    /// The controller, locked without holding the GIL while it waits (see [`lock_detached`]).
    fn lock(&self, py: Python<'_>) -> MutexGuard<'_, ComputedTorque> {
        lock_detached(py, &self.inner)
    }
}

/// A joint reference through time-stamped samples: a clamped cubic spline per joint (at rest
/// at both ends, continuous acceleration).
#[pyclass(name = "JointTrajectory", module = "rotcal.control", frozen)]
pub struct PyJointTrajectory {
    inner: JointTrajectory,
}

crate::pickling::pickle_inner!(PyJointTrajectory, "JointTrajectory", JointTrajectory);

#[pymethods]
impl PyJointTrajectory {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// A trajectory through `positions` (K, n) at `times` (K,) (s, strictly increasing,
    /// K >= 2).
    #[new]
    fn new(times: &Bound<'_, PyAny>, positions: &Bound<'_, PyAny>) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let t = FloatArray::vector(times, "times")?.values().into_owned();
            let p = FloatArray::extract(positions, "positions")?;
            let [k, n] = *p.shape() else {
                return Err(RotcalValueError::new_err(format!(
                    "positions: expected shape (K, n), got {}",
                    shape_text(p.shape())
                )));
            };
            if k != t.len() {
                return Err(RotcalValueError::new_err(format!(
                    "positions: {k} rows for {} times",
                    t.len()
                )));
            }
            let inner = JointTrajectory::from_samples(&t, &p.values(), n).map_err(core_err)?;
            Ok(Self { inner })
        })
    }

    /// The spline through the grid samples `(times, positions)` of a time-parameterized
    /// `rotcal.plan.Trajectory` (rest to rest), for `simulate`.
    #[staticmethod]
    fn from_trajectory(
        #[pyo3(from_py_with = crate::args::class)] trajectory: PyRef<'_, PyTrajectory>,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let trajectory: &PyTrajectory = &trajectory;
            Ok(Self {
                inner: trajectory.joint_trajectory()?,
            })
        })
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.dof()))
    }

    /// Time of the first sample (s).
    #[getter]
    fn start_time(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.inner.start_time()))
    }

    /// Time of the last sample (s).
    #[getter]
    fn end_time(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.inner.end_time()))
    }

    /// Positions, velocities and accelerations (each (N, n)) at the times `t` (N,) (a scalar
    /// gives N = 1); before the first / after the last sample the end sample, at rest.
    #[allow(clippy::type_complexity)]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        crate::guard::guarded(|| {
            let times = FloatArray::extract(t, "times")?;
            if times.shape().len() > 1 {
                return Err(RotcalValueError::new_err(format!(
                    "times: expected a scalar or a 1-D array, got shape {}",
                    shape_text(times.shape())
                )));
            }
            let times = times.values();
            let n = self.inner.dof();
            let len = times.len() * n;
            let (mut q, mut v, mut a) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
            for (k, &t) in times.iter().enumerate() {
                let r = k * n..(k + 1) * n;
                self.inner
                    .sample(t, &mut q[r.clone()], &mut v[r.clone()], &mut a[r]);
            }
            Ok((
                rows_to_py(py, q, n),
                rows_to_py(py, v, n),
                rows_to_py(py, a, n),
            ))
        })
    }

    /// `JointTrajectory(dof=..., start=..., end=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "JointTrajectory(dof={}, start={:.3}, end={:.3})",
                self.inner.dof(),
                self.inner.start_time(),
                self.inner.end_time()
            ))
        })
    }
}

/// Time series of one closed-loop run, one sample per control step.
#[pyclass(name = "SimulationResult", module = "rotcal.control", frozen)]
pub struct PySimulationResult {
    inner: SimulationResult,
}

crate::pickling::pickle_inner!(PySimulationResult, "SimulationResult", SimulationResult);

#[pymethods]
impl PySimulationResult {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// The controller's name ("PID", "CTC").
    #[getter]
    fn controller(&self) -> PyResult<&str> {
        crate::guard::guarded(|| Ok(self.inner.controller.as_str()))
    }

    /// Joint names of the simulated robot.
    #[getter]
    fn joint_names(&self) -> PyResult<Vec<String>> {
        crate::guard::guarded(|| Ok(self.inner.joint_names.clone()))
    }

    /// Sample times (K,) in s.
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.inner.time)))
    }

    /// True joint positions (K, n).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| Ok(rows_to_py(py, self.inner.q.clone(), self.inner.dof())))
    }

    /// True joint velocities (K, n).
    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| Ok(rows_to_py(py, self.inner.v.clone(), self.inner.dof())))
    }

    /// Commanded joint torques (K, n).
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| Ok(rows_to_py(py, self.inner.tau.clone(), self.inner.dof())))
    }

    /// Tracking error `q_ref − q` of the true state (K, n).
    #[getter]
    fn error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| Ok(rows_to_py(py, self.inner.error.clone(), self.inner.dof())))
    }

    /// Maximum and final absolute tracking error per joint.
    fn summary(&self) -> PyResult<PyTrackingSummary> {
        crate::guard::guarded(|| {
            Ok(PyTrackingSummary {
                inner: self.inner.summary(),
            })
        })
    }

    /// Number of samples.
    fn __len__(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.samples()))
    }

    /// `SimulationResult(controller=..., samples=..., dof=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "SimulationResult(controller='{}', samples={}, dof={})",
                self.inner.controller,
                self.inner.samples(),
                self.inner.dof()
            ))
        })
    }
}

/// Maximum and final absolute tracking error per joint of one run (rad or m).
#[pyclass(name = "TrackingSummary", module = "rotcal.control", frozen)]
pub struct PyTrackingSummary {
    inner: TrackingSummary,
}

crate::pickling::pickle_inner!(PyTrackingSummary, "TrackingSummary", TrackingSummary);

#[pymethods]
impl PyTrackingSummary {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// The controller's name.
    #[getter]
    fn controller(&self) -> PyResult<&str> {
        crate::guard::guarded(|| Ok(self.inner.controller.as_str()))
    }

    /// Joint names.
    #[getter]
    fn joint_names(&self) -> PyResult<Vec<String>> {
        crate::guard::guarded(|| Ok(self.inner.joint_names.clone()))
    }

    /// Largest |q_ref − q| over the run (n,).
    #[getter]
    fn max_error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.inner.max_error)))
    }

    /// |q_ref − q| at the last sample (n,).
    #[getter]
    fn final_error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.inner.final_error)))
    }

    /// `TrackingSummary(controller=..., max_error_deg=[...])`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            let deg: Vec<String> = self
                .inner
                .max_error
                .iter()
                .map(|e| format!("{:.4}", e.to_degrees()))
                .collect();
            Ok(format!(
                "TrackingSummary(controller='{}', max_error_deg=[{}])",
                self.inner.controller,
                deg.join(", ")
            ))
        })
    }
}

/// A controller's errors against a baseline's, joint by joint (the paper's Table 7);
/// `str()` gives the table in degrees.
#[pyclass(name = "TrackingComparison", module = "rotcal.control", frozen)]
pub struct PyTrackingComparison {
    inner: TrackingComparison,
}

crate::pickling::pickle_inner!(
    PyTrackingComparison,
    "TrackingComparison",
    TrackingComparison
);

#[pymethods]
impl PyTrackingComparison {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// The controller under test.
    #[getter]
    fn candidate(&self) -> PyResult<PyTrackingSummary> {
        crate::guard::guarded(|| {
            Ok(PyTrackingSummary {
                inner: self.inner.candidate.clone(),
            })
        })
    }

    /// The baseline.
    #[getter]
    fn baseline(&self) -> PyResult<PyTrackingSummary> {
        crate::guard::guarded(|| {
            Ok(PyTrackingSummary {
                inner: self.inner.baseline.clone(),
            })
        })
    }

    /// Reduction of the maximum error per joint, `100 (1 − candidate / baseline)` % (n,).
    #[getter]
    fn max_reduction_percent<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_vec(py, self.inner.max_reduction_percent())))
    }

    /// Reduction of the final error per joint in % (n,).
    #[getter]
    fn final_reduction_percent<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_vec(py, self.inner.final_reduction_percent())))
    }

    /// The Table-7 style text table (errors in degrees).
    fn __str__(&self) -> PyResult<String> {
        crate::guard::guarded(|| Ok(self.inner.to_string()))
    }

    /// `TrackingComparison(candidate=..., baseline=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "TrackingComparison(candidate='{}', baseline='{}')",
                self.inner.candidate.controller, self.inner.baseline.controller
            ))
        })
    }
}

/// The reference of `simulate`: a `JointTrajectory` or a `rotcal.plan.Trajectory`.
fn reference_of(obj: &Bound<'_, PyAny>) -> PyResult<JointTrajectory> {
    if let Ok(t) = obj.cast::<PyJointTrajectory>() {
        return Ok(t.get().inner.clone());
    }
    if let Ok(t) = obj.cast::<PyTrajectory>() {
        return t.get().joint_trajectory();
    }
    Err(RotcalValueError::new_err(format!(
        "reference: expected a JointTrajectory or a rotcal.plan.Trajectory, got {}",
        obj.get_type().name()?
    )))
}

/// Simulates `controller` (`Pid` or `ComputedTorque`) tracking `reference` (a
/// `JointTrajectory`, or a `rotcal.plan.Trajectory` through its grid samples) on `robot`,
/// whose true payload / gravity / friction / TCP wrench are given as in
/// `rotcal.dynamics.rnea` (give the controller a different model or payload for a model
/// mismatch). Each control period `step` (s) the controller sees the state plus seeded
/// Gaussian noise (`noise_q` rad, `noise_v` rad/s, `seed`); the torque is held while the robot
/// is integrated by forward dynamics (`integrator` "rk4" or "euler", semi-implicit). The run
/// starts at rest on the first sample and lasts until the last plus `settle_time`. Runs
/// without the GIL; raises RotcalError (with the time) if the simulation diverges.
#[pyfunction]
#[pyo3(signature = (robot, controller, reference, *, step=1e-3, integrator=None, noise_q=0.0,
                    noise_v=0.0, seed=0, settle_time=0.0, payload=None, gravity=None,
                    friction=false, tcp_wrench=None))]
#[pyo3(
    text_signature = "(robot, controller, reference, *, step=1e-3, integrator='rk4', noise_q=0.0, noise_v=0.0, seed=0, settle_time=0.0, payload=None, gravity=None, friction=False, tcp_wrench=None)"
)]
#[allow(clippy::too_many_arguments)]
fn simulate(
    py: Python<'_>,
    #[pyo3(from_py_with = crate::args::class)] robot: PyRef<'_, PyRobot>,
    controller: &Bound<'_, PyAny>,
    reference: &Bound<'_, PyAny>,
    #[pyo3(from_py_with = crate::args::real)] step: f64,
    #[pyo3(from_py_with = crate::args::opt_text)] integrator: Option<PyBackedStr>,
    #[pyo3(from_py_with = crate::args::real)] noise_q: f64,
    #[pyo3(from_py_with = crate::args::real)] noise_v: f64,
    #[pyo3(from_py_with = crate::args::int)] seed: u64,
    #[pyo3(from_py_with = crate::args::real)] settle_time: f64,
    payload: Option<&Bound<'_, PyAny>>,
    gravity: Option<&Bound<'_, PyAny>>,
    #[pyo3(from_py_with = crate::args::flag)] friction: bool,
    tcp_wrench: Option<&Bound<'_, PyAny>>,
) -> PyResult<PySimulationResult> {
    crate::guard::guarded(|| {
        let integrator: &str = integrator.as_deref().unwrap_or("rk4");
        let robot: &PyRobot = &robot;
        let integrator: Integrator = crate::args::named(integrator)?;
        let trajectory = reference_of(reference)?;
        let plant_options = crate::dynamics::options(gravity, payload, friction, tcp_wrench)?;
        let noise = (noise_q != 0.0 || noise_v != 0.0).then_some(SensorNoise {
            q_std: noise_q,
            v_std: noise_v,
            seed,
        });
        let options = SimulationOptions {
            step,
            integrator,
            noise,
            settle_time,
        };
        let plant = &robot.inner;
        // The controller's lock is taken without the GIL: a second thread simulating with the same
        // controller waits for it without blocking the first one's return.
        let result = if let Ok(pid) = controller.cast::<PyPid>() {
            let pid = pid.get();
            py.detach(|| {
                let mut c = pid.inner.lock().unwrap_or_else(|e| e.into_inner());
                run_simulation(plant, &plant_options, &mut *c, &trajectory, &options)
            })
        } else if let Ok(ctc) = controller.cast::<PyComputedTorque>() {
            let ctc = ctc.get();
            py.detach(|| {
                let mut c = ctc.inner.lock().unwrap_or_else(|e| e.into_inner());
                run_simulation(plant, &plant_options, &mut *c, &trajectory, &options)
            })
        } else {
            return Err(RotcalValueError::new_err(format!(
                "controller: expected a Pid or a ComputedTorque, got {}",
                controller.get_type().name()?
            )));
        };
        Ok(PySimulationResult {
            inner: result.map_err(core_err)?,
        })
    })
}

/// The Table-7 comparison of a `candidate` run against a `baseline` run (both
/// `SimulationResult` of the same robot).
#[pyfunction]
fn compare_tracking(
    #[pyo3(from_py_with = crate::args::class)] candidate: PyRef<'_, PySimulationResult>,
    #[pyo3(from_py_with = crate::args::class)] baseline: PyRef<'_, PySimulationResult>,
) -> PyResult<PyTrackingComparison> {
    crate::guard::guarded(|| {
        let candidate: &PySimulationResult = &candidate;
        let baseline: &PySimulationResult = &baseline;
        if candidate.inner.joint_names != baseline.inner.joint_names {
            return Err(RotcalValueError::new_err(
                "compare_tracking: the runs simulate different joints",
            ));
        }
        Ok(PyTrackingComparison {
            inner: TrackingComparison {
                candidate: candidate.inner.summary(),
                baseline: baseline.inner.summary(),
            },
        })
    })
}

/// The paper's tracking experiment (§4.2, Table 7) on rotcal6: CTC (with the PID outer loop)
/// against PID, both on a model whose link masses and inertias are off by ±`model_mass_error`
/// and with a wrong payload belief (3 kg true, 2.4 kg believed), closed-loop bandwidth
/// `bandwidth` rad/s, sensor noise (`noise_q` rad, `noise_v` rad/s, `seed`), through the
/// default waypoints (or `times` (K,) and `waypoints` (K, 6)). Returns a dict with `ctc`,
/// `pid` (SimulationResult), `comparison` (TrackingComparison) and `reference`
/// (JointTrajectory). Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (*, times=None, waypoints=None, model_mass_error=0.1, bandwidth=20.0,
                    noise_q=1e-4, noise_v=1e-3, settle_time=0.5, seed=42))]
#[allow(clippy::too_many_arguments)]
fn tracking_experiment<'py>(
    py: Python<'py>,
    times: Option<&Bound<'py, PyAny>>,
    waypoints: Option<&Bound<'py, PyAny>>,
    #[pyo3(from_py_with = crate::args::real)] model_mass_error: f64,
    #[pyo3(from_py_with = crate::args::real)] bandwidth: f64,
    #[pyo3(from_py_with = crate::args::real)] noise_q: f64,
    #[pyo3(from_py_with = crate::args::real)] noise_v: f64,
    #[pyo3(from_py_with = crate::args::real)] settle_time: f64,
    #[pyo3(from_py_with = crate::args::int)] seed: u64,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    crate::guard::guarded(|| {
        let mut exp = TrackingExperiment {
            model_mass_error,
            bandwidth,
            noise_q,
            noise_v,
            settle_time,
            seed,
            ..TrackingExperiment::default()
        };
        match (times, waypoints) {
            (None, None) => {}
            (Some(t), Some(w)) => {
                exp.times = FloatArray::vector(t, "times")?.values().into_owned();
                let rows = FloatArray::rows(w, "waypoints", 6)?;
                exp.waypoints = rows
                    .values()
                    .chunks_exact(6)
                    .map(|r| std::array::from_fn(|i| r[i]))
                    .collect();
            }
            _ => {
                return Err(RotcalValueError::new_err(
                    "tracking_experiment: give both times and waypoints, or neither",
                ))
            }
        }
        let r = py.detach(|| exp.run()).map_err(core_err)?;
        let d = pyo3::types::PyDict::new(py);
        d.set_item("ctc", PySimulationResult { inner: r.ctc })?;
        d.set_item("pid", PySimulationResult { inner: r.pid })?;
        d.set_item(
            "comparison",
            PyTrackingComparison {
                inner: r.comparison,
            },
        )?;
        d.set_item(
            "reference",
            PyJointTrajectory {
                inner: r.trajectory,
            },
        )?;
        Ok(d)
    })
}
