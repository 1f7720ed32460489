//! Nine-point calibration (paper §3.1.1, eqs. 27–32), generalised to N points: a planar map
//! from pixel coordinates to robot coordinates.
//!
//! The paper solves eqs. (31)–(32), `[x y 1] (a b c)ᵀ = x'` and `[x y 1] (a' b' c')ᵀ = y'`, for
//! three points; with N >= 3 points the same equations are solved in the least-squares sense.
//! Three models are offered ([`MapModel`]): a similarity (rotation, one scale, translation;
//! mirrored pixel axes allowed), the paper's affine map (eq. 28; reflections allowed) and a
//! homography (for a camera that does not look straight at the plane).
//!
//! Numerics: both point sets are normalised first (centroid to the origin, mean distance √2,
//! Hartley's conditioning), the linear systems are solved by SVD with a rank check, and the
//! result is mapped back. Degenerate input (too few, non-finite, duplicate or collinear
//! points) is an error, never a fit. [`fit_robust`] adds RANSAC (seeded) and Huber IRLS and
//! names the outliers.

mod ransac;

use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, Point2, Vector2, Vector3};
use rotcal_core::spec::Named;

use crate::error::{CalibError, Result};

/// Relative singular-value threshold below which a system counts as rank deficient.
const RANK_TOL: f64 = 1e-10;
/// Two points closer than this fraction of the point spread count as duplicates.
const DUPLICATE_TOL: f64 = 1e-9;

/// The family of pixel → robot maps to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum MapModel {
    /// `x' = s R x + t` with R a rotation or a reflection (4 parameters).
    Similarity,
    /// The paper's eq. (28): `x' = a x + b y + c`, `y' = a' x + b' y + c'` (6 parameters).
    Affine,
    /// A projective map (8 parameters).
    Homography,
}

impl Named for MapModel {
    const WHAT: &'static str = "model";
    const NAMES: &'static [(&'static str, Self)] = &[
        ("similarity", Self::Similarity),
        ("affine", Self::Affine),
        ("homography", Self::Homography),
    ];
}

impl MapModel {
    /// The smallest number of points that determine the map.
    pub fn min_points(self) -> usize {
        match self {
            MapModel::Similarity => 2,
            MapModel::Affine => 3,
            MapModel::Homography => 4,
        }
    }

    /// The number of points a fit needs: at least three (so that collinearity is checked and,
    /// for a similarity, a residual exists), and at least [`MapModel::min_points`].
    pub fn required_points(self) -> usize {
        self.min_points().max(3)
    }

    fn name(self) -> &'static str {
        match self {
            MapModel::Similarity => "similarity nine-point calibration",
            MapModel::Affine => "affine nine-point calibration",
            MapModel::Homography => "homography nine-point calibration",
        }
    }
}

/// A fitted planar map, stored as a 3x3 homogeneous matrix (last row `0 0 1` for similarity
/// and affine maps).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlanarMap {
    model: MapModel,
    h: Matrix3<f64>,
}

impl PlanarMap {
    /// The model the map belongs to.
    pub fn model(&self) -> MapModel {
        self.model
    }

    /// The homogeneous matrix `H`: `(x', y', 1) ~ H (x, y, 1)`.
    pub fn matrix(&self) -> &Matrix3<f64> {
        &self.h
    }

    /// For similarity and affine maps, eq. (28)'s `[[a, b], [a', b']]` and `(c, c')`.
    pub fn affine_parts(&self) -> Option<(Matrix2<f64>, Vector2<f64>)> {
        match self.model {
            MapModel::Homography => None,
            _ => Some((
                self.h.fixed_view::<2, 2>(0, 0).into_owned(),
                Vector2::new(self.h[(0, 2)], self.h[(1, 2)]),
            )),
        }
    }

