//! Bindings of `rotcal_calib`: the camera model, nine-point (pixel → robot plane) calibration,
//! pivot (TCP) calibration and hand–eye calibration.

use std::path::PathBuf;

use nalgebra::{Isometry3, Matrix3, Point2, Point3};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedStr;
use pyo3::types::PyDict;
use rotcal_calib::camera::{Camera, CameraFileFormat, Distortion, Intrinsics};
use rotcal_calib::hand_eye::{self, Method, RefineOptions, Setup};
use rotcal_calib::nine_point::{fit_map, fit_robust, relative_threshold, MapFit, MapModel, Robust};
use rotcal_calib::tcp::{pivot_calibration as pivot, PivotOptions};

use rotcal_core::math::pose_from_row_major;

use crate::convert::{pose_to_py, rows_to_py, shape_text, FloatArray, ROTATION_TOLERANCE};
use crate::{calib_err, RotcalTypeError, RotcalValueError};

/// Adds the calibration bindings to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyCamera>()?;
    m.add_function(wrap_pyfunction!(_camera_from_opencv, m)?)?;
    m.add_class::<PyNinePointFit>()?;
    m.add_function(wrap_pyfunction!(fit_nine_point, m)?)?;
    m.add_function(wrap_pyfunction!(pivot_calibration, m)?)?;
    m.add_function(wrap_pyfunction!(hand_eye_calibration, m)?)
}

/// An `(N, cols)` array as rows.
fn rows(obj: &Bound<'_, PyAny>, what: &str, cols: usize) -> PyResult<Vec<Vec<f64>>> {
    let a = FloatArray::rows(obj, what, cols)?;
    Ok(a.values().chunks(cols).map(<[f64]>::to_vec).collect())
}

