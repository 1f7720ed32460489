//! Exact k-nearest-neighbour matching of FPFH descriptors.
//!
//! Descriptors are quantised ([`Code`]) so the distance is an integer sum the compiler
//! vectorises. A [`DescriptorIndex`] over the reference descriptors is searched exactly
//! but prunes with lower bounds: the codes are projected onto their leading
//! [`PROJECTED`] principal axes (an orthonormal projection never lengthens a difference, so
//! the projected distance bounds the full one from below), the entries are sorted by the
//! first coordinate, and each query sweeps outward from its own first coordinate until
//! that coordinate's gap alone exceeds the current k-th best distance. An entry surviving
//! the projected bound is compared on its first [`HEAD`] bins before the rest. Ties are
//! broken by the reference index, so the result does not depend on the visiting order (it
//! is that of a brute-force scan).

use nalgebra::{DMatrix, SymmetricEigen};

use super::fpfh::{Fpfh, FPFH_LEN};

/// A descriptor quantised for matching: bins (0–100) times [`CODE_SCALE`], rounded, in
/// 16-bit integers padded to a multiple of eight lanes.
type Code = [i16; CODE_LEN];

/// Length of a [`Code`].
const CODE_LEN: usize = 40;

/// Quantisation step of a [`Code`]: 1/50 of a histogram unit (bins sum to 100 per block),
/// far below the descriptors' noise; `33 · (100 · 50)²` fits an `i32`.
const CODE_SCALE: f32 = 50.0;

/// Bins compared before the rest of a code.
const HEAD: usize = 16;

/// Principal axes of the projected lower bound.
pub const PROJECTED: usize = 8;

/// Relative margin that keeps the single-precision projected bound below the exact one.
const MARGIN: f64 = 1e-4;

fn quantise(f: &Fpfh) -> Code {
    let mut c = [0i16; CODE_LEN];
    for (q, v) in c.iter_mut().zip(f) {
        *q = (v.clamp(0.0, 100.0) * CODE_SCALE).round() as i16;
    }
    c
}

/// Squared distance of two code segments of length `N`.
#[inline]
fn code_distance2<const N: usize>(a: &[i16; N], b: &[i16; N]) -> i32 {
    let mut s = 0i32;
    for i in 0..N {
        let d = a[i].wrapping_sub(b[i]) as i32;
        s += d * d;
    }
    s
}

/// The bins `0..HEAD` and `HEAD..CODE_LEN` of a code.
fn split(c: &Code) -> ([i16; HEAD], [i16; CODE_LEN - HEAD]) {
    let (mut h, mut t) = ([0; HEAD], [0; CODE_LEN - HEAD]);
    h.copy_from_slice(&c[..HEAD]);
    t.copy_from_slice(&c[HEAD..]);
    (h, t)
}

/// Reference descriptors prepared for exact k-nearest-neighbour queries (see the module
/// docs); build once, query many times.
#[derive(Debug, Clone)]
pub struct DescriptorIndex {
    /// Mean code (the projection's origin).
    mean: [f64; FPFH_LEN],
    /// Leading principal axes of the codes, orthonormal.
    axes: [[f64; FPFH_LEN]; PROJECTED],
    /// Per entry, sorted by the first projected coordinate: projection, code halves and
    /// the reference index.
    proj: Vec<[f32; PROJECTED]>,
    heads: Vec<[i16; HEAD]>,
    tails: Vec<[i16; CODE_LEN - HEAD]>,
    index: Vec<u32>,
}

impl DescriptorIndex {
    /// Indexes `reference`.
    pub fn new(reference: &[Fpfh]) -> Self {
        let codes: Vec<Code> = reference.iter().map(quantise).collect();
        let n = codes.len().max(1) as f64;
        let mut mean = [0.0; FPFH_LEN];
        for c in &codes {
            for (m, &v) in mean.iter_mut().zip(c) {
                *m += v as f64 / n;
            }
        }
        let mut cov = DMatrix::<f64>::zeros(FPFH_LEN, FPFH_LEN);
        let mut d = [0.0; FPFH_LEN];
        for c in &codes {
            for (x, (&v, m)) in d.iter_mut().zip(c.iter().zip(&mean)) {
                *x = v as f64 - m;
            }
            for a in 0..FPFH_LEN {
                for b in a..FPFH_LEN {
                    cov[(a, b)] += d[a] * d[b];
                }
            }
        }
        for a in 0..FPFH_LEN {
            for b in 0..a {
                cov[(a, b)] = cov[(b, a)];
            }
        }
        let eig = SymmetricEigen::new(cov);
        let mut order: Vec<usize> = (0..FPFH_LEN).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
        let mut axes = [[0.0; FPFH_LEN]; PROJECTED];
        for (axis, &col) in axes.iter_mut().zip(&order) {
            for (x, v) in axis.iter_mut().zip(eig.eigenvectors.column(col).iter()) {
                *x = *v;
            }
        }
        let mut index = Self {
            mean,
            axes,
            proj: Vec::new(),
            heads: Vec::new(),
            tails: Vec::new(),
            index: Vec::new(),
        };
        let mut entries: Vec<([f32; PROJECTED], u32)> = codes
            .iter()
            .enumerate()
            .map(|(i, c)| (index.project(c), i as u32))
            .collect();
        entries.sort_by(|a, b| a.0[0].total_cmp(&b.0[0]).then(a.1.cmp(&b.1)));
        for (p, i) in entries {
            let (h, t) = split(&codes[i as usize]);
            index.proj.push(p);
            index.heads.push(h);
            index.tails.push(t);
            index.index.push(i);
        }
        index
    }

