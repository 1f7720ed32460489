//! The k nearest neighbours of every point of a cloud, computed once and shared by the
//! filters and the normal estimation of the pipeline (which would otherwise each build a
//! k-d tree and query it for every point).

use super::cloud::PointCloud;
use super::kdtree::KdTree;
use crate::error::{CalibError, Result};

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
