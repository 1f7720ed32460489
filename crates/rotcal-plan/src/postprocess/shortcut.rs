//! Shortcutting (as OMPL's `shortcutPath`): connect two points on different edges of the path
//! and splice the straight motion in when it is free. Deterministic: attempt `k` takes the two
//! arc-length fractions from the R2 low-discrepancy sequence instead of a random generator.

use crate::space::{distance, interpolate};

/// The point at arc length `s` of `path` with cumulative lengths `cum`: `(edge, point)`.
fn locate<const N: usize>(path: &[[f64; N]], cum: &[f64], s: f64) -> (usize, [f64; N]) {
    let e = cum.partition_point(|&c| c <= s).clamp(1, path.len() - 1) - 1;
    let len = cum[e + 1] - cum[e];
    let t = if len > 0.0 {
        ((s - cum[e]) / len).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (e, interpolate(&path[e], &path[e + 1], t))
}

/// `attempts` shortcut attempts on `path` (first and last state kept). A new state on an edge
/// of the path lies on a motion that was already checked, so only the new straight motion is
/// tested.
pub fn shortcut<const N: usize>(
    path: &[[f64; N]],
    attempts: usize,
    motion_valid: &mut impl FnMut(&[f64; N], &[f64; N]) -> bool,
) -> Vec<[f64; N]> {
    const A1: f64 = 0.754_877_666_246_692_7; // 1 / plastic number
    const A2: f64 = 0.569_840_290_998_053_2; // its square
    let mut path = path.to_vec();
    let mut cum = Vec::new();
    for k in 1..=attempts {
        if path.len() < 3 {
            break;
        }
        cum.clear();
        cum.push(0.0);
        for w in path.windows(2) {
            cum.push(cum[cum.len() - 1] + distance(&w[0], &w[1]));
        }
        let total = cum[cum.len() - 1];
        let (u, v) = ((k as f64 * A1).fract(), (k as f64 * A2).fract());
        let (s1, s2) = (u.min(v) * total, u.max(v) * total);
        let ((ea, mut pa), (eb, mut pb)) = (locate(&path, &cum, s1), locate(&path, &cum, s2));
        if distance(&pa, &path[ea]) <= 1e-12 {
            pa = path[ea];
        }
        if distance(&pb, &path[eb + 1]) <= 1e-12 {
            pb = path[eb + 1];
        }
        if ea == eb || distance(&pa, &pb) >= s2 - s1 - 1e-9 || !motion_valid(&pa, &pb) {
            continue;
        }
        let mut next = path[..=ea].to_vec();
        if pa != path[ea] {
            next.push(pa);
        }
        if pb != path[eb + 1] {
            next.push(pb);
        }
        next.extend_from_slice(&path[eb + 1..]);
        path = next;
    }
    path
}
