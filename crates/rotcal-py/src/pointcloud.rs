//! Bindings of `rotcal_calib::pointcloud` on `(N, 3)` arrays: voxel down-sampling,
//! statistical outlier removal, normals, bilateral filtering, RANSAC plane segmentation,
//! triangle meshes (STL, procedural parts, sampling), template training, the pose-estimation
//! pipeline (SAC-IA + point-to-plane ICP with the ambiguity warning) and synthetic depth
//! scenes with known ground truth.

use nalgebra::Point3;
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedStr;
use pyo3::types::PyDict;
use rotcal_calib::pointcloud::filters::{
    bilateral_filter as bilateral, statistical_outlier_removal as sor, voxel_downsample as voxel,
};
use rotcal_calib::pointcloud::normals::{estimate_normals as normals_of, NormalOrientation};
use rotcal_calib::pointcloud::plane::{segment_plane as ransac_plane, PlaneOptions};
use rotcal_calib::pointcloud::registration::{
    BilateralOptions, PipelineOptions, Registration, ScoredPose, TemplateOptions, Visibility,
};
use rotcal_calib::pointcloud::scene::{
    render, resting_pose, tilted_camera_pose, SceneObject, SceneSpec,
};
use rotcal_calib::pointcloud::{estimate_pose as pipeline, Template, TriangleMesh};

use crate::calib::PyCamera;
use crate::calib_err;
use crate::convert::{
    points3, points_to_py, pose, pose_to_py, poses_to_py, shape_text, vector3, vectors_to_py,
    FloatArray,
};
use crate::scan_files::cloud_from;
use crate::RotcalValueError;

/// Adds the point-cloud bindings to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTriangleMesh>()?;
    m.add_class::<PyTemplate>()?;
    m.add_class::<PyRegistration>()?;
    m.add_function(wrap_pyfunction!(voxel_downsample, m)?)?;
    m.add_function(wrap_pyfunction!(statistical_outlier_removal, m)?)?;
    m.add_function(wrap_pyfunction!(estimate_normals, m)?)?;
    m.add_function(wrap_pyfunction!(bilateral_filter, m)?)?;
    m.add_function(wrap_pyfunction!(segment_plane, m)?)?;
    m.add_function(wrap_pyfunction!(estimate_pose, m)?)?;
    m.add_function(wrap_pyfunction!(render_depth_scene, m)?)?;
    m.add_function(wrap_pyfunction!(camera_pose_tilted, m)?)?;
    m.add_function(wrap_pyfunction!(resting_pose_on_table, m)?)?;
    m.add_function(wrap_pyfunction!(_template_from_bytes, m)?)?;
    crate::scan_files::register(m)
}

/// An `(N, 3)` float64 array.
type Points<'py> = Bound<'py, PyArray2<f64>>;

/// Points `(N, 3)` with one value per point.
type PointsAnd<'py, T> = (Points<'py>, Bound<'py, PyArray1<T>>);

/// Indices as a new int64 array.
fn indices_to_py<'py>(py: Python<'py>, idx: &[usize]) -> Bound<'py, PyArray1<i64>> {
    PyArray1::from_vec(py, idx.iter().map(|&i| i as i64).collect())
}

/// Replaces the points (N, 3) of each cubic voxel of edge `voxel` (m) by their centroid, in
/// order of first occurrence: (M, 3). Runs without the GIL.
#[pyfunction]
#[pyo3(name = "voxel_downsample")]
fn voxel_downsample<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = crate::args::real)] voxel_size: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    crate::guard::guarded(|| {
        let c = cloud_from(points, None, "points")?;
        let out = py.detach(|| voxel(&c, voxel_size)).map_err(calib_err)?;
        Ok(points_to_py(py, out.points()))
    })
}

/// Drops the points (N, 3) whose mean distance to their `k` nearest neighbours exceeds the
/// cloud's mean of that statistic by more than `std_ratio` standard deviations. Returns
/// `(kept points (M, 3), kept indices (M,))`. Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (points, k=12, std_ratio=2.5))]
fn statistical_outlier_removal<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = crate::args::int)] k: usize,
    #[pyo3(from_py_with = crate::args::real)] std_ratio: f64,
) -> PyResult<PointsAnd<'py, i64>> {
    crate::guard::guarded(|| {
        let c = cloud_from(points, None, "points")?;
        let (kept, idx) = py.detach(|| sor(&c, k, std_ratio)).map_err(calib_err)?;
        Ok((points_to_py(py, kept.points()), indices_to_py(py, &idx)))
    })
}

