//! The k nearest neighbours of every point of a cloud, computed once and shared by the
//! filters and the normal estimation of the pipeline (which would otherwise each build a
//! k-d tree and query it for every point).

use nalgebra::Point3;

use super::cloud::PointCloud;
use super::filters::{voxel_key, voxel_of};
use super::kdtree::KdTree;
use crate::error::{CalibError, Result};

/// Rings of cells [`nearest_other_distances`] searches before it falls back to a k-d tree.
const MAX_RINGS: i64 = 6;

/// For every point, its nearest other points (index, squared distance), nearest first.
#[derive(Debug, Clone, PartialEq)]
pub struct Neighbourhoods {
    /// Neighbours of point `i`: `entries[start[i]..start[i + 1]]`.
    entries: Vec<(u32, f64)>,
    start: Vec<u32>,
}

impl Neighbourhoods {
    /// The `k` nearest other points of every point of `cloud` (an error unless
    /// `1 <= k < cloud.len()`).
    pub fn knn(cloud: &PointCloud, k: usize) -> Result<Self> {
        check_k("k nearest neighbours", cloud, k)?;
        let tree = KdTree::new(cloud.points());
        let mut nb = Vec::with_capacity(k + 1);
        let mut entries = Vec::with_capacity(cloud.len() * k);
        let mut start = Vec::with_capacity(cloud.len() + 1);
        start.push(0);
        for (i, p) in cloud.points().iter().enumerate() {
            tree.knn(p, k + 1, &mut nb);
            // The point itself is among the k + 1 nearest (first, unless it has twins).
            let own = nb.iter().position(|e| e.0 == i).unwrap_or(k);
            entries.extend(
                nb.iter()
                    .enumerate()
                    .filter(|&(m, _)| m != own)
                    .take(k)
                    .map(|(_, &(j, d2))| (j as u32, d2)),
            );
            start.push(entries.len() as u32);
        }
        Ok(Self { entries, start })
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.start.len() - 1
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The first (nearest) at most `k` neighbours of point `i`.
    pub fn of(&self, i: usize, k: usize) -> &[(u32, f64)] {
        let (s, e) = (self.start[i] as usize, self.start[i + 1] as usize);
        &self.entries[s..e.min(s.saturating_add(k))]
    }

    /// The neighbourhoods of the sub-cloud `keep` (indices into this one, increasing, as
    /// [`PointCloud::select`] takes them): neighbours that were not kept are dropped and
    /// the others renumbered.
    pub fn select(&self, keep: &[usize]) -> Self {
        let mut new_index = vec![u32::MAX; self.len()];
        for (n, &i) in keep.iter().enumerate() {
            new_index[i] = n as u32;
        }
        let mut entries = Vec::with_capacity(self.entries.len());
        let mut start = Vec::with_capacity(keep.len() + 1);
        start.push(0);
        for &i in keep {
            entries.extend(
                self.of(i, usize::MAX)
                    .iter()
                    .filter(|e| new_index[e.0 as usize] != u32::MAX)
                    .map(|&(j, d2)| (new_index[j as usize], d2)),
            );
            start.push(entries.len() as u32);
        }
        Self { entries, start }
    }

    /// An error unless these are the neighbourhoods of a cloud of `n` points.
    pub(crate) fn check_len(&self, what: &'static str, n: usize) -> Result<()> {
        if self.len() != n {
            return Err(CalibError::WrongLength {
                what,
                expected: n,
                got: self.len(),
            });
        }
        Ok(())
    }
}

/// An error unless `1 <= k < cloud.len()` (a point needs `k` other points).
pub(crate) fn check_k(what: &'static str, cloud: &PointCloud, k: usize) -> Result<()> {
    if k == 0 {
        return Err(CalibError::InvalidArgument(format!(
            "{what}: k must be at least 1"
        )));
    }
    if k >= cloud.len() {
        return Err(CalibError::TooFew {
            what,
            unit: "points (k + 1)",
            needed: k + 1,
            got: cloud.len(),
        });
    }
    Ok(())
}

/// For each of `queries` (indices into `points`, in range), the squared distance to its nearest other
/// point (0 for a twin), `None` when there is no other point: exactly the second entry of a
/// k-d tree's two nearest, for a few queries on a large cloud without building the tree.
///
/// The points are sorted into cubic cells of edge `cell` (a size near the point spacing,
/// such as a voxel filter's). A query scans the cells around its own in rings of growing
/// Chebyshev radius `r` and stops once its best distance is at most `r · cell` (a point
/// beyond ring `r` is farther than that along one axis); a query still open after
/// [`MAX_RINGS`] rings asks a k-d tree, built then, once.
pub(crate) fn nearest_other_distances(
    points: &[Point3<f64>],
    queries: &[usize],
    cell: f64,
) -> Vec<Option<f64>> {
    let inv = 1.0 / cell;
    // Distant cells may share a key, which only adds candidates.
    let mut sorted: Vec<(u64, u32)> = if cell.is_finite() && cell > 0.0 {
        points
            .iter()
            .enumerate()
            .map(|(i, p)| (voxel_key(voxel_of(p, inv)), i as u32))
            .collect()
    } else {
        Vec::new()
    };
    sorted.sort_unstable();
    let mut tree: Option<KdTree> = None;
    let mut out = Vec::new();
    queries
        .iter()
        .map(|&i| {
            let q = &points[i];
            let mut best = f64::INFINITY;
            if !sorted.is_empty() {
                let c = voxel_of(q, inv);
                for r in 0..=MAX_RINGS {
                    for dx in -r..=r {
                        for dy in -r..=r {
                            // The cells on the ring only.
                            let side = dx.abs() == r || dy.abs() == r;
                            for dz in (-r..=r).filter(|dz| side || dz.abs() == r) {
                                let key = voxel_key([c[0] + dx, c[1] + dy, c[2] + dz]);
                                let from = sorted.partition_point(|e| e.0 < key);
                                for &(k, j) in &sorted[from..] {
                                    if k != key {
                                        break;
                                    }
                                    if j as usize != i {
                                        let p = &points[j as usize];
                                        let (x, y, z) = (p.x - q.x, p.y - q.y, p.z - q.z);
                                        best = best.min(x * x + y * y + z * z);
                                    }
                                }
                            }
                        }
                    }
                    let reach = r as f64 * cell * (1.0 - 1e-9);
                    if best <= reach * reach {
                        return Some(best);
                    }
                }
            }
            let tree = tree.get_or_insert_with(|| KdTree::new(points));
            tree.knn(q, 2, &mut out);
            out.get(1).map(|e| e.1)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn nearest_other_distances_are_the_k_d_trees() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        // A surface-like cloud with twins, plus a few far outliers (the rings give up on them).
        let mut pts: Vec<Point3<f64>> = (0..4000)
            .map(|_| {
                Point3::new(
                    rng.random_range(-0.1..0.1),
                    rng.random_range(-0.1..0.1),
                    0.0,
                )
            })
            .collect();
        pts.extend_from_within(..20);
        pts.extend((0..5).map(|k| Point3::new(3.0 + k as f64, -2.0, 1.0)));
        let tree = KdTree::new(&pts);
        let queries: Vec<usize> = (0..pts.len())
            .step_by(7)
            .chain(pts.len() - 5..pts.len())
            .collect();
        let mut out = Vec::new();
        let want: Vec<Option<f64>> = queries
            .iter()
            .map(|&i| {
                tree.knn(&pts[i], 2, &mut out);
                out.get(1).map(|e| e.1)
            })
            .collect();
        for cell in [1e-4, 3e-3, 0.05, 10.0, 0.0, f64::NAN] {
            assert_eq!(
                nearest_other_distances(&pts, &queries, cell),
                want,
                "cell {cell}"
            );
        }
        assert_eq!(nearest_other_distances(&pts[..1], &[0], 1e-3), vec![None]);
    }
}
