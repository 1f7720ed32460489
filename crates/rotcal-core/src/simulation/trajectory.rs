//! A joint trajectory through time-stamped samples: a clamped cubic spline per joint (zero
//! velocity at both ends), continuous in position, velocity and acceleration.

use crate::error::{check_finite, CoreError, Result};

/// A joint-space reference built from time-stamped samples.
///
/// Between samples every joint follows a cubic spline that passes through all of them, starts
/// and ends at rest, and has continuous acceleration. Before the first sample the trajectory
/// holds the first sample, after the last one the last sample (at rest). Sampling does not
/// allocate.
///
/// ```
/// use rotcal_core::simulation::JointTrajectory;
/// let traj = JointTrajectory::from_samples(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.0], 1).unwrap();
/// let (mut q, mut v, mut a) = ([0.0], [0.0], [0.0]);
/// traj.sample(1.0, &mut q, &mut v, &mut a);
/// assert!((q[0] - 1.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone)]
pub struct JointTrajectory {
    dof: usize,
    times: Vec<f64>,
    /// Positions, row-major (samples x dof).
    positions: Vec<f64>,
    /// Second derivatives at the samples, row-major (samples x dof).
    moments: Vec<f64>,
}

impl JointTrajectory {
    /// A trajectory through `positions` (row-major, `times.len() x dof`) at `times` (s,
    /// strictly increasing, at least two).
    pub fn from_samples(times: &[f64], positions: &[f64], dof: usize) -> Result<Self> {
        let n = times.len();
        if n < 2 || dof == 0 {
            return Err(CoreError::InvalidArgument(format!(
                "a trajectory needs at least 2 samples of at least 1 joint, got {n} of {dof}"
            )));
        }
        if positions.len() != n * dof {
            return Err(CoreError::WrongLength {
                what: "trajectory positions (row-major samples x dof)",
                expected: n * dof,
                got: positions.len(),
            });
        }
        check_finite("sample time", times)?;
        check_finite("trajectory position", positions)?;
        if let Some(k) = times.windows(2).position(|w| w[1] <= w[0]) {
            return Err(CoreError::InvalidArgument(format!(
                "sample times must increase strictly; t[{}] = {} follows t[{k}] = {}",
                k + 1,
                times[k + 1],
                times[k]
            )));
        }
        let mut moments = vec![0.0; n * dof];
        // Tridiagonal system per joint (Thomas algorithm), clamped ends with zero slope.
        let h: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
        let (mut c_prime, mut d_prime) = (vec![0.0; n], vec![0.0; n]);
        for j in 0..dof {
            let y = |k: usize| positions[k * dof + j];
            for k in 0..n {
                let (lower, diag, upper, rhs) = if k == 0 {
                    (0.0, 2.0 * h[0], h[0], 6.0 * (y(1) - y(0)) / h[0])
                } else if k == n - 1 {
                    let hl = h[n - 2];
                    (hl, 2.0 * hl, 0.0, -6.0 * (y(n - 1) - y(n - 2)) / hl)
                } else {
                    let (hl, hr) = (h[k - 1], h[k]);
                    (
                        hl,
                        2.0 * (hl + hr),
                        hr,
                        6.0 * ((y(k + 1) - y(k)) / hr - (y(k) - y(k - 1)) / hl),
                    )
                };
                let denom = if k == 0 {
                    diag
                } else {
                    diag - lower * c_prime[k - 1]
                };
                c_prime[k] = upper / denom;
                d_prime[k] = if k == 0 {
                    rhs / denom
                } else {
                    (rhs - lower * d_prime[k - 1]) / denom
                };
            }
            let mut next = 0.0;
            for k in (0..n).rev() {
                let m = if k == n - 1 {
                    d_prime[k]
                } else {
                    d_prime[k] - c_prime[k] * next
                };
                moments[k * dof + j] = m;
                next = m;
            }
        }
        Ok(Self {
            dof,
            times: times.to_vec(),
            positions: positions.to_vec(),
            moments,
        })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Time of the first sample (s).
    pub fn start_time(&self) -> f64 {
        self.times[0]
    }

    /// Time of the last sample (s).
    pub fn end_time(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// Writes position, velocity and acceleration at time `t` into `q`, `v`, `a` (each of
    /// length [`JointTrajectory::dof`]; longer slices are filled in their first entries).
    pub fn sample(&self, t: f64, q: &mut [f64], v: &mut [f64], a: &mut [f64]) {
        let n = self.times.len();
        let dof = self.dof;
        if t <= self.times[0] || t >= self.times[n - 1] || t.is_nan() {
            let k = if t >= self.times[n - 1] { n - 1 } else { 0 };
            q[..dof].copy_from_slice(&self.positions[k * dof..(k + 1) * dof]);
            v[..dof].fill(0.0);
            a[..dof].fill(0.0);
            return;
        }
        let k = self.times.partition_point(|&s| s <= t) - 1;
        let h = self.times[k + 1] - self.times[k];
        let wb = (t - self.times[k]) / h;
        let wa = 1.0 - wb;
        for j in 0..dof {
            let (y0, y1) = (
                self.positions[k * dof + j],
                self.positions[(k + 1) * dof + j],
            );
            let (m0, m1) = (self.moments[k * dof + j], self.moments[(k + 1) * dof + j]);
            q[j] = wa * y0
                + wb * y1
                + ((wa * wa * wa - wa) * m0 + (wb * wb * wb - wb) * m1) * h * h / 6.0;
            v[j] = (y1 - y0) / h - (3.0 * wa * wa - 1.0) / 6.0 * h * m0
                + (3.0 * wb * wb - 1.0) / 6.0 * h * m1;
            a[j] = wa * m0 + wb * m1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_through_samples_at_rest_at_the_ends_and_is_consistent() {
        let times = [0.0, 0.7, 1.5, 2.0, 3.2];
        let pos = [0.0, 1.0, 0.5, -0.2, 0.3, 0.8, 0.1, 0.0, -1.0, 0.4];
        let traj = JointTrajectory::from_samples(&times, &pos, 2).unwrap();
        let (mut q, mut v, mut a) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        for (k, &t) in times.iter().enumerate() {
            traj.sample(t, &mut q, &mut v, &mut a);
            assert!((q[0] - pos[2 * k]).abs() < 1e-12 && (q[1] - pos[2 * k + 1]).abs() < 1e-12);
        }
        // Zero slope at the ends (just inside the interval).
        traj.sample(1e-9, &mut q, &mut v, &mut a);
        assert!(v[0].abs() < 1e-6 && v[1].abs() < 1e-6);
        // Velocity and acceleration are the derivatives of position.
        let h = 1e-6;
        for t in [0.3, 1.1, 1.9, 2.5] {
            let (mut qp, mut qm, mut vp, mut vm) = ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
            traj.sample(t + h, &mut qp, &mut vp, &mut a);
            traj.sample(t - h, &mut qm, &mut vm, &mut a);
            traj.sample(t, &mut q, &mut v, &mut a);
            for j in 0..2 {
                assert!(((qp[j] - qm[j]) / (2.0 * h) - v[j]).abs() < 1e-6);
                assert!(((vp[j] - vm[j]) / (2.0 * h) - a[j]).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn rejects_bad_samples() {
        assert!(JointTrajectory::from_samples(&[0.0], &[1.0], 1).is_err());
        assert!(JointTrajectory::from_samples(&[0.0, 0.0], &[1.0, 2.0], 1).is_err());
        assert!(JointTrajectory::from_samples(&[0.0, 1.0], &[1.0, f64::NAN], 1).is_err());
        assert!(JointTrajectory::from_samples(&[0.0, 1.0], &[1.0, 2.0, 3.0], 1).is_err());
    }
}
