//! Triangle meshes read from the files vendors ship: STL (ASCII and binary), Wavefront OBJ,
//! Collada `.dae` (with its `<unit>` and node transforms) and PLY (ASCII and binary, faces
//! triangulated as fans). The one mesh reader of the workspace: link and obstacle collision
//! meshes (planning) and part templates (point clouds) both come through [`TriMesh::read`].
//!
//! Readers are defensive: a file must be a regular file of at most [`MAX_MESH_FILE_BYTES`];
//! counts a header announces are checked against the bytes that follow before anything is
//! allocated; a truncated file, an index out of range or a non-finite vertex is an error
//! naming the file. STL, OBJ and Collada are parsed by the `mesh-loader` crate.

pub mod ply;

use std::path::Path;

use nalgebra::{Point3, Vector3};

use crate::error::{CoreError, Result};
use crate::files::read_regular_file;

/// Largest mesh file read, bytes (1 GiB).
pub const MAX_MESH_FILE_BYTES: u64 = 1 << 30;

/// A mesh file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    /// STL, ASCII or binary (told apart by the binary size rule, then by `solid`/`facet`).
    Stl,
    /// Wavefront OBJ (materials are not read).
    Obj,
    /// Collada `.dae`.
    Collada,
    /// PLY (`vertex` x, y, z and `face` vertex indices).
    Ply,
}

impl MeshFormat {
    /// The format of a file by its extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("stl") => Ok(Self::Stl),
            Some("obj") => Ok(Self::Obj),
            Some("dae") => Ok(Self::Collada),
            Some("ply") => Ok(Self::Ply),
            _ => Err(CoreError::File {
                path: path.display().to_string(),
                message: "unknown mesh format (expected .stl, .obj, .dae or .ply)".into(),
            }),
        }
    }
}

/// An indexed triangle mesh in the file's length unit (Collada: metres by its `<unit>`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriMesh {
    vertices: Vec<Point3<f64>>,
    triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// A mesh from vertices and triangles: at least one triangle, every index in range and
    /// every coordinate finite.
    pub fn new(vertices: Vec<Point3<f64>>, triangles: Vec<[u32; 3]>) -> Result<Self> {
        if triangles.is_empty() {
            return Err(CoreError::InvalidArgument("a mesh needs triangles".into()));
        }
        if let Some(t) = triangles
            .iter()
            .find(|t| t.iter().any(|&i| i as usize >= vertices.len()))
        {
            return Err(CoreError::InvalidArgument(format!(
                "triangle {t:?} indexes past the {} vertices",
                vertices.len()
            )));
        }
        if let Some(i) = vertices
            .iter()
            .position(|v| !v.coords.iter().all(|c| c.is_finite()))
        {
            return Err(CoreError::InvalidArgument(format!(
                "vertex {i} is not finite: {:?}",
                vertices[i]
            )));
        }
        Ok(Self {
            vertices,
            triangles,
        })
    }

    /// Reads a mesh file, its format by the extension.
    pub fn read(path: &Path) -> Result<Self> {
        let file_err = |message: String| CoreError::File {
            path: path.display().to_string(),
            message,
        };
        let format = MeshFormat::from_path(path)?;
        let bytes = read_regular_file(path, MAX_MESH_FILE_BYTES)
            .map_err(|e| CoreError::from_read(path, e))?;
        Self::parse(&bytes, format).map_err(|e| match e {
            CoreError::InvalidArgument(m) => file_err(m),
            other => other,
        })
    }

    /// Parses mesh bytes of the given format.
    pub fn parse(bytes: &[u8], format: MeshFormat) -> Result<Self> {
        let bad = |m: String| CoreError::InvalidArgument(m);
        // Meshes are merged here: `mesh-loader` 0.1.13's own merge offsets the faces wrongly.
        let loader = mesh_loader::Loader::default();
        let mut unit = 1.0;
        let scene = match format {
            MeshFormat::Ply => {
                let ply = ply::parse(bytes).map_err(bad)?;
                let vertices = ply.points.iter().map(|p| Point3::from(*p)).collect();
                return Self::new(vertices, ply.faces);
            }
            MeshFormat::Stl => {
                check_stl(bytes).map_err(bad)?;
                loader.load_stl_from_slice(bytes, "mesh.stl")
            }
            MeshFormat::Obj => {
                // Materials are not needed for geometry: `mtllib` files are not read.
                loader.load_obj_from_slice_with_reader(bytes, "mesh.obj", |_| Ok(Vec::new()))
            }
            MeshFormat::Collada => {
                // `mesh-loader` applies `<unit>` before the node transforms instead of after
                // them (a translated node would keep its translation in file units): read the
                // unit here, load in file units and scale the result.
                let (text, metres) = collada_in_file_units(bytes).map_err(bad)?;
                unit = metres;
                loader.load_collada_from_slice(text.as_bytes(), "mesh.dae")
            }
        }
        .map_err(|e| bad(format!("{format:?}: {e}")))?;
        let (mut vertices, mut triangles) = (Vec::new(), Vec::new());
        for mesh in scene.meshes {
            let offset = u32::try_from(vertices.len())
                .map_err(|_| bad(format!("{format:?}: over 2^32 vertices")))?;
            if let Some(f) = mesh
                .faces
                .iter()
                .find(|f| f.iter().any(|&i| i as usize >= mesh.vertices.len()))
            {
                return Err(bad(format!(
                    "{format:?}: mesh '{}': face {f:?} indexes past its {} vertices",
                    mesh.name,
                    mesh.vertices.len()
                )));
            }
            triangles.extend(mesh.faces.iter().map(|f| f.map(|i| i + offset)));
            vertices.extend(
                mesh.vertices
                    .iter()
                    .map(|v| Point3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2])) * unit),
            );
        }
        Self::new(vertices, triangles).map_err(|e| match e {
            CoreError::InvalidArgument(m) => bad(format!("{format:?}: {m}")),
            other => other,
        })
    }

    /// The vertices.
    pub fn vertices(&self) -> &[Point3<f64>] {
        &self.vertices
    }

    /// The triangles, as indices into [`TriMesh::vertices`].
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The three corners of triangle `t`.
    pub fn corners(&self, t: usize) -> [Point3<f64>; 3] {
        self.triangles[t].map(|i| self.vertices[i as usize])
    }

    /// The mesh with every vertex scaled per axis (URDF `scale`, or a unit change).
    pub fn scaled(mut self, scale: &Vector3<f64>) -> Self {
        for v in &mut self.vertices {
            v.coords.component_mul_assign(scale);
        }
        if scale.x * scale.y * scale.z < 0.0 {
            // A mirroring scale turns the faces inside out: keep the outward orientation.
            for t in &mut self.triangles {
                t.swap(1, 2);
            }
        }
        self
    }

    /// Total surface area.
    pub fn area(&self) -> f64 {
        surface_area(&self.vertices, &self.triangles)
    }

    /// The enclosed volume (see [`enclosed_volume`]).
    pub fn volume(&self) -> f64 {
        enclosed_volume(&self.vertices, &self.triangles)
    }

    /// The axis-aligned bounding box, `(min, max)`.
    pub fn aabb(&self) -> (Point3<f64>, Point3<f64>) {
        let mut lo = Point3::from(Vector3::repeat(f64::INFINITY));
        let mut hi = Point3::from(Vector3::repeat(f64::NEG_INFINITY));
        for v in &self.vertices {
            lo = lo.inf(v);
            hi = hi.sup(v);
        }
        (lo, hi)
    }
}

