//! A search tree: states, parents, costs from the root, children, and a k-d tree index.

use crate::kdtree::KdTree;
use crate::space::distance;

/// Sentinel parent of a root.
pub(crate) const ROOT: usize = usize::MAX;

pub(crate) struct Tree<const N: usize> {
    pub states: Vec<[f64; N]>,
    pub parent: Vec<usize>,
    pub cost: Vec<f64>,
    pub children: Vec<Vec<usize>>,
    index: KdTree<N>,
}

impl<const N: usize> Tree<N> {
    pub fn new(root: [f64; N]) -> Self {
        let mut t = Self {
            states: Vec::new(),
            parent: Vec::new(),
            cost: Vec::new(),
            children: Vec::new(),
            index: KdTree::new(),
        };
        t.push(root, ROOT, 0.0);
        t
    }

    fn push(&mut self, s: [f64; N], parent: usize, cost: f64) -> usize {
        let id = self.states.len();
        self.states.push(s);
        self.parent.push(parent);
        self.cost.push(cost);
        self.children.push(Vec::new());
        self.index.insert(s, id);
        id
    }

    /// Add `s` as a child of `parent`; its cost is the parent's plus the edge length.
    pub fn add(&mut self, s: [f64; N], parent: usize) -> usize {
        let cost = self.cost[parent] + distance(&self.states[parent], &s);
        let id = self.push(s, parent, cost);
        self.children[parent].push(id);
        id
    }

    pub fn len(&self) -> usize {
        self.states.len()
    }

    pub fn nearest(&self, q: &[f64; N]) -> usize {
        self.index.nearest(q).map_or(0, |(i, _)| i)
    }

    pub fn index(&self) -> &KdTree<N> {
        &self.index
    }

    /// Re-parent `node` under `new_parent` and propagate the cost change to its subtree.
    pub fn rewire(&mut self, node: usize, new_parent: usize) {
        let old = self.parent[node];
        if old != ROOT {
            self.children[old].retain(|&c| c != node);
        }
        self.parent[node] = new_parent;
        self.children[new_parent].push(node);
        let mut stack = vec![node];
        while let Some(n) = stack.pop() {
            let p = self.parent[n];
            self.cost[n] = self.cost[p] + distance(&self.states[p], &self.states[n]);
            stack.extend_from_slice(&self.children[n]);
        }
    }

    /// States from the root to `node`.
    pub fn path_to(&self, node: usize) -> Vec<[f64; N]> {
        let mut path = Vec::new();
        let mut n = node;
        while n != ROOT {
            path.push(self.states[n]);
            n = self.parent[n];
        }
        path.reverse();
        path
    }
}