/// Unit normals (N, 3) of the points (N, 3) by PCA over the `k` nearest neighbours, oriented
/// towards `viewpoint` (3,) (default the origin, i.e. the camera of a camera-frame cloud), or
/// along `reference` normals (N, 3) when given. Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (points, k=12, viewpoint=None, reference=None))]
fn estimate_normals<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = crate::args::int)] k: usize,
    viewpoint: Option<&Bound<'py, PyAny>>,
    reference: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    crate::guard::guarded(|| {
        let orientation = match (viewpoint, reference) {
            (Some(_), Some(_)) => {
                return Err(RotcalValueError::new_err(
                    "estimate_normals: give a viewpoint or reference normals, not both",
                ))
            }
            (_, Some(_)) => NormalOrientation::Reference,
            (Some(v), None) => NormalOrientation::Viewpoint(Point3::from(vector3(v, "viewpoint")?)),
            (None, None) => NormalOrientation::Viewpoint(Point3::origin()),
        };
        let c = cloud_from(points, reference, "points")?;
        let out = py
            .detach(|| normals_of(&c, k, orientation))
            .map_err(calib_err)?;
        Ok(vectors_to_py(py, out.normals().unwrap_or_default()))
    })
}

/// Bilateral filtering along the normals (Fleishman et al. 2003, PCL's `BilateralFilter`):
/// each point (N, 3) moves along its normal (N, 3) by a weighted mean of its `k` neighbours'
/// offsets, spatial sigma `sigma_spatial` and range sigma `sigma_range` (m; small keeps edges).
/// Returns the moved points (N, 3). Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (points, normals, k=12, sigma_spatial=3e-3, sigma_range=0.6e-3))]
fn bilateral_filter<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    normals: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = crate::args::int)] k: usize,
    #[pyo3(from_py_with = crate::args::real)] sigma_spatial: f64,
    #[pyo3(from_py_with = crate::args::real)] sigma_range: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    crate::guard::guarded(|| {
        let c = cloud_from(points, Some(normals), "points")?;
        let out = py
            .detach(|| bilateral(&c, k, sigma_spatial, sigma_range))
            .map_err(calib_err)?;
        Ok(points_to_py(py, out.points()))
    })
}

/// The dominant plane of the points (N, 3) by seeded RANSAC (`threshold` m inlier distance,
/// `iterations`, `seed`) refitted to its inliers: a dict with `normal` (3,), `offset` (the
/// plane is normal · x = offset), `inliers` and `outliers` (index arrays). Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (points, threshold=2e-3, iterations=200, seed=0))]
fn segment_plane<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = crate::args::real)] threshold: f64,
    #[pyo3(from_py_with = crate::args::int)] iterations: usize,
    #[pyo3(from_py_with = crate::args::int)] seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    crate::guard::guarded(|| {
        let c = cloud_from(points, None, "points")?;
        let options = PlaneOptions {
            threshold,
            iterations,
            seed,
        };
        let seg = py
            .detach(|| ransac_plane(&c, &options))
            .map_err(calib_err)?;
        let d = PyDict::new(py);
        d.set_item(
            "normal",
            PyArray1::from_slice(py, seg.plane.normal.as_slice()),
        )?;
        d.set_item("offset", seg.plane.offset)?;
        d.set_item("inliers", indices_to_py(py, &seg.inliers))?;
        d.set_item("outliers", indices_to_py(py, &seg.outliers))?;
        Ok(d)
    })
}

/// An indexed triangle mesh (m).
#[pyclass(name = "TriangleMesh", module = "rotcal.pointcloud", frozen)]
pub struct PyTriangleMesh {
    inner: TriangleMesh,
}

crate::pickling::pickle_inner!(PyTriangleMesh, "TriangleMesh", TriangleMesh);

fn mesh(r: rotcal_calib::Result<TriangleMesh>) -> PyResult<PyTriangleMesh> {
    r.map(|inner| PyTriangleMesh { inner }).map_err(calib_err)
}

