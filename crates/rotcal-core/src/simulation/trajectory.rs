//! A joint trajectory through time-stamped samples: a clamped cubic spline per joint (zero
//! velocity at both ends, continuous in position, velocity and acceleration), or a cubic
//! Hermite spline through samples with velocities (as a time parameterization outputs).

use crate::error::{check_finite, CoreError, Result};

/// A joint-space reference built from time-stamped samples.
///
/// Between samples every joint follows a cubic. [`JointTrajectory::from_samples`] fits the
/// cubic spline that passes through all positions, starts and ends at rest and has continuous
/// acceleration; [`JointTrajectory::from_samples_with_velocities`] the cubic Hermite spline
/// that also matches given velocities (continuous velocity). Before the first sample the
/// trajectory holds the first sample, after the last one the last sample (at rest). Sampling
/// does not allocate.
///
/// ```
/// use rotcal_core::simulation::JointTrajectory;
/// let traj = JointTrajectory::from_samples(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.0], 1).unwrap();
/// let (mut q, mut v, mut a) = ([0.0], [0.0], [0.0]);
/// traj.sample(1.0, &mut q, &mut v, &mut a);
/// assert!((q[0] - 1.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct JointTrajectory {
    dof: usize,
    times: Vec<f64>,
    /// Positions, row-major (samples x dof).
    positions: Vec<f64>,
    /// Second derivatives at the start and end of every segment, `[start, end]` per segment
    /// and joint, row-major (segments x dof).
    moments: Vec<[f64; 2]>,
}

impl JointTrajectory {
    /// A trajectory through `positions` (row-major, `times.len() x dof`) at `times` (s,
    /// strictly increasing, at least two).
    pub fn from_samples(times: &[f64], positions: &[f64], dof: usize) -> Result<Self> {
        validate(times, positions, dof)?;
        let n = times.len();
        let mut knot = vec![0.0; n * dof];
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
                knot[k * dof + j] = m;
                next = m;
            }
        }
        let moments = (0..(n - 1) * dof)
            .map(|s| [knot[s], knot[s + dof]])
            .collect();
        Ok(Self {
            dof,
            times: times.to_vec(),
            positions: positions.to_vec(),
            moments,
        })
    }

    /// The cubic Hermite trajectory through `positions` with `velocities` (both row-major,
    /// `times.len() x dof`) at `times` (s, strictly increasing, at least two): on each segment
    /// the one cubic matching both ends' position and velocity. Position and velocity are
    /// continuous, acceleration jumps at the samples. Use it to track a time-parameterized path
    /// sample by sample.
    pub fn from_samples_with_velocities(
        times: &[f64],
        positions: &[f64],
        velocities: &[f64],
        dof: usize,
    ) -> Result<Self> {
        validate(times, positions, dof)?;
        if velocities.len() != positions.len() {
            return Err(CoreError::WrongLength {
                what: "trajectory velocities (row-major samples x dof)",
                expected: positions.len(),
                got: velocities.len(),
            });
        }
        check_finite("trajectory velocity", velocities)?;
        let moments = (0..(times.len() - 1) * dof)
            .map(|s| {
                let h = times[s / dof + 1] - times[s / dof];
                let slope = (positions[s + dof] - positions[s]) / h;
                let (v0, v1) = (velocities[s], velocities[s + dof]);
                [
                    (6.0 * slope - 4.0 * v0 - 2.0 * v1) / h,
                    (4.0 * v1 + 2.0 * v0 - 6.0 * slope) / h,
                ]
            })
            .collect();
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
            let [m0, m1] = self.moments[k * dof + j];
            q[j] = wa * y0
                + wb * y1
                + ((wa * wa * wa - wa) * m0 + (wb * wb * wb - wb) * m1) * h * h / 6.0;
            v[j] = (y1 - y0) / h - (3.0 * wa * wa - 1.0) / 6.0 * h * m0
                + (3.0 * wb * wb - 1.0) / 6.0 * h * m1;
            a[j] = wa * m0 + wb * m1;
        }
    }
}

/// Checks sample times and positions shared by both constructors.
fn validate(times: &[f64], positions: &[f64], dof: usize) -> Result<()> {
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
    Ok(())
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
    fn hermite_samples_reproduce_a_cubic_exactly() {
        // q(t) = t³ − 2t² + 0.5t − 1 sampled with its exact velocity on an uneven grid.
        let f = |t: f64| {
            (
                t * t * t - 2.0 * t * t + 0.5 * t - 1.0,
                3.0 * t * t - 4.0 * t + 0.5,
            )
        };
        let times = [0.0, 0.4, 1.1, 1.5, 2.3];
        let pos: Vec<f64> = times.iter().map(|&t| f(t).0).collect();
        let vel: Vec<f64> = times.iter().map(|&t| f(t).1).collect();
        let traj = JointTrajectory::from_samples_with_velocities(&times, &pos, &vel, 1).unwrap();
        let (mut q, mut v, mut a) = ([0.0], [0.0], [0.0]);
        for t in [0.1, 0.4, 0.77, 1.3, 2.0, 2.29] {
            traj.sample(t, &mut q, &mut v, &mut a);
            let (q_true, v_true) = f(t);
            assert!((q[0] - q_true).abs() < 1e-12, "q at {t}");
            assert!((v[0] - v_true).abs() < 1e-12, "v at {t}");
            assert!((a[0] - (6.0 * t - 4.0)).abs() < 1e-11, "a at {t}");
        }
        assert!(JointTrajectory::from_samples_with_velocities(&times, &pos, &vel[1..], 1).is_err());
        let mut bad = vel.clone();
        bad[2] = f64::INFINITY;
        assert!(JointTrajectory::from_samples_with_velocities(&times, &pos, &bad, 1).is_err());
    }

    #[test]
    fn rejects_bad_samples() {
        assert!(JointTrajectory::from_samples(&[0.0], &[1.0], 1).is_err());
        assert!(JointTrajectory::from_samples(&[0.0, 0.0], &[1.0, 2.0], 1).is_err());
        assert!(JointTrajectory::from_samples(&[0.0, 1.0], &[1.0, f64::NAN], 1).is_err());
        assert!(JointTrajectory::from_samples(&[0.0, 1.0], &[1.0, 2.0, 3.0], 1).is_err());
    }
}