fn points2(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Point2<f64>>> {
    let a = FloatArray::rows(obj, what, 2)?;
    Ok(a.values()
        .chunks_exact(2)
        .map(|r| Point2::new(r[0], r[1]))
        .collect())
}

/// A stack of `(N, 4, 4)` homogeneous matrices as poses.
pub(crate) fn poses(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Isometry3<f64>>> {
    let a = FloatArray::extract(obj, what)?;
    match *a.shape() {
        [_, 4, 4] => {}
        _ => {
            return Err(RotcalValueError::new_err(format!(
                "{what}: expected shape (N, 4, 4), got {}",
                shape_text(a.shape())
            )))
        }
    }
    a.values()
        .chunks_exact(16)
        .enumerate()
        .map(|(i, m)| {
            pose_from_row_major(m, ROTATION_TOLERANCE, &format!("{what}[{i}]"))
                .map_err(|e| RotcalValueError::new_err(e.to_string()))
        })
        .collect()
}

/// A pinhole camera with OpenCV's distortion model (4, 5, 8, 12 or 14 coefficients).
#[pyclass(name = "Camera", module = "rotcal.calib", frozen)]
pub struct PyCamera {
    pub(crate) inner: Camera,
}

/// The arguments of `Camera.from_opencv` that rebuild a camera: matrix rows, distortion,
/// size.
type CameraArgs = (Vec<Vec<f64>>, Vec<f64>, (usize, usize));

/// The intrinsics of a 3 x 3 camera matrix (array-like).
fn camera_matrix(obj: &Bound<'_, PyAny>) -> PyResult<Intrinsics> {
    let a = FloatArray::extract(obj, "camera matrix")?;
    if a.shape() != [3, 3] {
        return Err(RotcalValueError::new_err(format!(
            "camera matrix: expected shape (3, 3), got {}",
            shape_text(a.shape())
        )));
    }
    Intrinsics::from_matrix(&Matrix3::from_row_slice(&a.values())).map_err(calib_err)
}

/// An image size `(width, height)`: two positive integers.
fn image_size(obj: &Bound<'_, PyAny>) -> PyResult<(usize, usize)> {
    let bad = || {
        RotcalValueError::new_err(format!(
            "image size: expected (width, height), two positive integers, got {}",
            obj.repr().map_or_else(|_| "?".into(), |r| r.to_string())
        ))
    };
    let v: Vec<i64> = obj.extract().map_err(|_| bad())?;
    match v[..] {
        [w, h] if w > 0 && h > 0 => Ok((w as usize, h as usize)),
        _ => Err(bad()),
    }
}

/// A distortion vector (array-like of any shape with 4, 5, 8, 12 or 14 values).
fn distortion_values(obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let a = FloatArray::extract(obj, "distortion coefficients")?;
    Ok(a.values().into_owned())
}

/// A path argument (`str` or `os.PathLike`).
fn path_arg(obj: &Bound<'_, PyAny>) -> PyResult<PathBuf> {
    obj.extract::<PathBuf>().map_err(|_| {
        RotcalTypeError::new_err(format!(
            "path: expected a str or os.PathLike, got {}",
            obj.get_type()
                .name()
                .map_or_else(|_| "?".into(), |n| n.to_string())
        ))
    })
}

fn file_format(format: Option<&str>) -> PyResult<Option<CameraFileFormat>> {
    format
        .map(CameraFileFormat::from_name)
        .transpose()
        .map_err(calib_err)
}

#[pymethods]
impl PyCamera {
    /// A camera from intrinsics in pixels, the image size and optional distortion in
    /// OpenCV's order (4, 5, 8, 12 or 14 coefficients, `(k1, k2, p1, p2, k3)` for
    /// Brown–Conrady).
    #[new]
    #[pyo3(signature = (fx, fy, cx, cy, width, height, distortion=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        #[pyo3(from_py_with = crate::args::real)] fx: f64,
        #[pyo3(from_py_with = crate::args::real)] fy: f64,
        #[pyo3(from_py_with = crate::args::real)] cx: f64,
        #[pyo3(from_py_with = crate::args::real)] cy: f64,
        #[pyo3(from_py_with = crate::args::int)] width: usize,
        #[pyo3(from_py_with = crate::args::int)] height: usize,
        distortion: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let k = Intrinsics { fx, fy, cx, cy };
            let inner = match distortion {
                None => Camera::new(k, Distortion::default(), width, height),
                Some(d) => Camera::from_opencv(k, &distortion_values(d)?, width, height),
            }
            .map_err(calib_err)?;
            Ok(Self { inner })
        })
    }

    /// A camera from OpenCV's calibration results: the 3 x 3 camera matrix
    /// `[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`, the distortion vector (4, 5, 8, 12 or 14
    /// coefficients in OpenCV's order; `None` for none) and the image size `(width, height)`.
    #[staticmethod]
    #[pyo3(signature = (camera_matrix, dist_coeffs, size))]
    fn from_opencv(
        camera_matrix: &Bound<'_, PyAny>,
        dist_coeffs: Option<&Bound<'_, PyAny>>,
        size: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let k = self::camera_matrix(camera_matrix)?;
            let size = image_size(size)?;
            let d = match dist_coeffs {
                Some(d) => distortion_values(d)?,
                None => vec![0.0; 5],
            };
            let inner = Camera::from_opencv(k, &d, size.0, size.1).map_err(calib_err)?;
            Ok(Self { inner })
        })
    }

    /// Reads a calibration file: OpenCV `FileStorage` YAML or JSON (`camera_matrix`,
    /// `distortion_coefficients`, `image_width`, `image_height`) or ROS `camera_info` YAML.
    /// `format` ("opencv-yaml", "opencv-json", "ros") defaults to the extension (.json, or
    /// .yaml / .yml with the dialect told by the content).
    #[staticmethod]
    #[pyo3(signature = (path, format=None))]
    fn read(
        py: Python<'_>,
        path: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = crate::args::opt_text)] format: Option<pyo3::pybacked::PyBackedStr>,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let format: Option<&str> = format.as_deref();
            let path = path_arg(path)?;
            let format = file_format(format)?;
            let inner = py
                .detach(|| Camera::read(&path, format))
                .map_err(calib_err)?;
            Ok(Self { inner })
        })
    }

    /// Writes a calibration file; `format` ("opencv-yaml", "opencv-json", "ros") defaults to
    /// the extension (.json: OpenCV JSON, .yaml / .yml: OpenCV YAML). `camera_name` is
    /// written into ROS files.
    #[pyo3(signature = (path, format=None, camera_name=None))]
    #[pyo3(text_signature = "($self, path, format=None, camera_name='camera')")]
    fn write(
        &self,
        py: Python<'_>,
        path: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = crate::args::opt_text)] format: Option<pyo3::pybacked::PyBackedStr>,
        #[pyo3(from_py_with = crate::args::opt_text)] camera_name: Option<PyBackedStr>,
    ) -> PyResult<()> {
        crate::guard::guarded(|| {
            let camera_name: &str = camera_name.as_deref().unwrap_or("camera");
            let format: Option<&str> = format.as_deref();
            let path = path_arg(path)?;
            let format = file_format(format)?;
            let camera = &self.inner;
            py.detach(|| camera.write(&path, format, camera_name))
                .map_err(calib_err)
        })
    }

    /// Pickle support: rebuilt by `rotcal._rotcal._camera_from_opencv(camera_matrix,
    /// distortion, size)` (`Camera.from_opencv`), exactly.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, CameraArgs)> {
        crate::guard::guarded(|| {
            let from_opencv = py
                .import("rotcal._rotcal")?
                .getattr("_camera_from_opencv")?;
            let c = &self.inner;
            let i = c.intrinsics();
            let k = vec![
                vec![i.fx, 0.0, i.cx],
                vec![0.0, i.fy, i.cy],
                vec![0.0, 0.0, 1.0],
            ];
            Ok((
                from_opencv,
                (k, c.opencv_distortion(), (c.width(), c.height())),
            ))
        })
    }

    /// The paper's global camera: 2048 x 2048 px, 3.45 µm pixels, 5 mm lens.
    #[staticmethod]
    fn paper_global() -> PyResult<Self> {
        crate::guard::guarded(|| {
            Ok(Self {
                inner: Camera::paper_global(),
            })
        })
    }

    /// The paper's local (eye-in-hand) camera: 2048 x 2048 px, 3.45 µm pixels, 9 mm lens.
    #[staticmethod]
    fn paper_local() -> PyResult<Self> {
        crate::guard::guarded(|| {
            Ok(Self {
                inner: Camera::paper_local(),
            })
        })
    }

    /// The 3 x 3 camera matrix `[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`.
    #[getter]
    fn camera_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| {
            let i = self.inner.intrinsics();
            Ok(rows_to_py(
                py,
                vec![i.fx, 0.0, i.cx, 0.0, i.fy, i.cy, 0.0, 0.0, 1.0],
                3,
            ))
        })
    }

    /// Distortion coefficients in OpenCV's order, as many as the camera was built with
    /// (5, `(k1, k2, p1, p2, k3)`, for cameras made without a distortion vector).
    #[getter]
    fn distortion<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_vec(py, self.inner.opencv_distortion())))
    }

    /// Image size `(width, height)` in pixels.
    #[getter]
    fn size(&self) -> PyResult<(usize, usize)> {
        crate::guard::guarded(|| Ok((self.inner.width(), self.inner.height())))
    }

    /// Pixels (N, 2) of camera-frame points (N, 3) in front of the camera.
    fn project<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| {
            let mut out = Vec::new();
            for r in rows(points, "points", 3)? {
                let p = self
                    .inner
                    .project(&Point3::new(r[0], r[1], r[2]))
                    .map_err(calib_err)?;
                out.extend([p.x, p.y]);
            }
            Ok(rows_to_py(py, out, 2))
        })
    }

    /// Camera-frame points (N, 3) at depth `z` (m, scalar) behind pixels (N, 2).
    fn unproject<'py>(
        &self,
        py: Python<'py>,
        pixels: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = crate::args::real)] z: f64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| {
            let mut out = Vec::new();
            for p in points2(pixels, "pixels")? {
                let q = self.inner.unproject(&p, z).map_err(calib_err)?;
                out.extend([q.x, q.y, q.z]);
            }
            Ok(rows_to_py(py, out, 3))
        })
    }

    /// A depth image (height, width) in m to camera-frame points (M, 3); pixels with no
    /// measurement (0, negative or non-finite) are skipped.
    fn depth_to_point_cloud<'py>(
        &self,
        py: Python<'py>,
        depth: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| {
            let a = FloatArray::extract(depth, "depth image")?;
            let [h, w] = *a.shape() else {
                return Err(RotcalValueError::new_err(format!(
                    "depth image: expected a 2-D array, got shape {}",
                    shape_text(a.shape())
                )));
            };
            let values = a.values();
            let camera = &self.inner;
            let points = py
                .detach(|| camera.depth_to_point_cloud(&values, w, h))
                .map_err(calib_err)?;
            Ok(rows_to_py(
                py,
                points.iter().flat_map(|p| [p.x, p.y, p.z]).collect(),
                3,
            ))
        })
    }

    /// `Camera(fx=..., fy=..., cx=..., cy=..., size=(w, h))`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            let i = self.inner.intrinsics();
            Ok(format!(
                "Camera(fx={:.3}, fy={:.3}, cx={:.3}, cy={:.3}, size=({}, {}))",
                i.fx,
                i.fy,
                i.cx,
                i.cy,
                self.inner.width(),
                self.inner.height()
            ))
        })
    }
}