#[pymethods]
impl PyTriangleMesh {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// A mesh from vertices (V, 3) and triangles (T, 3) of vertex indices (counter-clockwise
    /// seen from outside).
    #[new]
    fn new(vertices: &Bound<'_, PyAny>, triangles: &Bound<'_, PyAny>) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let v = points3(vertices, "vertices")?;
            let t = FloatArray::rows(triangles, "triangles", 3)?;
            let idx = t
                .values()
                .chunks_exact(3)
                .enumerate()
                .map(|(k, r)| {
                    let mut tri = [0u32; 3];
                    for (slot, &x) in tri.iter_mut().zip(r) {
                        if !(x >= 0.0 && x.fract() == 0.0 && x <= u32::MAX as f64) {
                            return Err(RotcalValueError::new_err(format!(
                                "triangles: row {k} holds {x}, not a vertex index"
                            )));
                        }
                        *slot = x as u32;
                    }
                    Ok(tri)
                })
                .collect::<PyResult<Vec<_>>>()?;
            mesh(TriangleMesh::new(v, idx))
        })
    }

    /// Reads a mesh file: STL (ASCII or binary), OBJ, Collada `.dae` or PLY, by the extension
    /// (units as stored, Collada by its `<unit>`; rotcal expects m).
    #[staticmethod]
    fn read(#[pyo3(from_py_with = crate::args::path)] path: std::path::PathBuf) -> PyResult<Self> {
        crate::guard::guarded(|| mesh(TriangleMesh::read(&path)))
    }

    /// [`PyTriangleMesh::read`] under its earlier name (any of the formats, not only STL).
    #[staticmethod]
    fn read_stl(
        #[pyo3(from_py_with = crate::args::path)] path: std::path::PathBuf,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| mesh(TriangleMesh::read(&path)))
    }

    /// An axis-aligned box of `size` (3,) centred on the origin.
    #[staticmethod]
    fn cuboid(size: &Bound<'_, PyAny>) -> PyResult<Self> {
        crate::guard::guarded(|| mesh(TriangleMesh::cuboid(vector3(size, "size")?)))
    }

    /// A box of `size` (3,) centred on the origin with a blind bore of `radius` and `depth`
    /// from its top face at `centre` (x, y), approximated by `segments` facets.
    #[staticmethod]
    #[pyo3(signature = (size, centre, radius, depth, segments=32))]
    fn box_with_bore(
        size: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = crate::args::typed)] centre: [f64; 2],
        #[pyo3(from_py_with = crate::args::real)] radius: f64,
        #[pyo3(from_py_with = crate::args::real)] depth: f64,
        #[pyo3(from_py_with = crate::args::int)] segments: usize,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            mesh(TriangleMesh::box_with_bore(
                vector3(size, "size")?,
                centre,
                radius,
                depth,
                segments,
            ))
        })
    }

    /// An L-shaped bracket.
    #[staticmethod]
    fn l_bracket(
        #[pyo3(from_py_with = crate::args::real)] length: f64,
        #[pyo3(from_py_with = crate::args::real)] height: f64,
        #[pyo3(from_py_with = crate::args::real)] width: f64,
        #[pyo3(from_py_with = crate::args::real)] thickness: f64,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| mesh(TriangleMesh::l_bracket(length, height, width, thickness)))
    }

    /// A closed cylinder along z centred on the origin, `segments` facets.
    #[staticmethod]
    #[pyo3(signature = (radius, length, segments=32))]
    fn cylinder(
        #[pyo3(from_py_with = crate::args::real)] radius: f64,
        #[pyo3(from_py_with = crate::args::real)] length: f64,
        #[pyo3(from_py_with = crate::args::int)] segments: usize,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| mesh(TriangleMesh::cylinder(radius, length, segments)))
    }

    /// The vertices (V, 3).
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| Ok(points_to_py(py, self.inner.vertices())))
    }

    /// The triangles (T, 3) as vertex indices.
    #[getter]
    fn triangles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        crate::guard::guarded(|| {
            let t: Vec<Vec<i64>> = self
                .inner
                .triangles()
                .iter()
                .map(|t| t.iter().map(|&i| i as i64).collect())
                .collect();
            Ok(PyArray2::from_vec2(py, &t)?)
        })
    }

    /// Surface area, m².
    #[getter]
    fn area(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.inner.area()))
    }

    /// Enclosed volume (m³; meaningful for a closed mesh with outward faces).
    #[getter]
    fn volume(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.inner.volume()))
    }

    /// The mesh moved by `pose` (4, 4).
    fn transformed(&self, pose_: &Bound<'_, PyAny>) -> PyResult<Self> {
        crate::guard::guarded(|| {
            Ok(Self {
                inner: self.inner.transformed(&pose(pose_, "pose")?),
            })
        })
    }

    /// `n` area-weighted random surface points with their outward face normals, seeded:
    /// `(points (n, 3), normals (n, 3))`.
    #[pyo3(signature = (n, seed=0))]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        #[pyo3(from_py_with = crate::args::int)] n: usize,
        #[pyo3(from_py_with = crate::args::int)] seed: u64,
    ) -> PyResult<(Points<'py>, Points<'py>)> {
        crate::guard::guarded(|| {
            let s = self.inner.sample(n, seed).map_err(calib_err)?;
            Ok((
                points_to_py(py, s.cloud.points()),
                vectors_to_py(py, s.cloud.normals().unwrap_or_default()),
            ))
        })
    }

    /// `TriangleMesh(vertices=..., triangles=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "TriangleMesh(vertices={}, triangles={})",
                self.inner.vertices().len(),
                self.inner.triangles().len()
            ))
        })
    }
}

