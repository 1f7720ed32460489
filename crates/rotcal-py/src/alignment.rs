//! Bindings of `rotcal_calib::alignment`: the simulated multi-station shaft-to-hole cell of
//! §4.3 (true and nominal arm, global and eye-in-hand cameras), one alignment (coarse global
//! step + iterative local steps) and repeated-run statistics (Tables 8 and 9).
//!
//! Deviations are rows `(alpha, beta, gamma in °, x, y, z in mm, total angle °, total
//! distance mm)` of the true TCP relative to the aligned pose, in the hole's frame.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rotcal_calib::alignment::{
    align as run_align, repeat_alignment, AlignmentCell, AlignmentOptions, AlignmentRun,
    AlignmentStatus, CellOptions, CellSetup, Deviation, DeviationStats, Insertion, Station,
    Verification,
};

use crate::calib_err;
use crate::convert::{pose_to_py, rows_to_py, FloatArray};
use crate::RotcalValueError;

/// Column names of a deviation row.
const COLUMNS: [&str; 8] = [
    "alpha_deg",
    "beta_deg",
    "gamma_deg",
    "x_mm",
    "y_mm",
    "z_mm",
    "angle_deg",
    "distance_mm",
];

/// Adds the alignment bindings to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyAlignmentCell>()?;
    m.add_class::<PyAlignmentRun>()?;
    m.add_class::<PyAlignmentStats>()?;
    m.add("DEVIATION_COLUMNS", COLUMNS.to_vec())
}

fn row(d: &Deviation) -> [f64; 8] {
    [
        d.alpha_deg,
        d.beta_deg,
        d.gamma_deg,
        d.x_mm,
        d.y_mm,
        d.z_mm,
        d.angle_deg,
        d.distance_mm,
    ]
}

/// The alignment settings of `align` and `repeat`.
#[allow(clippy::too_many_arguments)]
fn options(
    gain: f64,
    translation_tolerance: f64,
    rotation_tolerance: f64,
    max_fine_steps: usize,
    verify_translation_noise: f64,
    verify_rotation_noise: f64,
    max_verified_corrections: usize,
    search_steps: usize,
) -> AlignmentOptions {
    AlignmentOptions {
        gain,
        translation_tolerance,
        rotation_tolerance,
        max_fine_steps,
        verification: Verification {
            translation_noise: verify_translation_noise,
            rotation_noise: verify_rotation_noise,
            ..Verification::default()
        },
        max_verified_corrections,
        search_steps,
    }
}

/// Deviations as an (N, 8) array, one row each, columns `COLUMNS`.
fn deviation_rows<'a, 'py>(
    py: Python<'py>,
    deviations: impl Iterator<Item = &'a Deviation>,
) -> Bound<'py, PyArray2<f64>> {
    rows_to_py(py, deviations.flat_map(row).collect(), COLUMNS.len())
}

/// A deviation as a dict column -> value.
fn deviation_dict<'py>(py: Python<'py>, d: &Deviation) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (k, v) in COLUMNS.iter().zip(row(d)) {
        out.set_item(k, v)?;
    }
    Ok(out)
}

/// An insertion check as a dict.
fn insertion_dict<'py>(py: Python<'py>, i: &Insertion) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("clearance_mm", i.clearance_mm)?;
    d.set_item("mouth_offset_mm", i.mouth_offset_mm)?;
    d.set_item("depth_offset_mm", i.depth_offset_mm)?;
    d.set_item("tilt_deg", i.tilt_deg)?;
    d.set_item("inserted", i.inserted)?;
    Ok(d)
}

/// The simulated alignment cell of §4.3.
#[pyclass(name = "AlignmentCell", module = "rotcal.alignment", frozen)]
pub struct PyAlignmentCell {
    inner: AlignmentCell,
}

/// The stations of a custom cell: a list of dicts with `hole` (world <- hole, (4, 4), z out
/// of the hole) and `diameter` (m).
fn stations_from_py(obj: &Bound<'_, PyAny>) -> PyResult<Vec<Station>> {
    let list = obj
        .cast::<pyo3::types::PyList>()
        .map_err(|_| crate::RotcalTypeError::new_err("stations: expected a list of dicts"))?;
    list.iter()
        .enumerate()
        .map(|(k, item)| {
            let d = item.cast::<PyDict>().map_err(|_| {
                crate::RotcalTypeError::new_err(format!("stations[{k}]: expected a dict"))
            })?;
            let get = |key: &str| {
                d.get_item(key)?.ok_or_else(|| {
                    RotcalValueError::new_err(format!("stations[{k}]: missing '{key}'"))
                })
            };
            Ok(Station {
                hole: crate::convert::pose(&get("hole")?, &format!("stations[{k}].hole"))?,
                diameter: crate::args::real(&get("diameter")?)?,
            })
        })
        .collect()
}

