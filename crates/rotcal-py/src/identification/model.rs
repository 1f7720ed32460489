//! Bindings of the complete-model identification (`rotcal_calib::identification::poe`): any
//! serial robot (D-H or URDF), positions, poses or ball-bar distances with weights, optional
//! gravity compliance; the identifiability report of that model; O1 pose selection.
//!
//! Parameters are named `base x` … `base rz`, `<joint name> x` … `<joint name> rz` (the
//! increment of that joint's placement, `rz` its offset), `tool x` … `tool rz` and
//! `<joint name> compliance`.

use nalgebra::{Point3, Vector3};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rotcal_calib::identification::compliance::gravity_torques;
use rotcal_calib::identification::{
    identify_robot as run_identify, model_identifiability as report_of, screws,
    select_poses as run_select, GroupStats, MeasurementNoise, Observation, PoseSelectionOptions,
    ResidualStats, RobotIdentification, RobotIdentificationOptions,
};
use rotcal_core::Robot;

use crate::calib_err;
use crate::convert::{points3, vector3, FloatArray};
use crate::pickling::Pickle;
use crate::robot::PyRobot;
use crate::RotcalValueError;

/// Adds the complete-model bindings to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobotIdentification>()?;
    m.add_function(wrap_pyfunction!(identify_robot, m)?)?;
    m.add_function(wrap_pyfunction!(model_identifiability, m)?)?;
    m.add_function(wrap_pyfunction!(select_poses, m)?)
}

/// A Python robot for a Rust one (no D-H table: the geometry is no longer a D-H table's).
fn py_robot(py: Python<'_>, robot: &Robot) -> PyResult<Py<PyRobot>> {
    Py::new(
        py,
        <PyRobot as Pickle>::from_state(py, (robot.to_state_toml(), None))?,
    )
}

/// Joint configurations (M, n) as rows.
fn configurations(obj: &Bound<'_, PyAny>, what: &str, n: usize) -> PyResult<Vec<Vec<f64>>> {
    let a = FloatArray::rows(obj, what, n)?;
    Ok(a.values().chunks_exact(n).map(<[f64]>::to_vec).collect())
}

/// The observations of one call: exactly one of positions, poses or distances.
fn observations(
    qs: Vec<Vec<f64>>,
    n: usize,
    positions: Option<&Bound<'_, PyAny>>,
    poses: Option<&Bound<'_, PyAny>>,
    distances: Option<(&Bound<'_, PyAny>, &Bound<'_, PyAny>)>,
    weights: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<Observation>> {
    let m = qs.len();
    let count = |got: usize, what: &str| {
        if got == m {
            Ok(())
        } else {
            Err(RotcalValueError::new_err(format!(
                "identify_robot: {m} configurations but {got} {what}"
            )))
        }
    };
    let mut obs: Vec<Observation> =
        match (positions, poses, distances) {
            (Some(p), None, None) => {
                let ps: Vec<Point3<f64>> = points3(p, "measured positions")?;
                count(ps.len(), "measured positions")?;
                qs.into_iter()
                    .zip(ps)
                    .map(|(q, p)| Observation::position(q, p))
                    .collect()
            }
            (None, Some(p), None) => {
                let ps = crate::calib::poses(p, "measured poses")?;
                count(ps.len(), "measured poses")?;
                qs.into_iter()
                    .zip(ps)
                    .map(|(q, p)| Observation::pose(q, p))
                    .collect()
            }
            (None, None, Some((other, d))) => {
                let others = configurations(other, "q_other", n)?;
                let d = FloatArray::vector(d, "distances")?.values().to_vec();
                count(others.len(), "q_other rows")?;
                count(d.len(), "distances")?;
                qs.into_iter()
                    .zip(others)
                    .zip(d)
                    .map(|((q, o), d)| Observation::distance(q, o, d))
                    .collect()
            }
            _ => return Err(RotcalValueError::new_err(
                "identify_robot: give exactly one of positions, poses, or distances with q_other",
            )),
        };
    if let Some(w) = weights {
        let w = FloatArray::vector(w, "weights")?.values().to_vec();
        count(w.len(), "weights")?;
        for (o, w) in obs.iter_mut().zip(w) {
            o.weight = w;
        }
    }
    Ok(obs)
}

/// The noise setting from the two optional figures (both or neither).
fn noise(position: Option<f64>, orientation: Option<f64>) -> PyResult<Option<MeasurementNoise>> {
    match (position, orientation) {
        (None, None) => Ok(None),
        (Some(p), o) => Ok(Some(MeasurementNoise {
            position: p,
            // Positions or distances alone never use it; any positive value will do.
            orientation: o.unwrap_or(1.0),
        })),
        (None, Some(_)) => Err(RotcalValueError::new_err(
            "orientation_noise needs position_noise as well",
        )),
    }
}

/// Residual statistics as a dict of the kinds present: `position`, `orientation`,
/// `distance`, each `{count, rms, max}`.
fn stats_to_py<'py>(py: Python<'py>, s: &ResidualStats) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let group = |g: &GroupStats| -> PyResult<Bound<'py, PyDict>> {
        let x = PyDict::new(py);
        x.set_item("count", g.count)?;
        x.set_item("rms", g.rms)?;
        x.set_item("max", g.max)?;
        Ok(x)
    };
    for (name, g) in [
        ("position", &s.position),
        ("orientation", &s.orientation),
        ("distance", &s.distance),
    ] {
        if let Some(g) = g {
            d.set_item(name, group(g)?)?;
        }
    }
    Ok(d)
}

