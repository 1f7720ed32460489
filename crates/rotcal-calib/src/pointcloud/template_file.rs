//! Saving and loading trained [`Template`]s: a small versioned little-endian binary format
//! (magic `RTPL`) holding the feature settings, the dense samples with normals, the mesh and
//! each sample's triangle when trained on a mesh, the feature points with their FPFH, and
//! the point-pair-feature settings (the table is rebuilt from the dense samples).
//! Search structures are rebuilt on loading. Every count is checked against the bytes left,
//! so a truncated or corrupted file is an error, never a panic or a huge allocation.

use std::path::Path;

use nalgebra::{Point3, Vector3};

use super::cloud::PointCloud;
use super::fpfh::{Fpfh, FPFH_LEN};
use super::icp::IcpTarget;
use super::mesh::TriangleMesh;
use super::ppf::PpfOptions;
use super::template::{FeatureOptions, Template};
use crate::error::{CalibError, Result};

const MAGIC: &[u8; 4] = b"RTPL";
/// Version 2 adds the point-pair-feature settings (version 1 files have none).
const VERSION: u32 = 2;
/// The largest template file [`Template::load`] reads: 1 GiB.
const MAX_TEMPLATE_FILE_BYTES: u64 = 1 << 30;

fn err(why: impl std::fmt::Display) -> CalibError {
    CalibError::InvalidArgument(format!("template file: {why}"))
}

struct Writer(Vec<u8>);

impl Writer {
    fn u64(&mut self, v: usize) {
        self.0.extend_from_slice(&(v as u64).to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn xyz(&mut self, v: &[f64]) {
        for &x in v {
            self.f64(x);
        }
    }
    fn cloud(&mut self, c: &PointCloud) {
        self.u64(c.len());
        let normals = c.normals().unwrap_or_default();
        for (p, n) in c.points().iter().zip(normals) {
            self.xyz(p.coords.as_slice());
            self.xyz(n.as_slice());
        }
    }
}

struct Reader<'a>(&'a [u8]);

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8]> {
        if self.0.len() < n {
            return Err(err("truncated"));
        }
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        Ok(a)
    }
    fn u32(&mut self) -> Result<u32> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    fn u64(&mut self) -> Result<u64> {
        let mut a = [0u8; 8];
        a.copy_from_slice(self.take(8)?);
        Ok(u64::from_le_bytes(a))
    }
    fn f64(&mut self) -> Result<f64> {
        Ok(f64::from_bits(self.u64()?))
    }
    /// A count of items of `bytes` each, checked against what is left.
    fn count(&mut self, bytes: usize) -> Result<usize> {
        let n = self.u64()?;
        if n.saturating_mul(bytes as u64) > self.0.len() as u64 {
            return Err(err(format!("truncated: {n} items announced")));
        }
        Ok(n as usize)
    }
    fn vec3(&mut self) -> Result<[f64; 3]> {
        Ok([self.f64()?, self.f64()?, self.f64()?])
    }
    fn cloud(&mut self) -> Result<PointCloud> {
        let n = self.count(48)?;
        let (mut p, mut q) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for _ in 0..n {
            let a = self.vec3()?;
            let b = self.vec3()?;
            p.push(Point3::from(a));
            q.push(Vector3::from(b));
        }
        PointCloud::with_normals(p, q)
    }
}