    /// Whether the map mirrors (negative determinant of its linear part).
    pub fn is_reflection(&self) -> bool {
        let m = &self.h;
        let lin = if self.model == MapModel::Homography {
            m.determinant() * m[(2, 2)].signum()
        } else {
            m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)]
        };
        lin < 0.0
    }

    /// Maps a pixel to robot coordinates. A homography maps points on its vanishing line to
    /// infinity (non-finite coordinates).
    pub fn apply(&self, p: &Point2<f64>) -> Point2<f64> {
        let v = self.h * Vector3::new(p.x, p.y, 1.0);
        if self.model == MapModel::Homography {
            Point2::new(v.x / v.z, v.y / v.z)
        } else {
            Point2::new(v.x, v.y)
        }
    }

    /// The inverse map (robot → pixel). Fails for a singular map.
    pub fn inverse(&self) -> Result<PlanarMap> {
        let scale = self.h.abs().max();
        let det = self.h.determinant();
        if det.is_nan() || det.abs() <= 1e-14 * scale * scale * scale {
            return Err(CalibError::Degenerate {
                what: "inverse planar map",
                reason: format!("the map is singular (determinant {det:.3e})"),
            });
        }
        let mut inv = self.h.try_inverse().ok_or_else(|| CalibError::Degenerate {
            what: "inverse planar map",
            reason: "the map is singular".into(),
        })?;
        if self.model != MapModel::Homography {
            inv.set_row(2, &nalgebra::RowVector3::new(0.0, 0.0, 1.0));
        } else if inv[(2, 2)].abs() > 0.0 {
            inv /= inv[(2, 2)];
        }
        Ok(PlanarMap {
            model: self.model,
            h: inv,
        })
    }
}

/// A least-squares fit with its per-point residuals.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MapFit {
    /// The map.
    pub map: PlanarMap,
    /// Distance between the mapped pixel and the robot point, per point (robot units).
    pub residuals: Vec<f64>,
    /// Root mean square of the residuals.
    pub rms: f64,
    /// Largest residual.
    pub max: f64,
}

/// Fits a pixel → robot map to `N >= 3` corresponding points (paper eqs. 27–32 in the
/// least-squares sense for N > 3).
///
/// Errors: different list lengths, fewer than [`MapModel::required_points`] points,
/// non-finite coordinates, duplicate points, all pixel (or robot) points on one line.
pub fn fit_map(pixels: &[Point2<f64>], robot: &[Point2<f64>], model: MapModel) -> Result<MapFit> {
    validate(pixels, robot, model)?;
    let map = solve(pixels, robot, None, model)?;
    Ok(evaluate(map, pixels, robot))
}

/// How [`fit_robust`] resists outliers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Robust {
    /// RANSAC on minimal samples, then a least-squares refit on the consensus set. The number
    /// of samples adapts to the best consensus so far: it stops once
    /// `ln(1 − RANSAC_CONFIDENCE) / ln(1 − w^s)` samples are drawn (`w` the inlier ratio of the
    /// best consensus, `s` the minimal sample size; at once when every point agrees), so clean
    /// data takes a handful of samples. See [`relative_threshold`] for a scale-free threshold.
    Ransac {
        /// A point is an inlier when its residual is at most this (robot units).
        threshold: f64,
        /// Upper bound on the number of random minimal samples.
        iterations: usize,
        /// Seed of the sampler.
        seed: u64,
    },
    /// Iteratively reweighted least squares with Huber weights `min(1, delta / r)`.
    Huber {
        /// Residual (robot units) up to which a point has full weight.
        delta: f64,
        /// Points whose final residual exceeds this are reported as outliers.
        outlier_threshold: f64,
        /// Cap on reweighting rounds.
        max_iterations: usize,
    },
}

/// A robust fit: the map, the residuals of all points, and which points were outliers.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustFit {
    /// The map and the residuals of every point (outliers included); `rms` and `max` are over
    /// the inliers only.
    pub fit: MapFit,
    /// `inliers[i]` is true for points the map explains.
    pub inliers: Vec<bool>,
    /// Indices of the outliers, ascending.
    pub outliers: Vec<usize>,
    /// Minimal samples RANSAC drew (adaptive, at most its `iterations`), or reweighting rounds
    /// of Huber.
    pub iterations: usize,
}

/// Probability that RANSAC has drawn at least one all-inlier sample when it stops.
pub const RANSAC_CONFIDENCE: f64 = 0.999;

/// A RANSAC threshold proportional to the data: `fraction` of the RMS distance of the robot
/// points from their centroid (robot units). With `fraction = 5e-3`, a grid spread over
/// 100 mm gets about 0.4 mm whether the points are given in metres or millimetres.
pub fn relative_threshold(robot: &[Point2<f64>], fraction: f64) -> f64 {
    if robot.is_empty() {
        return f64::NAN;
    }
    let n = robot.len() as f64;
    let c = robot.iter().fold(Vector2::zeros(), |a, p| a + p.coords) / n;
    let ms = robot
        .iter()
        .map(|p| (p.coords - c).norm_squared())
        .sum::<f64>()
        / n;
    fraction * ms.sqrt()
}