/// A trained template of a part: dense surface samples (ICP target) and FPFH features of
/// synthetic depth views of its mesh.
#[pyclass(name = "Template", module = "rotcal.pointcloud", frozen)]
pub struct PyTemplate {
    inner: Template,
}

#[pymethods]
impl PyTemplate {
    /// Trains on `mesh` for a scene camera (`camera`, distortion-free) at `distance` m tilted
    /// `tilt` rad from the part's +z: views at that tilt and 25° either side, 8 azimuths each,
    /// `samples` surface samples (seeded). Runs without the GIL.
    #[new]
    #[pyo3(signature = (mesh, camera, distance=0.5, tilt=0.6108652381980153, samples=20000, seed=0))]
    fn new(
        py: Python<'_>,
        #[pyo3(from_py_with = crate::args::class)] mesh: PyRef<'_, PyTriangleMesh>,
        #[pyo3(from_py_with = crate::args::class)] camera: PyRef<'_, PyCamera>,
        #[pyo3(from_py_with = crate::args::real)] distance: f64,
        #[pyo3(from_py_with = crate::args::real)] tilt: f64,
        #[pyo3(from_py_with = crate::args::int)] samples: usize,
        #[pyo3(from_py_with = crate::args::int)] seed: u64,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let mesh: &PyTriangleMesh = &mesh;
            let camera: &PyCamera = &camera;
            let mut options = TemplateOptions::for_camera(camera.inner, distance, tilt);
            options.samples = samples;
            options.seed = seed;
            let m = &mesh.inner;
            let inner = py
                .detach(|| Template::from_mesh(m, &options))
                .map_err(calib_err)?;
            Ok(Self { inner })
        })
    }

    /// Trains on `mesh` with every length sized by the part (views over the whole sphere,
    /// `samples` surface samples, seeded). Runs without the GIL.
    #[staticmethod]
    #[pyo3(signature = (mesh, samples=20000, seed=0))]
    fn for_part(
        py: Python<'_>,
        #[pyo3(from_py_with = crate::args::class)] mesh: PyRef<'_, PyTriangleMesh>,
        #[pyo3(from_py_with = crate::args::int)] samples: usize,
        #[pyo3(from_py_with = crate::args::int)] seed: u64,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let mesh: &PyTriangleMesh = &mesh;
            let m = &mesh.inner;
            let inner = py
                .detach(|| {
                    let mut o = TemplateOptions::for_part(m.vertices())?;
                    o.samples = samples;
                    o.seed = seed;
                    Template::from_mesh(m, &o)
                })
                .map_err(calib_err)?;
            Ok(Self { inner })
        })
    }

    /// Trains on a model point cloud: `points` (N, 6) with outward normals, or (N, 3) with
    /// `normals` (N, 3); views over the whole sphere, lengths sized by the part. Runs without
    /// the GIL.
    #[staticmethod]
    #[pyo3(signature = (points, normals=None))]
    fn from_cloud(
        py: Python<'_>,
        points: &Bound<'_, PyAny>,
        normals: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let c = cloud_from(points, normals, "points")?;
            if c.normals().is_none() {
                return Err(RotcalValueError::new_err(
                    "Template.from_cloud needs normals: (N, 6) points or a normals array",
                ));
            }
            let inner = py
                .detach(|| Template::from_cloud(&c, &TemplateOptions::for_part(c.points())?))
                .map_err(calib_err)?;
            Ok(Self { inner })
        })
    }

    /// Saves the trained template to `path`.
    fn save(
        &self,
        #[pyo3(from_py_with = crate::args::path)] path: std::path::PathBuf,
    ) -> PyResult<()> {
        crate::guard::guarded(|| self.inner.save(&path).map_err(calib_err))
    }

    /// Loads a template saved by `save`.
    #[staticmethod]
    fn load(
        py: Python<'_>,
        #[pyo3(from_py_with = crate::args::path)] path: std::path::PathBuf,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let inner = py.detach(|| Template::load(&path)).map_err(calib_err)?;
            Ok(Self { inner })
        })
    }

    /// The template as bytes (the `save` format).
    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyBytes>> {
        crate::guard::guarded(|| Ok(pyo3::types::PyBytes::new(py, &self.inner.to_bytes())))
    }

    /// A template from `to_bytes` output.
    #[staticmethod]
    fn from_bytes(
        py: Python<'_>,
        #[pyo3(from_py_with = crate::args::typed)] data: Vec<u8>,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let inner = py
                .detach(|| Template::from_bytes(&data))
                .map_err(calib_err)?;
            Ok(Self { inner })
        })
    }

    /// Pickling: rebuilt from its bytes by `rotcal._rotcal._template_from_bytes`.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, pyo3::types::PyBytes>,))> {
        crate::guard::guarded(|| {
            let f = py
                .import("rotcal._rotcal")?
                .getattr("_template_from_bytes")?;
            Ok((f, (self.to_bytes(py)?,)))
        })
    }

    /// The part's rotational symmetries, found at training: a dict with `elements`, the
    /// (K, 4, 4) rigid motions (part frame, identity excluded) that map the part onto itself,
    /// and `axis`, None or `(point, direction)` of a line the part is symmetric about at
    /// every angle (its turns are then not listed, only a half turn that reverses it).
    #[getter]
    fn symmetry<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        crate::guard::guarded(|| {
            let s = self.inner.symmetry();
            let d = PyDict::new(py);
            d.set_item(
                "elements",
                poses_to_py(py, s.elements.iter().map(|g| g.to_homogeneous())),
            )?;
            d.set_item("axis", s.axis.as_ref().map(|a| axis_to_py(py, a)))?;
            Ok(d)
        })
    }

    /// The bounding-box diagonal of the part, m.
    #[getter]
    fn diameter(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.inner.diameter()))
    }

    /// The template's feature points (M, 3) in the part frame.
    #[getter]
    fn feature_points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| Ok(points_to_py(py, self.inner.features_cloud().points())))
    }

    /// `Template(features=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "Template(features={})",
                self.inner.features().len()
            ))
        })
    }
}