/// The three corners of each triangle.
fn corners<'a>(
    vertices: &'a [Point3<f64>],
    triangles: &'a [[u32; 3]],
) -> impl Iterator<Item = [Point3<f64>; 3]> + 'a {
    triangles.iter().map(|t| t.map(|i| vertices[i as usize]))
}

/// Total area of the triangles (indices must be in range).
pub fn surface_area(vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> f64 {
    corners(vertices, triangles)
        .map(|[a, b, c]| (b - a).cross(&(c - a)).norm() / 2.0)
        .sum()
}

/// The volume the triangles enclose, by the divergence theorem: positive for a closed mesh
/// with outward (counter-clockwise from outside) faces, meaningless for an open one.
pub fn enclosed_volume(vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> f64 {
    corners(vertices, triangles)
        .map(|[a, b, c]| a.coords.dot(&b.coords.cross(&c.coords)) / 6.0)
        .sum()
}

/// Collada text with its `<unit meter="…">` set to 1, and the metres per file unit it had.
fn collada_in_file_units(bytes: &[u8]) -> std::result::Result<(String, f64), String> {
    let text = std::str::from_utf8(bytes).map_err(|_| "Collada: the file is not UTF-8 text")?;
    let Some(tag) = text.find("<unit") else {
        return Ok((text.to_string(), 1.0));
    };
    let end = tag
        + text[tag..]
            .find('>')
            .ok_or("Collada: an unterminated <unit> tag")?;
    let Some(attr) = text[tag..end]
        .find("meter=")
        .map(|a| tag + a + "meter=".len())
    else {
        return Ok((text.to_string(), 1.0));
    };
    let quote = text[attr..]
        .chars()
        .next()
        .filter(|c| *c == '"' || *c == '\'');
    let quote = quote.ok_or("Collada: <unit meter=…> without a quoted value")?;
    let close = attr
        + 1
        + text[attr + 1..]
            .find(quote)
            .ok_or("Collada: an unterminated unit")?;
    let value = &text[attr + 1..close];
    let metres: f64 = value
        .trim()
        .parse()
        .ok()
        .filter(|m: &f64| m.is_finite() && *m > 0.0)
        .ok_or_else(|| format!("Collada: <unit meter=\"{value}\"> is not a positive number"))?;
    Ok((format!("{}1{}", &text[..attr + 1], &text[close..]), metres))
}

/// Rejects STL bytes that are neither a binary STL of the size its header announces nor a
/// complete ASCII STL (`mesh-loader` reads what it can of a truncated ASCII file).
fn check_stl(bytes: &[u8]) -> std::result::Result<(), String> {
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        if bytes.len() as u64 == 84 + 50 * n {
            return Ok(());
        }
    }
    let text = std::str::from_utf8(bytes).map_err(|_| {
        format!(
            "STL: {} bytes are neither a binary STL (84 + 50 per triangle) nor ASCII text",
            bytes.len()
        )
    })?;
    let trimmed = text.trim_start();
    if !trimmed.starts_with("solid") {
        return Err("STL: ASCII STL must start with 'solid'".into());
    }
    let facets = text.matches("facet normal").count();
    let loops = text.matches("endloop").count();
    let ends = text.matches("endfacet").count();
    let complete = text.contains("endsolid");
    if facets == 0 || facets != loops || facets != ends || !complete {
        return Err(format!(
            "STL: truncated ASCII STL ({facets} 'facet normal', {loops} 'endloop', {ends} \
             'endfacet'{})",
            if complete { "" } else { ", no 'endsolid'" }
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests;
