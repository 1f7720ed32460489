//! Scan files: PLY (ASCII, binary little- and big-endian) and PCD (`ascii`, `binary`,
//! `binary_compressed`) point clouds with optional normals and RGB colours, read and written.
//!
//! Readers are defensive: a file must be a regular file of at most [`MAX_FILE_BYTES`], its
//! header must announce at most [`MAX_POINTS`] points, and a body shorter than the header
//! announces is an error naming the format and what is missing. Points with a non-finite
//! coordinate (the invalid pixels of an organised scan) are dropped and counted in
//! [`Scan::dropped`]; normals that are zero or non-finite make the whole normal set absent.
//! Coordinates are converted from the file's [`LengthUnit`] to metres on reading and back on
//! writing.

mod lzf;
mod pcd;

use std::path::Path;

use nalgebra::{Point3, Vector3};
use rotcal_core::files::read_regular_file;
use rotcal_core::mesh::ply::{self, PlyData};
use rotcal_core::CoreError;

use super::cloud::PointCloud;
use crate::error::{CalibError, Result};

/// Largest scan file read, bytes (4 GiB).
pub const MAX_FILE_BYTES: u64 = 1 << 32;
/// Largest point count a header may announce.
pub const MAX_POINTS: usize = 100_000_000;

/// A point cloud read from or written to a scan file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scan {
    /// Positions (m) and, when the file has them, unit normals.
    pub cloud: PointCloud,
    /// Per-point RGB colours, when the file has them.
    pub colors: Option<Vec<[u8; 3]>>,
    /// Points of the file dropped for a non-finite coordinate.
    pub dropped: usize,
}

/// The length unit of a file's coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LengthUnit {
    /// Metres (rotcal's unit).
    #[default]
    Metre,
    /// Millimetres.
    Millimetre,
}

impl LengthUnit {
    /// Metres per file unit.
    pub fn to_metres(self) -> f64 {
        match self {
            Self::Metre => 1.0,
            Self::Millimetre => 1e-3,
        }
    }

    /// Parses `m` or `mm`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "m" => Ok(Self::Metre),
            "mm" => Ok(Self::Millimetre),
            _ => Err(CalibError::InvalidArgument(format!(
                "unknown length unit '{s}' (use 'm' or 'mm')"
            ))),
        }
    }
}

/// A scan file layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScanFormat {
    /// PLY, ASCII.
    PlyAscii,
    /// PLY, binary little-endian.
    PlyBinary,
    /// PCD, `DATA ascii`.
    PcdAscii,
    /// PCD, `DATA binary`.
    PcdBinary,
    /// PCD, `DATA binary_compressed` (LZF).
    PcdBinaryCompressed,
}

impl ScanFormat {
    /// The format of a path's extension (`.ply`, `.pcd`) in `encoding`: `ascii`,
    /// `binary` or (PCD only) `binary_compressed`.
    pub fn from_path(path: &Path, encoding: &str) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        Ok(match (ext.as_deref(), encoding) {
            (Some("ply"), "ascii") => Self::PlyAscii,
            (Some("ply"), "binary") => Self::PlyBinary,
            (Some("pcd"), "ascii") => Self::PcdAscii,
            (Some("pcd"), "binary") => Self::PcdBinary,
            (Some("pcd"), "binary_compressed") => Self::PcdBinaryCompressed,
            (Some("ply" | "pcd"), _) => {
                return Err(CalibError::InvalidArgument(format!(
                    "'{}': unknown encoding '{encoding}' (ascii, binary, or binary_compressed \
                     for PCD)",
                    path.display()
                )))
            }
            _ => {
                return Err(CalibError::InvalidArgument(format!(
                    "'{}': a scan file must end in .ply or .pcd",
                    path.display()
                )))
            }
        })
    }
}

/// Parses a PLY or PCD file's bytes (told apart by the `ply` magic), coordinates in `unit`.
pub fn parse_scan(bytes: &[u8], unit: LengthUnit) -> Result<Scan> {
    let raw = if bytes.starts_with(b"ply") {
        ply::parse(bytes).map_err(CalibError::InvalidArgument)?
    } else {
        pcd::parse(bytes)?
    };
    into_scan(raw, unit)
}

