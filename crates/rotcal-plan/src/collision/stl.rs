//! A small STL reader (binary and ASCII) for obstacle and link meshes.

use std::path::Path;

use crate::error::{PlanError, Result};

/// Triangles of an STL file as vertex triples (no vertex welding).
pub fn read_stl(path: impl AsRef<Path>) -> Result<Vec<[[f64; 3]; 3]>> {
    let path = path.as_ref();
    let err = |message: String| PlanError::File {
        source_name: path.display().to_string(),
        message,
    };
    let bytes = std::fs::read(path).map_err(|e| err(e.to_string()))?;
    parse_stl(&bytes).map_err(err)
}

/// Parse STL bytes; binary when the size matches the triangle count of the header, else ASCII.
pub fn parse_stl(bytes: &[u8]) -> std::result::Result<Vec<[[f64; 3]; 3]>, String> {
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if bytes.len() == 84 + 50 * n {
            let f = |o: usize| {
                f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) as f64
            };
            let tris: Vec<[[f64; 3]; 3]> = (0..n)
                .map(|t| {
                    let base = 84 + 50 * t + 12; // skip the normal
                    std::array::from_fn(|v| std::array::from_fn(|c| f(base + 12 * v + 4 * c)))
                })
                .collect();
            return check(tris);
        }
    }
    let text = std::str::from_utf8(bytes)
        .map_err(|_| "neither binary STL nor UTF-8 ASCII STL".to_string())?;
    let mut verts = Vec::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        if it.next() == Some("vertex") {
            let v: Vec<f64> = it
                .map(|s| s.parse::<f64>())
                .collect::<std::result::Result<_, _>>()
                .map_err(|e| e.to_string())?;
            if v.len() != 3 {
                return Err(format!("vertex line with {} values", v.len()));
            }
            verts.push([v[0], v[1], v[2]]);
        }
    }
    if verts.len() % 3 != 0 {
        return Err(format!("{} vertices do not form triangles", verts.len()));
    }
    check(verts.chunks(3).map(|c| [c[0], c[1], c[2]]).collect())
}

fn check(tris: Vec<[[f64; 3]; 3]>) -> std::result::Result<Vec<[[f64; 3]; 3]>, String> {
    if tris.is_empty() {
        return Err("no triangles".into());
    }
    if tris.iter().flatten().flatten().any(|v| !v.is_finite()) {
        return Err("non-finite vertex".into());
    }
    Ok(tris)
}