/// An optional (4, 4) pose argument.
fn opt_pose(
    obj: Option<&Bound<'_, PyAny>>,
    what: &str,
) -> PyResult<Option<nalgebra::Isometry3<f64>>> {
    obj.map(|o| crate::convert::pose(o, what)).transpose()
}

#[pymethods]
impl PyAlignmentCell {
    /// A custom cell: `stations` (a list of dicts with `hole`, world <- hole (4, 4) with z out
    /// of the hole, and `diameter` m) served by `robot` (a robot built from a modified D-H
    /// table; default rotcal6 with the paper's shaft). Camera poses (4, 4) default to the
    /// paper's; the calibrated ones (for instance from `hand_eye_calibration`) default to the
    /// true ones perturbed by the error levels; `global_camera` / `local_camera` are
    /// `rotcal.calib.Camera`s (default the paper's). The remaining keywords are those of
    /// `paper`. Stations the arm cannot reach with a 0.05 rad joint margin, or the global
    /// camera cannot see, are refused.
    #[new]
    #[pyo3(signature = (stations, *, robot=None, global_camera_pose=None,
                        global_camera_pose_calibrated=None, hand_eye=None, hand_eye_calibrated=None,
                        global_camera=None, local_camera=None,
                        length_error=0.3e-3, angle_error=0.0005235987755982988, pixel_noise=0.2,
                        hand_eye_translation_error=0.02e-3, hand_eye_rotation_error=0.00017453292519943296,
                        global_translation_error=1e-3, global_rotation_error=0.0017453292519943296,
                        shaft_diameter=9.95e-3, shaft_length=0.15, standoff=0.02, insertion_depth=0.015, seed=0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        stations: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = crate::args::opt_class)] robot: Option<
            PyRef<'_, crate::robot::PyRobot>,
        >,
        global_camera_pose: Option<&Bound<'_, PyAny>>,
        global_camera_pose_calibrated: Option<&Bound<'_, PyAny>>,
        hand_eye: Option<&Bound<'_, PyAny>>,
        hand_eye_calibrated: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = crate::args::opt_class)] global_camera: Option<
            PyRef<'_, crate::calib::PyCamera>,
        >,
        #[pyo3(from_py_with = crate::args::opt_class)] local_camera: Option<
            PyRef<'_, crate::calib::PyCamera>,
        >,
        #[pyo3(from_py_with = crate::args::real)] length_error: f64,
        #[pyo3(from_py_with = crate::args::real)] angle_error: f64,
        #[pyo3(from_py_with = crate::args::real)] pixel_noise: f64,
        #[pyo3(from_py_with = crate::args::real)] hand_eye_translation_error: f64,
        #[pyo3(from_py_with = crate::args::real)] hand_eye_rotation_error: f64,
        #[pyo3(from_py_with = crate::args::real)] global_translation_error: f64,
        #[pyo3(from_py_with = crate::args::real)] global_rotation_error: f64,
        #[pyo3(from_py_with = crate::args::real)] shaft_diameter: f64,
        #[pyo3(from_py_with = crate::args::real)] shaft_length: f64,
        #[pyo3(from_py_with = crate::args::real)] standoff: f64,
        #[pyo3(from_py_with = crate::args::real)] insertion_depth: f64,
        #[pyo3(from_py_with = crate::args::int)] seed: u64,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let table = match &robot {
                None => rotcal_core::robots::rotcal6_table(),
                Some(r) => r.table.clone().ok_or_else(|| {
                    RotcalValueError::new_err(
                        "AlignmentCell: the robot must be built from a modified D-H table \
                     (Robot.from_mdh, Robot.from_toml or rotcal.robots.rotcal6)",
                    )
                })?,
            };
            let defaults = CellSetup::default();
            let setup = CellSetup {
                global_camera: global_camera.map_or(defaults.global_camera, |c| c.inner),
                local_camera: local_camera.map_or(defaults.local_camera, |c| c.inner),
                global_pose: opt_pose(global_camera_pose, "global_camera_pose")?,
                global_pose_calibrated: opt_pose(
                    global_camera_pose_calibrated,
                    "global_camera_pose_calibrated",
                )?,
                hand_eye: opt_pose(hand_eye, "hand_eye")?,
                hand_eye_calibrated: opt_pose(hand_eye_calibrated, "hand_eye_calibrated")?,
            };
            let options = CellOptions {
                length_error,
                angle_error,
                pixel_noise,
                hand_eye_translation_error,
                hand_eye_rotation_error,
                global_translation_error,
                global_rotation_error,
                shaft_diameter,
                shaft_length,
                standoff,
                insertion_depth,
                seed,
            };
            let stations = stations_from_py(stations)?;
            let inner =
                AlignmentCell::with_setup(&table, stations, &setup, &options).map_err(calib_err)?;
            Ok(Self { inner })
        })
    }

    /// A custom cell from a TOML file: `robot`, `[[stations]]` (`hole` pose, `diameter`),
    /// the camera poses and calibration results, camera intrinsics files and `[options]`
    /// (the keywords of `paper`); see the Rust docs of `rotcal_calib::alignment::spec`.
    #[staticmethod]
    fn from_toml(
        #[pyo3(from_py_with = crate::args::path)] path: std::path::PathBuf,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let inner = AlignmentCell::from_toml_file(&path).map_err(calib_err)?;
            Ok(Self { inner })
        })
    }

    /// World <- global camera as calibrated (what the controller uses), (4, 4).
    #[getter]
    fn global_camera_pose_calibrated<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| Ok(pose_to_py(py, &self.inner.global_pose_calibrated)))
    }

    /// Flange <- local camera as calibrated, (4, 4).
    #[getter]
    fn hand_eye_calibrated<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| Ok(pose_to_py(py, &self.inner.hand_eye_calibrated)))
    }

    /// The paper's cell: rotcal6 with a 150 mm shaft, holes 1-3 (10.01, 10.18, 10.95 mm;
    /// vertical, tilted 42.7°, horizontal), the global camera 1.1-1.6 m away (5 mm lens) and
    /// the local camera 60 mm beside the shaft (9 mm lens). The true arm carries seeded D-H
    /// errors (`length_error` m, `angle_error` rad, one sigma), both cameras `pixel_noise` px,
    /// and the calibrated extrinsics residual errors (m, rad); `seed` draws them all.
    #[staticmethod]
    #[pyo3(signature = (*, length_error=0.3e-3, angle_error=0.0005235987755982988, pixel_noise=0.2,
                        hand_eye_translation_error=0.02e-3, hand_eye_rotation_error=0.00017453292519943296,
                        global_translation_error=1e-3, global_rotation_error=0.0017453292519943296,
                        shaft_diameter=9.95e-3, shaft_length=0.15, standoff=0.02, insertion_depth=0.015, seed=0))]
    #[allow(clippy::too_many_arguments)]
    fn paper(
        #[pyo3(from_py_with = crate::args::real)] length_error: f64,
        #[pyo3(from_py_with = crate::args::real)] angle_error: f64,
        #[pyo3(from_py_with = crate::args::real)] pixel_noise: f64,
        #[pyo3(from_py_with = crate::args::real)] hand_eye_translation_error: f64,
        #[pyo3(from_py_with = crate::args::real)] hand_eye_rotation_error: f64,
        #[pyo3(from_py_with = crate::args::real)] global_translation_error: f64,
        #[pyo3(from_py_with = crate::args::real)] global_rotation_error: f64,
        #[pyo3(from_py_with = crate::args::real)] shaft_diameter: f64,
        #[pyo3(from_py_with = crate::args::real)] shaft_length: f64,
        #[pyo3(from_py_with = crate::args::real)] standoff: f64,
        #[pyo3(from_py_with = crate::args::real)] insertion_depth: f64,
        #[pyo3(from_py_with = crate::args::int)] seed: u64,
    ) -> PyResult<Self> {
        crate::guard::guarded(|| {
            let options = CellOptions {
                length_error,
                angle_error,
                pixel_noise,
                hand_eye_translation_error,
                hand_eye_rotation_error,
                global_translation_error,
                global_rotation_error,
                shaft_diameter,
                shaft_length,
                standoff,
                insertion_depth,
                seed,
            };
            let inner = AlignmentCell::paper(&options).map_err(calib_err)?;
            Ok(Self { inner })
        })
    }

    /// The stations: a list of dicts with `hole` (world <- hole, (4, 4); z out of the hole)
    /// and `diameter` (m).
    #[getter]
    fn stations<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        crate::guard::guarded(|| {
            self.inner
                .stations
                .iter()
                .map(|s| {
                    let d = PyDict::new(py);
                    d.set_item("hole", pose_to_py(py, &s.hole))?;
                    d.set_item("diameter", s.diameter)?;
                    Ok(d)
                })
                .collect()
        })
    }

    /// World <- global camera (true), (4, 4).
    #[getter]
    fn global_camera_pose<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| Ok(pose_to_py(py, &self.inner.global_pose)))
    }

    /// Flange <- local camera (true hand-eye transform), (4, 4).
    #[getter]
    fn hand_eye<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| Ok(pose_to_py(py, &self.inner.hand_eye)))
    }

    /// A seeded random start configuration near the home pose (6,).
    fn start_configuration<'py>(
        &self,
        py: Python<'py>,
        #[pyo3(from_py_with = crate::args::int)] seed: u64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| {
            Ok(PyArray1::from_slice(
                py,
                &self.inner.start_configuration(seed),
            ))
        })
    }

    /// Aligns the shaft with hole `station` (0-based) from `start` (6,) (default: the
    /// seeded start configuration of `seed`), with pixel-noise seed `seed`: coarse step with
    /// the global camera, then fine steps with the local camera applying `gain` times the
    /// measured correction until it is below the tolerances (m, rad) or `max_fine_steps`
    /// (re-acquiring a hole out of view with up to `search_steps` search poses); then a
    /// touch-off (noise `verify_translation_noise` m, `verify_rotation_noise` rad per axis)
    /// verifies the final error, correcting it up to `max_verified_corrections` times. The run
    /// is `converged` only when the verified error is within the tolerances (with a 3-sigma
    /// margin), else `stopped` (or `failed` when it cannot continue); it raises only for bad
    /// arguments. Runs without the GIL.
    #[pyo3(signature = (station, start=None, seed=0, *, gain=0.8, translation_tolerance=0.03e-3,
                        rotation_tolerance=0.0005235987755982988, max_fine_steps=8,
                        verify_translation_noise=3e-6, verify_rotation_noise=3.490658503988659e-5,
                        max_verified_corrections=0, search_steps=24))]
    #[allow(clippy::too_many_arguments)]
    fn align(
        &self,
        py: Python<'_>,
        #[pyo3(from_py_with = crate::args::int)] station: usize,
        start: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = crate::args::int)] seed: u64,
        #[pyo3(from_py_with = crate::args::real)] gain: f64,
        #[pyo3(from_py_with = crate::args::real)] translation_tolerance: f64,
        #[pyo3(from_py_with = crate::args::real)] rotation_tolerance: f64,
        #[pyo3(from_py_with = crate::args::int)] max_fine_steps: usize,
        #[pyo3(from_py_with = crate::args::real)] verify_translation_noise: f64,
        #[pyo3(from_py_with = crate::args::real)] verify_rotation_noise: f64,
        #[pyo3(from_py_with = crate::args::int)] max_verified_corrections: usize,
        #[pyo3(from_py_with = crate::args::int)] search_steps: usize,
    ) -> PyResult<PyAlignmentRun> {
        crate::guard::guarded(|| {
            let q: [f64; 6] = match start {
                None => self.inner.start_configuration(seed),
                Some(s) => {
                    let v = FloatArray::vector(s, "start configuration")?
                        .values()
                        .into_owned();
                    v.as_slice().try_into().map_err(|_| {
                        RotcalValueError::new_err(format!(
                            "start configuration: expected 6 values, got {}",
                            v.len()
                        ))
                    })?
                }
            };
            let o = options(
                gain,
                translation_tolerance,
                rotation_tolerance,
                max_fine_steps,
                verify_translation_noise,
                verify_rotation_noise,
                max_verified_corrections,
                search_steps,
            );
            let cell = &self.inner;
            let inner = py
                .detach(|| run_align(cell, station, &q, &o, seed))
                .map_err(calib_err)?;
            Ok(PyAlignmentRun { inner })
        })
    }

    /// Repeats the alignment of `station` `runs` times (run k from the start configuration
    /// and pixel noise of seed `seed + k`): the Table-9 statistics. Runs without the GIL.
    #[pyo3(signature = (station, runs, seed=0, *, gain=0.8, translation_tolerance=0.03e-3,
                        rotation_tolerance=0.0005235987755982988, max_fine_steps=8,
                        verify_translation_noise=3e-6, verify_rotation_noise=3.490658503988659e-5,
                        max_verified_corrections=0, search_steps=24))]
    #[allow(clippy::too_many_arguments)]
    fn repeat(
        &self,
        py: Python<'_>,
        #[pyo3(from_py_with = crate::args::int)] station: usize,
        #[pyo3(from_py_with = crate::args::int)] runs: usize,
        #[pyo3(from_py_with = crate::args::int)] seed: u64,
        #[pyo3(from_py_with = crate::args::real)] gain: f64,
        #[pyo3(from_py_with = crate::args::real)] translation_tolerance: f64,
        #[pyo3(from_py_with = crate::args::real)] rotation_tolerance: f64,
        #[pyo3(from_py_with = crate::args::int)] max_fine_steps: usize,
        #[pyo3(from_py_with = crate::args::real)] verify_translation_noise: f64,
        #[pyo3(from_py_with = crate::args::real)] verify_rotation_noise: f64,
        #[pyo3(from_py_with = crate::args::int)] max_verified_corrections: usize,
        #[pyo3(from_py_with = crate::args::int)] search_steps: usize,
    ) -> PyResult<PyAlignmentStats> {
        crate::guard::guarded(|| {
            let o = options(
                gain,
                translation_tolerance,
                rotation_tolerance,
                max_fine_steps,
                verify_translation_noise,
                verify_rotation_noise,
                max_verified_corrections,
                search_steps,
            );
            let cell = &self.inner;
            let inner = py
                .detach(|| repeat_alignment(cell, station, runs, &o, seed))
                .map_err(calib_err)?;
            Ok(PyAlignmentStats { inner })
        })
    }

    /// `AlignmentCell(stations=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "AlignmentCell(stations={})",
                self.inner.stations.len()
            ))
        })
    }
}

