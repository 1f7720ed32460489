//! Interpolating uniform cubic B-spline (eqs. 8–11) with collision repair.
//!
//! The paper back-calculates control vertices from the path points ("type-value points") so that
//! the curve passes through them, then evaluates each span with the matrix form of eq. 11. With
//! data points `Q_0..Q_m` and control points `P_0..P_{m+2}`, span `i` starts at
//! `(P_i + 4 P_{i+1} + P_{i+2}) / 6 = Q_i`. The two missing conditions are chosen as natural
//! ends (zero second derivative), which gives `P_1 = Q_0`, `P_{m+1} = Q_m`, `P_0 = 2 P_1 - P_2`,
//! `P_{m+2} = 2 P_{m+1} - P_m`, and a tridiagonal (1, 4, 1) system for the interior control
//! points, solved by the Thomas algorithm.
//!
//! Repair (the paper only says that the curve must avoid obstacles): the curve is sampled
//! `samples_per_span` times per span and every sample edge is re-checked. The span between
//! `Q_i` and `Q_{i+1}` that collides gets the midpoint of that (collision-free) polyline edge as
//! an extra data point, which pulls the curve toward the edge; this repeats up to `max_repairs`
//! rounds. Spans still colliding after that are replaced by the straight edge `Q_i Q_{i+1}`
//! itself, so the returned path is always collision-free when the input polyline was.

use serde::{Deserialize, Serialize};

/// Which B-spline.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SmoothingMode {
    /// The paper's (§2.2.3): the curve interpolates the path's states (control vertices
    /// back-calculated). Smooth through every state, hence never shorter than the path.
    #[default]
    Interpolate,
    /// The path is the control polygon, corners are cut (`postprocess::corner`): never longer
    /// than the path, and only the spans around corners need collision checks. `fraction`
    /// (<= 0.5) of the shorter adjacent edge is used per corner.
    CornerCut {
        /// Share of the shorter adjacent edge a corner may use.
        fraction: f64,
    },
}

/// Smoothing settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Smoothing {
    /// Curve samples per span (>= 1); the output polyline has this many edges per span.
    pub samples_per_span: usize,
    /// Interpolate: rounds of midpoint insertion before a colliding span falls back to its
    /// straight edge. Corner cut: halvings of a colliding corner before it is made sharp.
    pub max_repairs: usize,
    /// Interpolating (the paper) or corner-cutting.
    #[serde(default)]
    pub mode: SmoothingMode,
}

impl Default for Smoothing {
    /// The paper's interpolating spline, 8 samples per span, 4 repair rounds.
    fn default() -> Self {
        Self {
            samples_per_span: 8,
            max_repairs: 4,
            mode: SmoothingMode::Interpolate,
        }
    }
}

impl Smoothing {
    /// Corner cutting with `fraction` of the shorter adjacent edge, 8 samples per curved span,
    /// 3 halvings before a corner is left sharp.
    pub fn corner_cut(fraction: f64) -> Self {
        Self {
            samples_per_span: 8,
            max_repairs: 3,
            mode: SmoothingMode::CornerCut { fraction },
        }
    }

    /// Smooth `path` with these settings.
    pub fn apply<const N: usize>(
        &self,
        path: &[[f64; N]],
        motion_valid: &mut impl FnMut(&[f64; N], &[f64; N]) -> bool,
    ) -> Vec<[f64; N]> {
        match self.mode {
            SmoothingMode::Interpolate => smooth_bspline(path, self, motion_valid),
            SmoothingMode::CornerCut { fraction } => super::corner::smooth_corners(
                path,
                fraction,
                self.samples_per_span,
                self.max_repairs,
                motion_valid,
            ),
        }
    }
}

/// A uniform cubic B-spline that interpolates its data points.
#[derive(Debug, Clone, PartialEq)]
pub struct BSplineCurve<const N: usize> {
    control: Vec<[f64; N]>,
}

