//! Python values <-> the crates' serde spec types (`rotcal_core::spec`, `PlannerSpec`, scenario
//! obstacles) through `pythonize`: dicts, lists, numbers and numpy arrays in, dicts and lists
//! out. No schema lives here; each one is the Rust type's.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::{RotcalTypeError, RotcalValueError};

/// Deepest nesting of dicts and lists accepted in a spec (a guard against hostile input).
pub const MAX_SPEC_DEPTH: usize = 32;

/// `obj` read as the spec type `T`; `what` names it in errors ("obstacle 2", "D-H row 1").
/// numpy arrays and scalars are read as lists and numbers; the spec type checks the values.
/// Errors name the key: "D-H row 1: 'a' must be a number, got string \"x\"" (a
/// `RotcalTypeError`), "obstacle 0: unknown key 'xzy' (expected one of ...)" (a
/// `RotcalValueError`).
pub fn from_py<T: DeserializeOwned>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<T> {
    let plain = plain(obj, what, 0)?;
    let mut de = pythonize::Depythonizer::from_object(&plain);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let key = e.path().to_string();
        let raw = e.into_inner().to_string();
        let message = format!("{what}: {}", readable(&key, &raw));
        if raw.starts_with("invalid type: ") || raw.contains("must be real number") {
            RotcalTypeError::new_err(message)
        } else {
            RotcalValueError::new_err(message)
        }
    })
}

/// serde's messages in the words of the rest of rotcal's errors: keys in quotes and named.
fn readable(key: &str, message: &str) -> String {
    let quoted = |s: &str| s.replace('`', "'");
    if let Some(rest) = message.strip_prefix("unknown field ") {
        return match rest.split_once(", expected ") {
            Some((field, expected)) => {
                format!(
                    "unknown key {} (expected {})",
                    quoted(field),
                    quoted(expected)
                )
            }
            None => format!("unknown key {}", quoted(rest)),
        };
    }
    let at = if key == "." || key.is_empty() {
        String::new()
    } else {
        format!("'{key}' ")
    };
    if let Some((got, expected)) = message
        .strip_prefix("invalid type: ")
        .and_then(|m| m.split_once(", expected "))
    {
        let expected = match expected {
            "f64" | "f32" => "a number".to_string(),
            "a string" | "a boolean" | "a sequence" => expected.to_string(),
            "u64" | "usize" | "u32" | "i64" => "an integer".to_string(),
            other => quoted(other),
        };
        return format!("{at}must be {expected}, got {got}");
    }
    // A Python number conversion that failed inside pythonize.
    let message = message.strip_prefix("TypeError: ").unwrap_or(message);
    if let Some(got) = message.strip_prefix("must be real number, not ") {
        return format!("{at}must be a number, got {got}");
    }
    format!("{at}{message}").trim_start().to_string()
}

/// `value` as Python dicts, lists and numbers.
pub fn to_py<'py>(py: Python<'py>, value: &impl Serialize) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, value).map_err(|e| RotcalValueError::new_err(e.to_string()))
}

/// `obj` with numpy arrays and scalars replaced by lists and Python numbers, recursively.
fn plain<'py>(obj: &Bound<'py, PyAny>, what: &str, depth: usize) -> PyResult<Bound<'py, PyAny>> {
    if depth > MAX_SPEC_DEPTH {
        return Err(RotcalValueError::new_err(format!(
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
