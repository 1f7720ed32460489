//! A small incremental k-d tree over `[f64; N]` points (Euclidean metric).
//!
//! Choice: an own tree rather than `kiddo`. The planners insert one node at a time and query
//! between insertions; kiddo's mutable float tree is bucketed and refuses (panics on) more than
//! a bucket of points that share a coordinate on a split axis, which happens here whenever
//! samples are clamped to a bound or a joint sits at a limit. This tree splits on the depth's axis
//! (`depth mod N`), stores one point per node, and has no such limit. Random insertion order (the
//! RRT case) keeps the expected depth logarithmic.

/// One stored point.
#[derive(Debug, Clone)]
struct Node<const N: usize> {
    point: [f64; N],
    item: usize,
    left: u32,
    right: u32,
}

const NONE: u32 = u32::MAX;

/// An incremental k-d tree mapping points to `usize` items (the planners' node indices).
#[derive(Debug, Clone, Default)]
pub struct KdTree<const N: usize> {
    nodes: Vec<Node<N>>,
}

/// Squared Euclidean distance between two points.
#[inline]
pub fn squared_distance<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    let mut s = 0.0;
    for i in 0..N {
        let d = a[i] - b[i];
        s += d * d;
    }
    s
}

impl<const N: usize> KdTree<N> {
    /// An empty tree.
    pub fn new() -> Self {
        Self { nodes: Vec::new() }
    }

    /// Number of stored points.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the tree is empty.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Insert `point` with payload `item`.
    pub fn insert(&mut self, point: [f64; N], item: usize) {
        let new = self.nodes.len() as u32;
        self.nodes.push(Node {
            point,
            item,
            left: NONE,
            right: NONE,
        });
        if new == 0 {
            return;
        }
        let mut cur = 0usize;
        let mut depth = 0usize;
        loop {
            let axis = depth % N;
            let go_left = point[axis] < self.nodes[cur].point[axis];
            let next = if go_left {
                self.nodes[cur].left
            } else {
                self.nodes[cur].right
            };
            if next == NONE {
                if go_left {
                    self.nodes[cur].left = new;
                } else {
                    self.nodes[cur].right = new;
                }
                return;
            }
            cur = next as usize;
            depth += 1;
        }
    }

    /// The nearest stored point: `(item, squared distance)`, or `None` when empty.
    pub fn nearest(&self, query: &[f64; N]) -> Option<(usize, f64)> {
        if self.nodes.is_empty() {
            return None;
        }
        let mut best = (usize::MAX, f64::INFINITY);
        self.nearest_rec(0, 0, query, &mut best);
        Some(best)
    }

    fn nearest_rec(&self, idx: u32, depth: usize, q: &[f64; N], best: &mut (usize, f64)) {
        let node = &self.nodes[idx as usize];
        let d2 = squared_distance(&node.point, q);
        if d2 < best.1 {
            *best = (node.item, d2);
        }
        let axis = depth % N;
        let diff = q[axis] - node.point[axis];
        let (near, far) = if diff < 0.0 {
            (node.left, node.right)
        } else {
            (node.right, node.left)
        };
        if near != NONE {
            self.nearest_rec(near, depth + 1, q, best);
        }
        if far != NONE && diff * diff < best.1 {
            self.nearest_rec(far, depth + 1, q, best);
        }
    }

    /// The `k` nearest points as `(item, squared distance)`, closest first.
    pub fn k_nearest(&self, query: &[f64; N], k: usize, out: &mut Vec<(usize, f64)>) {
        out.clear();
        if self.nodes.is_empty() || k == 0 {
            return;
        }
        self.knn_rec(0, 0, query, k, out);
    }

    fn knn_rec(&self, idx: u32, depth: usize, q: &[f64; N], k: usize, out: &mut Vec<(usize, f64)>) {
        let node = &self.nodes[idx as usize];
        let d2 = squared_distance(&node.point, q);
        if out.len() < k || d2 < out[out.len() - 1].1 {
            let pos = out.partition_point(|e| e.1 <= d2);
            out.insert(pos, (node.item, d2));
            out.truncate(k);
        }
        let axis = depth % N;
        let diff = q[axis] - node.point[axis];
        let (near, far) = if diff < 0.0 {
            (node.left, node.right)
        } else {
            (node.right, node.left)
        };
        if near != NONE {
            self.knn_rec(near, depth + 1, q, k, out);
        }
        if far != NONE && (out.len() < k || diff * diff < out[out.len() - 1].1) {
            self.knn_rec(far, depth + 1, q, k, out);
        }
    }

    /// All points within Euclidean `radius` of `query` as `(item, squared distance)`, unordered.
    pub fn within(&self, query: &[f64; N], radius: f64, out: &mut Vec<(usize, f64)>) {
        out.clear();
        if self.nodes.is_empty() {
            return;
        }
        let r2 = radius * radius;
        let mut stack = vec![(0u32, 0usize)];
        while let Some((idx, depth)) = stack.pop() {
            let node = &self.nodes[idx as usize];
            let d2 = squared_distance(&node.point, query);
            if d2 <= r2 {
                out.push((node.item, d2));
            }
            let axis = depth % N;
            let diff = query[axis] - node.point[axis];
            if node.left != NONE && diff < radius {
                stack.push((node.left, depth + 1));
            }
            if node.right != NONE && diff >= -radius {
                stack.push((node.right, depth + 1));
            }
        }
    }
}