/// Rebuilds a pickled camera (`Camera.__reduce__`): `Camera.from_opencv`.
#[pyfunction]
fn _camera_from_opencv(
    camera_matrix: &Bound<'_, PyAny>,
    dist_coeffs: Option<&Bound<'_, PyAny>>,
    size: &Bound<'_, PyAny>,
) -> PyResult<PyCamera> {
    crate::guard::guarded(|| PyCamera::from_opencv(camera_matrix, dist_coeffs, size))
}

/// A fitted pixel → robot-plane map (the nine-point calibration).
#[pyclass(name = "NinePointFit", module = "rotcal.calib", frozen)]
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct PyNinePointFit {
    fit: MapFit,
    inliers: Vec<bool>,
    iterations: usize,
}

#[pymethods]
impl PyNinePointFit {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// The map as a 3 x 3 homogeneous matrix acting on `(u, v, 1)`.
    #[getter]
    fn matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| {
            let m = self.fit.map.matrix();
            Ok(rows_to_py(
                py,
                (0..9).map(|k| m[(k / 3, k % 3)]).collect(),
                3,
            ))
        })
    }

    /// Residual per point (robot units), outliers included.
    #[getter]
    fn residuals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.fit.residuals)))
    }

    /// RMS residual over the inliers.
    #[getter]
    fn rms(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.fit.rms))
    }

    /// Largest inlier residual.
    #[getter]
    fn max(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.fit.max))
    }

    /// Which points the map explains (all true without a robust fit).
    #[getter]
    fn inliers<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<bool>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.inliers)))
    }

    /// Minimal samples RANSAC drew (adaptive) or Huber reweighting rounds; 0 for a plain fit.
    #[getter]
    fn iterations(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.iterations))
    }

    /// Whether the map mirrors (pixel axes flipped against the robot's).
    #[getter]
    fn is_reflection(&self) -> PyResult<bool> {
        crate::guard::guarded(|| Ok(self.fit.map.is_reflection()))
    }

    /// Robot-plane points (N, 2) of pixels (N, 2).
    fn apply<'py>(
        &self,
        py: Python<'py>,
        pixels: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| {
            let out: Vec<f64> = points2(pixels, "pixels")?
                .iter()
                .flat_map(|p| {
                    let q = self.fit.map.apply(p);
                    [q.x, q.y]
                })
                .collect();
            Ok(rows_to_py(py, out, 2))
        })
    }

    /// Pixels (N, 2) of robot-plane points (N, 2) (the inverse map).
    fn apply_inverse<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| {
            let inverse = self.fit.map.inverse().map_err(calib_err)?;
            let out: Vec<f64> = points2(points, "robot points")?
                .iter()
                .flat_map(|p| {
                    let q = inverse.apply(p);
                    [q.x, q.y]
                })
                .collect();
            Ok(rows_to_py(py, out, 2))
        })
    }
}

