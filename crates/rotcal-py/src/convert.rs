//! numpy <-> nalgebra conversions shared by every binding module.
//!
//! Inputs are read through [`FloatArray`]: a float64 ndarray is used as it is (no copy when it
//! is C-contiguous); anything else numpy can turn into an integer or floating-point array (lists,
//! int arrays, float32 arrays) is converted; strings, booleans, complex numbers, objects and
//! ragged lists are rejected with a [`RotcalError`] that names the argument. Outputs are new
//! float64 arrays: poses `(4, 4)` row-major homogeneous matrices, batches of poses `(N, 4, 4)`.

use std::borrow::Cow;

use nalgebra::{Isometry3, IsometryMatrix3, Matrix6xX};
use numpy::ndarray::{Array2, Array3, ArrayView2, ShapeBuilder};
use numpy::prelude::*;
use numpy::IntoPyArray;
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayDyn, PyReadonlyArrayDyn, PyUntypedArray};
use pyo3::prelude::*;
use rotcal_core::math::{matrix_pose_from_row_major, pose_from_row_major};

use crate::{RotcalTypeError, RotcalValueError};

/// Largest orthonormality error accepted in the rotation block of an input pose.
pub const ROTATION_TOLERANCE: f64 = 1e-6;

/// A read-only float64 view of a Python argument.
pub struct FloatArray<'py> {
    array: PyReadonlyArrayDyn<'py, f64>,
}

