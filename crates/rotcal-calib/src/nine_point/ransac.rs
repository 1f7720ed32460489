//! RANSAC for [`super::fit_robust`]: minimal samples solved in closed form, scored by squared
//! residuals without allocation, the sample count adapted to the best consensus, and the
//! consensus refitted by least squares.

use nalgebra::{Matrix2, Matrix3, Point2, Vector2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{check_spread, solve, MapModel, PlanarMap, RANSAC_CONFIDENCE};
use crate::error::{CalibError, Result};

/// A minimal affine sample whose triangle has an angle below this (rad, as its sine) is
/// skipped: its pixels (or robot points) are (nearly) collinear or coincide.
const SAMPLE_SINE_TOL: f64 = 1e-6;

/// Samples RANSAC needs for [`RANSAC_CONFIDENCE`] with inlier ratio `w` and sample size `s`.
pub(super) fn adaptive_iterations(w: f64, s: usize) -> usize {
    let good = w.powi(s as i32);
    if good >= 1.0 {
        return 1;
    }
    if good <= 0.0 {
        return usize::MAX;
    }
    let needed = (1.0 - RANSAC_CONFIDENCE).ln() / (1.0 - good).ln();
    if needed.is_finite() {
        needed.ceil().max(1.0) as usize
    } else {
        usize::MAX
    }
}

/// Squared distance between the mapped pixel and the robot point.
#[inline]
fn squared_residual(h: &Matrix3<f64>, model: MapModel, p: &Point2<f64>, r: &Point2<f64>) -> f64 {
    let x = h[(0, 0)] * p.x + h[(0, 1)] * p.y + h[(0, 2)];
    let y = h[(1, 0)] * p.x + h[(1, 1)] * p.y + h[(1, 2)];
    let (x, y) = if model == MapModel::Homography {
        let w = h[(2, 0)] * p.x + h[(2, 1)] * p.y + h[(2, 2)];
        (x / w, y / w)
    } else {
        (x, y)
    };
    let (dx, dy) = (x - r.x, y - r.y);
    let d = dx * dx + dy * dy;
    // A point mapped to infinity (homography) is no inlier.
    if d.is_nan() {
        f64::INFINITY
    } else {
        d
    }
}

/// Inlier count and inlier sum of squared residuals of a map.
fn score(
    h: &Matrix3<f64>,
    model: MapModel,
    pixels: &[Point2<f64>],
    robot: &[Point2<f64>],
    t2: f64,
) -> (usize, f64) {
    let (mut count, mut sse) = (0, 0.0);
    for (p, r) in pixels.iter().zip(robot) {
        let d = squared_residual(h, model, p, r);
        if d <= t2 {
            count += 1;
            sse += d;
        }
    }
    (count, sse)
}

fn inlier_mask(
    h: &Matrix3<f64>,
    model: MapModel,
    pixels: &[Point2<f64>],
    robot: &[Point2<f64>],
    t2: f64,
) -> Vec<bool> {
    pixels
        .iter()
        .zip(robot)
        .map(|(p, r)| squared_residual(h, model, p, r) <= t2)
        .collect()
}

/// Whether the triangle `a b c` is proper: no angle below [`SAMPLE_SINE_TOL`].
fn proper_triangle(a: &Point2<f64>, b: &Point2<f64>, c: &Point2<f64>) -> Option<Matrix2<f64>> {
    let (e1, e2) = (b - a, c - a);
    let cross = e1.x * e2.y - e1.y * e2.x;
    let scale = e1.norm() * e2.norm().max((c - b).norm());
    (cross.abs() > SAMPLE_SINE_TOL * scale).then(|| Matrix2::from_columns(&[e1, e2]))
}

/// The affine map through three point pairs, `None` for a degenerate sample.
fn affine_through(p: [&Point2<f64>; 3], r: [&Point2<f64>; 3]) -> Option<Matrix3<f64>> {
    let lp = proper_triangle(p[0], p[1], p[2])?;
    let lr = proper_triangle(r[0], r[1], r[2])?;
    let a = lr * lp.try_inverse()?;
    let t: Vector2<f64> = r[0].coords - a * p[0].coords;
    let h = Matrix3::new(
        a[(0, 0)],
        a[(0, 1)],
        t.x,
        a[(1, 0)],
        a[(1, 1)],
        t.y,
        0.0,
        0.0,
        1.0,
    );
    h.iter().all(|v| v.is_finite()).then_some(h)
}

/// The map of a minimal sample, `None` when the sample is degenerate.
fn minimal_map(
    pixels: &[Point2<f64>],
    robot: &[Point2<f64>],
    idx: &[usize],
    model: MapModel,
) -> Option<Matrix3<f64>> {
    if model == MapModel::Affine {
        let (i, j, k) = (idx[0], idx[1], idx[2]);
        return affine_through(
            [&pixels[i], &pixels[j], &pixels[k]],
            [&robot[i], &robot[j], &robot[k]],
        );
    }
    let sp: Vec<_> = idx.iter().map(|&i| pixels[i]).collect();
    let sr: Vec<_> = idx.iter().map(|&i| robot[i]).collect();
    check_spread(&sp, &sr, model).ok()?;
    solve(&sp, &sr, None, model).ok().map(|m| m.h)
}

/// RANSAC on validated input: the map refitted on the consensus, the inliers and the samples
/// drawn.
pub(super) fn ransac(
    pixels: &[Point2<f64>],
    robot: &[Point2<f64>],
    model: MapModel,
    threshold: f64,
    iterations: usize,
    seed: u64,
) -> Result<(PlanarMap, Vec<bool>, usize)> {
    let n = pixels.len();
    let k = model.min_points();
    let t2 = threshold * threshold;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut best: Option<(usize, f64, Matrix3<f64>)> = None;
    let mut idx = [0usize; 4];
    let (mut drawn, mut needed) = (0, iterations);
    while drawn < needed {
        drawn += 1;
        let mut len = 0;
        while len < k {
            let i = rng.random_range(0..n);
            if !idx[..len].contains(&i) {
                idx[len] = i;
                len += 1;
            }
        }
        let Some(h) = minimal_map(pixels, robot, &idx[..k], model) else {
            continue;
        };
        let (count, sse) = score(&h, model, pixels, robot, t2);
        if best
            .as_ref()
            .is_none_or(|(c, s, _)| count > *c || (count == *c && sse < *s))
        {
            best = Some((count, sse, h));
            needed = adaptive_iterations(count as f64 / n as f64, k).min(iterations);
        }
    }
    let need = model.required_points();
    let Some((count, _, h)) = best.filter(|(c, _, _)| *c >= need) else {
        return Err(CalibError::Degenerate {
            what: model.name(),
            reason: format!("RANSAC found no consensus of {need} points within {threshold}"),
        });
    };
    let mut inliers = inlier_mask(&h, model, pixels, robot, t2);
    // Refit on the consensus set until it stops changing (at most a few rounds).
    let mut map = None;
    let (mut sp, mut sr) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for _ in 0..5 {
        sp.clear();
        sr.clear();
        for i in (0..n).filter(|&i| inliers[i]) {
            sp.push(pixels[i]);
            sr.push(robot[i]);
        }
        if check_spread(&sp, &sr, model).is_err() {
            break;
        }
        let m = solve(&sp, &sr, None, model)?;
        map = Some(m);
        let new = inlier_mask(&m.h, model, pixels, robot, t2);
        if new == inliers || new.iter().filter(|&&b| b).count() < count.min(need) {
            break;
        }
        inliers = new;
    }
    let map = map.ok_or_else(|| CalibError::Degenerate {
        what: model.name(),
        reason: "the RANSAC consensus set is collinear".into(),
    })?;
    Ok((map, inliers, drawn))
}
