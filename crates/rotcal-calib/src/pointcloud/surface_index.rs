//! Exact nearest-sample queries on a densely sampled surface: a k-d tree plus, for the
//! cells of a regular grid near the surface, the samples that can be nearest to a point in
//! the cell.
//!
//! For a cell with centre `c` and half-diagonal `ρ` whose nearest sample lies at `D`, the
//! nearest sample of any point `q` in the cell lies within `D + 2ρ` of `c` (it is at most
//! `|q − s_c| ≤ D + ρ` from `q`). Those samples are listed per cell, sorted by their
//! distance `e` to `c`; a query scans its cell's list and stops once `e − |q − c|` exceeds
//! the best distance found (no later sample can be nearer). Cells are kept only up to
//! [`BAND`] cell edges from the surface (where ICP correspondences and inlier tests live);
//! other queries, and every query when the grid would exceed [`MAX_CELLS`], go to the k-d
//! tree. The answers are the tree's (the nearest sample, exactly).
//!
//! A cell's list is built when [`BUILD_AFTER`] queries have fallen in it (training only
//! flags the cells near the samples; until then the k-d tree answers), so a template pays
//! only for the cells its scenes use. The list is a function of the cell alone and both
//! paths give the exact nearest sample, so the answers do not depend on the order or the
//! thread of the queries.

use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::OnceLock;

use nalgebra::Point3;

use super::kdtree::{box_dist2, KdTree};

/// Cells farther than this many cell edges from the surface are left to the k-d tree.
pub const BAND: f64 = 2.5;

/// Largest grid (cells) built; beyond it every query uses the k-d tree.
pub const MAX_CELLS: usize = 4_000_000;

/// Queries of a near cell answered by the k-d tree before its list is built (callgrind, 4
/// real-part scenes: 3, 8 and 32 cost the same within 2 %; building on the first query
/// cost 16 % more in the first registration).
pub const BUILD_AFTER: u8 = 8;

/// Slot of a grid cell too far from every sample to be listed.
const FAR: u32 = u32::MAX;

/// Samples looked at to estimate the sample spacing (the cell edge).
const SPACING_PROBES: usize = 256;

/// The cell lists (see the module docs).
#[derive(Debug, Clone)]
struct CellLists {
    origin: [f64; 3],
    cell: f64,
    inv: f64,
    dims: [usize; 3],
    /// Per grid cell, its index in `near`, or [`FAR`].
    slot: Vec<u32>,
    /// The cells within [`BAND`] + ½ edges of a sample, each built on its first query.
    near: Vec<OnceLock<NearCell>>,
    /// Queries of each near cell answered by the k-d tree before its list is built.
    misses: Misses,
    /// Half the cell diagonal.
    rho: f64,
    /// A lower bound on the distance from any point of a [`FAR`] cell, or outside the
    /// grid, to the samples.
    outside: f64,
    /// Per grid cell, the city-block distance in cells to the nearest cell holding a
    /// sample (saturated at 255): a lower bound for [`FAR`] cells beyond `outside`.
    steps: Vec<u8>,
    /// The samples' bounding box: a lower bound for points outside the grid.
    bounds: [[f64; 3]; 2],
}

/// Per near cell, the queries answered by the k-d tree so far.
#[derive(Debug)]
struct Misses(Vec<AtomicU8>);

impl Clone for Misses {
    fn clone(&self) -> Self {
        Self(
            self.0
                .iter()
                .map(|m| AtomicU8::new(m.load(Ordering::Relaxed)))
                .collect(),
        )
    }
}

/// A near cell once built.
#[derive(Debug, Clone)]
enum NearCell {
    /// The samples that can be nearest to a point of the cell, with their distances to its
    /// centre, nearest first.
    Listed(Box<[(u32, f32)]>),
    /// Farther than [`BAND`] edges from the samples: no sample within this distance of
    /// any point of the cell.
    Clear(f32),
}

/// Where a query point falls.
enum Cell<'a> {
    /// A listed cell: its list and centre.
    Listed(&'a [(u32, f32)], Point3<f64>),
    /// No sample within this distance.
    Clear(f64),
    /// A near cell queried fewer than [`BUILD_AFTER`] times so far: ask the k-d tree.
    Unbuilt,
}

/// A k-d tree over surface samples with near-surface cell lists for fast exact nearest
/// queries.
#[derive(Debug, Clone)]
pub struct SurfaceIndex {
    points: Vec<Point3<f64>>,
    tree: KdTree,
    lists: Option<CellLists>,
}

impl SurfaceIndex {
    /// Indexes `points` (finite, as a [`super::PointCloud`] guarantees).
    pub fn new(points: &[Point3<f64>]) -> Self {
        let tree = KdTree::new(points);
        let lists = CellLists::new(points, &tree);
        Self {
            points: points.to_vec(),
            tree,
            lists,
        }
    }

