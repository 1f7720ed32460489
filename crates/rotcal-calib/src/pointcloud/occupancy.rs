//! A dilated voxel occupancy grid of a surface: constant-time "is this point near the
//! surface" tests for scoring registration hypotheses.

use nalgebra::{Point3, Vector3};

use crate::error::{CalibError, Result};

/// Most cells an [`OccupancyGrid`] may hold (one byte each): 100 million, 100 MB. The grid of
/// a part spans its bounding box at the score cell, so a part 1000 times too large for its
/// cell (a mesh in millimetres with lengths meant in metres) exceeds it by far.
pub const MAX_OCCUPANCY_CELLS: usize = 100_000_000;

/// The grid dimensions (cells per axis, padding included) of points spanning `lo..hi` at cell
/// edge `cell`, checked against [`MAX_OCCUPANCY_CELLS`] before anything is allocated.
pub fn grid_dims(lo: &Vector3<f64>, hi: &Vector3<f64>, cell: f64) -> Result<[usize; 3]> {
    let span = hi - lo;
    let per_axis = span.map(|x| (x / cell).ceil() + 5.0);
    let total = per_axis.x * per_axis.y * per_axis.z;
    if !(cell.is_finite() && cell > 0.0 && total.is_finite()) || total > MAX_OCCUPANCY_CELLS as f64
    {
        return Err(CalibError::InvalidArgument(format!(
            "the surface occupancy grid would need {total:.3e} cells (a part {:.4} x {:.4} x \
             {:.4} m at a {cell:.3e} m cell), over the limit of {MAX_OCCUPANCY_CELLS}: the part \
             is far too large for the feature lengths (lengths are in metres; a mesh in \
             millimetres must be scaled by 0.001, or use lengths sized by the part)",
            span.x, span.y, span.z
        )));
    }
    Ok([
        per_axis.x as usize,
        per_axis.y as usize,
        per_axis.z as usize,
    ])
}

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
    ///
    /// Errors: no points, non-finite points, or a grid over [`MAX_OCCUPANCY_CELLS`].
    pub fn new(points: &[Point3<f64>], cell: f64) -> Result<Self> {
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for (index, p) in points.iter().enumerate() {
            if !p.coords.iter().all(|x| x.is_finite()) {
                return Err(CalibError::NonFinite {
                    what: "surface point",
                    index,
                });
            }
            lo = lo.inf(&p.coords);
            hi = hi.sup(&p.coords);
        }
        if points.is_empty() {
            return Err(CalibError::TooFew {
                what: "surface occupancy grid",
                unit: "points",
                needed: 1,
                got: 0,
            });
        }
        // Cells per axis: the span and two cells of padding below, three above.
        let dims = grid_dims(&lo, &hi, cell)?;
        let origin = lo - Vector3::repeat(2.0 * cell);
        let inv = 1.0 / cell;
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
        Ok(Self {
            origin,
            inv,
            dims,
            bits,
        })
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
