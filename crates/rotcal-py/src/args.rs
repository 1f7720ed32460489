//! Argument extractors for `#[pyo3(from_py_with = ...)]`: integers and paths whose pyo3
//! conversion would fail with a bare `OverflowError` or `TypeError` fail with a
//! [`RotcalOverflowError`] (an `OverflowError`) or a [`RotcalTypeError`] (a `TypeError`)
//! instead, naming what was expected; pyo3 adds the argument's name as a note.
//!
//! | extractor | Rust type | refuses |
//! |---|---|---|
//! | [`int`] | `usize`, `u64`, `u32`, `u8`, `isize`, `i64`, `i32` | a non-integer ([`RotcalTypeError`]), an integer out of range ([`RotcalOverflowError`]) |
//! | [`opt_int`] | `Option` of those | the same; `None` passes |
//! | [`path`] | `PathBuf` | anything but `str` or `os.PathLike` (`bytes` included) |
//! | [`opt_path`] | `Option<PathBuf>` | the same; `None` passes |
//! | [`path_list`] | `Vec<PathBuf>` | a single `str`/`bytes`/path (not a list), a list with a non-path |
//! | [`opt_path_list`] | `Option<Vec<PathBuf>>` | the same; `None` passes |
//! | [`real`], [`opt_real`] | `f64`, `Option<f64>` | anything `float()` refuses (a string, an array of more than one value) |
//! | [`flag`], [`opt_flag`] | `bool`, `Option<bool>` | anything but `True` / `False` (numpy's too) |
//! | [`text`], [`opt_text`] | `PyBackedStr`, `Option<PyBackedStr>` (for `&str`) | anything but a `str` |
//! | [`class`], [`opt_class`] | `PyRef<T>`, `Option<PyRef<T>>` (for `&T`) | an object of another class |
//! | [`typed`] | any other pyo3-convertible type (`[f64; 2]`, `Vec<u8>`, a dict, tuples) | what pyo3 refuses |
//! | [`named`] (on a `&str` already extracted) | a [`Named`] setting (`ForwardMethod`, `MotionCheck`, …) | a name not in the setting's table ([`RotcalValueError`]) |
//!
//! The bindings take these through `#[pyo3(from_py_with = crate::args::...)]`; a `&str` or
//! `&T` parameter becomes the owning type above, re-borrowed on the function's first line. A
//! `str` parameter with a string default (`method="cholesky"`) takes [`opt_text`] with a `None`
//! default in `signature`, the real default in an explicit `text_signature` (what Python's
//! `inspect` and the stubs show), and `unwrap_or("cholesky")` on the first line: pyo3 needs a
//! default of the parameter's own type, and a `PyBackedStr` has no literal.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::pybacked::PyBackedStr;
use pyo3::types::{PyBytes, PyInt, PyString};
use pyo3::PyClass;
use rotcal_core::spec::Named;

use crate::{RotcalOverflowError, RotcalTypeError, RotcalValueError};