impl Template {
    /// The template as bytes (see the module docs).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer(MAGIC.to_vec());
        w.0.extend_from_slice(&VERSION.to_le_bytes());
        let o = self.feature_options();
        w.f64(o.voxel);
        w.u64(o.normal_k);
        w.f64(o.radius);
        w.f64(o.score_cell);
        w.cloud(self.target().cloud());
        match self.target().mesh_sample() {
            None => w.0.push(0),
            Some((mesh, tri)) => {
                w.0.push(1);
                w.u64(mesh.vertices().len());
                for v in mesh.vertices() {
                    w.xyz(v.coords.as_slice());
                }
                w.u64(mesh.triangles().len());
                for t in mesh.triangles().iter().flatten().chain(tri) {
                    w.0.extend_from_slice(&t.to_le_bytes());
                }
            }
        }
        w.cloud(self.features_cloud());
        for f in self.features() {
            for v in f {
                w.0.extend_from_slice(&v.to_le_bytes());
            }
        }
        match self.ppf() {
            None => w.0.push(0),
            Some(m) => {
                let o = m.options();
                w.0.push(1);
                w.f64(o.step_ratio);
                w.u64(o.angle_bins);
                w.u64(o.reference_stride);
                w.u64(o.keep);
                w.f64(o.cluster_angle);
                w.f64(o.cluster_distance_ratio);
            }
        }
        w.0
    }

    /// A template from [`Template::to_bytes`] output.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self> {
        let mut r = Reader(bytes);
        if r.take(4).ok() != Some(MAGIC.as_slice()) {
            return Err(err("not a rotcal template (bad magic)"));
        }
        let v = r.u32()?;
        if v != VERSION && v != 1 {
            return Err(err(format!("version {v}, this build reads {VERSION}")));
        }
        let options = FeatureOptions {
            voxel: r.f64()?,
            normal_k: r.u64()?.min(1 << 20) as usize,
            radius: r.f64()?,
            score_cell: r.f64()?,
        };
        let pos = |x: f64| x.is_finite() && x > 0.0;
        if !(pos(options.voxel) && pos(options.radius) && pos(options.score_cell)) {
            return Err(err(format!("bad feature settings {options:?}")));
        }
        let dense = r.cloud()?;
        let target = match r.take(1)?[0] {
            0 => IcpTarget::new(dense)?,
            1 => {
                let nv = r.count(24)?;
                let vertices = (0..nv)
                    .map(|_| r.vec3().map(Point3::from))
                    .collect::<Result<Vec<_>>>()?;
                let nt = r.count(12)?;
                let mut t = Vec::with_capacity(nt);
                for _ in 0..nt {
                    t.push([r.u32()?, r.u32()?, r.u32()?]);
                }
                let mut tri = Vec::with_capacity(dense.len());
                for _ in 0..dense.len() {
                    tri.push(r.u32()?);
                }
                IcpTarget::from_mesh_sample(dense, TriangleMesh::new(vertices, t)?, tri)?
            }
            k => return Err(err(format!("bad mesh flag {k}"))),
        };
        let fc = r.cloud()?;
        if (r.0.len() as u64) < fc.len() as u64 * 4 * FPFH_LEN as u64 {
            return Err(err("truncated descriptors"));
        }
        let mut features: Vec<Fpfh> = Vec::with_capacity(fc.len());
        for _ in 0..fc.len() {
            let mut f = [0f32; FPFH_LEN];
            for v in f.iter_mut() {
                *v = f32::from_bits(r.u32()?);
            }
            features.push(f);
        }
        let ppf = match if v == 1 { 0 } else { r.take(1)?[0] } {
            0 => None,
            1 => Some(PpfOptions {
                step_ratio: r.f64()?,
                angle_bins: r.u64()?.min(1 << 20) as usize,
                reference_stride: r.u64()?.min(1 << 20) as usize,
                keep: r.u64()?.min(1 << 20) as usize,
                cluster_angle: r.f64()?,
                cluster_distance_ratio: r.f64()?,
            }),
            k => return Err(err(format!("bad point-pair-feature flag {k}"))),
        };
        if !r.0.is_empty() {
            return Err(err(format!("{} bytes after the end", r.0.len())));
        }
        let (pts, nrm) = (
            fc.points().to_vec(),
            fc.normals().unwrap_or_default().to_vec(),
        );
        Template::assemble(target, pts, nrm, features, options, ppf)
    }

    /// Saves the template to a file.
    pub fn save(&self, path: &Path) -> Result<()> {
        std::fs::write(path, self.to_bytes()).map_err(|e| err(format!("'{}': {e}", path.display())))
    }

    /// Loads a template saved by [`Template::save`].
    pub fn load(path: &Path) -> Result<Self> {
        let bytes = rotcal_core::files::read_regular_file(path, MAX_TEMPLATE_FILE_BYTES)
            .map_err(|e| rotcal_core::CoreError::from_read(path, e))?;
        Self::from_bytes(&bytes)
    }
}
