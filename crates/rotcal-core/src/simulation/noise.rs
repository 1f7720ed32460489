//! Seeded Gaussian sensor noise on measured joint positions and velocities.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{CoreError, Result};

/// Zero-mean Gaussian noise added to the measured joint positions and velocities fed to a
/// controller; the same seed gives the same noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorNoise {
    /// Standard deviation on positions (rad or m).
    pub q_std: f64,
    /// Standard deviation on velocities (rad/s or m/s).
    pub v_std: f64,
    /// Seed of the noise generator.
    pub seed: u64,
}

/// A seeded generator of standard normal samples (Box–Muller on ChaCha8).
#[derive(Debug, Clone)]
pub struct Gaussian {
    rng: ChaCha8Rng,
    spare: Option<f64>,
}

impl Gaussian {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
            spare: None,
        }
    }

    /// One standard normal sample.
    pub fn sample(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        // u1 in (0, 1] so that ln(u1) is finite.
        let u1 = 1.0 - self.rng.random::<f64>();
        let u2 = self.rng.random::<f64>();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

impl SensorNoise {
    /// Checks that both standard deviations are finite and non-negative.
    pub fn validate(&self) -> Result<()> {
        let ok = |s: f64| s.is_finite() && s >= 0.0;
        if !(ok(self.q_std) && ok(self.v_std)) {
            return Err(CoreError::InvalidArgument(format!(
                "sensor noise standard deviations must be finite and >= 0, got {} and {}",
                self.q_std, self.v_std
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standard_normal_moments_and_determinism() {
        let mut g = Gaussian::new(7);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| g.sample()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(
            mean.abs() < 0.01 && (var - 1.0).abs() < 0.02,
            "{mean} {var}"
        );
        let mut h = Gaussian::new(7);
        assert_eq!(h.sample(), xs[0]);
    }
}