/// Rebuilds a pickled template (`Template.__reduce__`).
#[pyfunction]
fn _template_from_bytes(
    py: Python<'_>,
    #[pyo3(from_py_with = crate::args::typed)] data: Vec<u8>,
) -> PyResult<PyTemplate> {
    crate::guard::guarded(|| PyTemplate::from_bytes(py, data))
}

/// The result of `estimate_pose`.
#[pyclass(name = "Registration", module = "rotcal.pointcloud", frozen)]
pub struct PyRegistration {
    inner: Registration,
}

crate::pickling::pickle_inner!(PyRegistration, "Registration", Registration);

#[pymethods]
impl PyRegistration {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// Scene (camera) <- part, (4, 4).
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| Ok(pose_to_py(py, &self.inner.pose)))
    }

    /// Fraction of the segmented scene points within the ICP distance of the part.
    #[getter]
    fn fitness(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.inner.fitness))
    }

    /// RMS point-to-plane residual of those points, m.
    #[getter]
    fn inlier_rmse(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.inner.inlier_rmse))
    }

    /// Iterations of the final ICP.
    #[getter]
    fn iterations(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.iterations))
    }

    /// None, or a clearly distinct pose that fits almost as well (symmetric parts): a dict
    /// with `pose` (4, 4), `fitness`, `inlier_rmse`, `angle` (rad from the reported pose)
    /// and `symmetric` (the rival equals the pose up to one of the template's symmetries).
    #[getter]
    fn ambiguity<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        crate::guard::guarded(|| {
            self.inner
                .ambiguity
                .map(|a| {
                    let d = PyDict::new(py);
                    d.set_item("pose", pose_to_py(py, &a.pose))?;
                    d.set_item("fitness", a.fitness)?;
                    d.set_item("inlier_rmse", a.inlier_rmse)?;
                    d.set_item("angle", a.angle)?;
                    d.set_item("symmetric", a.symmetric)?;
                    Ok(d)
                })
                .transpose()
        })
    }

    /// The poses equivalent to `pose` under the template's symmetries, (K, 4, 4) (scene <-
    /// part, the pose itself excluded; K = 0 for a part without symmetry).
    #[getter]
    fn equivalent_poses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        crate::guard::guarded(|| {
            Ok(poses_to_py(
                py,
                self.inner
                    .equivalent_poses
                    .iter()
                    .map(|p| p.to_homogeneous()),
            ))
        })
    }

    /// None, or `(point, direction)` in the scene frame of the axis the part is symmetric
    /// about at every angle: the pose is free to turn about it.
    #[getter]
    fn symmetry_axis<'py>(&self, py: Python<'py>) -> PyResult<Option<AxisArrays<'py>>> {
        crate::guard::guarded(|| Ok(self.inner.symmetry_axis.as_ref().map(|a| axis_to_py(py, a))))
    }

    /// The self-check: the camera-facing part surface is explained (coverage), little is
    /// seen through it (violation), the part does not reach through the support plane
    /// (`below_support`) and the inlier RMSE is small. False means "not found".
    #[getter]
    fn success(&self) -> PyResult<bool> {
        crate::guard::guarded(|| Ok(self.inner.success))
    }

    /// The share of the part's surface samples beyond the removed support plane (away
    /// from the sensor, farther than the depth tolerance); 0 without a plane.
    #[getter]
    fn below_support(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.inner.below_support))
    }

    /// The visibility-aware score of the pose: coverage less twice the violation.
    #[getter]
    fn score(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.inner.visibility.score()))
    }

    /// The visibility check of the pose: a dict with `coverage`, `violation`, `occlusion`
    /// (fractions) and `explained` (direction bins).
    #[getter]
    fn visibility<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        crate::guard::guarded(|| visibility_dict(py, &self.inner.visibility))
    }

    /// The refined hypotheses, best first: dicts with `pose` (4, 4), `score`, `coverage`,
    /// `violation`, `occlusion`, `explained`, `fitness`, `inlier_rmse`, `below_support`
    /// (share of the part beyond the support plane) and `rank` (the ranking score).
    #[getter]
    fn hypotheses<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        crate::guard::guarded(|| {
            self.inner
                .hypotheses
                .iter()
                .map(|h: &ScoredPose| {
                    let d = visibility_dict(py, &h.visibility)?;
                    d.set_item("pose", pose_to_py(py, &h.pose))?;
                    d.set_item("fitness", h.fitness)?;
                    d.set_item("inlier_rmse", h.inlier_rmse)?;
                    d.set_item("below_support", h.below_support)?;
                    d.set_item("rank", h.rank)?;
                    Ok(d)
                })
                .collect()
        })
    }

    /// Seconds per stage: a dict with `preprocess`, `features`, `coarse`, `refine`, `finish`.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        crate::guard::guarded(|| {
            let t = &self.inner.times;
            let d = PyDict::new(py);
            d.set_item("preprocess", t.preprocess)?;
            d.set_item("features", t.features)?;
            d.set_item("coarse", t.coarse)?;
            d.set_item("refine", t.refine)?;
            d.set_item("finish", t.finish)?;
            Ok(d)
        })
    }

    /// The support plane that was removed, `(normal (3,), offset)`, or None.
    #[getter]
    fn plane<'py>(&self, py: Python<'py>) -> PyResult<Option<(Bound<'py, PyArray1<f64>>, f64)>> {
        crate::guard::guarded(|| {
            Ok(self
                .inner
                .plane
                .map(|p| (PyArray1::from_slice(py, p.normal.as_slice()), p.offset)))
        })
    }

    /// `Registration(success=..., fitness=..., inlier_rmse=..., ambiguous=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "Registration(success={}, fitness={:.3}, inlier_rmse={:.3e}, ambiguous={})",
                self.inner.success,
                self.inner.fitness,
                self.inner.inlier_rmse,
                self.inner.ambiguity.is_some()
            ))
        })
    }
}

