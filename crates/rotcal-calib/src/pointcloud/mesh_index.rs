//! The mesh behind an ICP target's samples, for correspondences on the CAD surface itself.
//!
//! For each sample it gives the triangles within [`MeshIndex::near_radius`] (three sample
//! spacings) of it, and for each triangle those sharing a vertex position with it. The
//! per-sample lists are built on the first query of the sample, from a uniform grid of the
//! triangles' bounding boxes: a registration touches a few per cent of the samples, so
//! training does not pay for the rest. A list is a function of its sample alone (the
//! triangles within the radius, ascending), so answers do not depend on the order or the
//! thread of the queries.

use std::sync::OnceLock;

use nalgebra::{Point3, Vector3};
use rotcal_core::math::floor_i64;

use super::mesh::{closest_point_on_triangle, TriangleMesh};

/// Largest triangle grid (cells); a finer one is coarsened until it fits.
const MAX_GRID_CELLS: usize = 1 << 22;

/// Grid entries allowed per triangle on average (plus a fixed allowance) before the grid is
/// coarsened: large triangles of a fine grid would otherwise be filed in many cells.
const ENTRIES_PER_TRIANGLE: usize = 16;

/// A mesh with the triangle of every sample, its vertex adjacency and lazily built lists
/// of the triangles near each sample.
#[derive(Debug, Clone)]
pub(super) struct MeshIndex {
    /// The mesh.
    pub(super) mesh: TriangleMesh,
    /// The triangle each sample lies on.
    pub(super) triangle: Vec<u32>,
    /// Radius of the per-sample lists, m.
    pub(super) near_radius: f64,
    adjacency: VertexAdjacency,
    /// Centroid and bounding radius of each triangle.
    balls: Vec<(Point3<f64>, f64)>,
    grid: TriangleGrid,
    near: Vec<OnceLock<Box<[u32]>>>,
}

impl MeshIndex {
    /// Indexes `mesh` for `samples` on it (`triangle[i]` holds sample `i`).
    pub(super) fn new(mesh: TriangleMesh, triangle: Vec<u32>, samples: &[Point3<f64>]) -> Self {
        let near_radius = 3.0 * (mesh.area() / samples.len().max(1) as f64).sqrt();
        let balls = (0..mesh.triangles().len())
            .map(|t| {
                let [a, b, c] = mesh.corners(t);
                let centre = Point3::from((a.coords + b.coords + c.coords) / 3.0);
                let reach = [a, b, c]
                    .iter()
                    .map(|v| (v - centre).norm())
                    .fold(0.0, f64::max);
                (centre, reach)
            })
            .collect();
        Self {
            adjacency: VertexAdjacency::new(&mesh),
            grid: TriangleGrid::new(&mesh, near_radius),
            near: (0..samples.len()).map(|_| OnceLock::new()).collect(),
            balls,
            mesh,
            triangle,
            near_radius,
        }
    }

    /// The closest point on the triangles within the radius of sample `i` (at `sample`), its
    /// squared distance to `p` and the triangle.
    pub(super) fn closest_near(
        &self,
        i: usize,
        sample: &Point3<f64>,
        p: &Point3<f64>,
    ) -> Option<(f64, Point3<f64>, u32)> {
        let list = self.near[i].get_or_init(|| self.near_list(sample));
        let mut best: Option<(f64, Point3<f64>, u32)> = None;
        for &t in list.iter() {
            let c = self.mesh.closest_point_on_triangle(t as usize, p);
            let d = (p - c).norm_squared();
            if best.is_none_or(|b| d < b.0) {
                best = Some((d, c, t));
            }
        }
        best
    }

    /// The triangles sharing a vertex position with triangle `t` (itself included; a
    /// triangle may come more than once).
    pub(super) fn neighbours(&self, t: u32) -> impl Iterator<Item = u32> + '_ {
        self.adjacency.around(t)
    }

    /// The triangles within the radius of `s`, ascending: those whose bounding box meets the
    /// cube of the radius around `s` are tested exactly.
    fn near_list(&self, s: &Point3<f64>) -> Box<[u32]> {
        let r = self.near_radius;
        let r2 = r * r;
        let mut list = self
            .grid
            .meeting(&(s - Vector3::repeat(r)), &(s + Vector3::repeat(r)));
        list.retain(|&t| {
            let (centre, reach) = self.balls[t as usize];
            let d2 = (s - centre).norm_squared();
            let bound = reach + r;
            // Within the radius of the centroid is within it of the triangle.
            d2 <= r2
                || (d2 <= bound * bound && {
                    let [a, b, c] = self.mesh.corners(t as usize);
                    (s - closest_point_on_triangle(s, &a, &b, &c)).norm_squared() <= r2
                })
        });
        list.into_boxed_slice()
    }
}