/// One alignment: the deviation after every step.
#[pyclass(name = "AlignmentRun", module = "rotcal.alignment", frozen)]
pub struct PyAlignmentRun {
    inner: AlignmentRun,
}

crate::pickling::pickle_inner!(PyAlignmentRun, "AlignmentRun", AlignmentRun);

#[pymethods]
impl PyAlignmentRun {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// Station index.
    #[getter]
    fn station(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.station))
    }

    /// Deviation per step (S, 8), columns `DEVIATION_COLUMNS`; row 0 is the start, row 1
    /// the coarse step, then the fine steps.
    #[getter]
    fn steps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| Ok(deviation_rows(py, self.inner.steps.iter())))
    }

    /// The final (true) deviation as a dict column -> value.
    #[getter]
    fn last<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        crate::guard::guarded(|| deviation_dict(py, self.inner.last()))
    }

    /// Whether the verified final error is within the tolerances.
    #[getter]
    fn converged(&self) -> PyResult<bool> {
        crate::guard::guarded(|| Ok(self.inner.converged))
    }

    /// How the run ended: `"converged"`, `"stopped"` or `"failed"`.
    #[getter]
    fn status(&self) -> PyResult<&'static str> {
        crate::guard::guarded(|| Ok(status_name(self.inner.status)))
    }

    /// The touch-off's estimate of the remaining error (dict as `last`), None for a failed run.
    #[getter]
    fn estimated_error<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        crate::guard::guarded(|| {
            self.inner
                .estimated_error
                .as_ref()
                .map(|d| deviation_dict(py, d))
                .transpose()
        })
    }

    /// The insertion check of the final pose (`clearance_mm`, `mouth_offset_mm`,
    /// `depth_offset_mm`, `tilt_deg`, `inserted`), None for a failed run.
    #[getter]
    fn insertion<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        crate::guard::guarded(|| {
            self.inner
                .insertion
                .as_ref()
                .map(|i| insertion_dict(py, i))
                .transpose()
        })
    }

    /// Times the hole was re-acquired by the search pattern.
    #[getter]
    fn reacquisitions(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.reacquisitions))
    }

    /// Why a failed run stopped (None otherwise).
    #[getter]
    fn failure(&self) -> PyResult<Option<String>> {
        crate::guard::guarded(|| Ok(self.inner.failure.clone()))
    }

    /// `AlignmentRun(station=..., steps=..., status=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "AlignmentRun(station={}, steps={}, status='{}')",
                self.inner.station,
                self.inner.steps.len(),
                status_name(self.inner.status)
            ))
        })
    }
}