/// A visibility check as a dict.
fn visibility_dict<'py>(py: Python<'py>, v: &Visibility) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("score", v.score())?;
    d.set_item("coverage", v.coverage())?;
    d.set_item("violation", v.violation())?;
    d.set_item("occlusion", v.occlusion())?;
    d.set_item("explained", v.explained)?;
    Ok(d)
}

/// Estimates the pose of `template`'s part in the scene `points` ((N, 3) or (N, 6), camera
/// frame, m): voxel down-sampling (`voxel` m), support-plane removal (`plane=True`, RANSAC
/// `plane_threshold` m), statistical outlier removal, normals towards `viewpoint` (default
/// the origin), bilateral filtering (`bilateral=True`), coarse poses from point-pair-feature
/// voting and FPFH + SAC-IA (`seed`) as `coarse` says: "cascade" (voting first, SAC-IA only
/// when the voted result fails the self-check), "both", "sac_ia" or "ppf" (part-sized
/// templates have a point-pair table; without one, SAC-IA), point-to-plane ICP
/// (`max_correspondence_distance` m) of every coarse pose, ranked by the visibility-aware
/// score, and the self-check `success`.
/// Lengths left as None are sized by the template's part. A scene and template in different
/// units is an error. Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (points, template, *, viewpoint=None, voxel=None, plane=true,
                    plane_threshold=None, bilateral=true, max_correspondence_distance=None, seed=0,
                    coarse=None),
       text_signature = "(points, template, *, viewpoint=None, voxel=None, plane=True, \
                         plane_threshold=None, bilateral=True, max_correspondence_distance=None, \
                         seed=0, coarse='cascade')")]