    /// The k-d tree over the samples.
    pub fn tree(&self) -> &KdTree {
        &self.tree
    }

    /// The nearest sample within squared distance `max_d2`: `(index, squared distance)`
    /// (as [`KdTree::nearest_within`]).
    #[inline]
    pub fn nearest_within(&self, q: &Point3<f64>, max_d2: f64) -> Option<(usize, f64)> {
        let Some(l) = self.lists.as_ref() else {
            return self.tree.nearest_within(q, max_d2);
        };
        match l.cell_of(q, &self.tree) {
            Cell::Listed(list, centre) => {
                let dq = (q - centre).norm() as f32;
                let mut best = (u32::MAX, f64::INFINITY);
                let mut best_d = f32::INFINITY;
                for &(i, e) in list {
                    // Sample i is at least e − dq from q (the slack covers f32 rounding).
                    if e - dq > best_d * 1.0001 + 1e-9 {
                        break;
                    }
                    let d2 = (self.points[i as usize] - q).norm_squared();
                    if d2 < best.1 {
                        best = (i, d2);
                        best_d = d2.sqrt() as f32;
                    }
                }
                (best.1 <= max_d2).then_some((best.0 as usize, best.1))
            }
            Cell::Clear(d) if d * d > max_d2 => None,
            Cell::Clear(_) | Cell::Unbuilt => self.tree.nearest_within(q, max_d2),
        }
    }
}

impl CellLists {
    fn new(points: &[Point3<f64>], tree: &KdTree) -> Option<Self> {
        if points.len() < 2 {
            return None;
        }
        // Cell edge: twice the median nearest-neighbour distance of a regular subsample
        // (about the mean sample spacing for random samples).
        let stride = (points.len() / SPACING_PROBES).max(1);
        let mut buf = Vec::new();
        let mut nn: Vec<f64> = points
            .iter()
            .step_by(stride)
            .filter_map(|p| {
                tree.knn(p, 2, &mut buf);
                buf.get(1).map(|e| e.1.sqrt())
            })
            .filter(|&d| d > 0.0)
            .collect();
        if nn.is_empty() {
            return None;
        }
        nn.sort_by(f64::total_cmp);
        let cell = 2.0 * nn[nn.len() / 2];
        let reach = (BAND.ceil() as usize + 1) as f64 * cell;
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for p in points {
            for a in 0..3 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
        let origin = lo.map(|v| v - reach);
        let inv = 1.0 / cell;
        let dims = [0, 1, 2].map(|a| ((hi[a] + reach - origin[a]) * inv).ceil() as usize + 1);
        let total = dims.iter().try_fold(1usize, |acc, &d| acc.checked_mul(d))?;
        if total > MAX_CELLS {
            return None;
        }
        // Cells within BAND edges of a sample (a superset of the cells listed): a cell whose
        // centre lies within BAND edges of a sample is at most BAND + 1/2 cells from the
        // sample's cell along each axis.
        let r = (BAND + 0.5).ceil() as i64;
        let mut slot = vec![FAR; total];
        for p in points {
            let c = [0, 1, 2].map(|a| ((p[a] - origin[a]) * inv) as i64);
            let [x0, y0, z0] = [0, 1, 2].map(|a| (c[a] - r).max(0) as usize);
            let [x1, y1, z1] = [0, 1, 2].map(|a| ((c[a] + r) as usize).min(dims[a] - 1));
            for z in z0..=z1 {
                for y in y0..=y1 {
                    let row = (z * dims[1] + y) * dims[0];
                    slot[row + x0..=row + x1].fill(0);
                }
            }
        }
        let steps = city_block_steps(points, origin, inv, dims);
        let mut count = 0u32;
        for s in slot.iter_mut().filter(|s| **s == 0) {
            *s = count;
            count += 1;
        }
        Some(Self {
            origin,
            cell,
            inv,
            dims,
            slot,
            near: (0..count).map(|_| OnceLock::new()).collect(),
            misses: Misses((0..count).map(|_| AtomicU8::new(0)).collect()),
            rho: 0.5 * 3f64.sqrt() * cell,
            // A sample outside the cube of ±r cells around a cell is at least r edges from it.
            outside: r as f64 * cell,
            steps,
            bounds: [lo, hi],
        })
    }

    /// Builds near cell `centre`: its list when its nearest sample lies within [`BAND`]
    /// edges, else the distance within which no sample lies.
    fn build(&self, centre: &Point3<f64>, tree: &KdTree) -> NearCell {
        let d = tree.nearest(centre).map_or(f64::INFINITY, |e| e.1.sqrt());
        if d > BAND * self.cell {
            // f32 rounding must not raise the bound above the truth.
            return NearCell::Clear(((d - self.rho).max(0.0) * (1.0 - 1e-6)) as f32);
        }
        let mut buf = Vec::new();
        tree.radius(centre, d + 2.0 * self.rho, &mut buf);
        let mut list: Vec<(u32, f32)> = buf
            .iter()
            .map(|&(i, e2)| (i as u32, e2.sqrt() as f32))
            .collect();
        list.sort_unstable_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        NearCell::Listed(list.into_boxed_slice())
    }

    /// The distance from `q` to the samples' bounding box (no sample is nearer).
    fn box_distance(&self, q: &Point3<f64>) -> f64 {
        box_dist2(&self.bounds, &[q.x, q.y, q.z]).sqrt() * (1.0 - 1e-9)
    }

    /// The cell holding `q`: listed, or the distance within which no sample lies.
    #[inline]
    fn cell_of(&self, q: &Point3<f64>, tree: &KdTree) -> Cell<'_> {
        let f = [0, 1, 2].map(|a| (q[a] - self.origin[a]) * self.inv);
        let (x, y, z) = (f[0] as usize, f[1] as usize, f[2] as usize);
        let inside = f.iter().all(|&v| v >= 0.0);
        if !inside || x >= self.dims[0] || y >= self.dims[1] || z >= self.dims[2] {
            return Cell::Clear(self.outside.max(self.box_distance(q)));
        }
        let cell = (z * self.dims[1] + y) * self.dims[0] + x;
        let slot = self.slot[cell];
        if slot == FAR {
            // Cells k city-block steps apart hold points at least (k − 3) / √3 edges apart.
            let k = f64::from(self.steps[cell]);
            let bound = (k - 3.0).max(0.0) / 3f64.sqrt() * self.cell * (1.0 - 1e-9);
            return Cell::Clear(self.outside.max(bound));
        }
        let centre = Point3::new(
            self.origin[0] + (x as f64 + 0.5) * self.cell,
            self.origin[1] + (y as f64 + 0.5) * self.cell,
            self.origin[2] + (z as f64 + 0.5) * self.cell,
        );
        let slot = slot as usize;
        // A cell's list costs about as much as a dozen tree queries: cells that queries
        // only graze (wrong hypotheses, outliers) never get one. The answers are the same
        // either way, so racing counts cannot change them.
        if self.near[slot].get().is_none()
            && self.misses.0[slot].fetch_add(1, Ordering::Relaxed) < BUILD_AFTER
        {
            return Cell::Unbuilt;
        }
        match self.near[slot].get_or_init(|| self.build(&centre, tree)) {
            NearCell::Listed(list) => Cell::Listed(list, centre),
            NearCell::Clear(d) => Cell::Clear(*d as f64),
        }
    }
}

