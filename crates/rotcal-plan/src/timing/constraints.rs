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

use rotcal_core::{DynamicsOptions, Robot};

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

/// One half-plane `alpha a + beta b ≤ bound` of a sample's admissible `(a, b)` set.
#[derive(Debug, Clone, Copy)]
pub(crate) struct HalfPlane {
    pub alpha: f64,
    pub beta: f64,
    pub bound: f64,
}

/// Path samples on a uniform grid with their constraints.
#[derive(Debug, Clone)]
pub(crate) struct PathConstraints {
    pub dof: usize,
    /// Grid parameters `s_k`, `k = 0..=K`, strictly increasing (uniform unless refined).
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
    /// Samples `path` at the grid parameters `s` and adds the velocity and acceleration
    /// constraints (limits already validated; infinite ones are left out).
    pub fn kinematic(
        path: &JointPath,
        s: Vec<f64>,
        velocity: &[f64],
        acceleration: &[f64],
    ) -> Self {
        let dof = path.dof();
        let samples = s.len();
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
    /// (gravity and payload from `dynamics`; friction and external wrench are not modelled).
    pub fn add_torque(
        &mut self,
        robot: &Robot,
        dynamics: &DynamicsOptions,
        torque: &[f64],
    ) -> Result<()> {
        let data = &mut robot.dynamics_data();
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
            let mass = robot.mass_matrix(q, dynamics, data)?;
            for i in 0..dof {
                m[i] = (0..dof).map(|j| mass[(i, j)] * dq[j]).sum();
                c[i] = (0..dof).map(|j| mass[(i, j)] * ddq[j]).sum();
            }
            let h = robot.nonlinear_effects(q, dq, dynamics, data)?;
            for (ci, hi) in c.iter_mut().zip(h) {
                *ci += hi;
            }
            let g = robot.gravity_torque(q, dynamics, data)?;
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

    /// Sample `k`'s rows as half-planes with unit normals (in `(a, b)`), followed by the bounds
    /// `b_lo ≤ b ≤ min(b_hi, b_max,k)`; also returns how many come from rows.
    fn half_planes(&self, k: usize, b_lo: f64, b_hi: f64) -> (Vec<HalfPlane>, usize) {
        let mut planes = Vec::with_capacity(2 * self.kinds.len() + 2);
        // A row whose normal is negligible against its bound is a constant condition: it
        // holds everywhere (left out) or nowhere (an impossible half-plane `0 ≤ −1`).
        let push = |planes: &mut Vec<HalfPlane>, alpha: f64, beta: f64, bound: f64| {
            let norm = alpha.hypot(beta);
            if norm <= 1e-9 * bound.abs() || norm == 0.0 {
                if bound < 0.0 {
                    planes.push(HalfPlane {
                        alpha: 0.0,
                        beta: 0.0,
                        bound: -1.0,
                    });
                }
                return;
            }
            planes.push(HalfPlane {
                alpha: alpha / norm,
                beta: beta / norm,
                bound: bound / norm,
            });
        };
        for r in self.sample_rows(k) {
            if r.hi.is_finite() {
                push(&mut planes, r.alpha, r.beta, r.hi);
            }
            if r.lo.is_finite() {
                push(&mut planes, -r.alpha, -r.beta, -r.lo);
            }
        }
        let rows = planes.len();
        push(&mut planes, 0.0, -1.0, -b_lo);
        let b_hi = b_hi.min(self.b_max[k]);
        if b_hi.is_finite() {
            push(&mut planes, 0.0, 1.0, b_hi);
        }
        (planes, rows)
    }

    /// The half-planes of sample `k`'s rows (unit normals) that bound its admissible set
    /// `P_k = {(a, b): rows hold, 0 ≤ b ≤ b_max,k}`, the others dropped. Exact: a half-plane
    /// whose boundary line misses a non-empty convex `P_k` cannot change it (a point of the
    /// enlarged set outside the half-plane would join a point of `P_k` by a segment crossing
    /// the line inside the enlarged set, hence inside `P_k`). An empty `P_k` keeps every
    /// half-plane, so that the solver sees the infeasibility.
    pub fn bounding_half_planes(&self, k: usize) -> Vec<HalfPlane> {
        let (mut planes, rows) = self.half_planes(k, 0.0, f64::INFINITY);
        let keep: Vec<bool> = (0..planes.len()).map(|j| touches(&planes, j)).collect();
        planes.truncate(rows);
        if keep.iter().any(|&t| t) {
            planes
                .into_iter()
                .zip(keep)
                .filter_map(|(p, t)| t.then_some(p))
                .collect()
        } else {
            planes
        }
    }

    /// Why no `(a, b)` with `b` in `[b_lo, b_hi]` meets the rows of sample `k` on its own, or
    /// `None` when some does. The set is a convex polygon bounded below in `b`, so it is
    /// non-empty exactly when one of its boundary lines keeps a point.
    pub fn infeasibility(&self, k: usize, b_lo: f64, b_hi: f64) -> Option<String> {
        let (planes, _) = self.half_planes(k, b_lo, b_hi);
        if (0..planes.len()).any(|j| touches(&planes, j)) {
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

/// `samples` uniformly spaced parameters from 0 to the length of `path` (the last exactly).
pub(crate) fn uniform_grid(path: &JointPath, samples: usize) -> Vec<f64> {
    let intervals = samples - 1;
    let ds = path.length() / intervals as f64;
    (0..samples)
        .map(|k| {
            if k == intervals {
                path.length()
            } else {
                k as f64 * ds
            }
        })
        .collect()
}

/// Relative tolerance by which every half-plane is widened in [`touches`].
const WIDEN: f64 = 1e-9;

/// Whether the boundary line of `planes[j]` (unit normal) keeps a point when clipped by all
/// the other half-planes, each widened by `WIDEN (1 + |bound|)`.
fn touches(planes: &[HalfPlane], j: usize) -> bool {
    let h = planes[j];
    if h.alpha == 0.0 && h.beta == 0.0 {
        // The impossible half-plane: no line.
        return false;
    }
    // Points x0 + t d of the line n · x = bound.
    let (x0, y0) = (h.bound * h.alpha, h.bound * h.beta);
    let (dx, dy) = (-h.beta, h.alpha);
    let (mut t_lo, mut t_hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for (i, o) in planes.iter().enumerate() {
        if i == j {
            continue;
        }
        let rate = o.alpha * dx + o.beta * dy;
        let slack = o.bound - (o.alpha * x0 + o.beta * y0) + WIDEN * (1.0 + o.bound.abs());
        if rate.abs() <= 1e-14 {
            if slack < 0.0 {
                return false;
            }
        } else if rate > 0.0 {
            t_hi = t_hi.min(slack / rate);
        } else {
            t_lo = t_lo.max(slack / rate);
        }
    }
    t_hi >= t_lo
}
