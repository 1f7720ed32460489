//! A small static k-d tree over 3-D points: nearest neighbour, k nearest and radius search.
//!
//! Written here rather than taken from a crate (`kiddo`) to keep the dependency set small:
//! the pipeline only needs exact queries on a few thousand points, built once per cloud.
//! The tree is balanced (median splits along the widest axis of each node's bounding box)
//! with leaves of up to [`LEAF_SIZE`] points stored contiguously.

use nalgebra::Point3;

/// Maximum number of points in a leaf.
pub const LEAF_SIZE: usize = 8;

#[derive(Debug, Clone)]
struct Node {
    /// Range of `order` covered by this node.
    start: u32,
    end: u32,
    /// Split axis (0, 1, 2) or 3 for a leaf.
    axis: u8,
    /// Split coordinate.
    split: f64,
    /// Child node indices (leaf: unused).
    left: u32,
    right: u32,
}

/// A k-d tree holding a copy of the points it was built from.
#[derive(Debug, Clone)]
pub struct KdTree {
    /// Points in tree order.
    pts: Vec<[f64; 3]>,
    /// Original index of each point in tree order.
    order: Vec<u32>,
    nodes: Vec<Node>,
}

impl KdTree {
    /// Builds the tree. The points must be finite (the [`crate::pointcloud::PointCloud`]
    /// constructor guarantees it).
    pub fn new(points: &[Point3<f64>]) -> Self {
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * points.len() / LEAF_SIZE + 1);
        if !points.is_empty() {
            build(points, &mut order, 0, points.len(), &mut nodes);
        }
        let pts = order
            .iter()
            .map(|&i| {
                let p = points[i as usize];
                [p.x, p.y, p.z]
            })
            .collect();
        Self { pts, order, nodes }
    }

    /// Number of points in the tree.
    pub fn len(&self) -> usize {
        self.pts.len()
    }

    /// Whether the tree is empty.
    pub fn is_empty(&self) -> bool {
        self.pts.is_empty()
    }

    /// The nearest point: `(index, squared distance)`, `None` for an empty tree.
    pub fn nearest(&self, q: &Point3<f64>) -> Option<(usize, f64)> {
        if self.nodes.is_empty() {
            return None;
        }
        let q = [q.x, q.y, q.z];
        let mut best = (u32::MAX, f64::INFINITY);
        self.nearest_rec(0, &q, &mut best);
        Some((self.order[best.0 as usize] as usize, best.1))
    }

    fn nearest_rec(&self, n: usize, q: &[f64; 3], best: &mut (u32, f64)) {
        let node = &self.nodes[n];
        if node.axis == 3 {
            for i in node.start..node.end {
                let d = dist2(&self.pts[i as usize], q);
                if d < best.1 {
                    *best = (i, d);
                }
            }
            return;
        }
        let diff = q[node.axis as usize] - node.split;
        let (near, far) = if diff < 0.0 {
            (node.left, node.right)
        } else {
            (node.right, node.left)
        };
        self.nearest_rec(near as usize, q, best);
        if diff * diff < best.1 {
            self.nearest_rec(far as usize, q, best);
        }
    }

    /// The `k` nearest points into `out` as `(index, squared distance)`, nearest first
    /// (fewer when the tree holds fewer than `k` points).
    pub fn knn(&self, q: &Point3<f64>, k: usize, out: &mut Vec<(usize, f64)>) {
        out.clear();
        if self.nodes.is_empty() || k == 0 {
            return;
        }
        let q = [q.x, q.y, q.z];
        let mut heap: Vec<(u32, f64)> = Vec::with_capacity(k + 1);
        self.knn_rec(0, &q, k, &mut heap);
        out.extend(
            heap.iter()
                .map(|&(i, d)| (self.order[i as usize] as usize, d)),
        );
    }

    fn knn_rec(&self, n: usize, q: &[f64; 3], k: usize, heap: &mut Vec<(u32, f64)>) {
        let node = &self.nodes[n];
        if node.axis == 3 {
            for i in node.start..node.end {
                let d = dist2(&self.pts[i as usize], q);
                if heap.len() < k || d < heap[heap.len() - 1].1 {
                    // Sorted insertion (k is small).
                    let pos = heap.partition_point(|e| e.1 <= d);
                    heap.insert(pos, (i, d));
                    heap.truncate(k);
                }
            }
            return;
        }
        let diff = q[node.axis as usize] - node.split;
        let (near, far) = if diff < 0.0 {
            (node.left, node.right)
        } else {
            (node.right, node.left)
        };
        self.knn_rec(near as usize, q, k, heap);
        if heap.len() < k || diff * diff < heap[heap.len() - 1].1 {
            self.knn_rec(far as usize, q, k, heap);
        }
    }

    /// All points within `radius` of `q` into `out` as `(index, squared distance)`, unordered.
    pub fn radius(&self, q: &Point3<f64>, radius: f64, out: &mut Vec<(usize, f64)>) {
        out.clear();
        if self.nodes.is_empty() || radius.is_nan() || radius < 0.0 {
            return;
        }
        let q = [q.x, q.y, q.z];
        self.radius_rec(0, &q, radius * radius, out);
    }

    fn radius_rec(&self, n: usize, q: &[f64; 3], r2: f64, out: &mut Vec<(usize, f64)>) {
        let node = &self.nodes[n];
        if node.axis == 3 {
            for i in node.start..node.end {
                let d = dist2(&self.pts[i as usize], q);
                if d <= r2 {
                    out.push((self.order[i as usize] as usize, d));
                }
            }
            return;
        }
        let diff = q[node.axis as usize] - node.split;
        let (near, far) = if diff < 0.0 {
            (node.left, node.right)
        } else {
            (node.right, node.left)
        };
        self.radius_rec(near as usize, q, r2, out);
        if diff * diff <= r2 {
            self.radius_rec(far as usize, q, r2, out);
        }
    }
}

fn dist2(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let (x, y, z) = (a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    x * x + y * y + z * z
}

/// Builds the node of `order[start..end]`, returns its index.
fn build(
    points: &[Point3<f64>],
    order: &mut [u32],
    start: usize,
    end: usize,
    nodes: &mut Vec<Node>,
) -> u32 {
    let id = nodes.len() as u32;
    nodes.push(Node {
        start: start as u32,
        end: end as u32,
        axis: 3,
        split: 0.0,
        left: 0,
        right: 0,
    });
    if end - start <= LEAF_SIZE {
        return id;
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &i in &order[start..end] {
        let p = points[i as usize];
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let axis = (0..3)
        .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
        .unwrap_or(0);
    if hi[axis] - lo[axis] <= 0.0 {
        // All points coincide: keep them in one leaf.
        return id;
    }
    let mid = (end - start) / 2;
    order[start..end].select_nth_unstable_by(mid, |&a, &b| {
        points[a as usize][axis].total_cmp(&points[b as usize][axis])
    });
    let split = points[order[start + mid] as usize][axis];
    let left = build(points, order, start, start + mid, nodes);
    let right = build(points, order, start + mid, end, nodes);
    let node = &mut nodes[id as usize];
    node.axis = axis as u8;
    node.split = split;
    node.left = left;
    node.right = right;
    id
}