/// Fits a map while ignoring (RANSAC) or down-weighting (Huber) outliers, and names them.
/// Same input checks as [`fit_map`]; RANSAC fails when no sample reaches a consensus of
/// [`MapModel::required_points`] points.
pub fn fit_robust(
    pixels: &[Point2<f64>],
    robot: &[Point2<f64>],
    model: MapModel,
    robust: &Robust,
) -> Result<RobustFit> {
    validate(pixels, robot, model)?;
    let n = pixels.len();
    let (map, inliers, rounds) = match *robust {
        Robust::Ransac {
            threshold,
            iterations,
            seed,
        } => {
            let limit = crate::pointcloud::plane::MAX_RANSAC_ITERATIONS;
            if !(threshold.is_finite() && threshold > 0.0 && (1..=limit).contains(&iterations)) {
                return Err(CalibError::InvalidArgument(format!(
                    "RANSAC needs a positive threshold and 1 to {limit} iterations (the limit), \
                     got {threshold} and {iterations}"
                )));
            }
            ransac::ransac(pixels, robot, model, threshold, iterations, seed)?
        }
        Robust::Huber {
            delta,
            outlier_threshold,
            max_iterations,
        } => {
            if !(delta.is_finite() && delta > 0.0 && outlier_threshold > 0.0) {
                return Err(CalibError::InvalidArgument(format!(
                    "Huber fitting needs positive delta and outlier threshold, got {delta} and {outlier_threshold}"
                )));
            }
            let mut map = solve(pixels, robot, None, model)?;
            let mut weights = vec![1.0; n];
            let mut rounds = 0;
            for _ in 0..max_iterations {
                rounds += 1;
                let fit = evaluate(map, pixels, robot);
                let new: Vec<f64> = fit
                    .residuals
                    .iter()
                    .map(|&r| if r <= delta { 1.0 } else { delta / r })
                    .collect();
                let change = new
                    .iter()
                    .zip(&weights)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                weights = new;
                map = solve(pixels, robot, Some(&weights), model)?;
                if change < 1e-9 {
                    break;
                }
            }
            let fit = evaluate(map, pixels, robot);
            let inliers = fit
                .residuals
                .iter()
                .map(|&r| r <= outlier_threshold)
                .collect();
            (map, inliers, rounds)
        }
    };
    let mut fit = evaluate(map, pixels, robot);
    let inlier_res: Vec<f64> = fit
        .residuals
        .iter()
        .zip(&inliers)
        .filter(|(_, &ok)| ok)
        .map(|(&r, _)| r)
        .collect();
    (fit.rms, fit.max) = rms_max(&inlier_res);
    let outliers = (0..n).filter(|&i| !inliers[i]).collect();
    Ok(RobustFit {
        fit,
        inliers,
        outliers,
        iterations: rounds,
    })
}

/// Residuals of a map on the points.
fn evaluate(map: PlanarMap, pixels: &[Point2<f64>], robot: &[Point2<f64>]) -> MapFit {
    let residuals: Vec<f64> = pixels
        .iter()
        .zip(robot)
        .map(|(p, r)| (map.apply(p) - r).norm())
        .collect();
    let (rms, max) = rms_max(&residuals);
    MapFit {
        map,
        residuals,
        rms,
        max,
    }
}

fn rms_max(r: &[f64]) -> (f64, f64) {
    if r.is_empty() {
        return (0.0, 0.0);
    }
    let ss: f64 = r.iter().map(|v| v * v).sum();
    (
        (ss / r.len() as f64).sqrt(),
        r.iter().cloned().fold(0.0, f64::max),
    )
}

fn validate(pixels: &[Point2<f64>], robot: &[Point2<f64>], model: MapModel) -> Result<()> {
    if pixels.len() != robot.len() {
        return Err(CalibError::WrongLength {
            what: "robot points (one per pixel point)",
            expected: pixels.len(),
            got: robot.len(),
        });
    }
    let need = model.required_points();
    if pixels.len() < need {
        return Err(CalibError::TooFew {
            what: model.name(),
            unit: "points",
            needed: need,
            got: pixels.len(),
        });
    }
    for (what, pts) in [("pixel point", pixels), ("robot point", robot)] {
        if let Some(i) = pts
            .iter()
            .position(|p| !(p.x.is_finite() && p.y.is_finite()))
        {
            return Err(CalibError::NonFinite { what, index: i });
        }
    }
    check_spread(pixels, robot, model)
}

