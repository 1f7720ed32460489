//! Bindings of `rotcal_calib::identification`: kinematic parameter identification of a
//! modified-D-H arm (Levenberg–Marquardt on the D-H rows, the base pose and the tool offset)
//! from measured TCP positions, and the identifiability report.
//!
//! Parameters are named as the Rust `Display` of `identification::Parameter` does: `a0`,
//! `alpha0`, `d1`, `theta1` (row i holds `a_{i-1}, alpha_{i-1}, d_i, theta_i`), `base x`,
//! `base rx`, `tool z`.

use nalgebra::Point3;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rotcal_calib::identification::{
    columns, identifiability as report_of, identify as run_identify, IdentificationOptions,
    IdentificationResult, Measurement,
};
use rotcal_calib::mdh::MdhArm;
use rotcal_core::model::dh::DhTable;

use crate::calib_err;
use crate::convert::{points3, pose_to_py, FloatArray};
use crate::pickling::Pickle;
use crate::robot::PyRobot;
use crate::RotcalValueError;

pub mod model;

/// Adds the identification bindings to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    model::register(m)?;
    m.add_class::<PyIdentificationResult>()?;
    m.add_function(wrap_pyfunction!(identify, m)?)?;
    m.add_function(wrap_pyfunction!(identifiability, m)?)
}

/// The robot's modified-D-H table and arm, or an error saying why there is none.
fn arm_of(robot: &PyRobot) -> PyResult<(&DhTable, MdhArm)> {
    let table = robot.table.as_ref().ok_or_else(|| {
        RotcalValueError::new_err(
            "identify needs a robot built from a modified D-H table \
             (Robot.from_mdh, Robot.from_toml or rotcal.robots.rotcal6); \
             rotcal.calib.identify_robot identifies any serial robot, URDF ones included",
        )
    })?;
    Ok((table, MdhArm::from_table(table).map_err(calib_err)?))
}

/// Joint configurations (M, n) as rows.
fn configurations(obj: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<Vec<f64>>> {
    let a = FloatArray::rows(obj, "joint configurations", n)?;
    Ok(a.values().chunks_exact(n).map(<[f64]>::to_vec).collect())
}

/// The report as a dict (`rank`, `condition_number`, `estimated`, `fixed`), each parameter
/// named by `name`.
pub(crate) fn report_to_py<'py, P>(
    py: Python<'py>,
    r: &columns::Identifiability<P>,
    name: impl Fn(&P) -> String,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("rank", r.rank)?;
    d.set_item("condition_number", r.condition_number)?;
    let names: Vec<String> = r.estimated.iter().map(&name).collect();
    d.set_item("estimated", names)?;
    let fixed = PyDict::new(py);
    for f in &r.fixed {
        let merges: Vec<String> = f.merges_with.iter().map(&name).collect();
        fixed.set_item(name(&f.parameter), merges)?;
    }
    d.set_item("fixed", fixed)?;
    Ok(d)
}

/// Which kinematic parameters the configurations `q` (M, n) can identify on `robot` (built
/// from a modified D-H table; its tool translation is the TCP offset): a dict with `rank`,
/// `condition_number` (of the column-scaled Jacobian), `estimated` (parameter names) and
/// `fixed` (name -> names of the estimated parameters it merges with; empty when it does not
/// move the TCP at all).
#[pyfunction]
#[pyo3(signature = (robot, q, rank_tolerance=1e-6))]
fn identifiability<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = crate::args::class)] robot: PyRef<'_, PyRobot>,
    q: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = crate::args::real)] rank_tolerance: f64,
) -> PyResult<Bound<'py, PyDict>> {
    crate::guard::guarded(|| {
        let robot: &PyRobot = &robot;
        let (_, arm) = arm_of(robot)?;
        let qs = configurations(q, arm.dof())?;
        let refs: Vec<&[f64]> = qs.iter().map(Vec::as_slice).collect();
        let r = py
            .detach(|| report_of(&arm, &refs, rank_tolerance))
            .map_err(calib_err)?;
        report_to_py(py, &r, ToString::to_string)
    })
}

