//! Camera calibration files: OpenCV `FileStorage` YAML and JSON (the keys `calibrateCamera`
//! samples write: `camera_matrix`, `distortion_coefficients` as `opencv-matrix` nodes,
//! `image_width`, `image_height`; other keys are ignored) and ROS `camera_info` YAML
//! (`image_width`, `image_height`, `camera_name`, `camera_matrix`, `distortion_model`
//! `plumb_bob` or `rational_polynomial`, `distortion_coefficients`, `rectification_matrix`,
//! `projection_matrix`, each matrix as `rows`, `cols`, `data`).
//!
//! Reading is strict: a missing or malformed key is an error naming the file, the key and
//! the line. ROS's rectification and projection matrices (stereo rectification) are checked
//! for shape but not used: the camera is the raw, unrectified one.

use std::path::Path;

use nalgebra::Matrix3;
use rotcal_core::files::read_text_file;
use rotcal_core::CoreError;

use super::yaml::{self, Node};
use super::{Camera, Intrinsics};
use crate::error::{CalibError, Result};

/// Largest calibration file read, bytes (files with the per-view image points of a
/// calibration run are a few MB).
const MAX_CAMERA_FILE_BYTES: u64 = 64 << 20;

/// The calibration file formats [`Camera::read`] and [`Camera::write`] know.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraFileFormat {
    /// OpenCV `FileStorage` YAML (`%YAML:1.0`, `!!opencv-matrix` nodes).
    OpenCvYaml,
    /// OpenCV `FileStorage` JSON (`"type_id": "opencv-matrix"` objects).
    OpenCvJson,
    /// ROS `camera_info` YAML (as `camera_calibration` and `camera_info_manager` write it).
    Ros,
}

impl CameraFileFormat {
    /// The format called `name`: `"opencv-yaml"`, `"opencv-json"` or `"ros"`.
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "opencv-yaml" => Ok(Self::OpenCvYaml),
            "opencv-json" => Ok(Self::OpenCvJson),
            "ros" => Ok(Self::Ros),
            _ => Err(CalibError::InvalidArgument(format!(
                "unknown camera file format '{name}' (opencv-yaml, opencv-json or ros)"
            ))),
        }
    }

    /// The format's name (as [`CameraFileFormat::from_name`] takes it).
    pub fn name(&self) -> &'static str {
        match self {
            Self::OpenCvYaml => "opencv-yaml",
            Self::OpenCvJson => "opencv-json",
            Self::Ros => "ros",
        }
    }
}

/// The lower-case extension of a path.
fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

fn unknown_extension(path: &Path) -> CalibError {
    CalibError::InvalidArgument(format!(
        "'{}': unknown calibration file extension (expected .yaml, .yml or .json, or name \
         the format: opencv-yaml, opencv-json, ros)",
        path.display()
    ))
}

impl Camera {
    /// Reads a calibration file. Without `format` it is chosen by the extension (`.json`:
    /// OpenCV JSON; `.yaml`, `.yml`: OpenCV or ROS YAML, told apart by the content). The
    /// file must be a regular UTF-8 file of at most 64 MiB; a missing one is
    /// [`CoreError::FileNotFound`] (inside [`CalibError::Core`]).
    pub fn read(path: &Path, format: Option<CameraFileFormat>) -> Result<Self> {
        let fail = |e: String| CalibError::InvalidArgument(format!("'{}': {e}", path.display()));
        let format = match (format, extension(path).as_deref()) {
            (Some(f), _) => Some(f),
            (None, Some("json")) => Some(CameraFileFormat::OpenCvJson),
            (None, Some("yaml" | "yml")) => None,
            (None, _) => return Err(unknown_extension(path)),
        };
        let text = read_text_file(path, MAX_CAMERA_FILE_BYTES)
            .map_err(|e| CoreError::from_read(path, e))?;
        Self::parse_calibration(&text, format).map_err(|e| match e {
            CalibError::InvalidArgument(m) => fail(m),
            other => fail(other.to_string()),
        })
    }

