//! The time-stamped result of a time parameterization, and its sampling at a fixed rate.

use rotcal_core::simulation::JointTrajectory;

use super::{JointPath, Result, TimingError};

/// The most samples [`TimedTrajectory::resample`] makes.
pub const MAX_RESAMPLE_SAMPLES: usize = 10_000_000;

/// A joint path with its time law `s(t)`: constant path acceleration `s̈ = a_k` between the
/// grid samples `s_k`, so `s(t)` is piecewise quadratic and `ṡ` continuous.
///
/// The samples are the grid points: times, `q`, `q̇ = q' ṡ` and `q̈ = q' s̈ + q'' ṡ²`
/// (row-major, samples x dof). `s̈` jumps at the samples; the stored `q̈` of sample `k` uses the
/// interval that starts there (the last sample uses the last interval). The limits hold for
/// the accelerations on both sides of every sample. [`TimedTrajectory::sample`] evaluates the
/// exact motion at any time; [`TimedTrajectory::resample`] and
/// [`TimedTrajectory::to_joint_trajectory`] give fixed-rate samples for
/// [`rotcal_core::simulation::simulate`].
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct TimedTrajectory {
    path: JointPath,
    s: Vec<f64>,
    sdot: Vec<f64>,
    sddot: Vec<f64>,
    times: Vec<f64>,
    positions: Vec<f64>,
    velocities: Vec<f64>,
    accelerations: Vec<f64>,
}

impl TimedTrajectory {
    /// Builds the trajectory from grid parameters `s`, their path samples `q`, `q'`, `q''`
    /// (row-major) and squared path speeds `b` (non-negative). Fails when the speed vanishes
    /// on both ends of an interval.
    pub(crate) fn new(
        path: &JointPath,
        s: &[f64],
        (q, dq, ddq): (&[f64], &[f64], &[f64]),
        b: &[f64],
    ) -> Result<Self> {
        let dof = path.dof();
        let samples = s.len();
        let sdot: Vec<f64> = b.iter().map(|v| v.sqrt()).collect();
        let mut sddot = Vec::with_capacity(samples - 1);
        let mut times = Vec::with_capacity(samples);
        times.push(0.0);
        for k in 0..samples - 1 {
            let ds = s[k + 1] - s[k];
            let speed = sdot[k] + sdot[k + 1];
            if speed <= 1e-12 * (1.0 + sdot.iter().fold(0.0_f64, |m, v| m.max(*v))) {
                return Err(TimingError::Solver(format!(
                    "the optimal motion comes to a standstill between samples {k} and {} \
                     (s = {:.6}..{:.6}); the limits leave no speed there",
                    k + 1,
                    s[k],
                    s[k + 1]
                )));
            }
            sddot.push((b[k + 1] - b[k]) / (2.0 * ds));
            times.push(times[k] + 2.0 * ds / speed);
        }
        let (mut velocities, mut accelerations) =
            (vec![0.0; samples * dof], vec![0.0; samples * dof]);
        for k in 0..samples {
            let a = sddot[k.min(samples - 2)];
            for i in 0..dof {
                let j = k * dof + i;
                velocities[j] = dq[j] * sdot[k];
                accelerations[j] = dq[j] * a + ddq[j] * b[k];
            }
        }
        Ok(Self {
            path: path.clone(),
            s: s.to_vec(),
            sdot,
            sddot,
            times,
            positions: q.to_vec(),
            velocities,
            accelerations,
        })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.path.dof()
    }