/// Identifies `robot`'s kinematic parameters from measured TCP positions `positions` (M, 3,
/// m, in the measuring device's frame) at joint configurations `q` (M, n), starting at the
/// robot's nominal D-H rows, base (device <- link_0) and tool translation. Unidentifiable
/// parameters stay nominal (see `identifiability`). Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (robot, q, positions, *, max_iterations=50, rank_tolerance=1e-6, tolerance=1e-14))]
fn identify(
    py: Python<'_>,
    #[pyo3(from_py_with = crate::args::class)] robot: PyRef<'_, PyRobot>,
    q: &Bound<'_, PyAny>,
    positions: &Bound<'_, PyAny>,
    #[pyo3(from_py_with = crate::args::int)] max_iterations: usize,
    #[pyo3(from_py_with = crate::args::real)] rank_tolerance: f64,
    #[pyo3(from_py_with = crate::args::real)] tolerance: f64,
) -> PyResult<PyIdentificationResult> {
    crate::guard::guarded(|| {
        let robot: &PyRobot = &robot;
        let (table, arm) = arm_of(robot)?;
        let qs = configurations(q, arm.dof())?;
        let ps: Vec<Point3<f64>> = points3(positions, "measured positions")?;
        if ps.len() != qs.len() {
            return Err(RotcalValueError::new_err(format!(
                "identify: {} configurations but {} measured positions",
                qs.len(),
                ps.len()
            )));
        }
        let measurements: Vec<Measurement> = qs
            .into_iter()
            .zip(ps)
            .map(|(q, position)| Measurement { q, position })
            .collect();
        let options = IdentificationOptions {
            max_iterations,
            rank_tolerance,
            tolerance,
        };
        let result = py
            .detach(|| run_identify(&arm, &measurements, &options))
            .map_err(calib_err)?;
        warn_all(py, result.warnings.iter().map(ToString::to_string))?;
        let identified = PyRobot::from_table(result.arm.to_table(table).map_err(calib_err)?)?;
        Ok(PyIdentificationResult {
            inner: result,
            robot: Py::new(py, identified)?,
        })
    })
}

/// Issues every message as a `UserWarning` (attributed to the caller).
pub(crate) fn warn_all(py: Python<'_>, messages: impl Iterator<Item = String>) -> PyResult<()> {
    let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
    let warnings = py.import("warnings")?;
    for m in messages {
        warnings.call_method1("warn", (m, &category, 2))?;
    }
    Ok(())
}

/// The outcome of `identify`.
#[pyclass(name = "IdentificationResult", module = "rotcal.calib", frozen)]
pub struct PyIdentificationResult {
    inner: IdentificationResult,
    robot: Py<PyRobot>,
}

#[pymethods]
impl PyIdentificationResult {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// The identified robot (names, limits and inertia of the nominal one).
    #[getter]
    fn robot(&self, py: Python<'_>) -> PyResult<Py<PyRobot>> {
        crate::guard::guarded(|| Ok(self.robot.clone_ref(py)))
    }

    /// Identified modified-D-H rows `(a, alpha, d, theta_offset)`, shape (n, 4).
    #[getter]
    fn dh_parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        crate::guard::guarded(|| {
            let rows: Vec<f64> = self
                .inner
                .arm
                .rows
                .iter()
                .flat_map(|r| [r.a, r.alpha, r.d, r.theta_offset])
                .collect();
            Ok(crate::convert::rows_to_py(py, rows, 4))
        })
    }

    /// Identified base pose (device <- link_0), (4, 4).
    #[getter]
    fn base<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        crate::guard::guarded(|| Ok(pose_to_py(py, &self.inner.arm.base)))
    }

    /// Identified tool transform (flange <- TCP; only its translation is identified), (4, 4).
    #[getter]
    fn tool<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        crate::guard::guarded(|| Ok(pose_to_py(py, &self.inner.arm.tool)))
    }

    /// Names of the estimated parameters.
    #[getter]
    fn estimated(&self) -> PyResult<Vec<String>> {
        crate::guard::guarded(|| {
            Ok(self
                .inner
                .identifiability
                .estimated
                .iter()
                .map(ToString::to_string)
                .collect())
        })
    }

    /// Standard deviations of the estimated parameters (m or rad), in `estimated` order.
    #[getter]
    fn std<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.inner.std)))
    }

    /// The identifiability report (as returned by `identifiability`).
    #[getter]
    fn identifiability<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        crate::guard::guarded(|| report_to_py(py, &self.inner.identifiability, ToString::to_string))
    }

    /// RMS position residual per coordinate with the nominal arm, m.
    #[getter]
    fn rms_before(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.inner.rms_before))
    }

    /// RMS position residual per coordinate with the identified arm, m.
    #[getter]
    fn rms_after(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.inner.rms_after))
    }

    /// Levenberg–Marquardt iterations spent.
    #[getter]
    fn iterations(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.iterations))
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

    /// Data warnings, each starting with its name (`condition_number`).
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

    /// `IdentificationResult(rms_before=..., rms_after=..., rank=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "IdentificationResult(rms_before={:.3e}, rms_after={:.3e}, rank={})",
                self.inner.rms_before, self.inner.rms_after, self.inner.identifiability.rank
            ))
        })
    }
}

impl Pickle for PyIdentificationResult {
    const CLASS: &'static str = "IdentificationResult";
    /// The result and the state of the identified robot.
    type State = (IdentificationResult, <PyRobot as Pickle>::State);
    fn state(&self, py: Python<'_>) -> PyResult<Self::State> {
        Ok((
            self.inner.clone(),
            Pickle::state(&*self.robot.borrow(py), py)?,
        ))
    }
    fn from_state(py: Python<'_>, (inner, robot): Self::State) -> PyResult<Self> {
        Ok(Self {
            inner,
            robot: Py::new(py, <PyRobot as Pickle>::from_state(py, robot)?)?,
        })
    }
}