impl<'py> FloatArray<'py> {
    /// Reads `obj` as a float64 array; `what` names the argument in error messages.
    pub fn extract(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Self> {
        if let Ok(array) = obj.cast::<PyArrayDyn<f64>>() {
            return Self::readonly(array, what);
        }
        let bad = |detail: String| RotcalTypeError::new_err(format!("{what}: {detail}"));
        let np = numpy::get_array_module(obj.py())?;
        let any = np
            .call_method1("asarray", (obj,))
            .map_err(|e| bad(format!("not a numeric array ({e})")))?;
        let untyped = any
            .cast::<PyUntypedArray>()
            .map_err(|_| bad("not a numeric array".into()))?;
        let dtype = untyped.dtype();
        if !matches!(dtype.kind(), b'i' | b'u' | b'f') {
            return Err(bad(format!(
                "expected real numbers, got an array of dtype {dtype}"
            )));
        }
        let converted = any.call_method1("astype", (numpy::dtype::<f64>(obj.py()),))?;
        Self::readonly(converted.cast::<PyArrayDyn<f64>>()?, what)
    }

    fn readonly(array: &Bound<'py, PyArrayDyn<f64>>, what: &str) -> PyResult<Self> {
        let array = array
            .try_readonly()
            .map_err(|e| RotcalValueError::new_err(format!("{what}: {e}")))?;
        Ok(Self { array })
    }

    /// Reads `obj` as a 1-D array (a joint vector and the like).
    pub fn vector(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Self> {
        let a = Self::extract(obj, what)?;
        if a.shape().len() != 1 {
            return Err(RotcalValueError::new_err(format!(
                "{what}: expected a 1-D array, got shape {}",
                shape_text(a.shape())
            )));
        }
        Ok(a)
    }

    /// Reads `obj` as a 2-D array with `cols` columns (a batch of `N` rows).
    pub fn rows(obj: &Bound<'py, PyAny>, what: &str, cols: usize) -> PyResult<Self> {
        let a = Self::extract(obj, what)?;
        match *a.shape() {
            [_, c] if c == cols => Ok(a),
            _ => Err(RotcalValueError::new_err(format!(
                "{what}: expected shape (N, {cols}), got {}",
                shape_text(a.shape())
            ))),
        }
    }

    /// The array's shape.
    pub fn shape(&self) -> &[usize] {
        self.array.shape()
    }

    /// The values in row-major (C) order; borrowed when the array is C-contiguous.
    pub fn values(&self) -> Cow<'_, [f64]> {
        // `as_slice` also succeeds for Fortran-contiguous arrays (memory order), so check the
        // layout first.
        match self.array.as_slice() {
            Ok(s) if self.array.is_c_contiguous() => Cow::Borrowed(s),
            _ => Cow::Owned(self.array.as_array().iter().copied().collect()),
        }
    }
}

/// `out` (a caller's array, checked) or a new float64 array of `shape`, filled by `fill` with
/// the values in row-major order, without the GIL. A caller's array must be float64, of
/// exactly `shape`, writeable, aligned and C-ordered by its strides (an F-ordered or strided
/// view is refused, not silently written in the wrong order); it is what is returned.
pub fn fill_out<'py, F>(
    py: Python<'py>,
    out: Option<Bound<'py, PyAny>>,
    shape: &[usize],
    fill: F,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
where
    F: FnOnce(&mut [f64]) -> rotcal_core::Result<()> + Send,
{
    let array = match out {
        Some(o) => checked_out(o, shape)?,
        None => PyArrayDyn::zeros(py, shape, false),
    };
    {
        let mut view = array
            .try_readwrite()
            .map_err(|e| RotcalValueError::new_err(format!("out: {e}")))?;
        let flat = view
            .as_slice_mut()
            .map_err(|_| RotcalValueError::new_err("out: must be a C-contiguous float64 array"))?;
        py.detach(|| fill(flat)).map_err(crate::core_err)?;
    }
    Ok(array)
}

/// A caller's output array, checked: float64, `shape`, C order by strides, aligned.
fn checked_out<'py>(
    out: Bound<'py, PyAny>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let want = shape_text(shape);
    let array = out.cast_into::<PyArrayDyn<f64>>().map_err(|e| {
        let got = e.into_inner();
        let what = match got.getattr("dtype") {
            Ok(dtype) => format!("an array of dtype {dtype}"),
            Err(_) => got.get_type().to_string(),
        };
        RotcalValueError::new_err(format!(
            "out: expected a float64 array of shape {want}, got {what}"
        ))
    })?;
    if array.shape() != shape {
        return Err(RotcalValueError::new_err(format!(
            "out: expected shape {want}, got {}",
            shape_text(array.shape())
        )));
    }
    // C order by strides: each axis of more than one element steps over the whole axes after
    // it (axes of length 0 or 1 have no meaningful stride).
    let mut step = std::mem::size_of::<f64>() as isize;
    for (&len, &stride) in shape.iter().zip(array.strides()).rev() {
        if len > 1 && stride != step {
            return Err(RotcalValueError::new_err(format!(
                "out: must be a C-contiguous float64 array (strides {:?} for shape {want})",
                array.strides()
            )));
        }
        step *= len as isize;
    }
    if !(array.data() as usize).is_multiple_of(std::mem::align_of::<f64>()) {
        return Err(RotcalValueError::new_err(
            "out: the array's data is not aligned for float64",
        ));
    }
    Ok(array)
}

/// Values up to which [`vector_values`] copies a float64 ndarray onto the stack.
const INLINE_VALUES: usize = 16;

/// The values of a 1-D argument (see [`vector_values`]): on the stack when a short float64
/// ndarray gave them, otherwise in a vector.
pub enum Values {
    /// The first `len` entries of `buf`.
    Inline {
        /// Storage.
        buf: [f64; INLINE_VALUES],
        /// Number of values.
        len: usize,
    },
    /// Any length.
    Heap(Vec<f64>),
}

impl std::ops::Deref for Values {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        match self {
            Values::Inline { buf, len } => &buf[..*len],
            Values::Heap(v) => v,
        }
    }
}

/// The values of a 1-D argument, copied: a float64 ndarray of at most [`INLINE_VALUES`]
/// entries element by element onto the stack, a longer one from its buffer (the fast paths of
/// the single-sample functions: no conversion, no borrow bookkeeping, no allocation for a joint
/// vector), anything else through [`FloatArray::vector`].
pub fn vector_values(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Values> {
    if let Ok(array) = obj.cast::<PyArray1<f64>>() {
        let len = array.len();
        if len <= INLINE_VALUES {
            let mut buf = [0.0; INLINE_VALUES];
            let copied = buf[..len]
                .iter_mut()
                .enumerate()
                .all(|(i, x)| array.get_owned(i).map(|v| *x = v).is_some());
            if copied {
                return Ok(Values::Inline { buf, len });
            }
        } else if let Ok(values) = array.to_vec() {
            return Ok(Values::Heap(values));
        }
    }
    Ok(Values::Heap(
        FloatArray::vector(obj, what)?.values().into_owned(),
    ))
}

/// A shape as Python prints it: `(4,)`, `(2, 3)`.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => {
            let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
            format!("({})", dims.join(", "))
        }
    }
}