/// Identifies the complete kinematic model of any serial `robot` (D-H or URDF): base
/// (measuring device <- root link), every joint placement in all six degrees of freedom
/// (axis position, direction, offset), the tool and, with `compliance=True`, a gravity
/// compliance per joint (`dq = C * tau_g(q)`). Measurements at the joint readings `q` (M, n):
/// exactly one of `positions` (M, 3), `poses` (M, 4, 4), or `distances` (M,) between the TCP
/// at `q` and at `q_other` (M, n) (ball-bar). `weights` (M,) are inverse relative variances.
/// Data problems (joint coverage, condition number, residual above the stated noise) are
/// issued as `UserWarning`s named in the message (errors with `strict=True`); positions in
/// millimetres are an error. Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (robot, q, positions=None, *, poses=None, distances=None, q_other=None,
    weights=None, position_noise=None, orientation_noise=None, compliance=false,
    gravity=None, max_iterations=100, tolerance=1e-14, rank_tolerance=1e-6,
    min_coverage=0.1, max_condition_number=1e4, strict=false))]
#[allow(clippy::too_many_arguments)]
fn identify_robot(
    py: Python<'_>,
    #[pyo3(from_py_with = crate::args::class)] robot: PyRef<'_, PyRobot>,
    q: &Bound<'_, PyAny>,
    positions: Option<&Bound<'_, PyAny>>,
    poses: Option<&Bound<'_, PyAny>>,
    distances: Option<&Bound<'_, PyAny>>,
    q_other: Option<&Bound<'_, PyAny>>,
    weights: Option<&Bound<'_, PyAny>>,
    #[pyo3(from_py_with = crate::args::opt_real)] position_noise: Option<f64>,
    #[pyo3(from_py_with = crate::args::opt_real)] orientation_noise: Option<f64>,
    #[pyo3(from_py_with = crate::args::flag)] compliance: bool,
    gravity: Option<&Bound<'_, PyAny>>,
    #[pyo3(from_py_with = crate::args::int)] max_iterations: usize,
    #[pyo3(from_py_with = crate::args::real)] tolerance: f64,
    #[pyo3(from_py_with = crate::args::real)] rank_tolerance: f64,
    #[pyo3(from_py_with = crate::args::real)] min_coverage: f64,
    #[pyo3(from_py_with = crate::args::real)] max_condition_number: f64,
    #[pyo3(from_py_with = crate::args::flag)] strict: bool,
) -> PyResult<PyRobotIdentification> {
    crate::guard::guarded(|| {
        let nominal = robot.inner.clone();
        let n = nominal.dof();
        let qs = configurations(q, "joint configurations", n)?;
        let dist = match (distances, q_other) {
            (Some(d), Some(o)) => Some((o, d)),
            (None, None) => None,
            _ => {
                return Err(RotcalValueError::new_err(
                    "identify_robot: distances and q_other go together",
                ))
            }
        };
        let obs = observations(qs, n, positions, poses, dist, weights)?;
        let mut options = RobotIdentificationOptions {
            max_iterations,
            tolerance,
            rank_tolerance,
            noise: noise(position_noise, orientation_noise)?,
            compliance,
            min_coverage,
            max_condition_number,
            strict,
            ..Default::default()
        };
        if let Some(g) = gravity {
            options.gravity = vector3(g, "gravity")?;
        }
        let result = py
            .detach(|| run_identify(&nominal, &obs, &options))
            .map_err(calib_err)?;
        super::warn_all(py, result.warnings.iter().map(ToString::to_string))?;
        Ok(PyRobotIdentification {
            robot: py_robot(py, &result.robot)?,
            nominal,
            gravity: options.gravity,
            inner: result,
        })
    })
}