/// The Python name of a run's status.
fn status_name(s: AlignmentStatus) -> &'static str {
    match s {
        AlignmentStatus::Converged => "converged",
        AlignmentStatus::Stopped => "stopped",
        AlignmentStatus::Failed => "failed",
    }
}

/// Statistics of repeated alignments (Table 9): over the runs' final deviations, per axis
/// (alpha, beta, gamma in °, x, y, z in mm).
#[pyclass(name = "AlignmentStats", module = "rotcal.alignment", frozen)]
pub struct PyAlignmentStats {
    inner: DeviationStats,
}

crate::pickling::pickle_inner!(PyAlignmentStats, "AlignmentStats", DeviationStats);

#[pymethods]
impl PyAlignmentStats {
    /// Pickle support: the class name and its state (see `rotcal._rotcal._unpickle`).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickling::Reduced<'py>> {
        crate::guard::guarded(|| crate::pickling::reduce(py, self))
    }

    /// Number of runs.
    #[getter]
    fn runs(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.runs))
    }

    /// Mean of |deviation| per axis (6,).
    #[getter]
    fn mean<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.inner.mean)))
    }

    /// Maximum of |deviation| per axis (6,).
    #[getter]
    fn max<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.inner.max)))
    }

    /// Standard deviation of |deviation| per axis (6,).
    #[getter]
    fn std<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| Ok(PyArray1::from_slice(py, &self.inner.std)))
    }

    /// Mean total rotation error, °.
    #[getter]
    fn mean_angle_deg(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.inner.mean_angle_deg))
    }

    /// Mean total position error, mm.
    #[getter]
    fn mean_distance_mm(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.inner.mean_distance_mm))
    }

    /// Runs whose verified final error met the tolerances.
    #[getter]
    fn converged(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.converged))
    }

    /// Runs stopped with a verified error above the tolerances.
    #[getter]
    fn stopped(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.stopped))
    }

    /// Runs that could not finish.
    #[getter]
    fn failed(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.failed))
    }

    /// Runs whose true final error is within the tolerances.
    #[getter]
    fn within_tolerance(&self) -> PyResult<usize> {
        crate::guard::guarded(|| Ok(self.inner.within_tolerance))
    }

    /// Fraction of the runs whose shaft enters the hole.
    #[getter]
    fn insertion_rate(&self) -> PyResult<f64> {
        crate::guard::guarded(|| Ok(self.inner.insertion_rate))
    }

    /// The insertion success rate (fraction of all runs) at each radial clearance of
    /// `clearances_mm` (mm): the runs' final poses checked against other shaft diameters.
    fn insertion_rate_vs_clearance<'py>(
        &self,
        py: Python<'py>,
        clearances_mm: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::guard::guarded(|| {
            let c = FloatArray::vector(clearances_mm, "clearances_mm")?
                .values()
                .into_owned();
            if c.iter().any(|v| v.is_nan()) {
                return Err(RotcalValueError::new_err("clearances_mm: NaN"));
            }
            Ok(PyArray1::from_vec(
                py,
                self.inner.insertion_rate_vs_clearance(&c),
            ))
        })
    }

    /// The final deviations of every run (runs, 8), columns `DEVIATION_COLUMNS`.
    #[getter]
    fn finals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::guard::guarded(|| Ok(deviation_rows(py, self.inner.all.iter().map(|r| r.last()))))
    }

    /// `AlignmentStats(runs=..., mean_distance_mm=..., mean_angle_deg=...)`.
    fn __repr__(&self) -> PyResult<String> {
        crate::guard::guarded(|| {
            Ok(format!(
                "AlignmentStats(runs={}, mean_distance_mm={:.4}, mean_angle_deg={:.4})",
                self.inner.runs, self.inner.mean_distance_mm, self.inner.mean_angle_deg
            ))
        })
    }
}