/// Reads a `(4, 4)` homogeneous matrix as a pose: the bottom row must be `[0, 0, 0, 1]` and the
/// rotation block orthonormal to within [`ROTATION_TOLERANCE`] (it is re-orthonormalised).
pub fn pose(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Isometry3<f64>> {
    pose_from_row_major(&pose_values(obj, what)?, ROTATION_TOLERANCE, what)
        .map_err(|e| RotcalValueError::new_err(e.to_string()))
}

/// [`pose`] with the rotation kept as a matrix (no round trip through a quaternion).
pub fn matrix_pose(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<IsometryMatrix3<f64>> {
    matrix_pose_from_row_major(&pose_values(obj, what)?, ROTATION_TOLERANCE, what)
        .map_err(|e| RotcalValueError::new_err(e.to_string()))
}

/// The 16 row-major values of a `(4, 4)` argument.
fn pose_values(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    // A C-ordered float64 (4, 4) array is copied out without numpy's borrow bookkeeping (a
    // third of the binding's cost of an IK call).
    if let Ok(array) = obj.cast::<PyArray2<f64>>() {
        if array.shape() == [4, 4] && array.is_c_contiguous() {
            if let Ok(values) = array.to_vec() {
                return Ok(values);
            }
        }
    }
    let a = FloatArray::extract(obj, what)?;
    if a.shape() != [4, 4] {
        return Err(RotcalValueError::new_err(format!(
            "{what}: expected a (4, 4) homogeneous matrix, got shape {}",
            shape_text(a.shape())
        )));
    }
    Ok(a.values().into_owned())
}

/// A pose as a new `(4, 4)` float64 array.
pub fn pose_to_py<'py>(py: Python<'py>, pose: &Isometry3<f64>) -> Bound<'py, PyArray2<f64>> {
    let m = pose.to_homogeneous().transpose();
    copy_rows_to_py(py, m.as_slice(), 4)
}

/// A rotation-matrix pose as a new `(4, 4)` float64 array (its entries as they are, no
/// conversion through a quaternion).
pub fn matrix_pose_to_py<'py>(
    py: Python<'py>,
    pose: &nalgebra::IsometryMatrix3<f64>,
) -> Bound<'py, PyArray2<f64>> {
    let (r, p) = (pose.rotation.matrix(), &pose.translation.vector);
    #[rustfmt::skip]
    let rows = [
        r[(0, 0)], r[(0, 1)], r[(0, 2)], p.x,
        r[(1, 0)], r[(1, 1)], r[(1, 2)], p.y,
        r[(2, 0)], r[(2, 1)], r[(2, 2)], p.z,
        0.0, 0.0, 0.0, 1.0,
    ];
    copy_rows_to_py(py, &rows, 4)
}

/// Row-major homogeneous matrices (16 values per pose, as
/// `Robot::fk_batch_homogeneous_into` writes them) as a new `(N, 4, 4)` float64 array.
#[allow(clippy::expect_used, reason = "the length is 16 n by construction")]
pub fn homogeneous_to_py(py: Python<'_>, values: Vec<f64>) -> Bound<'_, PyArray3<f64>> {
    let n = values.len() / 16;
    let array = Array3::from_shape_vec((n, 4, 4), values).expect("callers pass 16 values per pose");
    PyArray3::from_owned_array(py, array)
}

/// Homogeneous matrices as a new `(N, 4, 4)` float64 array.
pub fn poses_to_py(
    py: Python<'_>,
    poses: impl IntoIterator<Item = nalgebra::Matrix4<f64>>,
) -> Bound<'_, PyArray3<f64>> {
    let flat = poses
        .into_iter()
        .flat_map(|m| (0..16).map(move |k| m[(k / 4, k % 4)]))
        .collect();
    homogeneous_to_py(py, flat)
}