#[allow(clippy::too_many_arguments)]
fn estimate_pose(
    py: Python<'_>,
    points: &Bound<'_, PyAny>,
    #[pyo3(from_py_with = crate::args::class)] template: PyRef<'_, PyTemplate>,
    viewpoint: Option<&Bound<'_, PyAny>>,
    #[pyo3(from_py_with = crate::args::opt_real)] voxel: Option<f64>,
    #[pyo3(from_py_with = crate::args::flag)] plane: bool,
    #[pyo3(from_py_with = crate::args::opt_real)] plane_threshold: Option<f64>,
    #[pyo3(from_py_with = crate::args::flag)] bilateral: bool,
    #[pyo3(from_py_with = crate::args::opt_real)] max_correspondence_distance: Option<f64>,
    #[pyo3(from_py_with = crate::args::int)] seed: u64,
    #[pyo3(from_py_with = crate::args::opt_text)] coarse: Option<PyBackedStr>,
) -> PyResult<PyRegistration> {
    crate::guard::guarded(|| {
        let template: &PyTemplate = &template;
        let scene = cloud_from(points, None, "points")?;
        let mut options = PipelineOptions::for_template(&template.inner);
        if let Some(v) = voxel {
            options.voxel = v;
        }
        options.plane = match (plane, options.plane) {
            (true, Some(p)) => Some(PlaneOptions {
                threshold: plane_threshold.unwrap_or(p.threshold),
                seed,
                ..p
            }),
            _ => None,
        };
        if !bilateral {
            options.bilateral = None::<BilateralOptions>;
        }
        if let Some(v) = viewpoint {
            options.viewpoint = Point3::from(vector3(v, "viewpoint")?);
        }
        if let Some(d) = max_correspondence_distance {
            options.icp.max_correspondence_distance = d;
        }
        options.sac_ia.seed = seed;
        if let Some(c) = coarse {
            options.coarse = c.parse().map_err(calib_err)?;
        }
        let t = &template.inner;
        let inner = py
            .detach(|| pipeline(&scene, t, &options))
            .map_err(calib_err)?;
        Ok(PyRegistration { inner })
    })
}