/// Reads a PLY or PCD scan file (see the module docs).
pub fn read_scan(path: &Path, unit: LengthUnit) -> Result<Scan> {
    let fail = |e: String| CalibError::InvalidArgument(format!("'{}': {e}", path.display()));
    let bytes =
        read_regular_file(path, MAX_FILE_BYTES).map_err(|e| CoreError::from_read(path, e))?;
    parse_scan(&bytes, unit).map_err(|e| fail(e.to_string()))
}

/// Encodes a scan in `format`, coordinates written in `unit`.
pub fn encode_scan(scan: &Scan, format: ScanFormat, unit: LengthUnit) -> Result<Vec<u8>> {
    let n = scan.cloud.len();
    if let Some(c) = &scan.colors {
        if c.len() != n {
            return Err(CalibError::WrongLength {
                what: "scan colours",
                expected: n,
                got: c.len(),
            });
        }
    }
    let s = 1.0 / unit.to_metres();
    let points: Vec<[f64; 3]> = scan
        .cloud
        .points()
        .iter()
        .map(|p| [p.x * s, p.y * s, p.z * s])
        .collect();
    let normals = scan
        .cloud
        .normals()
        .map(|ns| ns.iter().map(|v| [v.x, v.y, v.z]).collect::<Vec<_>>());
    let view = RawScan {
        points,
        normals,
        colors: scan.colors.clone(),
        faces: Vec::new(),
    };
    Ok(match format {
        ScanFormat::PlyAscii => ply::write(&view, false),
        ScanFormat::PlyBinary => ply::write(&view, true),
        ScanFormat::PcdAscii => pcd::write(&view, pcd::Data::Ascii)?,
        ScanFormat::PcdBinary => pcd::write(&view, pcd::Data::Binary)?,
        ScanFormat::PcdBinaryCompressed => pcd::write(&view, pcd::Data::Compressed)?,
    })
}

/// Writes a scan file (see [`encode_scan`]).
pub fn write_scan(path: &Path, scan: &Scan, format: ScanFormat, unit: LengthUnit) -> Result<()> {
    let bytes = encode_scan(scan, format, unit)?;
    std::fs::write(path, bytes)
        .map_err(|e| CalibError::InvalidArgument(format!("'{}': {e}", path.display())))
}

/// What a reader found, in file units, before validation (PLY's and PCD's readers share it).
type RawScan = PlyData;

/// Scales to metres, drops non-finite points and keeps the normals only when all the kept
/// ones are usable.
fn into_scan(raw: RawScan, unit: LengthUnit) -> Result<Scan> {
    let s = unit.to_metres();
    let keep: Vec<usize> = (0..raw.points.len())
        .filter(|&i| raw.points[i].iter().all(|v| v.is_finite()))
        .collect();
    let points = keep
        .iter()
        .map(|&i| {
            let p = raw.points[i];
            Point3::new(p[0] * s, p[1] * s, p[2] * s)
        })
        .collect();
    let mut cloud = PointCloud::new(points)?;
    if let Some(ns) = &raw.normals {
        let ns: Vec<Vector3<f64>> = keep
            .iter()
            .map(|&i| Vector3::new(ns[i][0], ns[i][1], ns[i][2]))
            .collect();
        // Zero or NaN normals (unestimated points) make the set unusable, not the file.
        let _ = cloud.set_normals(ns);
    }
    let colors = raw
        .colors
        .map(|c| keep.iter().map(|&i| c[i]).collect::<Vec<_>>());
    Ok(Scan {
        dropped: raw.points.len() - keep.len(),
        cloud,
        colors,
    })
}

/// A header's point count, checked against [`MAX_POINTS`] and against the bytes left when
/// each point needs at least `min_bytes` of them.
fn checked_count(format: &str, count: usize, min_bytes: usize, left: usize) -> Result<usize> {
    ply::checked_count(format, count, MAX_POINTS, min_bytes, left)
        .map_err(CalibError::InvalidArgument)
}

#[cfg(test)]
mod tests;
