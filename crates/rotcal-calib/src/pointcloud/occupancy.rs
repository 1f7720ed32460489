//! A dilated voxel occupancy grid of a surface: constant-time "is this point near the
//! surface" tests for scoring registration hypotheses.

use nalgebra::{Point3, Vector3};

/// A dilated occupancy grid: a point within `cell` of one of the points always lands in a
/// marked cell, and a marked cell lies within 2·√3 cells of one.
#[derive(Debug, Clone)]
pub struct OccupancyGrid {
    origin: Vector3<f64>,
    inv: f64,
    dims: [usize; 3],
    bits: Vec<bool>,
}

impl OccupancyGrid {
    /// The grid of cell edge `cell` (m) marking the cells of `points` and their 26
    /// neighbours.
    pub fn new(points: &[Point3<f64>], cell: f64) -> Self {
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for p in points {
            lo = lo.inf(&p.coords);
            hi = hi.sup(&p.coords);
        }
        let origin = lo - Vector3::repeat(2.0 * cell);
        let inv = 1.0 / cell;
        let ext = (hi - origin) * inv;
        let dims = [0, 1, 2].map(|a| ext[a].ceil() as usize + 3);
        let mut bits = vec![false; dims[0] * dims[1] * dims[2]];
        for p in points {
            let c = (p.coords - origin) * inv;
            let (x, y, z) = (c.x as usize, c.y as usize, c.z as usize);
            for dz in z - 1..=z + 1 {
                for dy in y - 1..=y + 1 {
                    for dx in x - 1..=x + 1 {
                        bits[(dz * dims[1] + dy) * dims[0] + dx] = true;
                    }
                }
            }
        }
        Self {
            origin,
            inv,
            dims,
            bits,
        }
    }

    /// Whether `p` falls into a marked cell.
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        let c = (p.coords - self.origin) * self.inv;
        if !(c.x >= 0.0 && c.y >= 0.0 && c.z >= 0.0) {
            return false;
        }
        let (x, y, z) = (c.x as usize, c.y as usize, c.z as usize);
        x < self.dims[0]
            && y < self.dims[1]
            && z < self.dims[2]
            && self.bits[(z * self.dims[1] + y) * self.dims[0] + x]
    }
}
