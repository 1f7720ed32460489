//! Corner-cutting cubic B-spline smoothing: the uniform cubic B-spline (the basis of eq. 11)
//! whose *control polygon* is the path, so the curve cuts the path's corners instead of
//! overshooting them, and is never longer than the path.
//!
//! Control points: every interior vertex `v_i` is replaced by the triple `a_i, v_i, b_i`, with
//! `a_i` and `b_i` on the incoming and outgoing edges at distance `d_i = fraction * min(|e_in|,
//! |e_out|)` from `v_i` (`fraction <= 0.5`, so neighbouring corners never overlap); the end
//! vertices are tripled (the curve starts and ends on them). Then every span is either
//! - *straight*: its four control points lie on one path edge, so the span is a sub-segment of
//!   an edge the path already passed (at the motion resolution) and needs no new check; or
//! - *curved*: one of the two spans around a corner. These are sampled `samples_per_span` times
//!   and every sample edge is checked.
//!
//! Repair: a corner whose curved spans collide has `d_i` halved, up to `max_repairs` times,
//! then set to 0, which makes its spans straight again (the curve then runs through `v_i`).
//! Neighbouring corners share control points, so a corner is re-checked whenever its own or a
//! neighbour's `d` changed; the loop ends with every corner either checked or straight, so the
//! result is collision-free whenever the input path was.
//!
//! Length: a B-spline curve is never longer than its control polygon (the polygon here traces the
//! path exactly), and the sampled polyline is never longer than the curve, so the result is at
//! most as long as the input; it is returned unchanged otherwise (rounding).

use crate::space::{distance, path_length};

/// Point `t` of the uniform cubic B-spline span with control points `p` (eq. 11).
fn eval<const N: usize>(p: [&[f64; N]; 4], t: f64) -> [f64; N] {
    let (t2, t3) = (t * t, t * t * t);
    let b = [
        (1.0 - t).powi(3) / 6.0,
        (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0,
        (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0,
        t3 / 6.0,
    ];
    std::array::from_fn(|i| b[0] * p[0][i] + b[1] * p[1][i] + b[2] * p[2][i] + b[3] * p[3][i])
}

/// The point at distance `d` from `v` toward `w` (edge length `len`).
fn toward<const N: usize>(v: &[f64; N], w: &[f64; N], d: f64, len: f64) -> [f64; N] {
    if len <= 0.0 {
        return *v;
    }
    std::array::from_fn(|i| v[i] + d / len * (w[i] - v[i]))
}

/// Smooth `path` by corner cutting (see the module docs); `fraction` in `[0, 0.5]` sets how
/// much of the shorter adjacent edge a corner may use.
pub fn smooth_corners<const N: usize>(
    path: &[[f64; N]],
    fraction: f64,
    samples_per_span: usize,
    max_repairs: usize,
    motion_valid: &mut impl FnMut(&[f64; N], &[f64; N]) -> bool,
) -> Vec<[f64; N]> {
    let n = path.len();
    if n <= 2 || fraction.is_nan() || fraction <= 0.0 {
        return path.to_vec();
    }
    let fraction = fraction.min(0.5);
    let samples = samples_per_span.max(1);
    let edges: Vec<f64> = path.windows(2).map(|w| distance(&w[0], &w[1])).collect();
    let mut d: Vec<f64> = (0..n)
        .map(|i| {
            if i == 0 || i == n - 1 {
                0.0
            } else {
                fraction * edges[i - 1].min(edges[i])
            }
        })
        .collect();
    let mut halvings = vec![0usize; n];
    // Per corner, the (d_{i-1}, d_i, d_{i+1}) its curved spans were last found free with.
    let mut checked: Vec<Option<[f64; 3]>> = vec![None; n];
    let controls = |d: &[f64]| -> Vec<[f64; N]> {
        let mut c = Vec::with_capacity(3 * n);
        for i in 0..n {
            let a = if i == 0 {
                path[0]
            } else {
                toward(&path[i], &path[i - 1], d[i], edges[i - 1])
            };
            let b = if i == n - 1 {
                path[n - 1]
            } else {
                toward(&path[i], &path[i + 1], d[i], edges[i])
            };
            c.extend([a, path[i], b]);
        }
        c
    };
    // The two curved spans of corner i start at control indices 3i - 1 and 3i.
    let corner_free =
        |c: &[[f64; N]], i: usize, mv: &mut dyn FnMut(&[f64; N], &[f64; N]) -> bool| {
            for k in [3 * i - 1, 3 * i] {
                let p = [&c[k], &c[k + 1], &c[k + 2], &c[k + 3]];
                let mut prev = eval(p, 0.0);
                for s in 1..=samples {
                    let q = eval(p, s as f64 / samples as f64);
                    if !mv(&prev, &q) {
                        return false;
                    }
                    prev = q;
                }
            }
            true
        };
    loop {
        let c = controls(&d);
        let mut failed = false;
        for i in 1..n - 1 {
            let key = [d[i - 1], d[i], d[i + 1]];
            if d[i] == 0.0 || checked[i] == Some(key) {
                continue;
            }
            if corner_free(&c, i, &mut |a: &[f64; N], b: &[f64; N]| motion_valid(a, b)) {
                checked[i] = Some(key);
            } else {
                failed = true;
                checked[i] = None;
                halvings[i] += 1;
                d[i] = if halvings[i] > max_repairs {
                    0.0
                } else {
                    0.5 * d[i]
                };
            }
        }
        if !failed {
            break;
        }
    }
    let c = controls(&d);
    let mut out = vec![path[0]];
    for k in 0..c.len() - 3 {
        let p = [&c[k], &c[k + 1], &c[k + 2], &c[k + 3]];
        // Span 3i + 1 lies on edge i; spans 3i - 1 and 3i around corner i are straight when
        // d_i = 0 (and at the ends).
        let corner = (k + 1) / 3;
        let curved = k % 3 != 1 && corner > 0 && corner < n - 1 && d[corner] > 0.0;
        let steps = if curved { samples } else { 1 };
        for s in 1..=steps {
            let q = eval(p, s as f64 / steps as f64);
            if distance(&q, &out[out.len() - 1]) > 1e-12 {
                out.push(q);
            }
        }
    }
    // The curve ends exactly on the goal in exact arithmetic; make it exact.
    let last = out.len() - 1;
    if distance(&out[last], &path[n - 1]) <= 1e-9 {
        out[last] = path[n - 1];
    } else {
        out.push(path[n - 1]);
    }
    if path_length(&out) <= path_length(path) {
        out
    } else {
        path.to_vec()
    }
}