/// Renders a synthetic depth scene (z-buffer, exact occlusion) seen by `camera`
/// (distortion-free) at `camera_pose` (world <- camera, (4, 4)): `objects` is a list of
/// `(TriangleMesh, pose (4, 4) world <- object)`, `table` the half extents (hx, hy) of a table
/// top at world z = 0 (or None), with seeded Gaussian `depth_noise` (m) and random pixel
/// `dropout` (fraction). Returns `(points (N, 3) in the camera frame, labels (N,))`, label 0
/// the table and k + 1 object k. Runs without the GIL.
#[pyfunction]
#[pyo3(name = "render_depth_scene", signature = (camera, camera_pose, objects, *, table=None, depth_noise=0.0, dropout=0.0, seed=0))]
#[allow(clippy::too_many_arguments)]
fn render_depth_scene<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = crate::args::class)] camera: PyRef<'_, PyCamera>,
    camera_pose: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = crate::args::typed)] objects: Vec<(
        PyRef<'py, PyTriangleMesh>,
        Bound<'py, PyAny>,
    )>,
    #[pyo3(from_py_with = crate::args::typed)] table: Option<[f64; 2]>,
    #[pyo3(from_py_with = crate::args::real)] depth_noise: f64,
    #[pyo3(from_py_with = crate::args::real)] dropout: f64,
    #[pyo3(from_py_with = crate::args::int)] seed: u64,
) -> PyResult<PointsAnd<'py, u32>> {
    crate::guard::guarded(|| {
        let camera: &PyCamera = &camera;
        let objects = objects
            .iter()
            .enumerate()
            .map(|(k, (m, p))| {
                Ok(SceneObject {
                    mesh: m.inner.clone(),
                    pose: pose(p, &format!("objects[{k}] pose"))?,
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        let spec = SceneSpec {
            camera: camera.inner,
            camera_pose: pose(camera_pose, "camera pose")?,
            table,
            objects,
            depth_noise,
            dropout,
            seed,
        };
        let r = py.detach(|| render(&spec)).map_err(calib_err)?;
        Ok((
            points_to_py(py, r.cloud.points()),
            PyArray1::from_slice(py, &r.labels),
        ))
    })
}

/// A camera (world <- camera, (4, 4)) at `distance` m from the world origin looking at it,
/// its optical axis tilted `tilt` rad from straight down towards -y.
#[pyfunction]
#[pyo3(name = "tilted_camera_pose")]
fn camera_pose_tilted(
    py: Python<'_>,
    #[pyo3(from_py_with = crate::args::real)] distance: f64,
    #[pyo3(from_py_with = crate::args::real)] tilt: f64,
) -> PyResult<Bound<'_, PyArray2<f64>>> {
    crate::guard::guarded(|| Ok(pose_to_py(py, &tilted_camera_pose(distance, tilt))))
}

/// The pose (world <- object, (4, 4)) that rests `mesh`, rotated by `rotation` (3, 3), on the
/// table (lowest vertex at z = 0) with its origin above (x, y).
#[pyfunction]
#[pyo3(name = "resting_pose")]
fn resting_pose_on_table<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = crate::args::class)] mesh: PyRef<'_, PyTriangleMesh>,
    rotation: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = crate::args::real)] x: f64,
    #[pyo3(from_py_with = crate::args::real)] y: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    crate::guard::guarded(|| {
        let mesh: &PyTriangleMesh = &mesh;
        let r = FloatArray::extract(rotation, "rotation")?;
        if r.shape() != [3, 3] {
            return Err(RotcalValueError::new_err(format!(
                "rotation: expected shape (3, 3), got {}",
                shape_text(r.shape())
            )));
        }
        let m = nalgebra::Matrix3::from_row_slice(&r.values());
        let rot = rotcal_core::math::rotation_from_matrix(&m, crate::convert::ROTATION_TOLERANCE)
            .map_err(|e| RotcalValueError::new_err(format!("rotation: {e}")))?;
        Ok(pose_to_py(py, &resting_pose(&mesh.inner, rot, x, y)))
    })
}

/// A line's point and direction as two new `(3,)` arrays.
type AxisArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// `(point, direction)` of a line as `(3,)` arrays.
fn axis_to_py<'py>(
    py: Python<'py>,
    (p, v): &(Point3<f64>, nalgebra::Vector3<f64>),
) -> AxisArrays<'py> {
    (
        PyArray1::from_slice(py, p.coords.as_slice()),
        PyArray1::from_slice(py, v.as_slice()),
    )
}
