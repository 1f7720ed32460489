//! Python values <-> the crates' serde spec types (`rotcal_core::spec`, `PlannerSpec`, scenario
//! obstacles) through `pythonize`: dicts, lists, numbers and numpy arrays in, dicts and lists
//! out. No schema lives here; each one is the Rust type's.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::RotcalError;

/// Deepest nesting of dicts and lists accepted in a spec (a guard against hostile input).
pub const MAX_SPEC_DEPTH: usize = 32;

/// `obj` read as the spec type `T`; `what` names it in errors ("obstacle 2", "D-H rows").
/// numpy arrays and scalars are read as lists and numbers; the spec type checks the values.
pub fn from_py<T: DeserializeOwned>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<T> {
    let plain = plain(obj, what, 0)?;
    pythonize::depythonize(&plain).map_err(|e| RotcalError::new_err(format!("{what}: {e}")))
}

/// `value` as Python dicts, lists and numbers.
pub fn to_py<'py>(py: Python<'py>, value: &impl Serialize) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, value).map_err(|e| RotcalError::new_err(e.to_string()))
}

/// `obj` with numpy arrays and scalars replaced by lists and Python numbers, recursively.
fn plain<'py>(obj: &Bound<'py, PyAny>, what: &str, depth: usize) -> PyResult<Bound<'py, PyAny>> {
    if depth > MAX_SPEC_DEPTH {
        return Err(RotcalError::new_err(format!(
            "{what}: nested deeper than {MAX_SPEC_DEPTH} levels"
        )));
    }
    let py = obj.py();
    if let Ok(dict) = obj.cast::<PyDict>() {
        let out = PyDict::new(py);
        for (k, v) in dict.iter() {
            out.set_item(k, plain(&v, what, depth + 1)?)?;
        }
        return Ok(out.into_any());
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let items = obj
            .try_iter()?
            .map(|item| plain(&item?, what, depth + 1))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(PyList::new(py, items)?.into_any());
    }
    if !obj.is_instance_of::<PyString>() && obj.hasattr("tolist")? {
        return plain(&obj.call_method0("tolist")?, what, depth + 1);
    }
    Ok(obj.clone())
}