    /// Number of samples (grid points).
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Always false: a trajectory has at least two samples.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// Total duration (s).
    pub fn duration(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// The geometric path.
    pub fn path(&self) -> &JointPath {
        &self.path
    }

    /// Sample times (s), starting at 0.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Path parameters `s_k` of the samples.
    pub fn path_parameters(&self) -> &[f64] {
        &self.s
    }

    /// Path speeds `ṡ_k` at the samples.
    pub fn path_speeds(&self) -> &[f64] {
        &self.sdot
    }

    /// Path accelerations `s̈` of the intervals (one fewer than samples).
    pub fn path_accelerations(&self) -> &[f64] {
        &self.sddot
    }

    /// Joint positions, row-major (samples x dof).
    pub fn positions(&self) -> &[f64] {
        &self.positions
    }

    /// Joint velocities, row-major (samples x dof).
    pub fn velocities(&self) -> &[f64] {
        &self.velocities
    }

    /// Joint accelerations, row-major (samples x dof); sample `k` uses the interval after it.
    pub fn accelerations(&self) -> &[f64] {
        &self.accelerations
    }

    /// Writes `q`, `q̇` and `q̈` of the exact motion at time `t` into the first
    /// [`TimedTrajectory::dof`] entries of `q`, `v`, `a`. Times outside `[0, duration]` give
    /// the first or last sample. Does not allocate.
    pub fn sample(&self, t: f64, q: &mut [f64], v: &mut [f64], a: &mut [f64]) {
        let t = if t.is_nan() {
            0.0
        } else {
            t.clamp(0.0, self.duration())
        };
        self.sample_in(self.interval_at(t), t, q, v, a);
    }

    /// [`TimedTrajectory::sample`] at a time `t` of grid interval `k` (the motion of that
    /// interval, so that both sides of a sample can be evaluated).
    pub(crate) fn sample_in(&self, k: usize, t: f64, q: &mut [f64], v: &mut [f64], a: &mut [f64]) {
        let tau = t - self.times[k];
        let acc = self.sddot[k];
        let s = (self.s[k] + self.sdot[k] * tau + 0.5 * acc * tau * tau)
            .clamp(self.s[k], self.s[k + 1]);
        let sdot = (self.sdot[k] + acc * tau).max(0.0);
        self.path.evaluate(s, q, v, a);
        for i in 0..self.dof() {
            a[i] = v[i] * acc + a[i] * sdot * sdot;
            v[i] *= sdot;
        }
    }

    /// The grid interval that holds time `t` (clamped to the trajectory's).
    fn interval_at(&self, t: f64) -> usize {
        let n = self.times.len();
        (self.times.partition_point(|&x| x <= t).max(1) - 1).min(n - 2)
    }

    /// Samples the positions at a fixed rate (Hz) from 0 to the duration (the last sample at
    /// exactly the duration): `(times, positions row-major)`, at most [`MAX_RESAMPLE_SAMPLES`].
    pub fn resample(&self, rate: f64) -> Result<(Vec<f64>, Vec<f64>)> {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(TimingError::InvalidArgument(format!(
                "the sampling rate must be positive and finite, got {rate}"
            )));
        }
        let dof = self.dof();
        let duration = self.duration();
        let step = 1.0 / rate;
        let steps = (duration * rate).floor();
        if !(steps.is_finite() && steps <= MAX_RESAMPLE_SAMPLES as f64) {
            return Err(TimingError::InvalidArgument(format!(
                "resampling {duration} s at {rate} Hz gives {steps:.3e} samples, over the limit \
                 of {MAX_RESAMPLE_SAMPLES}"
            )));
        }
        let steps = steps as usize;
        let mut times: Vec<f64> = (0..=steps).map(|i| i as f64 * step).collect();
        if duration - times[times.len() - 1] > 1e-9 * step {
            times.push(duration);
        } else {
            let last = times.len() - 1;
            times[last] = duration;
        }
        if times.len() < 2 {
            times = vec![0.0, duration];
        }
        let mut positions = vec![0.0; times.len() * dof];
        let (mut v, mut a) = (vec![0.0; dof], vec![0.0; dof]);
        for (t, q) in times.iter().zip(positions.chunks_exact_mut(dof)) {
            self.sample(*t, q, &mut v, &mut a);
        }
        Ok((times, positions))
    }

    /// The core's spline trajectory through the fixed-rate samples of
    /// [`TimedTrajectory::resample`], ready for [`rotcal_core::simulation::simulate`].
    pub fn to_joint_trajectory(&self, rate: f64) -> Result<JointTrajectory> {
        let (times, positions) = self.resample(rate)?;
        Ok(JointTrajectory::from_samples(
            &times,
            &positions,
            self.dof(),
        )?)
    }
}