/// The Python type name of `obj` (for messages).
fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// An integer type [`int`] extracts, with its range for the messages.
pub trait IntArg: Sized {
    /// Smallest value, as text.
    const MIN: &'static str;
    /// Largest value, as text.
    const MAX: &'static str;
    /// pyo3's own conversion.
    fn convert(obj: &Bound<'_, PyAny>) -> PyResult<Self>;
}

macro_rules! int_arg {
    ($($t:ty: $min:literal, $max:literal;)*) => {
        $(
            impl IntArg for $t {
                const MIN: &'static str = $min;
                const MAX: &'static str = $max;
                fn convert(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
                    obj.extract::<$t>()
                }
            }
        )*
    };
}

int_arg! {
    usize: "0", "2**64 - 1";
    u64: "0", "2**64 - 1";
    u32: "0", "2**32 - 1";
    u8: "0", "255";
    isize: "-2**63", "2**63 - 1";
    i64: "-2**63", "2**63 - 1";
    i32: "-2**31", "2**31 - 1";
}

/// An integer argument (see the module docs).
pub fn int<T: IntArg>(obj: &Bound<'_, PyAny>) -> PyResult<T> {
    T::convert(obj).map_err(|_| {
        let expected = format!("expected an integer from {} to {}", T::MIN, T::MAX);
        if obj.is_instance_of::<PyInt>() {
            RotcalOverflowError::new_err(format!("{expected}, got {obj}"))
        } else {
            RotcalTypeError::new_err(format!("{expected}, got {}", type_name(obj)))
        }
    })
}

/// An optional integer argument: `None` or [`int`].
pub fn opt_int<T: IntArg>(obj: &Bound<'_, PyAny>) -> PyResult<Option<T>> {
    optional(obj, int)
}

/// A path argument: a `str` or an `os.PathLike` (see the module docs).
pub fn path(obj: &Bound<'_, PyAny>) -> PyResult<PathBuf> {
    if obj.is_instance_of::<PyBytes>() {
        return Err(RotcalTypeError::new_err(
            "expected a path (str or os.PathLike), got bytes: decode it first",
        ));
    }
    obj.extract::<PathBuf>().map_err(|_| {
        RotcalTypeError::new_err(format!(
            "expected a path (str or os.PathLike), got {}",
            type_name(obj)
        ))
    })
}

/// An optional path argument: `None` or [`path`].
pub fn opt_path(obj: &Bound<'_, PyAny>) -> PyResult<Option<PathBuf>> {
    optional(obj, path)
}

/// A list (any iterable but a string) of paths.
pub fn path_list(obj: &Bound<'_, PyAny>) -> PyResult<Vec<PathBuf>> {
    if obj.is_instance_of::<PyString>()
        || obj.is_instance_of::<PyBytes>()
        || path(obj).is_ok() && obj.try_iter().is_err()
    {
        return Err(RotcalTypeError::new_err(format!(
            "expected a list of paths, got a single {} (wrap one directory in a list)",
            type_name(obj)
        )));
    }
    let items = obj.try_iter().map_err(|_| {
        RotcalTypeError::new_err(format!("expected a list of paths, got {}", type_name(obj)))
    })?;
    items.map(|item| path(&item?)).collect()
}

/// An optional list of paths: `None` or [`path_list`].
pub fn opt_path_list(obj: &Bound<'_, PyAny>) -> PyResult<Option<Vec<PathBuf>>> {
    optional(obj, path_list)
}

/// `None` or the extractor's value.
fn optional<'a, 'py, T>(
    obj: &'a Bound<'py, PyAny>,
    extract: impl FnOnce(&'a Bound<'py, PyAny>) -> PyResult<T>,
) -> PyResult<Option<T>> {
    if obj.is_none() {
        Ok(None)
    } else {
        extract(obj).map(Some)
    }
}

/// A real-number argument: a Python or numpy scalar (see the module docs).
pub fn real(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    obj.extract::<f64>().map_err(|_| {
        RotcalTypeError::new_err(format!("expected a real number, got {}", type_name(obj)))
    })
}

/// An optional real number: `None` or [`real`].
pub fn opt_real(obj: &Bound<'_, PyAny>) -> PyResult<Option<f64>> {
    optional(obj, real)
}

/// A boolean argument: `True` or `False`.
pub fn flag(obj: &Bound<'_, PyAny>) -> PyResult<bool> {
    obj.extract::<bool>().map_err(|_| {
        RotcalTypeError::new_err(format!("expected True or False, got {}", type_name(obj)))
    })
}

/// An optional boolean: `None` or [`flag`].
pub fn opt_flag(obj: &Bound<'_, PyAny>) -> PyResult<Option<bool>> {
    optional(obj, flag)
}

/// A string argument.
pub fn text(obj: &Bound<'_, PyAny>) -> PyResult<PyBackedStr> {
    obj.extract::<PyBackedStr>()
        .map_err(|_| RotcalTypeError::new_err(format!("expected a str, got {}", type_name(obj))))
}

/// An optional string: `None` or [`text`].
pub fn opt_text(obj: &Bound<'_, PyAny>) -> PyResult<Option<PyBackedStr>> {
    optional(obj, text)
}

/// An object of the rotcal class `T` (borrowed for the call).
pub fn class<'py, T: PyClass>(obj: &Bound<'py, PyAny>) -> PyResult<PyRef<'py, T>> {
    obj.extract::<PyRef<'py, T>>().map_err(|_| {
        RotcalTypeError::new_err(format!("expected a {}, got {}", T::NAME, type_name(obj)))
    })
}

/// An optional object of the rotcal class `T`: `None` or [`class`].
pub fn opt_class<'py, T: PyClass>(obj: &Bound<'py, PyAny>) -> PyResult<Option<PyRef<'py, T>>> {
    optional(obj, class)
}

/// Any other argument type pyo3 converts (`[f64; 2]`, `Vec<u8>`, a dict, a list of tuples):
/// pyo3's conversion error becomes a [`RotcalTypeError`] with its message.
pub fn typed<'py, T>(obj: &Bound<'py, PyAny>) -> PyResult<T>
where
    T: for<'a> FromPyObject<'a, 'py>,
{
    obj.extract::<T>().map_err(|e| {
        let e: PyErr = e.into();
        RotcalTypeError::new_err(format!("{} (got {})", e, type_name(obj)))
    })
}

/// The setting called `name` ([`Named`]: solver, frame, integrator names), or a
/// [`RotcalValueError`] that lists the names it takes.
pub fn named<T: Named>(name: &str) -> PyResult<T> {
    T::from_name(name).map_err(|e| RotcalValueError::new_err(e.to_string()))
}