    /// Parses the text of a calibration file; without `format` a YAML file's dialect (OpenCV
    /// or ROS) is told by its content.
    pub fn parse_calibration(text: &str, format: Option<CameraFileFormat>) -> Result<Self> {
        let bad = CalibError::InvalidArgument;
        let root = match format {
            Some(CameraFileFormat::OpenCvJson) => yaml::parse_json(text),
            _ => yaml::parse(text),
        }
        .map_err(bad)?;
        if !root.is_map() {
            return Err(bad(format!(
                "line {}: expected a mapping of keys at the top level",
                root.line
            )));
        }
        let ros = match format {
            Some(f) => f == CameraFileFormat::Ros,
            None => {
                let k = root.get("camera_matrix").ok_or_else(|| {
                    bad("no 'camera_matrix' key: not an OpenCV or ROS camera calibration".into())
                })?;
                // OpenCV's matrices are tagged and carry an element type `dt`; ROS's are not.
                let opencv = k.tag.as_deref() == Some("opencv-matrix")
                    || k.get("type_id").is_some()
                    || k.get("dt").is_some();
                !opencv && (root.get("distortion_model").is_some() || k.get("data").is_some())
            }
        };
        if ros {
            parse_ros(&root)
        } else {
            parse_opencv(&root)
        }
        .map_err(bad)
    }

    /// Writes a calibration file. Without `format` it is chosen by the extension (`.json`:
    /// OpenCV JSON, `.yaml` / `.yml`: OpenCV YAML); `camera_name` goes into ROS files.
    pub fn write(
        &self,
        path: &Path,
        format: Option<CameraFileFormat>,
        camera_name: &str,
    ) -> Result<()> {
        let format = match (format, extension(path).as_deref()) {
            (Some(f), _) => f,
            (None, Some("json")) => CameraFileFormat::OpenCvJson,
            (None, Some("yaml" | "yml")) => CameraFileFormat::OpenCvYaml,
            (None, _) => return Err(unknown_extension(path)),
        };
        let text = match format {
            CameraFileFormat::OpenCvYaml => self.to_opencv_yaml(),
            CameraFileFormat::OpenCvJson => self.to_opencv_json(),
            CameraFileFormat::Ros => self.to_ros_yaml(camera_name)?,
        };
        std::fs::write(path, text)
            .map_err(|e| CalibError::InvalidArgument(format!("'{}': {e}", path.display())))
    }

    /// The camera as OpenCV `FileStorage` YAML (what `cv::FileStorage` reads back exactly).
    pub fn to_opencv_yaml(&self) -> String {
        let mut s = String::from("%YAML:1.0\n---\n");
        s += &format!(
            "image_width: {}\nimage_height: {}\n",
            self.width, self.height
        );
        let matrix = |name: &str, rows: usize, cols: usize, data: &[f64]| {
            format!(
                "{name}: !!opencv-matrix\n   rows: {rows}\n   cols: {cols}\n   dt: d\n   data: [ {} ]\n",
                numbers(data)
            )
        };
        let d = self.opencv_distortion();
        s += &matrix("camera_matrix", 3, 3, &self.camera_matrix_rows());
        s += &matrix("distortion_coefficients", d.len(), 1, &d);
        s
    }

    /// The camera as OpenCV `FileStorage` JSON.
    pub fn to_opencv_json(&self) -> String {
        let matrix = |rows: usize, cols: usize, data: &[f64]| {
            format!(
                "{{\n        \"type_id\": \"opencv-matrix\",\n        \"rows\": {rows},\n        \
                 \"cols\": {cols},\n        \"dt\": \"d\",\n        \"data\": [ {} ]\n    }}",
                numbers(data)
            )
        };
        let d = self.opencv_distortion();
        format!(
            "{{\n    \"image_width\": {},\n    \"image_height\": {},\n    \"camera_matrix\": {},\n    \
             \"distortion_coefficients\": {}\n}}\n",
            self.width,
            self.height,
            matrix(3, 3, &self.camera_matrix_rows()),
            matrix(1, d.len(), &d)
        )
    }