/// Nine-point calibration generalised to N >= 3 points: a least-squares pixel → robot-plane map
/// (`model`: "similarity", "affine" — the paper's eq. 28 — or "homography"; reflections
/// allowed), optionally robust: `robust="ransac"` (residual `threshold` in robot units,
/// at most `iterations` samples, adaptive, `seed`) or `robust="huber"` (`threshold` = Huber
/// delta; points above 3 x threshold are outliers). `threshold=None`: 0.5 % of the robot
/// points' RMS spread about their centroid (the same in m or mm). Collinear, duplicate or too
/// few points raise RotcalError.
#[pyfunction]
#[pyo3(signature = (pixels, robot_points, model=None, robust=None, threshold=None, iterations=500, seed=0))]
#[pyo3(
    text_signature = "(pixels, robot_points, model='affine', robust=None, threshold=None, iterations=500, seed=0)"
)]
#[allow(clippy::too_many_arguments)]
fn fit_nine_point(
    pixels: &Bound<'_, PyAny>,
    robot_points: &Bound<'_, PyAny>,
    #[pyo3(from_py_with = crate::args::opt_text)] model: Option<PyBackedStr>,
    #[pyo3(from_py_with = crate::args::opt_text)] robust: Option<pyo3::pybacked::PyBackedStr>,
    #[pyo3(from_py_with = crate::args::opt_real)] threshold: Option<f64>,
    #[pyo3(from_py_with = crate::args::int)] iterations: usize,
    #[pyo3(from_py_with = crate::args::int)] seed: u64,
) -> PyResult<PyNinePointFit> {
    crate::guard::guarded(|| {
        let model: &str = model.as_deref().unwrap_or("affine");
        let robust: Option<&str> = robust.as_deref();
        let model: MapModel = crate::args::named(model)?;
        let (px, rb) = (
            points2(pixels, "pixels")?,
            points2(robot_points, "robot points")?,
        );
        let threshold = threshold.unwrap_or_else(|| relative_threshold(&rb, 5e-3));
        let robust = match robust {
            None => None,
            Some("ransac") => Some(Robust::Ransac {
                threshold,
                iterations,
                seed,
            }),
            Some("huber") => Some(Robust::Huber {
                delta: threshold,
                outlier_threshold: 3.0 * threshold,
                max_iterations: iterations.min(100),
            }),
            Some(other) => {
                return Err(RotcalValueError::new_err(format!(
                    "robust must be None, 'ransac' or 'huber', got '{other}'"
                )))
            }
        };
        match robust {
            None => {
                let fit = fit_map(&px, &rb, model).map_err(calib_err)?;
                let inliers = vec![true; px.len()];
                Ok(PyNinePointFit {
                    fit,
                    inliers,
                    iterations: 0,
                })
            }
            Some(r) => {
                let fit = fit_robust(&px, &rb, model, &r).map_err(calib_err)?;
                Ok(PyNinePointFit {
                    fit: fit.fit,
                    inliers: fit.inliers,
                    iterations: fit.iterations,
                })
            }
        }
    })
}