    /// Number of indexed descriptors.
    pub fn len(&self) -> usize {
        self.index.len()
    }

    /// Whether the index is empty.
    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }

    fn project(&self, c: &Code) -> [f32; PROJECTED] {
        let mut p = [0.0f32; PROJECTED];
        for (x, axis) in p.iter_mut().zip(&self.axes) {
            let s: f64 = axis
                .iter()
                .zip(c.iter().zip(&self.mean))
                .map(|(a, (&v, m))| a * (v as f64 - m))
                .sum();
            *x = s as f32;
        }
        p
    }

    /// For every query descriptor, the reference indices of its `k` nearest descriptors
    /// among the references `0..limit`, nearest first (ties: lower index first).
    pub fn nearest(&self, query: &[Fpfh], k: usize, limit: usize) -> Vec<Vec<usize>> {
        let limit = limit.min(self.len());
        let k = k.min(limit);
        let mut best: Vec<(i32, u32)> = Vec::with_capacity(k + 1);
        query
            .iter()
            .map(|q| {
                best.clear();
                if k > 0 {
                    self.search(&quantise(q), k, limit as u32, &mut best);
                }
                best.iter().map(|e| e.1 as usize).collect()
            })
            .collect()
    }

    /// The `k` nearest of `code` among references `0..limit` into `best`, sorted.
    fn search(&self, code: &Code, k: usize, limit: u32, best: &mut Vec<(i32, u32)>) {
        let pq = self.project(code);
        let (qh, qt) = split(code);
        let bound = |best: &Vec<(i32, u32)>| {
            if best.len() < k {
                f64::INFINITY
            } else {
                best[k - 1].0 as f64
            }
        };
        let gap2 = |e: usize| {
            let g = (self.proj[e][0] - pq[0]) as f64;
            g * g * (1.0 - MARGIN)
        };
        let start = self.proj.partition_point(|p| p[0] < pq[0]);
        let (mut down, mut up) = (start, start);
        loop {
            // The nearer side in the first coordinate; when even it is beyond the bound,
            // so is everything left.
            let e = match (down > 0, up < self.len()) {
                (true, true) if gap2(down - 1) <= gap2(up) => down - 1,
                (true, false) => down - 1,
                (_, true) => up,
                (false, false) => break,
            };
            let b = bound(best);
            if gap2(e) > b {
                break;
            }
            if e < start {
                down -= 1;
            } else {
                up += 1;
            }
            let j = self.index[e];
            if j >= limit {
                continue;
            }
            let p = &self.proj[e];
            let mut lb = 0.0f32;
            for i in 0..PROJECTED {
                let g = p[i] - pq[i];
                lb += g * g;
            }
            if lb as f64 * (1.0 - MARGIN) > b {
                continue;
            }
            let head = code_distance2(&qh, &self.heads[e]);
            if head as f64 > b {
                continue;
            }
            let d = head + code_distance2(&qt, &self.tails[e]);
            if best.len() < k || (d, j) < best[k - 1] {
                let pos = best.partition_point(|x| *x < (d, j));
                best.insert(pos, (d, j));
                best.truncate(k);
            }
        }
    }
}

/// For every query descriptor, the indices of its `k` nearest descriptors in `reference`,
/// nearest first (an exact search, see [`DescriptorIndex`]; index `reference` once when
/// it is queried repeatedly).
pub fn nearest_descriptors(query: &[Fpfh], reference: &[Fpfh], k: usize) -> Vec<Vec<usize>> {
    DescriptorIndex::new(reference).nearest(query, k, reference.len())
}