/// A `6 x n` matrix as a new `(6, n)` float64 array in Fortran order (its storage copied as it
/// is, one numpy allocation and no transpose; Pinocchio's Jacobians are Fortran-ordered too).
#[allow(clippy::expect_used, reason = "a 6 x n matrix holds 6 n values")]
pub fn matrix6x_to_py<'py>(py: Python<'py>, m: &Matrix6xX<f64>) -> Bound<'py, PyArray2<f64>> {
    ArrayView2::from_shape((6, m.ncols()).f(), m.as_slice())
        .expect("6 n values")
        .to_pyarray(py)
}

/// Values up to which an output is copied into a new numpy array rather than handed over:
/// handing a buffer to numpy also creates a Python object that keeps it alive, which costs
/// more than copying a small array.
const COPY_UP_TO: usize = 4096;

/// Row-major values as a new `(len / cols, cols)` float64 array.
#[allow(clippy::expect_used, reason = "callers pass whole rows")]
pub fn rows_to_py(py: Python<'_>, values: Vec<f64>, cols: usize) -> Bound<'_, PyArray2<f64>> {
    if values.len() <= COPY_UP_TO {
        return copy_rows_to_py(py, &values, cols);
    }
    Array2::from_shape_vec((values.len() / cols.max(1), cols), values)
        .expect("whole rows")
        .into_pyarray(py)
}

/// Row-major values copied into a new `(len / cols, cols)` float64 array (one numpy
/// allocation; for small outputs, see [`rows_to_py`]).
#[allow(clippy::expect_used, reason = "callers pass whole rows")]
fn copy_rows_to_py<'py>(py: Python<'py>, values: &[f64], cols: usize) -> Bound<'py, PyArray2<f64>> {
    ArrayView2::from_shape((values.len() / cols.max(1), cols), values)
        .expect("whole rows")
        .to_pyarray(py)
}

/// One value per joint: a scalar (the same for every joint) or an `(n,)` array.
pub fn per_joint(obj: &Bound<'_, PyAny>, what: &str, n: usize) -> PyResult<Vec<f64>> {
    let a = FloatArray::extract(obj, what)?;
    match *a.shape() {
        [] => Ok(vec![a.values()[0]; n]),
        [m] if m == n => Ok(a.values().into_owned()),
        _ => Err(RotcalValueError::new_err(format!(
            "{what}: expected a scalar or shape ({n},), got {}",
            shape_text(a.shape())
        ))),
    }
}

/// An `(N, 3)` array as points.
pub fn points3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<nalgebra::Point3<f64>>> {
    let a = FloatArray::rows(obj, what, 3)?;
    let v = a.values();
    Ok(v.chunks_exact(3)
        .map(|r| nalgebra::Point3::new(r[0], r[1], r[2]))
        .collect())
}

/// A `(3,)` array as a vector.
pub fn vector3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<nalgebra::Vector3<f64>> {
    let a = FloatArray::vector(obj, what)?;
    let v = a.values();
    if v.len() != 3 {
        return Err(RotcalValueError::new_err(format!(
            "{what}: expected 3 values, got {}",
            v.len()
        )));
    }
    Ok(nalgebra::Vector3::new(v[0], v[1], v[2]))
}

/// Points as a new `(N, 3)` float64 array.
pub fn points_to_py<'a, 'py>(
    py: Python<'py>,
    points: impl IntoIterator<Item = &'a nalgebra::Point3<f64>>,
) -> Bound<'py, PyArray2<f64>> {
    rows_to_py(
        py,
        points.into_iter().flat_map(|p| [p.x, p.y, p.z]).collect(),
        3,
    )
}

/// Vectors as a new `(N, 3)` float64 array.
pub fn vectors_to_py<'a, 'py>(
    py: Python<'py>,
    vectors: impl IntoIterator<Item = &'a nalgebra::Vector3<f64>>,
) -> Bound<'py, PyArray2<f64>> {
    rows_to_py(
        py,
        vectors.into_iter().flat_map(|p| [p.x, p.y, p.z]).collect(),
        3,
    )
}