/// Pivot (TCP) calibration from N >= 4 flange poses (N, 4, 4) that all touch one fixed point
/// with the tool tip: returns a dict with `tool_offset` (3,) in the flange frame, `pivot_point`
/// (3,) in the base frame, `residuals` (N,), `rms`, `condition_number`, `dof` (3N − 6),
/// `residual_sigma` (noise per axis from the residuals), `coverage_factor` (Student t),
/// `tool_offset_std`, `pivot_point_std` (±3σ covers 99.73 % for any N), `rotation_spread`
/// (tilt of the tool axis, rad; spin about it does not count), `weak` and `warnings` (list of
/// str). Weak poses (fewer than 6, under 30° of tilt, ill-conditioned) and a residual sigma
/// above 3 times the stated `noise` (per axis, m; default 0.5 mm) also raise a `UserWarning`.
#[pyfunction]
#[pyo3(signature = (flange_poses, noise=None))]
fn pivot_calibration<'py>(
    py: Python<'py>,
    flange_poses: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = crate::args::opt_real)] noise: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    crate::guard::guarded(|| {
        let poses = poses(flange_poses, "flange poses")?;
        let mut options = PivotOptions::default();
        if let Some(noise) = noise {
            options.noise = noise;
        }
        let r = pivot(&poses, &options).map_err(calib_err)?;
        let d = PyDict::new(py);
        let v3 = |v: &nalgebra::Vector3<f64>| PyArray1::from_slice(py, v.as_slice());
        d.set_item("tool_offset", v3(&r.tool_offset))?;
        d.set_item("pivot_point", v3(&r.pivot_point.coords))?;
        d.set_item("residuals", PyArray1::from_slice(py, &r.residuals))?;
        d.set_item("rms", r.rms)?;
        d.set_item("condition_number", r.condition_number)?;
        d.set_item("tool_offset_std", v3(&r.tool_offset_std))?;
        d.set_item("pivot_point_std", v3(&r.pivot_point_std))?;
        d.set_item("rotation_spread", r.rotation_spread)?;
        d.set_item("dof", r.dof)?;
        d.set_item("residual_sigma", r.residual_sigma)?;
        d.set_item("coverage_factor", r.coverage_factor)?;
        let warnings: Vec<String> = r.warnings.iter().map(ToString::to_string).collect();
        if !warnings.is_empty() {
            let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
            py.import("warnings")?.call_method1(
                "warn",
                (
                    format!("weak pivot calibration: {}", warnings.join("; ")),
                    &category,
                    2,
                ),
            )?;
        }
        d.set_item("weak", r.is_weak())?;
        d.set_item("warnings", warnings)?;
        Ok(d)
    })
}