/// Duplicate and collinearity checks on both point sets.
fn check_spread(pixels: &[Point2<f64>], robot: &[Point2<f64>], model: MapModel) -> Result<()> {
    for (what, pts) in [("pixel", pixels), ("robot", robot)] {
        let t = Normalizer::new(pts, None);
        let tol = DUPLICATE_TOL / t.scale;
        for i in 0..pts.len() {
            for j in i + 1..pts.len() {
                if (pts[i] - pts[j]).norm() <= tol {
                    return Err(CalibError::Degenerate {
                        what: model.name(),
                        reason: format!("{what} points {i} and {j} coincide"),
                    });
                }
            }
        }
        if pts.len() >= 3 {
            // Scatter of the normalised points: one direction only means one line.
            let mut s = Matrix2::zeros();
            for p in pts {
                let v = t.apply(p);
                s += v * v.transpose();
            }
            let e = s.symmetric_eigenvalues();
            let (lo, hi) = (e.min(), e.max());
            if lo <= RANK_TOL * hi {
                return Err(CalibError::Degenerate {
                    what: model.name(),
                    reason: format!("the {what} points are collinear"),
                });
            }
        }
    }
    Ok(())
}

/// Hartley conditioning: `v = scale (p - centroid)`, mean distance √2.
struct Normalizer {
    centroid: Vector2<f64>,
    scale: f64,
}

impl Normalizer {
    fn new(pts: &[Point2<f64>], w: Option<&[f64]>) -> Self {
        let weight = |i: usize| w.map_or(1.0, |w| w[i]);
        let wsum: f64 = (0..pts.len())
            .map(weight)
            .sum::<f64>()
            .max(f64::MIN_POSITIVE);
        let centroid = pts
            .iter()
            .enumerate()
            .fold(Vector2::zeros(), |acc, (i, p)| acc + p.coords * weight(i))
            / wsum;
        let mean = pts
            .iter()
            .enumerate()
            .map(|(i, p)| (p.coords - centroid).norm() * weight(i))
            .sum::<f64>()
            / wsum;
        let scale = if mean > 0.0 {
            std::f64::consts::SQRT_2 / mean
        } else {
            1.0
        };
        Self { centroid, scale }
    }

    fn apply(&self, p: &Point2<f64>) -> Vector2<f64> {
        (p.coords - self.centroid) * self.scale
    }

    /// The conditioning as a homogeneous matrix.
    fn matrix(&self) -> Matrix3<f64> {
        let s = self.scale;
        Matrix3::new(
            s,
            0.0,
            -s * self.centroid.x,
            0.0,
            s,
            -s * self.centroid.y,
            0.0,
            0.0,
            1.0,
        )
    }

    /// The inverse of [`Normalizer::matrix`].
    fn inverse_matrix(&self) -> Matrix3<f64> {
        let s = 1.0 / self.scale;
        Matrix3::new(
            s,
            0.0,
            self.centroid.x,
            0.0,
            s,
            self.centroid.y,
            0.0,
            0.0,
            1.0,
        )
    }
}

/// Least-squares solution of `a x = b` by SVD with a rank check.
fn lstsq(a: DMatrix<f64>, b: DVector<f64>, what: &'static str) -> Result<DVector<f64>> {
    let svd = a.svd(true, true);
    let s = &svd.singular_values;
    let (hi, lo) = (s.max(), s.min());
    if lo.is_nan() || lo <= RANK_TOL * hi {
        return Err(CalibError::Degenerate {
            what,
            reason: format!("the system is rank deficient (singular values {hi:.3e} .. {lo:.3e})"),
        });
    }
    svd.solve(&b, 0.0).map_err(|e| CalibError::Degenerate {
        what,
        reason: e.to_string(),
    })
}