/// Which parameters of `robot`'s complete model measurements at `q` (M, n) can identify:
/// `poses=True` for full-pose measurements (else positions), `compliance=True` to include
/// the gravity compliances. A dict with `rank`, `condition_number`, `estimated` and `fixed`
/// (name -> the estimated parameters it merges with; empty when it has no effect).
#[pyfunction]
#[pyo3(signature = (robot, q, *, poses=false, compliance=false, rank_tolerance=1e-6))]
fn model_identifiability<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = crate::args::class)] robot: PyRef<'_, PyRobot>,
    q: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = crate::args::flag)] poses: bool,
    #[pyo3(from_py_with = crate::args::flag)] compliance: bool,
    #[pyo3(from_py_with = crate::args::real)] rank_tolerance: f64,
) -> PyResult<Bound<'py, PyDict>> {
    crate::guard::guarded(|| {
        let robot = robot.inner.clone();
        let qs = configurations(q, "joint configurations", robot.dof())?;
        let r = py
            .detach(|| {
                let obs = qs
                    .into_iter()
                    .map(|q| {
                        let tcp = robot.fk(&q)?;
                        Ok(if poses {
                            Observation::pose(q, tcp)
                        } else {
                            Observation::position(q, tcp.translation.vector.into())
                        })
                    })
                    .collect::<rotcal_calib::Result<Vec<_>>>()?;
                let options = RobotIdentificationOptions {
                    compliance,
                    rank_tolerance,
                    ..Default::default()
                };
                report_of(&robot, &obs, &options)
            })
            .map_err(calib_err)?;
        super::report_to_py(py, &r, |p| p.label(&robot))
    })
}

/// Picks `count` configurations of `candidates` (K, n) that maximise the observability index
/// O1 of `robot`'s complete model (seeded greedy start, then exchange passes). Candidates
/// outside the joint limits are not used. Returns `(indices (count,), o1)`.
/// `rotcal.calib.select_poses` adds the collision check of a `World`.
#[pyfunction]
#[pyo3(signature = (robot, candidates, count, *, seed=0, poses=false, compliance=false,
    rank_tolerance=1e-6, max_passes=20))]
#[allow(clippy::too_many_arguments)]
fn select_poses<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = crate::args::class)] robot: PyRef<'_, PyRobot>,
    candidates: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = crate::args::int)] count: usize,
    #[pyo3(from_py_with = crate::args::int)] seed: u64,
    #[pyo3(from_py_with = crate::args::flag)] poses: bool,
    #[pyo3(from_py_with = crate::args::flag)] compliance: bool,
    #[pyo3(from_py_with = crate::args::real)] rank_tolerance: f64,
    #[pyo3(from_py_with = crate::args::int)] max_passes: usize,
) -> PyResult<(Bound<'py, PyArray1<i64>>, f64)> {
    crate::guard::guarded(|| {
        let robot = robot.inner.clone();
        let qs = configurations(candidates, "candidate configurations", robot.dof())?;
        let options = PoseSelectionOptions {
            count,
            seed,
            poses,
            compliance,
            rank_tolerance,
            max_passes,
            ..Default::default()
        };
        let sel = py
            .detach(|| run_select(&robot, &qs, &options, |_| true))
            .map_err(calib_err)?;
        let idx: Vec<i64> = sel.indices.iter().map(|&i| i as i64).collect();
        Ok((PyArray1::from_vec(py, idx), sel.o1))
    })
}

/// The outcome of `identify_robot`.
#[pyclass(name = "RobotIdentification", module = "rotcal.calib", frozen)]
pub struct PyRobotIdentification {
    inner: RobotIdentification,
    robot: Py<PyRobot>,
    /// The nominal robot (its masses give the gravity torques of `predict`).
    nominal: Robot,
    gravity: Vector3<f64>,
}

#[pymethods]
impl PyRobotIdentification {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// The identified robot: the nominal one with its joint placements, base and tool
    /// replaced (names, limits, inertia and geometry kept); its FK reproduces the fit.
    #[getter]
    fn robot(&self, py: Python<'_>) -> PyResult<Py<PyRobot>> {
        crate::guard::guarded(|| Ok(self.robot.clone_ref(py)))
    }

    /// Whether the fit reached its optimum (False with `max_iterations=0`).
    #[getter]
    fn converged(&self) -> PyResult<bool> {
        crate::guard::guarded(|| Ok(self.inner.converged))
    }

    /// Why the iteration stopped, in words.
    #[getter]
    fn stop_reason(&self) -> PyResult<String> {
        crate::guard::guarded(|| Ok(self.inner.stop_reason.to_string()))
    }