/// Hand–eye calibration AX = XB from robot poses (base ← gripper, N x 4 x 4) and target poses
/// seen by the camera (camera ← target, N x 4 x 4). `setup="eye_in_hand"` gives X = gripper ←
/// camera, `"eye_to_hand"` X = base ← camera; `method` is "tsai_lenz", "park_martin",
/// "daniilidis", "horaud" or "andreff" (the last two as OpenCV's); `refine` adds the two-stage
/// refinement (rotations, then translations with the rotations fixed, noise estimated per
/// case). Returns a dict with `x` (4, 4), `target` (4, 4), `rotation_rms` (rad),
/// `translation_rms` (m), `iterations` and, when refined (else None): `rotation_std` (3,) rad
/// per axis of X's frame, `translation_std` (3,) m, `rotation_sigma` / `rotation_sigma_deg`
/// (RMS rotation error to expect), `translation_sigma` (m), `covariance` (6, 6) of (rotation
/// vector, translation), `noise_rotation` / `noise_translation` (estimated per-pose noise) and
/// `dof` (6N − 12). `rotation_sigma` (rad) / `translation_sigma` (m): the per-pose noise
/// prior (defaults 0.1° and 0.5 mm); `estimate_noise=False` keeps it for the weights and scales
/// the covariance by the variance factor instead.
#[pyfunction]
#[pyo3(signature = (robot_poses, target_poses, setup=None, method=None, refine=true, rotation_sigma=None, translation_sigma=None, estimate_noise=true))]
#[pyo3(
    text_signature = "(robot_poses, target_poses, setup='eye_in_hand', method='tsai_lenz', refine=True, rotation_sigma=None, translation_sigma=None, estimate_noise=True)"
)]
#[allow(clippy::too_many_arguments)]
fn hand_eye_calibration<'py>(
    py: Python<'py>,
    robot_poses: &Bound<'py, PyAny>,
    target_poses: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = crate::args::opt_text)] setup: Option<PyBackedStr>,
    #[pyo3(from_py_with = crate::args::opt_text)] method: Option<PyBackedStr>,
    #[pyo3(from_py_with = crate::args::flag)] refine: bool,
    #[pyo3(from_py_with = crate::args::opt_real)] rotation_sigma: Option<f64>,
    #[pyo3(from_py_with = crate::args::opt_real)] translation_sigma: Option<f64>,
    #[pyo3(from_py_with = crate::args::flag)] estimate_noise: bool,
) -> PyResult<Bound<'py, PyDict>> {
    crate::guard::guarded(|| {
        let setup: &str = setup.as_deref().unwrap_or("eye_in_hand");
        let method: &str = method.as_deref().unwrap_or("tsai_lenz");
        let setup: Setup = crate::args::named(setup)?;
        let method: Method = crate::args::named(method)?;
        let (robot, target) = (
            poses(robot_poses, "robot poses")?,
            poses(target_poses, "target poses")?,
        );
        let defaults = RefineOptions::default();
        let options = RefineOptions {
            rotation_sigma: rotation_sigma.unwrap_or(defaults.rotation_sigma),
            translation_sigma: translation_sigma.unwrap_or(defaults.translation_sigma),
            estimate_noise,
            ..defaults
        };
        let r = py
            .detach(|| {
                hand_eye::calibrate(&robot, &target, setup, method, refine.then_some(&options))
            })
            .map_err(calib_err)?;
        let d = PyDict::new(py);
        d.set_item("x", pose_to_py(py, &r.x))?;
        d.set_item("target", pose_to_py(py, &r.target))?;
        d.set_item("rotation_rms", r.rotation_rms)?;
        d.set_item("translation_rms", r.translation_rms)?;
        d.set_item("iterations", r.iterations)?;
        let u = r.uncertainty.as_ref();
        let v3 = |v: &nalgebra::Vector3<f64>| PyArray1::from_slice(py, v.as_slice()).into_any();
        d.set_item("rotation_std", u.map(|u| v3(&u.rotation_std)))?;
        d.set_item("translation_std", u.map(|u| v3(&u.translation_std)))?;
        d.set_item("rotation_sigma", u.map(|u| u.rotation_sigma))?;
        d.set_item(
            "rotation_sigma_deg",
            u.map(|u| u.rotation_sigma.to_degrees()),
        )?;
        d.set_item("translation_sigma", u.map(|u| u.translation_sigma))?;
        d.set_item(
            "covariance",
            u.map(|u| {
                rows_to_py(
                    py,
                    (0..36).map(|k| u.covariance[(k / 6, k % 6)]).collect(),
                    6,
                )
            }),
        )?;
        d.set_item("noise_rotation", u.map(|u| u.noise.rotation))?;
        d.set_item("noise_translation", u.map(|u| u.noise.translation))?;
        d.set_item("dof", u.map(|u| u.dof))?;
        Ok(d)
    })
}

impl crate::pickling::Pickle for PyNinePointFit {
    const CLASS: &'static str = "NinePointFit";
    type State = Self;
    fn state(&self, _py: Python<'_>) -> PyResult<Self> {
        Ok(self.clone())
    }
    fn from_state(_py: Python<'_>, state: Self) -> PyResult<Self> {
        Ok(state)
    }
}