    /// The camera as a ROS `camera_info` YAML file (`R` the identity, `P = [K | 0]`). ROS
    /// knows `plumb_bob` (5 coefficients; a 4-coefficient camera is written with k3 = 0) and
    /// `rational_polynomial` (8); thin-prism or tilt coefficients are an error.
    pub fn to_ros_yaml(&self, camera_name: &str) -> Result<String> {
        let d = self.distortion();
        let all = d.to_array();
        if all[8..].iter().any(|&c| c != 0.0) {
            return Err(CalibError::InvalidArgument(
                "ROS camera_info holds plumb_bob (5) or rational_polynomial (8) distortion; \
                 this camera has thin-prism or tilt coefficients"
                    .into(),
            ));
        }
        let (model, coefficients) = if self.coefficients <= 5 && d.is_brown_conrady() {
            ("plumb_bob", &all[..5])
        } else {
            ("rational_polynomial", &all[..8])
        };
        let i = self.intrinsics;
        let p = [
            i.fx, 0.0, i.cx, 0.0, 0.0, i.fy, i.cy, 0.0, 0.0, 0.0, 1.0, 0.0,
        ];
        let identity = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let matrix = |name: &str, rows: usize, cols: usize, data: &[f64]| {
            format!(
                "{name}:\n  rows: {rows}\n  cols: {cols}\n  data: [{}]\n",
                numbers(data)
            )
        };
        let mut s = format!(
            "image_width: {}\nimage_height: {}\ncamera_name: {}\n",
            self.width,
            self.height,
            ros_name(camera_name)?
        );
        s += &matrix("camera_matrix", 3, 3, &self.camera_matrix_rows());
        s += &format!("distortion_model: {model}\n");
        s += &matrix(
            "distortion_coefficients",
            1,
            coefficients.len(),
            coefficients,
        );
        s += &matrix("rectification_matrix", 3, 3, &identity);
        s += &matrix("projection_matrix", 3, 4, &p);
        Ok(s)
    }

    fn camera_matrix_rows(&self) -> [f64; 9] {
        let i = self.intrinsics;
        [i.fx, 0.0, i.cx, 0.0, i.fy, i.cy, 0.0, 0.0, 1.0]
    }
}

/// Numbers as the shortest text that reads back exactly, always with a `.` or an exponent
/// (so OpenCV reads them as reals), comma separated.
fn numbers(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| {
            let s = format!("{v:?}");
            match s.find('e') {
                Some(e) if !s.contains('.') => format!("{}.0{}", &s[..e], &s[e..]),
                _ => s,
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// A camera name as a YAML scalar: plain when it is a simple name, else double-quoted.
fn ros_name(name: &str) -> Result<String> {
    if name.is_empty() || name.chars().any(char::is_control) {
        return Err(CalibError::InvalidArgument(format!(
            "camera name {name:?}: must be non-empty, without control characters"
        )));
    }
    let plain = name
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || "_-./".contains(c))
        && name.starts_with(|c: char| c.is_ascii_alphanumeric() || c == '_' || c == '/');
    Ok(if plain {
        name.to_string()
    } else {
        format!("\"{}\"", name.replace('\\', "\\\\").replace('"', "\\\""))
    })
}

/// `line N: 'key'` for error messages.
fn at(node: &Node, key: &str) -> String {
    if node.line > 0 {
        format!("line {}: '{key}'", node.line)
    } else {
        format!("'{key}'")
    }
}

/// The node under `key`, or an error naming the key.
fn required<'a>(map: &'a Node, key: &str, within: &str) -> std::result::Result<&'a Node, String> {
    map.get(key).ok_or_else(|| {
        if within.is_empty() {
            format!("missing key '{key}'")
        } else {
            format!("{}: missing key '{key}'", at(map, within))
        }
    })
}

/// An unquoted scalar as an unsigned integer.
fn integer(node: &Node, key: &str) -> std::result::Result<usize, String> {
    match node.scalar() {
        Some((text, false)) => text.parse::<usize>().map_err(|_| {
            format!(
                "{}: expected a non-negative integer, got '{text}'",
                at(node, key)
            )
        }),
        Some((text, true)) => Err(format!(
            "{}: expected an integer, got the string \"{text}\"",
            at(node, key)
        )),
        None => Err(format!(
            "{}: expected an integer, got a collection",
            at(node, key)
        )),
    }
}

/// An unquoted scalar as a finite number.
fn number(node: &Node, what: &str) -> std::result::Result<f64, String> {
    match node.scalar() {
        Some((text, false)) => match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) => Err(format!("{}: not a finite number: '{text}'", at(node, what))),
            Err(_) => Err(format!("{}: not a number: '{text}'", at(node, what))),
        },
        Some((text, true)) => Err(format!(
            "{}: expected a number, got the string \"{text}\"",
            at(node, what)
        )),
        None => Err(format!(
            "{}: expected a number, got a collection",
            at(node, what)
        )),
    }
}