    /// Levenberg-Marquardt iterations spent.
    #[getter]
    fn iterations(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.iterations))
    }

    /// Names of the estimated parameters.
    #[getter]
    fn estimated(&self) -> PyResult<Vec<String>> {
        crate::guard::guarded(|| {
            let r = &self.inner.robot;
            Ok(self
                .inner
                .identifiability
                .estimated
                .iter()
                .map(|p| p.label(r))
                .collect())
        })
    }

    /// Values of the estimated parameters relative to the nominal model (m, rad,
    /// rad/(N·m)), in `estimated` order.
    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.inner.values)))
    }

    /// Standard deviations of the estimated parameters, in `estimated` order.
    #[getter]
    fn std<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.inner.std)))
    }

    /// Identified gravity compliance of every joint (joint-vector order, 0 where not
    /// identified).
    #[getter]
    fn compliance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.inner.compliance)))
    }

    /// The identifiability report (as `model_identifiability` returns it).
    #[getter]
    fn identifiability<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        crate::guard::guarded(|| {
            super::report_to_py(py, &self.inner.identifiability, |p| {
                p.label(&self.inner.robot)
            })
        })
    }

    /// Residuals with the nominal model: `{kind: {count, rms, max}}` for the kinds measured
    /// (`position` m, `orientation` rad, `distance` m; rms of the error magnitude).
    #[getter]
    fn before<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        crate::guard::guarded(|| stats_to_py(py, &self.inner.before))
    }

    /// Residuals with the identified model (as `before`).
    #[getter]
    fn after<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        crate::guard::guarded(|| stats_to_py(py, &self.inner.after))
    }

    /// RMS of the noise-whitened residual per degree of freedom (about 1 when the model fits
    /// and the stated noise is right); None without a stated noise.
    #[getter]
    fn noise_ratio(&self) -> PyResult<Option<f64>> {
        crate::guard::guarded(|| Ok(self.inner.noise_ratio))
    }

    /// The data warnings, each starting with its name (`joint_coverage`,
    /// `condition_number`, `residual_above_noise`).
    #[getter]
    fn warnings(&self) -> PyResult<Vec<String>> {
        crate::guard::guarded(|| {
            Ok(self
                .inner
                .warnings
                .iter()
                .map(ToString::to_string)
                .collect())
        })
    }

    /// Each chain joint's screw axis `(w, v)` in the world frame at q = 0, root to tip, (k, 6).
    #[getter]
    fn screws<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| {
            let s = screws(&self.inner.robot).map_err(calib_err)?;
            let rows: Vec<f64> = s.iter().flat_map(|v| v.iter().copied()).collect();
            Ok(crate::convert::rows_to_py(py, rows, 6))
        })
    }

    /// TCP poses (N, 4, 4) the identified model predicts at the joint readings `q` (N, n),
    /// gravity deflection included.
    fn predict<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, numpy::PyArray3<f64>>> {
        crate::guard::guarded(|| {
            let qs = configurations(q, "joint configurations", self.nominal.dof())?;
            let refs: Vec<&[f64]> = qs.iter().map(Vec::as_slice).collect();
            let poses = py
                .detach(|| {
                    let taus = if self.inner.compliance.iter().any(|c| *c != 0.0) {
                        gravity_torques(&self.nominal, self.gravity, &refs)?
                    } else {
                        vec![vec![0.0; self.nominal.dof()]; refs.len()]
                    };
                    refs.iter()
                        .zip(&taus)
                        .map(|(q, t)| self.inner.predict(q, t))
                        .collect::<rotcal_calib::Result<Vec<_>>>()
                })
                .map_err(calib_err)?;
            let values: Vec<f64> = poses
                .iter()
                .flat_map(|p| {
                    let m = p.to_homogeneous();
                    (0..16).map(move |k| m[(k / 4, k % 4)])
                })
                .collect();
            Ok(crate::convert::homogeneous_to_py(py, values))
        })
    }

    /// `RobotIdentification(converged=..., rank=..., position_rms_after=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            let rms = |s: &ResidualStats| {
                s.position
                    .or(s.distance)
                    .map_or(f64::NAN, |g: GroupStats| g.rms)
            };
            Ok(format!(
            "RobotIdentification(converged={}, rank={}, rms_before={:.3e}, rms_after={:.3e}, warnings={})",
            if self.inner.converged { "True" } else { "False" },
            self.inner.identifiability.rank,
            rms(&self.inner.before),
            rms(&self.inner.after),
            self.inner.warnings.len()
        ))
        })
    }
}

impl Pickle for PyRobotIdentification {
    const CLASS: &'static str = "RobotIdentification";
    /// The result (its robot as state TOML), the nominal robot and the gravity.
    type State = (RobotIdentification, String, [f64; 3]);
    fn state(&self, _py: Python<'_>) -> PyResult<Self::State> {
        Ok((
            self.inner.clone(),
            self.nominal.to_state_toml(),
            self.gravity.into(),
        ))
    }
    fn from_state(py: Python<'_>, (inner, nominal, gravity): Self::State) -> PyResult<Self> {
        let nominal = Robot::from_state_toml(&nominal).map_err(crate::core_err)?;
        Ok(Self {
            robot: py_robot(py, &inner.robot)?,
            nominal,
            gravity: Vector3::from(gravity),
            inner,
        })
    }
}
