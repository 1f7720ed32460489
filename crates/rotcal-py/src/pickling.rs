//! Pickling of rotcal's result and value classes through the serde form of their Rust state.
//!
//! `__reduce__` returns `(rotcal._rotcal._unpickle, (class name, state))`, where the state is
//! the Rust value turned into plain Python lists, dicts and floats by `pythonize` (exact: every
//! float is a Python float, NaN and infinities included). `_unpickle` turns it back through
//! serde, so a pickle restores exactly the object that was pickled. `Robot`'s state is its
//! state TOML and its D-H table; `Template` pickles through its binary file form; `World` re-runs its
//! constructor (`__getnewargs_ex__`).

use pyo3::prelude::*;
use pyo3::PyClass;
use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::alignment::{PyAlignmentRun, PyAlignmentStats};
use crate::calib::PyNinePointFit;
use crate::control::{
    PyJointTrajectory, PyPid, PySimulationResult, PyTrackingComparison, PyTrackingSummary,
};
use crate::identification::model::PyRobotIdentification;
use crate::identification::PyIdentificationResult;
use crate::plan::{PyArmPlan, PyBenchReport, PyPlanResult, PyPlanner, PyScenario, PyTrajectory};
use crate::pointcloud::{PyRegistration, PyTriangleMesh};
use crate::robot::{PyIkResult, PyRobot};
use crate::RotcalValueError;

/// Adds `_unpickle` to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_unpickle, m)?)
}

/// A class that pickles as its serializable Rust state.
pub(crate) trait Pickle: PyClass + Into<PyClassInitializer<Self>> + Sized {
    /// The name `_unpickle` knows the class by (its Python name).
    const CLASS: &'static str;
    /// The state that is pickled.
    type State: Serialize + DeserializeOwned;
    /// The state of `self`.
    fn state(&self, py: Python<'_>) -> PyResult<Self::State>;
    /// The object rebuilt from its state.
    fn from_state(py: Python<'_>, state: Self::State) -> PyResult<Self>;
}

/// What `__reduce__` returns: the reconstructor and its arguments.
pub(crate) type Reduced<'py> = (Bound<'py, PyAny>, (&'static str, Bound<'py, PyAny>));

/// The `__reduce__` value of `obj`.
pub(crate) fn reduce<'py, T: Pickle>(py: Python<'py>, obj: &T) -> PyResult<Reduced<'py>> {
    let unpickle = py.import("rotcal._rotcal")?.getattr("_unpickle")?;
    let state = pythonize::pythonize(py, &obj.state(py)?)
        .map_err(|e| RotcalValueError::new_err(format!("pickling {}: {e}", T::CLASS)))?;
    Ok((unpickle, (T::CLASS, state)))
}

fn restore<T: Pickle>(state: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
    let py = state.py();
    let state: T::State = pythonize::depythonize(state)
        .map_err(|e| RotcalValueError::new_err(format!("unpickling {}: {e}", T::CLASS)))?;
    Ok(Bound::new(py, T::from_state(py, state)?)?
        .into_any()
        .unbind())
}

/// Rebuilds a pickled object (the reconstructor that `__reduce__` names).
#[pyfunction]
fn _unpickle(
    #[pyo3(from_py_with = crate::args::text)] class: pyo3::pybacked::PyBackedStr,
    state: &Bound<'_, PyAny>,
) -> PyResult<Py<PyAny>> {
    crate::guard::guarded(|| {
        let class: &str = &class;
        match class {
            PyAlignmentRun::CLASS => restore::<PyAlignmentRun>(state),
            PyAlignmentStats::CLASS => restore::<PyAlignmentStats>(state),
            PyArmPlan::CLASS => restore::<PyArmPlan>(state),
            PyBenchReport::CLASS => restore::<PyBenchReport>(state),
            PyIdentificationResult::CLASS => restore::<PyIdentificationResult>(state),
            PyIkResult::CLASS => restore::<PyIkResult>(state),
            PyJointTrajectory::CLASS => restore::<PyJointTrajectory>(state),
            PyNinePointFit::CLASS => restore::<PyNinePointFit>(state),
            PyPid::CLASS => restore::<PyPid>(state),
            PyPlanResult::CLASS => restore::<PyPlanResult>(state),
            PyPlanner::CLASS => restore::<PyPlanner>(state),
            PyRegistration::CLASS => restore::<PyRegistration>(state),
            PyRobot::CLASS => restore::<PyRobot>(state),
            PyRobotIdentification::CLASS => restore::<PyRobotIdentification>(state),
            PyScenario::CLASS => restore::<PyScenario>(state),
            PySimulationResult::CLASS => restore::<PySimulationResult>(state),
            PyTrackingComparison::CLASS => restore::<PyTrackingComparison>(state),
            PyTrackingSummary::CLASS => restore::<PyTrackingSummary>(state),
            PyTrajectory::CLASS => restore::<PyTrajectory>(state),
            PyTriangleMesh::CLASS => restore::<PyTriangleMesh>(state),
            other => Err(RotcalValueError::new_err(format!(
                "unpickling: unknown rotcal class '{other}'"
            ))),
        }
    })
}

/// Implements [`Pickle`] for a wrapper whose whole state is its `inner` field.
macro_rules! pickle_inner {
    ($class:ty, $name:literal, $state:ty) => {
        impl $crate::pickling::Pickle for $class {
            const CLASS: &'static str = $name;
            type State = $state;
            fn state(&self, _py: Python<'_>) -> PyResult<$state> {
                Ok(self.inner.clone())
            }
            fn from_state(_py: Python<'_>, inner: $state) -> PyResult<Self> {
                Ok(Self { inner })
            }
        }
    };
}
pub(crate) use pickle_inner;