/// A string scalar.
fn string<'a>(node: &'a Node, key: &str) -> std::result::Result<&'a str, String> {
    node.scalar()
        .map(|(s, _)| s)
        .ok_or_else(|| format!("{}: expected a string, got a collection", at(node, key)))
}

/// The image size from `image_width` and `image_height`.
fn image_size(root: &Node) -> std::result::Result<(usize, usize), String> {
    let mut size = [0; 2];
    for (k, key) in ["image_width", "image_height"].into_iter().enumerate() {
        let node = required(root, key, "")?;
        size[k] = integer(node, key)?;
        if size[k] == 0 {
            return Err(format!("{}: must be positive", at(node, key)));
        }
    }
    Ok((size[0], size[1]))
}

/// A matrix node (`rows`, `cols`, `data`) of `key`, with its shape and values.
fn matrix(
    root: &Node,
    key: &str,
    opencv: bool,
) -> std::result::Result<(usize, usize, Vec<f64>), String> {
    let node = required(root, key, "")?;
    if !node.is_map() {
        return Err(format!(
            "{}: expected a matrix (rows, cols, data)",
            at(node, key)
        ));
    }
    if opencv {
        let type_id = node.get("type_id").and_then(Node::scalar).map(|s| s.0);
        if node.tag.as_deref() != Some("opencv-matrix") && type_id != Some("opencv-matrix") {
            return Err(format!(
                "{}: expected an opencv-matrix node (!!opencv-matrix in YAML, \"type_id\": \
                 \"opencv-matrix\" in JSON)",
                at(node, key)
            ));
        }
        let dt = required(node, "dt", key)?;
        let dt_text = string(dt, &format!("{key}.dt"))?;
        if !["d", "f", "i", "u", "s", "w", "c"].contains(&dt_text) {
            return Err(format!(
                "{}: element type '{dt_text}' is not a single-channel number type",
                at(dt, &format!("{key}.dt"))
            ));
        }
    }
    let rows = integer(required(node, "rows", key)?, &format!("{key}.rows"))?;
    let cols = integer(required(node, "cols", key)?, &format!("{key}.cols"))?;
    let data_node = required(node, "data", key)?;
    let items = data_node.items().ok_or_else(|| {
        format!(
            "{}: expected a sequence of numbers",
            at(data_node, &format!("{key}.data"))
        )
    })?;
    let values = items
        .iter()
        .enumerate()
        .map(|(i, v)| number(v, &format!("{key}.data[{i}]")))
        .collect::<std::result::Result<Vec<_>, _>>()?;
    if rows.checked_mul(cols) != Some(values.len()) {
        return Err(format!(
            "{}: a {rows} x {cols} matrix needs {} values, data has {}",
            at(data_node, &format!("{key}.data")),
            rows.saturating_mul(cols),
            values.len()
        ));
    }
    Ok((rows, cols, values))
}

/// The intrinsics of the 3 x 3 matrix under `key`.
fn intrinsics(root: &Node, opencv: bool) -> std::result::Result<Intrinsics, String> {
    let key = "camera_matrix";
    let (rows, cols, k) = matrix(root, key, opencv)?;
    let node = required(root, key, "")?;
    if (rows, cols) != (3, 3) {
        return Err(format!(
            "{}: expected 3 x 3, got {rows} x {cols}",
            at(node, key)
        ));
    }
    Intrinsics::from_matrix(&Matrix3::from_row_slice(&k))
        .map_err(|e| format!("{}: {}", at(node, key), strip_prefix(&e)))
}

/// The distortion vector under `key` (a row or a column).
fn distortion(root: &Node, opencv: bool) -> std::result::Result<Vec<f64>, String> {
    let key = "distortion_coefficients";
    let (rows, cols, d) = matrix(root, key, opencv)?;
    if rows != 1 && cols != 1 {
        return Err(format!(
            "{}: expected a row or a column, got {rows} x {cols}",
            at(required(root, key, "")?, key)
        ));
    }
    Ok(d)
}

/// A `CalibError`'s message without the "invalid argument: " prefix.
fn strip_prefix(e: &CalibError) -> String {
    let s = e.to_string();
    s.strip_prefix("invalid argument: ")
        .map_or(s.clone(), str::to_string)
}