/// Weighted least-squares fit in normalised coordinates (inputs already validated).
fn solve(
    pixels: &[Point2<f64>],
    robot: &[Point2<f64>],
    weights: Option<&[f64]>,
    model: MapModel,
) -> Result<PlanarMap> {
    let n = pixels.len();
    let tp = Normalizer::new(pixels, weights);
    let tr = Normalizer::new(robot, weights);
    let sw = |i: usize| weights.map_or(1.0, |w| w[i].sqrt());
    let what = model.name();
    let hn = match model {
        MapModel::Affine => {
            // Normal equations of `[x y 1] (a b c)ᵀ = x'` (and y') in normalised coordinates:
            // well scaled, so the 3 x 3 system loses nothing against an SVD of the stacked rows.
            let mut m = Matrix3::zeros();
            let mut rhs = nalgebra::Matrix3x2::zeros();
            for i in 0..n {
                let (p, r) = (tp.apply(&pixels[i]), tr.apply(&robot[i]));
                let w = weights.map_or(1.0, |w| w[i]);
                let v = Vector3::new(p.x, p.y, 1.0);
                m += v * v.transpose() * w;
                rhs += v * r.transpose() * w;
            }
            let e = m.symmetric_eigenvalues();
            let (hi, lo) = (e.max(), e.min());
            // Eigenvalues of MᵀM are squared singular values of the stacked rows.
            if lo.is_nan() || lo <= RANK_TOL * hi {
                return Err(CalibError::Degenerate {
                    what,
                    reason: format!(
                        "the system is rank deficient (singular values {:.3e} .. {:.3e})",
                        hi.sqrt(),
                        lo.max(0.0).sqrt()
                    ),
                });
            }
            let x = m
                .cholesky()
                .map(|c| c.solve(&rhs))
                .ok_or_else(|| CalibError::Degenerate {
                    what,
                    reason: "the normal equations are not positive definite".into(),
                })?;
            Matrix3::new(
                x[(0, 0)],
                x[(1, 0)],
                x[(2, 0)],
                x[(0, 1)],
                x[(1, 1)],
                x[(2, 1)],
                0.0,
                0.0,
                1.0,
            )
        }
        MapModel::Similarity => {
            let mut best: Option<(f64, Matrix3<f64>)> = None;
            for mirror in [false, true] {
                // proper:    x' = a x - b y + c,  y' = b x + a y + d
                // reflected: x' = a x + b y + c,  y' = b x - a y + d
                let m = if mirror { -1.0 } else { 1.0 };
                let mut a = DMatrix::zeros(2 * n, 4);
                let mut b = DVector::zeros(2 * n);
                for i in 0..n {
                    let (p, r, w) = (tp.apply(&pixels[i]), tr.apply(&robot[i]), sw(i));
                    a[(2 * i, 0)] = w * p.x;
                    a[(2 * i, 1)] = -m * w * p.y;
                    a[(2 * i, 2)] = w;
                    b[2 * i] = w * r.x;
                    a[(2 * i + 1, 0)] = m * w * p.y;
                    a[(2 * i + 1, 1)] = w * p.x;
                    a[(2 * i + 1, 3)] = w;
                    b[2 * i + 1] = w * r.y;
                }
                let x = lstsq(a.clone(), b.clone(), what)?;
                let sse = (a * &x - b).norm_squared();
                let h = Matrix3::new(x[0], -m * x[1], x[2], x[1], m * x[0], x[3], 0.0, 0.0, 1.0);
                if best.as_ref().is_none_or(|(s, _)| sse < *s) {
                    best = Some((sse, h));
                }
            }
            best.map(|(_, h)| h).unwrap_or_else(Matrix3::identity)
        }
        MapModel::Homography => {
            // Direct linear transform; padded with zero rows so that the SVD has all nine
            // right singular vectors.
            let rows = (2 * n).max(9);
            let mut a = DMatrix::zeros(rows, 9);
            for i in 0..n {
                let (p, r, w) = (tp.apply(&pixels[i]), tr.apply(&robot[i]), sw(i));
                let ph = [p.x * w, p.y * w, w];
                for k in 0..3 {
                    a[(2 * i, 3 + k)] = -ph[k];
                    a[(2 * i, 6 + k)] = r.y * ph[k];
                    a[(2 * i + 1, k)] = ph[k];
                    a[(2 * i + 1, 6 + k)] = -r.x * ph[k];
                }
            }
            let svd = a.svd(false, true);
            let vt = svd.v_t.as_ref().ok_or_else(|| CalibError::Degenerate {
                what,
                reason: "SVD failed".into(),
            })?;
            let s = &svd.singular_values;
            let mut order: Vec<usize> = (0..s.len()).collect();
            order.sort_by(|&i, &j| s[i].total_cmp(&s[j]));
            let (smallest, second) = (order[0], order[1]);
            if s[second].is_nan() || s[second] <= RANK_TOL * s.max() {
                return Err(CalibError::Degenerate {
                    what,
                    reason: "the homography is not unique (three or more points on a line)".into(),
                });
            }
            let h = vt.row(smallest);
            Matrix3::new(h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], h[8])
        }
    };
    let mut h = tr.inverse_matrix() * hn * tp.matrix();
    if model == MapModel::Homography {
        let scale = h.abs().max();
        if h[(2, 2)].abs() > 1e-12 * scale {
            h /= h[(2, 2)];
        } else {
            h /= scale;
        }
    } else {
        h.set_row(2, &nalgebra::RowVector3::new(0.0, 0.0, 1.0));
    }
    if h.iter().any(|v| !v.is_finite()) {
        return Err(CalibError::Degenerate {
            what,
            reason: "the fitted map is not finite".into(),
        });
    }
    Ok(PlanarMap { model, h })
}
