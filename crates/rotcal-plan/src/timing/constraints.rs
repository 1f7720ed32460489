//! The limits along the discretised path as constraints on the path acceleration `a = s̈` and
//! the squared path speed `b = ṡ²`, and the per-sample feasibility diagnosis.
//!
//! With `q̇ = q' ṡ` and `q̈ = q' s̈ + q'' ṡ²`, at every grid sample `s_k`:
//! - joint velocity `|q'_i| √b ≤ v_i` gives `b ≤ (v_i / |q'_i|)²`;
//! - joint acceleration gives `−α_i ≤ q'_i a + q''_i b ≤ α_i`;
//! - joint torque `τ = M(q) q̈ + C(q, q̇) q̇ + g(q) = m a + c b + g` with `m = M(q) q'`,
//!   `c = M(q) q'' + C(q, q') q'` (since `C(q, q̇) q̇` is quadratic in `q̇`) and `g = g(q)`
//!   gives `−τ_i − g_i ≤ m_i a + c_i b ≤ τ_i − g_i`.
//!
//! `C(q, q') q'` is read off the core's `nonlinear_effects(q, q') − gravity_torque(q)`.

use rotcal_core::{DynamicsData, Robot};

use super::{JointPath, Result};

/// What a constraint row limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RowKind {
    /// Acceleration of joint `i`.
    Acceleration(usize),
    /// Torque of joint `i`.
    Torque(usize),
}

/// One linear constraint `lo ≤ alpha a + beta b ≤ hi` at a sample.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Row {
    pub alpha: f64,
    pub beta: f64,
    pub lo: f64,
    pub hi: f64,
}

/// Path samples on a uniform grid with their constraints.
#[derive(Debug, Clone)]
pub(crate) struct PathConstraints {
    pub dof: usize,
    /// Grid spacing `Δs`.
    pub ds: f64,
    /// Grid parameters `s_k`, `k = 0..=K`.
    pub s: Vec<f64>,
    /// `q(s_k)`, `q'(s_k)`, `q''(s_k)`, row-major (samples x dof).
    pub q: Vec<f64>,
    pub dq: Vec<f64>,
    pub ddq: Vec<f64>,
    /// Upper bound of `b` from the velocity limits (`∞` when none applies).
    pub b_max: Vec<f64>,
    /// What each of the `kinds.len()` rows of a sample limits.
    pub kinds: Vec<RowKind>,
    /// Rows, sample-major (samples x kinds.len()).
    pub rows: Vec<Row>,
    /// Gravity torque per sample (samples x dof) when torque rows are present.
    pub gravity: Vec<f64>,
}