impl<const N: usize> BSplineCurve<N> {
    /// The interpolating curve through `points` (at least two).
    pub fn interpolate(points: &[[f64; N]]) -> Option<Self> {
        if points.len() < 2 {
            return None;
        }
        let m = points.len() - 1;
        let mut control = vec![[0.0; N]; m + 3];
        control[1] = points[0];
        control[m + 1] = points[m];
        // Unknowns x_k = P_{k+1}, k = 1..m-1: x_{k-1} + 4 x_k + x_{k+1} = 6 Q_k.
        let n = m.saturating_sub(1);
        if n > 0 {
            let mut c_prime = vec![0.0; n];
            let mut d = vec![[0.0; N]; n];
            for k in 0..n {
                let mut rhs = points[k + 1].map(|v| 6.0 * v);
                if k == 0 {
                    for (r, q) in rhs.iter_mut().zip(&points[0]) {
                        *r -= q;
                    }
                }
                if k == n - 1 {
                    for (r, q) in rhs.iter_mut().zip(&points[m]) {
                        *r -= q;
                    }
                }
                let (denom, prev) = if k == 0 {
                    (4.0, [0.0; N])
                } else {
                    (4.0 - c_prime[k - 1], d[k - 1])
                };
                c_prime[k] = 1.0 / denom;
                for i in 0..N {
                    d[k][i] = (rhs[i] - prev[i]) / denom;
                }
            }
            for k in (0..n).rev() {
                let mut x = d[k];
                if k + 1 < n {
                    for i in 0..N {
                        x[i] -= c_prime[k] * control[k + 3][i];
                    }
                }
                control[k + 2] = x;
            }
        }
        for i in 0..N {
            control[0][i] = 2.0 * control[1][i] - control[2][i];
            control[m + 2][i] = 2.0 * control[m + 1][i] - control[m][i];
        }
        Some(Self { control })
    }

    /// Number of spans (data points minus one).
    pub fn spans(&self) -> usize {
        self.control.len() - 3
    }

    /// The point of span `i` at `t in [0, 1]` (eq. 11).
    pub fn eval(&self, span: usize, t: f64) -> [f64; N] {
        let (t2, t3) = (t * t, t * t * t);
        let b = [
            (-t3 + 3.0 * t2 - 3.0 * t + 1.0) / 6.0,
            (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0,
            (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0,
            t3 / 6.0,
        ];
        let mut p = [0.0; N];
        for (k, bk) in b.iter().enumerate() {
            let c = &self.control[span + k];
            for i in 0..N {
                p[i] += bk * c[i];
            }
        }
        p
    }
}

/// Smooth a collision-free polyline into a sampled, collision-checked B-spline (see the module
/// docs for the repair rule). Paths of two points are returned unchanged.
pub fn smooth_bspline<const N: usize>(
    path: &[[f64; N]],
    settings: &Smoothing,
    motion_valid: &mut impl FnMut(&[f64; N], &[f64; N]) -> bool,
) -> Vec<[f64; N]> {
    if path.len() <= 2 {
        return path.to_vec();
    }
    let samples = settings.samples_per_span.max(1);
    let mut data = path.to_vec();
    let mut round = 0;
    loop {
        let Some(curve) = BSplineCurve::interpolate(&data) else {
            return path.to_vec();
        };
        let last_round = round == settings.max_repairs;
        let mut out = vec![data[0]];
        let mut colliding = Vec::new();
        for span in 0..curve.spans() {
            let start = out.len();
            let mut ok = true;
            for k in 1..=samples {
                let p = if k == samples {
                    data[span + 1]
                } else {
                    curve.eval(span, k as f64 / samples as f64)
                };
                if ok && !motion_valid(&out[out.len() - 1], &p) {
                    ok = false;
                }
                out.push(p);
            }
            if !ok {
                colliding.push(span);
                if last_round {
                    out.truncate(start);
                    out.push(data[span + 1]);
                }
            }
        }
        if colliding.is_empty() || last_round {
            return out;
        }
        for &span in colliding.iter().rev() {
            let mid = std::array::from_fn(|i| 0.5 * (data[span][i] + data[span + 1][i]));
            data.insert(span + 1, mid);
        }
        round += 1;
    }
}
