//! The geometric path `q(s)`: a natural cubic spline through joint-space waypoints,
//! parameterised by cumulative chord length.

use super::{check_finite, Result, TimingError};

/// A joint path `q(s)`, `s ∈ [0, length]`, through waypoints.
///
/// Parameterisation: the knots are the cumulative joint-space chord lengths
/// `s_j = Σ ‖w_{l+1} − w_l‖₂` (rad for revolute joints), so `‖q'(s)‖ ≈ 1` and the path speed
/// `ṡ` is roughly the joint-space speed. Between knots every joint follows a natural cubic
/// spline (zero second derivative at both ends) through all waypoints; `q`, `q'` and `q''`
/// are continuous and evaluated analytically. Two waypoints give a straight line.
///
/// ```
/// use rotcal_plan::timing::JointPath;
/// let path = JointPath::through_waypoints(&[0.0, 0.0, 3.0, 4.0], 2).unwrap();
/// assert!((path.length() - 5.0).abs() < 1e-12);
/// let (mut q, mut dq, mut ddq) = ([0.0; 2], [0.0; 2], [0.0; 2]);
/// path.evaluate(2.5, &mut q, &mut dq, &mut ddq);
/// assert!((q[0] - 1.5).abs() < 1e-12 && (dq[1] - 0.8).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JointPath {
    dof: usize,
    /// Knot parameters `s_j` (cumulative chord length), strictly increasing, `knots[0] = 0`.
    knots: Vec<f64>,
    /// Waypoints, row-major (knots x dof).
    points: Vec<f64>,
    /// Second derivatives `q''(s_j)`, row-major (knots x dof).
    moments: Vec<f64>,
}

impl JointPath {
    /// The natural cubic spline through `waypoints` (row-major, `N x dof`, `N ≥ 2`).
    /// Consecutive waypoints must differ (a zero chord has no parameter interval).
    pub fn through_waypoints(waypoints: &[f64], dof: usize) -> Result<Self> {
        if dof == 0 || waypoints.len() < 2 * dof || !waypoints.len().is_multiple_of(dof) {
            return Err(TimingError::InvalidArgument(format!(
                "a path needs at least 2 waypoints of at least 1 joint as a row-major N x dof \
                 array; got {} values for {dof} joints",
                waypoints.len()
            )));
        }
        check_finite("waypoint value", waypoints)?;
        let n = waypoints.len() / dof;
        let row = |k: usize| &waypoints[k * dof..(k + 1) * dof];
        let mut knots = Vec::with_capacity(n);
        knots.push(0.0);
        for k in 1..n {
            let chord = row(k)
                .iter()
                .zip(row(k - 1))
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            if chord <= 1e-12 * (1.0 + knots[k - 1]) {
                return Err(TimingError::InvalidArgument(format!(
                    "waypoints {} and {k} coincide: the path has a zero-length segment",
                    k - 1
                )));
            }
            knots.push(knots[k - 1] + chord);
        }
        let moments = natural_moments(&knots, waypoints, dof);
        Ok(Self {
            dof,
            knots,
            points: waypoints.to_vec(),
            moments,
        })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The path length `s_end` (sum of the waypoint chords).
    pub fn length(&self) -> f64 {
        self.knots[self.knots.len() - 1]
    }

    /// The knot parameters `s_j` of the waypoints.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Writes `q(s)`, `q'(s)` and `q''(s)` into the first [`JointPath::dof`] entries of `q`,
    /// `dq` and `ddq`. `s` is clamped to `[0, length]`. Does not allocate.
    pub fn evaluate(&self, s: f64, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]) {
        let n = self.knots.len();
        let s = if s.is_nan() {
            0.0
        } else {
            s.clamp(0.0, self.length())
        };
        let k = (self.knots.partition_point(|&x| x <= s).max(1) - 1).min(n - 2);
        let h = self.knots[k + 1] - self.knots[k];
        let wb = (s - self.knots[k]) / h;
        let wa = 1.0 - wb;
        let dof = self.dof;
        for j in 0..dof {
            let (y0, y1) = (self.points[k * dof + j], self.points[(k + 1) * dof + j]);
            let (m0, m1) = (self.moments[k * dof + j], self.moments[(k + 1) * dof + j]);
            q[j] = wa * y0
                + wb * y1
                + ((wa * wa * wa - wa) * m0 + (wb * wb * wb - wb) * m1) * h * h / 6.0;
            dq[j] = (y1 - y0) / h - (3.0 * wa * wa - 1.0) / 6.0 * h * m0
                + (3.0 * wb * wb - 1.0) / 6.0 * h * m1;
            ddq[j] = wa * m0 + wb * m1;
        }
    }
}

/// Second derivatives of the natural cubic spline through `points` (row-major) at `knots`,
/// by the Thomas algorithm on the interior equations (zero at both ends).
fn natural_moments(knots: &[f64], points: &[f64], dof: usize) -> Vec<f64> {
    let n = knots.len();
    let mut moments = vec![0.0; n * dof];
    if n < 3 {
        return moments;
    }
    let h: Vec<f64> = knots.windows(2).map(|w| w[1] - w[0]).collect();
    // Unknowns M_1 .. M_{n-2}; row i (knot k = i + 1):
    // h[k-1] M_{k-1} + 2 (h[k-1] + h[k]) M_k + h[k] M_{k+1} = 6 (slope_k − slope_{k-1}).
    let m = n - 2;
    let (mut c_prime, mut d_prime) = (vec![0.0; m], vec![0.0; m]);
    for j in 0..dof {
        let y = |k: usize| points[k * dof + j];
        for i in 0..m {
            let k = i + 1;
            let (lower, diag, upper) = (h[k - 1], 2.0 * (h[k - 1] + h[k]), h[k]);
            let rhs = 6.0 * ((y(k + 1) - y(k)) / h[k] - (y(k) - y(k - 1)) / h[k - 1]);
            let (denom, prev_d) = if i == 0 {
                (diag, 0.0)
            } else {
                (diag - lower * c_prime[i - 1], d_prime[i - 1])
            };
            c_prime[i] = upper / denom;
            d_prime[i] = (rhs - lower * prev_d) / denom;
        }
        let mut next = 0.0;
        for i in (0..m).rev() {
            let value = d_prime[i] - c_prime[i] * next;
            moments[(i + 1) * dof + j] = value;
            next = value;
        }
    }
    moments
}