/// Per cell of the grid (`origin`, `inv` = 1 / edge, `dims`), the city-block distance in
/// cells to the nearest cell holding one of `points`, saturated at 255: two raster sweeps
/// (forward, then backward), exact for the city-block metric.
fn city_block_steps(
    points: &[Point3<f64>],
    origin: [f64; 3],
    inv: f64,
    dims: [usize; 3],
) -> Vec<u8> {
    let [nx, ny, nz] = dims;
    let mut d = vec![u8::MAX; nx * ny * nz];
    for p in points {
        let c = [0, 1, 2].map(|a| (((p[a] - origin[a]) * inv) as usize).min(dims[a] - 1));
        d[(c[2] * ny + c[1]) * nx + c[0]] = 0;
    }
    let (sy, sz) = (nx, nx * ny);
    let step = |v: u8| v.saturating_add(1);
    for z in 0..nz {
        for y in 0..ny {
            let row = z * sz + y * sy;
            for x in 0..nx {
                let i = row + x;
                let mut v = d[i];
                if x > 0 {
                    v = v.min(step(d[i - 1]));
                }
                if y > 0 {
                    v = v.min(step(d[i - sy]));
                }
                if z > 0 {
                    v = v.min(step(d[i - sz]));
                }
                d[i] = v;
            }
        }
    }
    for z in (0..nz).rev() {
        for y in (0..ny).rev() {
            let row = z * sz + y * sy;
            for x in (0..nx).rev() {
                let i = row + x;
                let mut v = d[i];
                if x + 1 < nx {
                    v = v.min(step(d[i + 1]));
                }
                if y + 1 < ny {
                    v = v.min(step(d[i + sy]));
                }
                if z + 1 < nz {
                    v = v.min(step(d[i + sz]));
                }
                d[i] = v;
            }
        }
    }
    d
}