fn build(
    k: Intrinsics,
    d: &[f64],
    (w, h): (usize, usize),
    root: &Node,
) -> std::result::Result<Camera, String> {
    Camera::from_opencv(k, d, w, h).map_err(|e| {
        let node = root.get("distortion_coefficients").unwrap_or(root);
        format!(
            "{}: {}",
            at(node, "distortion_coefficients"),
            strip_prefix(&e)
        )
    })
}

fn parse_opencv(root: &Node) -> std::result::Result<Camera, String> {
    let k = intrinsics(root, true)?;
    let d = distortion(root, true)?;
    build(k, &d, image_size(root)?, root)
}

fn parse_ros(root: &Node) -> std::result::Result<Camera, String> {
    let size = image_size(root)?;
    if let Some(name) = root.get("camera_name") {
        string(name, "camera_name")?;
    }
    let k = intrinsics(root, false)?;
    let model_node = required(root, "distortion_model", "")?;
    let model = string(model_node, "distortion_model")?;
    let d = distortion(root, false)?;
    let allowed: &[usize] = match model {
        "plumb_bob" => &[4, 5],
        "rational_polynomial" => &[8, 12, 14],
        other => {
            return Err(format!(
                "{}: unsupported distortion model '{other}' (plumb_bob or rational_polynomial)",
                at(model_node, "distortion_model")
            ))
        }
    };
    if !allowed.contains(&d.len()) {
        return Err(format!(
            "{}: {model} needs {} coefficients, got {}",
            at(
                required(root, "distortion_coefficients", "")?,
                "distortion_coefficients"
            ),
            if model == "plumb_bob" {
                "5 (or 4)"
            } else {
                "8 (or 12, 14)"
            },
            d.len()
        ));
    }
    for (key, shape) in [
        ("rectification_matrix", (3, 3)),
        ("projection_matrix", (3, 4)),
    ] {
        if root.get(key).is_some() {
            let (rows, cols, _) = matrix(root, key, false)?;
            if (rows, cols) != shape {
                return Err(format!(
                    "{}: expected {} x {}, got {rows} x {cols}",
                    at(required(root, key, "")?, key),
                    shape.0,
                    shape.1
                ));
            }
        }
    }
    build(k, &d, size, root)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera(n: usize) -> Camera {
        let c: Vec<f64> = [
            -0.2843, 0.0912, 3.1e-4, -7.7e-4, -0.0123, 0.041, -0.0071, 0.0013, 1.2e-3, -4e-4, 8e-4,
            2e-4, 0.0123, -0.0087,
        ][..n]
            .to_vec();
        let k = Intrinsics {
            fx: 1210.123456789,
            fy: 1207.987654321,
            cx: 643.2500000001,
            cy: 481.5,
        };
        Camera::from_opencv(k, &c, 1280, 960).unwrap()
    }

    #[test]
    fn files_round_trip_exactly() {
        for n in super::super::OPENCV_DISTORTION_LENGTHS {
            let cam = camera(n);
            let yaml = cam.to_opencv_yaml();
            assert_eq!(Camera::parse_calibration(&yaml, None).unwrap(), cam);
            let json = cam.to_opencv_json();
            assert_eq!(
                Camera::parse_calibration(&json, Some(CameraFileFormat::OpenCvJson)).unwrap(),
                cam
            );
            if n <= 8 {
                let ros = cam.to_ros_yaml("cam_1").unwrap();
                let back = Camera::parse_calibration(&ros, None).unwrap();
                assert_eq!(back.intrinsics(), cam.intrinsics());
                assert_eq!(back.distortion(), cam.distortion());
                assert_eq!(back.opencv_distortion().len(), n.max(5));
            } else {
                assert!(cam.to_ros_yaml("cam").is_err());
            }
        }
    }

    #[test]
    fn ros_names_and_models() {
        let ros = camera(8).to_ros_yaml("my camera \"A\"").unwrap();
        assert!(
            ros.contains("camera_name: \"my camera \\\"A\\\"\""),
            "{ros}"
        );
        assert!(ros.contains("distortion_model: rational_polynomial"));
        assert!(Camera::parse_calibration(&ros, Some(CameraFileFormat::Ros)).is_ok());
        assert!(camera(5)
            .to_ros_yaml("narrow_stereo")
            .unwrap()
            .contains("camera_name: narrow_stereo\n"));
        assert!(camera(5).to_ros_yaml("").is_err());
        assert!(camera(5).to_ros_yaml("a\nb").is_err());
    }

    #[test]
    fn ros_files_in_flow_and_block_styles() {
        let text = "image_width: 640\nimage_height: 480\ncamera_name: 'cam'\n\
                    camera_matrix: {rows: 3, cols: 3, data: [500.0, 0, 319.5, 0, 501, 239.5, 0, 0, 1]}\n\
                    distortion_model: \"plumb_bob\"\n\
                    distortion_coefficients:\n  rows: 1\n  cols: 5\n  data:\n  - -0.1\n  - 0.01\n  - 0\n  - 0\n  - 0\n";
        let cam = Camera::parse_calibration(text, None).unwrap();
        assert_eq!(cam.intrinsics().fy, 501.0);
        assert_eq!(cam.opencv_distortion(), vec![-0.1, 0.01, 0.0, 0.0, 0.0]);
        assert_eq!((cam.width(), cam.height()), (640, 480));
    }

    #[test]
    fn numbers_read_back_as_reals() {
        assert_eq!(
            numbers(&[1e-7, 1000.0, -0.0, 0.1]),
            "1.0e-7, 1000.0, -0.0, 0.1"
        );
        for v in [1e-7, 1e300, 5e-324, 0.1 + 0.2] {
            assert_eq!(numbers(&[v]).parse::<f64>().unwrap(), v);
        }
    }

    #[test]
    fn malformed_files_name_the_key_and_line() {
        let good = camera(5).to_opencv_yaml();
        let cases = [
            (
                good.replace("dt: d", "dt: 2f"),
                "line 8: 'camera_matrix.dt'",
            ),
            (
                good.replace("image_width: 1280\n", ""),
                "missing key 'image_width'",
            ),
            (
                good.replace("   rows: 5", "   rows: 4"),
                "line 14: 'distortion_coefficients.data'",
            ),
            (good.replace("!!opencv-matrix", ""), "'camera_matrix'"),
            (
                good.replace("   cols: 3\n", ""),
                "line 5: 'camera_matrix': missing key 'cols'",
            ),
            (
                good.replace("image_height: 960", "image_height: \"960\""),
                "line 4: 'image_height'",
            ),
            (
                "camera_matrix: [1, 2]\n".to_string(),
                "line 1: 'camera_matrix': expected a matrix",
            ),
            ("- a\n- b\n".to_string(), "expected a mapping"),
            ("image_width: 1\n".to_string(), "no 'camera_matrix' key"),
        ];
        for (text, want) in cases {
            let e = Camera::parse_calibration(&text, None)
                .unwrap_err()
                .to_string();
            assert!(e.contains(want), "{want:?} not in {e:?}");
        }
        let ros = camera(5).to_ros_yaml("c").unwrap();
        let e = Camera::parse_calibration(&ros.replace("plumb_bob", "fisheye"), None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 8: 'distortion_model': unsupported distortion model 'fisheye'"),
            "{e}"
        );
        let e = Camera::parse_calibration(
            &ros.replace("  rows: 3\n  cols: 4", "  rows: 4\n  cols: 3"),
            None,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("projection_matrix"), "{e}");
    }

    #[test]
    fn formats_by_name_and_extension() {
        for f in [
            CameraFileFormat::OpenCvYaml,
            CameraFileFormat::OpenCvJson,
            CameraFileFormat::Ros,
        ] {
            assert_eq!(CameraFileFormat::from_name(f.name()).unwrap(), f);
        }
        assert!(CameraFileFormat::from_name("xml").is_err());
        let dir = std::env::temp_dir().join(format!("rotcal-camera-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let cam = camera(14);
        for name in ["c.yaml", "c.YML", "c.json"] {
            let path = dir.join(name);
            cam.write(&path, None, "c").unwrap();
            assert_eq!(Camera::read(&path, None).unwrap(), cam);
        }
        let path = dir.join("c.txt");
        assert!(cam.write(&path, None, "c").is_err());
        cam.write(&path, Some(CameraFileFormat::OpenCvJson), "c")
            .unwrap();
        assert!(Camera::read(&path, None)
            .unwrap_err()
            .to_string()
            .contains("extension"));
        assert_eq!(
            Camera::read(&path, Some(CameraFileFormat::OpenCvJson)).unwrap(),
            cam
        );
        let e = Camera::read(&dir.join("none.yaml"), None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("none.yaml"), "{e}");
        let e = Camera::read(&dir, Some(CameraFileFormat::Ros))
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a regular file"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