/// Triangles filed by the cells of a uniform grid that their bounding boxes meet.
#[derive(Debug, Clone)]
struct TriangleGrid {
    origin: [f64; 3],
    cell: f64,
    dims: [usize; 3],
    /// Triangles of cell `k`: `triangles[start[k]..start[k + 1]]`, ascending.
    start: Vec<u32>,
    triangles: Vec<u32>,
}

impl TriangleGrid {
    /// Files the triangles of `mesh` in cells of at least `cell` m (coarser when the grid
    /// or its entries would be too many).
    fn new(mesh: &TriangleMesh, cell: f64) -> Self {
        let boxes: Vec<([f64; 3], [f64; 3])> = (0..mesh.triangles().len())
            .map(|t| {
                let [a, b, c] = mesh.corners(t);
                let lo = [0, 1, 2].map(|k| a[k].min(b[k]).min(c[k]));
                let hi = [0, 1, 2].map(|k| a[k].max(b[k]).max(c[k]));
                (lo, hi)
            })
            .collect();
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for (l, h) in &boxes {
            for k in 0..3 {
                lo[k] = lo[k].min(l[k]);
                hi[k] = hi[k].max(h[k]);
            }
        }
        let budget = ENTRIES_PER_TRIANGLE * boxes.len() + MAX_GRID_CELLS / 4;
        let mut grid = Self {
            origin: lo,
            cell: cell.max(f64::MIN_POSITIVE),
            dims: [1; 3],
            start: Vec::new(),
            triangles: Vec::new(),
        };
        loop {
            grid.dims = [0, 1, 2].map(|k| ((hi[k] - lo[k]) / grid.cell) as usize + 1);
            let cells = grid.dims.iter().try_fold(1usize, |a, &d| a.checked_mul(d));
            let entries = cells.filter(|&c| c <= MAX_GRID_CELLS).map(|_| {
                boxes
                    .iter()
                    .map(|(l, h)| {
                        grid.span(l, h)
                            .iter()
                            .map(|r| r.1 - r.0 + 1)
                            .product::<usize>()
                    })
                    .sum::<usize>()
            });
            if entries.is_some_and(|e| e <= budget) {
                break;
            }
            grid.cell *= 2.0;
        }
        let cells = grid.dims.iter().product::<usize>();
        // Counting sort by cell, triangles in ascending order within each cell.
        let mut start = vec![0u32; cells + 1];
        for (l, h) in &boxes {
            grid.for_each_cell(l, h, |k| start[k + 1] += 1);
        }
        for k in 0..cells {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut triangles = vec![0u32; start[cells] as usize];
        for (t, (l, h)) in boxes.iter().enumerate() {
            grid.for_each_cell(l, h, |k| {
                triangles[fill[k] as usize] = t as u32;
                fill[k] += 1;
            });
        }
        grid.start = start;
        grid.triangles = triangles;
        grid
    }

    /// The cell range `(first, last)` along each axis that the box `lo..hi` meets, clamped to
    /// the grid.
    fn span(&self, lo: &[f64; 3], hi: &[f64; 3]) -> [(usize, usize); 3] {
        [0, 1, 2].map(|k| {
            let at = |v: f64| {
                floor_i64((v - self.origin[k]) / self.cell).clamp(0, self.dims[k] as i64 - 1)
                    as usize
            };
            (at(lo[k]), at(hi[k]))
        })
    }

    fn for_each_cell(&self, lo: &[f64; 3], hi: &[f64; 3], mut f: impl FnMut(usize)) {
        let [x, y, z] = self.span(lo, hi);
        for zi in z.0..=z.1 {
            for yi in y.0..=y.1 {
                for xi in x.0..=x.1 {
                    f((zi * self.dims[1] + yi) * self.dims[0] + xi);
                }
            }
        }
    }

    /// The triangles filed in the cells that the box `lo..hi` meets, ascending, each once.
    fn meeting(&self, lo: &Point3<f64>, hi: &Point3<f64>) -> Vec<u32> {
        let mut out = Vec::new();
        self.for_each_cell(&[lo.x, lo.y, lo.z], &[hi.x, hi.y, hi.z], |k| {
            out.extend_from_slice(
                &self.triangles[self.start[k] as usize..self.start[k + 1] as usize],
            );
        });
        out.sort_unstable();
        out.dedup();
        out
    }
}

/// The triangles around each vertex position (vertices are matched to 1e-9 m: STL files
/// repeat them per facet).
#[derive(Debug, Clone)]
struct VertexAdjacency {
    /// Position group of each triangle corner (triangle `t`: `3t..3t + 3`).
    corner_group: Vec<u32>,
    /// Triangles of group `g`: `triangles[start[g]..start[g + 1]]`.
    start: Vec<u32>,
    triangles: Vec<u32>,
}

impl VertexAdjacency {
    fn new(mesh: &TriangleMesh) -> Self {
        let key = |p: &Point3<f64>| [p.x, p.y, p.z].map(|c| (c * 1e9).round() as i64);
        let mut corners: Vec<([i64; 3], u32)> = mesh
            .triangles()
            .iter()
            .enumerate()
            .flat_map(|(t, tri)| tri.map(|v| (key(&mesh.vertices()[v as usize]), t as u32)))
            .collect();
        corners.sort_unstable();
        let mut start = Vec::new();
        let mut corner_group = vec![0u32; corners.len()];
        let mut filled = vec![0usize; mesh.triangles().len()];
        for (k, &(p, t)) in corners.iter().enumerate() {
            if k == 0 || corners[k - 1].0 != p {
                start.push(k as u32);
            }
            let t = t as usize;
            corner_group[3 * t + filled[t]] = (start.len() - 1) as u32;
            filled[t] += 1;
        }
        start.push(corners.len() as u32);
        Self {
            corner_group,
            start,
            triangles: corners.into_iter().map(|(_, t)| t).collect(),
        }
    }

