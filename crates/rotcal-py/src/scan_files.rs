//! Bindings of `rotcal_calib::pointcloud::scan`: PLY and PCD scan files as numpy arrays, and
//! the `(N, 3)` / `(N, 6)` (points and normals) array layout shared by the point-cloud calls.

use numpy::prelude::*;
use numpy::{PyArray2, PyUntypedArray};
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedStr;
use rotcal_calib::pointcloud::scan::{read_scan, write_scan, LengthUnit, Scan, ScanFormat};
use rotcal_calib::pointcloud::PointCloud;

use crate::calib_err;
use crate::convert::{points_to_py, shape_text, vectors_to_py, FloatArray};
use crate::RotcalValueError;

/// Adds the scan-file functions to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(read_point_cloud, m)?)?;
    m.add_function(wrap_pyfunction!(write_point_cloud, m)?)
}

/// A cloud from `(N, 3)` points or `(N, 6)` points and normals (any real dtype), with
/// optional separate `(N, 3)` normals.
pub fn cloud_from(
    points: &Bound<'_, PyAny>,
    normals: Option<&Bound<'_, PyAny>>,
    what: &str,
) -> PyResult<PointCloud> {
    let a = FloatArray::extract(points, what)?;
    let cols = match *a.shape() {
        [_, c @ (3 | 6)] => c,
        _ => {
            return Err(RotcalValueError::new_err(format!(
                "{what}: expected shape (N, 3) or (N, 6), got {}",
                shape_text(a.shape())
            )))
        }
    };
    let v = a.values();
    let pts = v
        .chunks_exact(cols)
        .map(|r| nalgebra::Point3::new(r[0], r[1], r[2]))
        .collect();
    let inline = (cols == 6).then(|| {
        v.chunks_exact(6)
            .map(|r| nalgebra::Vector3::new(r[3], r[4], r[5]))
            .collect::<Vec<_>>()
    });
    let separate = normals
        .map(|n| -> PyResult<Vec<nalgebra::Vector3<f64>>> {
            let a = FloatArray::rows(n, "normals", 3)?;
            let v = a.values();
            Ok(v.chunks_exact(3)
                .map(|r| nalgebra::Vector3::new(r[0], r[1], r[2]))
                .collect())
        })
        .transpose()?;
    let mut c = PointCloud::new(pts).map_err(calib_err)?;
    match (inline, separate) {
        (Some(_), Some(_)) => Err(RotcalValueError::new_err(format!(
            "{what}: (N, 6) points already hold normals; do not pass normals too"
        ))),
        (Some(n), None) | (None, Some(n)) => {
            c.set_normals(n).map_err(calib_err)?;
            Ok(c)
        }
        (None, None) => Ok(c),
    }
}

/// Per-point RGB colours `(N, 3)`: integers in 0..255, or floats in 0..1 (scaled).
fn colours(obj: &Bound<'_, PyAny>) -> PyResult<Vec<[u8; 3]>> {
    let np = numpy::get_array_module(obj.py())?;
    let any = np.call_method1("asarray", (obj,))?;
    let float = any
        .cast::<PyUntypedArray>()
        .map(|a| a.dtype().kind() == b'f')
        .unwrap_or(false);
    let a = FloatArray::rows(&any, "colors", 3)?;
    let scale = if float { 255.0 } else { 1.0 };
    a.values()
        .chunks_exact(3)
        .enumerate()
        .map(|(i, r)| {
            let mut c = [0u8; 3];
            for (slot, &x) in c.iter_mut().zip(r) {
                let v = x * scale;
                if !(0.0..=255.0).contains(&v) {
                    return Err(RotcalValueError::new_err(format!(
                        "colors: row {i} holds {x}, outside {}",
                        if float { "0..1" } else { "0..255" }
                    )));
                }
                *slot = v.round() as u8;
            }
            Ok(c)
        })
        .collect()
}

/// `(points (N, 3), normals (N, 3) or None, colors (N, 3) uint8 or None)`.
type ScanArrays<'py> = (
    Bound<'py, PyArray2<f64>>,
    Option<Bound<'py, PyArray2<f64>>>,
    Option<Bound<'py, PyArray2<u8>>>,
);

/// Reads a PLY (ascii, binary) or PCD (ascii, binary, binary_compressed) point cloud whose
/// coordinates are in `unit` ("m" or "mm"; returned in m). Points with a non-finite
/// coordinate are dropped. Returns `(points (N, 3), normals (N, 3) or None, colors (N, 3)
/// uint8 or None)`. Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (path, *, unit=None))]
#[pyo3(text_signature = "(path, *, unit='m')")]
fn read_point_cloud<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = crate::args::path)] path: std::path::PathBuf,
    #[pyo3(from_py_with = crate::args::opt_text)] unit: Option<PyBackedStr>,
) -> PyResult<ScanArrays<'py>> {
    crate::guard::guarded(|| {
        let unit: &str = unit.as_deref().unwrap_or("m");
        let unit = LengthUnit::parse(unit).map_err(calib_err)?;
        let s = py.detach(|| read_scan(&path, unit)).map_err(calib_err)?;
        let colors = s
            .colors
            .map(|c| {
                let rows: Vec<Vec<u8>> = c.iter().map(|c| c.to_vec()).collect();
                PyArray2::from_vec2(py, &rows)
            })
            .transpose()?;
        Ok((
            points_to_py(py, s.cloud.points()),
            s.cloud.normals().map(|n| vectors_to_py(py, n)),
            colors,
        ))
    })
}

/// Writes points `(N, 3)` (or `(N, 6)` with normals), optional `normals (N, 3)` and
/// `colors (N, 3)` (uint8 0..255 or float 0..1) to a `.ply` or `.pcd` file, `encoding`
/// "binary" (default), "ascii" or, for PCD, "binary_compressed"; coordinates are written in
/// `unit` ("m" or "mm"). Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (path, points, normals=None, colors=None, *, encoding=None, unit=None))]
#[pyo3(
    text_signature = "(path, points, normals=None, colors=None, *, encoding='binary', unit='m')"
)]
fn write_point_cloud(
    py: Python<'_>,
    #[pyo3(from_py_with = crate::args::path)] path: std::path::PathBuf,
    points: &Bound<'_, PyAny>,
    normals: Option<&Bound<'_, PyAny>>,
    colors: Option<&Bound<'_, PyAny>>,
    #[pyo3(from_py_with = crate::args::opt_text)] encoding: Option<PyBackedStr>,
    #[pyo3(from_py_with = crate::args::opt_text)] unit: Option<PyBackedStr>,
) -> PyResult<()> {
    crate::guard::guarded(|| {
        let encoding: &str = encoding.as_deref().unwrap_or("binary");
        let unit: &str = unit.as_deref().unwrap_or("m");
        let unit = LengthUnit::parse(unit).map_err(calib_err)?;
        let format = ScanFormat::from_path(&path, encoding).map_err(calib_err)?;
        let scan = Scan {
            cloud: cloud_from(points, normals, "points")?,
            colors: colors.map(colours).transpose()?,
            dropped: 0,
        };
        py.detach(|| write_scan(&path, &scan, format, unit))
            .map_err(calib_err)
    })
}