impl PathConstraints {
    /// Samples `path` at `samples` uniformly spaced parameters and adds the velocity and
    /// acceleration constraints (limits already validated; infinite ones are left out).
    pub fn kinematic(
        path: &JointPath,
        samples: usize,
        velocity: &[f64],
        acceleration: &[f64],
    ) -> Self {
        let dof = path.dof();
        let intervals = samples - 1;
        let ds = path.length() / intervals as f64;
        let s: Vec<f64> = (0..samples)
            .map(|k| {
                if k == intervals {
                    path.length()
                } else {
                    k as f64 * ds
                }
            })
            .collect();
        let (mut q, mut dq, mut ddq) = (
            vec![0.0; samples * dof],
            vec![0.0; samples * dof],
            vec![0.0; samples * dof],
        );
        for (k, &sk) in s.iter().enumerate() {
            let r = k * dof..(k + 1) * dof;
            path.evaluate(
                sk,
                &mut q[r.clone()],
                &mut dq[r.clone()],
                &mut ddq[r.clone()],
            );
        }
        let b_max = dq
            .chunks_exact(dof)
            .map(|d| {
                d.iter()
                    .zip(velocity)
                    .filter(|(di, v)| di.abs() > 0.0 && v.is_finite())
                    .map(|(di, v)| (v / di) * (v / di))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let limited: Vec<usize> = (0..dof).filter(|&i| acceleration[i].is_finite()).collect();
        let mut rows = Vec::with_capacity(samples * limited.len());
        for k in 0..samples {
            for &i in &limited {
                rows.push(Row {
                    alpha: dq[k * dof + i],
                    beta: ddq[k * dof + i],
                    lo: -acceleration[i],
                    hi: acceleration[i],
                });
            }
        }
        Self {
            dof,
            ds,
            s,
            q,
            dq,
            ddq,
            b_max,
            kinds: limited.into_iter().map(RowKind::Acceleration).collect(),
            rows,
            gravity: Vec::new(),
        }
    }

    /// Adds the torque constraints `|τ_i| ≤ torque[i]` of the rigid-body model of `robot`
    /// (gravity and payload from `data`; friction and external wrench are not modelled).
    pub fn add_torque(
        &mut self,
        robot: &Robot,
        data: &mut DynamicsData,
        torque: &[f64],
    ) -> Result<()> {
        let dof = self.dof;
        let samples = self.s.len();
        let old_kinds = std::mem::take(&mut self.kinds);
        let limited: Vec<usize> = (0..dof).filter(|&i| torque[i].is_finite()).collect();
        let per = old_kinds.len() + limited.len();
        let mut rows = Vec::with_capacity(samples * per);
        let mut gravity = vec![0.0; samples * dof];
        let (mut m, mut c) = (vec![0.0; dof], vec![0.0; dof]);
        for k in 0..samples {
            let r = k * dof..(k + 1) * dof;
            let (q, dq, ddq) = (
                &self.q[r.clone()],
                &self.dq[r.clone()],
                &self.ddq[r.clone()],
            );
            let mass = robot.mass_matrix(q, data)?;
            for i in 0..dof {
                m[i] = (0..dof).map(|j| mass[(i, j)] * dq[j]).sum();
                c[i] = (0..dof).map(|j| mass[(i, j)] * ddq[j]).sum();
            }
            let h = robot.nonlinear_effects(q, dq, data)?;
            for (ci, hi) in c.iter_mut().zip(h) {
                *ci += hi;
            }
            let g = robot.gravity_torque(q, data)?;
            gravity[r].copy_from_slice(g);
            for (ci, gi) in c.iter_mut().zip(g) {
                *ci -= gi;
            }
            rows.extend_from_slice(&self.rows[k * old_kinds.len()..(k + 1) * old_kinds.len()]);
            for &i in &limited {
                let gi = gravity[k * dof + i];
                rows.push(Row {
                    alpha: m[i],
                    beta: c[i],
                    lo: -torque[i] - gi,
                    hi: torque[i] - gi,
                });
            }
        }
        self.kinds = old_kinds;
        self.kinds.extend(limited.into_iter().map(RowKind::Torque));
        self.rows = rows;
        self.gravity = gravity;
        Ok(())
    }

    /// Number of grid samples.
    pub fn samples(&self) -> usize {
        self.s.len()
    }

    /// The rows of sample `k`.
    pub fn sample_rows(&self, k: usize) -> &[Row] {
        let per = self.kinds.len();
        &self.rows[k * per..(k + 1) * per]
    }

    /// Why no `(a, b)` with `b` in `[b_lo, b_hi]` meets the rows of sample `k` on its own, or
    /// `None` when some does. Exact: the admissible `a` interval for a given `b` is bounded by
    /// lines in `b`, so its width is concave and piecewise linear; it is maximised over the
    /// interval ends and the lines' crossings.
    pub fn infeasibility(&self, k: usize, b_lo: f64, b_hi: f64) -> Option<String> {
        let rows = self.sample_rows(k);
        let scale = rows
            .iter()
            .map(|r| r.lo.abs().max(r.hi.abs()))
            .fold(1.0, f64::max);
        let tol = 1e-9 * scale;
        let (mut lo_b, mut hi_b) = (b_lo, b_hi.min(self.b_max[k]));
        // Lines `p + slope b` bounding `a` from below and above.
        let mut lower: Vec<(f64, f64)> = Vec::new();
        let mut upper: Vec<(f64, f64)> = Vec::new();
        for r in rows {
            if r.alpha.abs() <= 1e-12 * (1.0 + r.beta.abs()) {
                if r.beta.abs() <= 1e-300 {
                    if r.lo > tol || r.hi < -tol {
                        return Some(self.reason(k));
                    }
                } else {
                    let (x, y) = (r.lo / r.beta, r.hi / r.beta);
                    lo_b = lo_b.max(x.min(y));
                    hi_b = hi_b.min(x.max(y));
                }
                continue;
            }
            let l = (r.lo / r.alpha, -r.beta / r.alpha);
            let u = (r.hi / r.alpha, -r.beta / r.alpha);
            if r.alpha > 0.0 {
                lower.push(l);
                upper.push(u);
            } else {
                lower.push(u);
                upper.push(l);
            }
        }
        if lo_b > hi_b + 1e-12 * (1.0 + hi_b.abs()) {
            return Some(self.reason(k));
        }
        let width = |b: f64| {
            let up = upper
                .iter()
                .map(|(p, m)| p + m * b)
                .fold(f64::INFINITY, f64::min);
            let low = lower
                .iter()
                .map(|(p, m)| p + m * b)
                .fold(f64::NEG_INFINITY, f64::max);
            up - low
        };
        let lines: Vec<(f64, f64)> = lower.iter().chain(&upper).copied().collect();
        let mut candidates = vec![lo_b];
        if hi_b.is_finite() {
            candidates.push(hi_b);
        }
        let mut last = lo_b;
        for (i, &(p1, m1)) in lines.iter().enumerate() {
            for &(p2, m2) in &lines[i + 1..] {
                if (m1 - m2).abs() > 1e-300 {
                    let b = (p2 - p1) / (m1 - m2);
                    if b > lo_b && b < hi_b {
                        candidates.push(b);
                        last = last.max(b);
                    }
                }
            }
        }
        if !hi_b.is_finite() {
            // Past the last crossing the width is linear: probe it further out.
            candidates.push(last + 1.0 + last.abs());
        }
        let a_tol = tol * lines.iter().map(|l| l.1.abs()).fold(1.0, f64::max);
        if candidates.iter().any(|&b| width(b) >= -a_tol) {
            None
        } else {
            Some(self.reason(k))
        }
    }

    /// A message naming what makes sample `k` infeasible, as far as it can be told apart.
    fn reason(&self, k: usize) -> String {
        let dof = self.dof;
        for (kind, r) in self.kinds.iter().zip(self.sample_rows(k)) {
            if let RowKind::Torque(i) = *kind {
                let g = self.gravity[k * dof + i];
                let limit = r.hi + g;
                if g.abs() > limit {
                    return format!(
                        "holding joint {i} against gravity takes {g:.4} N·m, above its torque \
                         limit {limit:.4} N·m (and no path acceleration within the other \
                         limits makes up for it)"
                    );
                }
            }
        }
        "no path speed and acceleration meet the velocity, acceleration and torque limits \
         (and the boundary speed) at this sample"
            .to_string()
    }
}