    fn around(&self, t: u32) -> impl Iterator<Item = u32> + '_ {
        let t = t as usize;
        self.corner_group[3 * t..3 * t + 3].iter().flat_map(|&g| {
            self.triangles[self.start[g as usize] as usize..self.start[g as usize + 1] as usize]
                .iter()
                .copied()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Isometry3;

    /// The triangles within the radius of `s`, by testing every triangle.
    fn brute_force(index: &MeshIndex, s: &Point3<f64>) -> Vec<u32> {
        let r2 = index.near_radius * index.near_radius;
        (0..index.mesh.triangles().len() as u32)
            .filter(|&t| {
                (s - index.mesh.closest_point_on_triangle(t as usize, s)).norm_squared() <= r2
            })
            .collect()
    }

    /// Parts of coarse (a 12-triangle box), mixed (a bored box) and fine (a 64-segment
    /// cylinder) triangulation, also a union of two parts a bore's width apart.
    fn parts() -> Vec<TriangleMesh> {
        let mut pair = TriangleMesh::cylinder(0.02, 0.1, 64).unwrap();
        pair.merge(
            &TriangleMesh::cuboid(Vector3::new(0.05, 0.05, 0.05))
                .unwrap()
                .transformed(&Isometry3::translation(0.0, 0.0, 0.0801)),
        );
        vec![
            TriangleMesh::cuboid(Vector3::new(0.1, 0.06, 0.03)).unwrap(),
            TriangleMesh::box_with_bore(
                Vector3::new(0.1, 0.08, 0.05),
                [0.01, 0.0],
                0.015,
                0.03,
                48,
            )
            .unwrap(),
            TriangleMesh::cylinder(0.03, 0.12, 64).unwrap(),
            pair,
        ]
    }

    #[test]
    fn near_lists_are_the_triangles_within_the_radius() {
        for mesh in parts() {
            let s = mesh.sample(3000, 7).unwrap();
            let index = MeshIndex::new(mesh, s.triangle, s.cloud.points());
            for (i, p) in s.cloud.points().iter().enumerate().step_by(7) {
                assert_eq!(*index.near_list(p), *brute_force(&index, p), "sample {i}");
            }
        }
    }

    /// A cell far too fine for the part is coarsened (the grid would not fit), and the
    /// triangles meeting a box are still all found.
    #[test]
    fn a_too_fine_grid_is_coarsened_and_stays_complete() {
        let mesh = TriangleMesh::box_with_bore(
            Vector3::new(0.1, 0.08, 0.05),
            [0.01, 0.0],
            0.015,
            0.03,
            48,
        )
        .unwrap();
        let grid = TriangleGrid::new(&mesh, 1e-9);
        assert!(grid.dims.iter().product::<usize>() <= MAX_GRID_CELLS);
        assert!(grid.cell > 1e-9);
        let (lo, hi) = (
            Point3::new(-0.01, -0.01, -0.01),
            Point3::new(0.02, 0.01, 0.03),
        );
        let found = grid.meeting(&lo, &hi);
        for t in 0..mesh.triangles().len() {
            let [a, b, c] = mesh.corners(t);
            let meets = (0..3)
                .all(|k| a[k].min(b[k]).min(c[k]) <= hi[k] && a[k].max(b[k]).max(c[k]) >= lo[k]);
            if meets {
                assert!(found.binary_search(&(t as u32)).is_ok(), "triangle {t}");
            }
        }
    }
}
