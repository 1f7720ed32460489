//! Honesty checks of an identification: data that cannot determine the model (joints that
//! hardly move, an ill-conditioned Jacobian), a fit far worse than the stated measurement
//! noise, and measurements in the wrong unit. Each finding has a name ([`IdentificationWarning::name`]);
//! units that cannot be metres are an error.

use nalgebra::Point3;

use crate::error::{CalibError, Result};

/// Default condition number of the column-scaled Jacobian above which the data are reported
/// as ill-conditioned.
pub const DEFAULT_MAX_CONDITION: f64 = 1e4;

/// Default fraction of a joint's range the data must cover.
pub const DEFAULT_MIN_COVERAGE: f64 = 0.1;

/// Something about the data that makes the identified model untrustworthy.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum IdentificationWarning {
    /// A joint moved over less than the required fraction of its range.
    LowJointCoverage {
        /// Joint name.
        joint: String,
        /// Spread of the joint's values in the data (max − min, rad or m).
        spread: f64,
        /// The joint's range (its limits, at most 2π for a revolute joint).
        range: f64,
    },
    /// The column-scaled Jacobian of the estimated parameters is ill-conditioned.
    IllConditioned {
        /// Its condition number.
        condition_number: f64,
        /// The limit it exceeds.
        limit: f64,
    },
    /// Consecutive joint axes of a D-H model are (nearly) parallel: modified D-H cannot
    /// represent a tilt between them, so a real arm's error there is left in the residual.
    ParallelAxes {
        /// The first joint of the pair (1-based, as in D-H tables).
        joint: usize,
    },
    /// The residual is far above the stated measurement noise: the model or the noise figure
    /// is wrong (or the data contain outliers).
    ResidualAboveNoise {
        /// RMS of the noise-whitened residual (1 when the noise figure is right).
        ratio: f64,
    },
}

impl IdentificationWarning {
    /// A short name: `joint_coverage`, `condition_number`, `residual_above_noise` or
    /// `parallel_axes`.
    pub fn name(&self) -> &'static str {
        match self {
            IdentificationWarning::LowJointCoverage { .. } => "joint_coverage",
            IdentificationWarning::IllConditioned { .. } => "condition_number",
            IdentificationWarning::ResidualAboveNoise { .. } => "residual_above_noise",
            IdentificationWarning::ParallelAxes { .. } => "parallel_axes",
        }
    }
}

impl std::fmt::Display for IdentificationWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            IdentificationWarning::LowJointCoverage {
                joint,
                spread,
                range,
            } => write!(
                f,
                "joint_coverage: joint '{joint}' moves over {spread:.3e} of its range {range:.3} \
                 ({:.2} %); its parameters are poorly determined",
                100.0 * spread / range
            ),
            IdentificationWarning::IllConditioned {
                condition_number,
                limit,
            } => write!(
                f,
                "condition_number: the scaled identification Jacobian has condition number \
                 {condition_number:.3e} (above {limit:.1e}); spread the configurations"
            ),
            IdentificationWarning::ParallelAxes { joint } => write!(
                f,
                "parallel_axes: the axes of joints {joint} and {} are parallel; modified D-H cannot \
                 represent a tilt between them (identify_robot's complete model can)",
                joint + 1
            ),
            IdentificationWarning::ResidualAboveNoise { ratio } => write!(
                f,
                "residual_above_noise: the residual is {ratio:.2} times the stated noise; the \
                 model does not fit the data (or the noise figure is wrong)"
            ),
        }
    }
}

/// Checks a limit given by the user: finite and within `(lo, hi)`.
pub(crate) fn check_open(what: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
    if !(v > lo && v < hi) {
        return Err(CalibError::InvalidArgument(format!(
            "{what} must lie in ({lo}, {hi}), got {v}"
        )));
    }
    Ok(())
}

/// The joints (name, range) whose spread over `qs` is below `min_coverage` of their range.
pub(crate) fn coverage(
    qs: &[&[f64]],
    joints: &[(usize, String, f64)],
    min_coverage: f64,
) -> Vec<IdentificationWarning> {
    let mut out = Vec::new();
    for (index, name, range) in joints {
        let (lo, hi) = qs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
                (lo.min(q[*index]), hi.max(q[*index]))
            });
        let spread = (hi - lo).max(0.0);
        if *range > 0.0 && spread < min_coverage * range {
            out.push(IdentificationWarning::LowJointCoverage {
                joint: name.clone(),
                spread,
                range: *range,
            });
        }
    }
    out
}

/// A warning when `condition_number` exceeds `limit`.
pub(crate) fn condition_with(condition_number: f64, limit: f64) -> Option<IdentificationWarning> {
    (condition_number > limit || !condition_number.is_finite()).then_some(
        IdentificationWarning::IllConditioned {
            condition_number,
            limit,
        },
    )
}

/// [`condition_with`] at [`DEFAULT_MAX_CONDITION`].
pub(crate) fn condition(condition_number: f64) -> Option<IdentificationWarning> {
    condition_with(condition_number, DEFAULT_MAX_CONDITION)
}

/// A warning when the whitened residual RMS `ratio` (with `dof` degrees of freedom) is
/// implausibly far above 1: more than 1.5, and beyond the chi-square spread `1 + 5/√(2 dof)`.
pub(crate) fn noise(ratio: f64, dof: usize) -> Option<IdentificationWarning> {
    let spread = 1.0 + 5.0 / (2.0 * dof.max(1) as f64).sqrt();
    (ratio > spread.max(1.5)).then_some(IdentificationWarning::ResidualAboveNoise { ratio })
}

/// RMS distance of points from their centroid.
fn spread(points: &[Point3<f64>]) -> f64 {
    let n = points.len().max(1) as f64;
    let c = points
        .iter()
        .fold(nalgebra::Vector3::zeros(), |a, p| a + p.coords)
        / n;
    (points
        .iter()
        .map(|p| (p.coords - c).norm_squared())
        .sum::<f64>()
        / n)
        .sqrt()
}

/// An error when measured values are on another scale than the nominal model's predictions
/// of them (`ratio` measured / predicted beyond 10 either way, checked when the predictions
/// spread over more than a millimetre), naming millimetres when the ratio is near 1000.
pub(crate) fn scale(what: &'static str, quantity: &str, ratio: f64) -> Result<()> {
    if ratio.is_finite() && (0.1..=10.0).contains(&ratio) {
        return Ok(());
    }
    let unit = if (300.0..=3000.0).contains(&ratio) {
        " they look like millimetres; give metres"
    } else {
        " check the unit (metres) and the measuring frame"
    };
    Err(CalibError::Degenerate {
        what,
        reason: format!(
            "units: the measured {quantity} spread {ratio:.4} times as far as the model predicts;{unit}"
        ),
    })
}

/// [`scale`] for measured positions against the nominal predictions.
pub(crate) fn units(
    what: &'static str,
    measured: &[Point3<f64>],
    predicted: &[Point3<f64>],
) -> Result<()> {
    let p = spread(predicted);
    if p < 1e-3 || measured.len() < 2 {
        return Ok(());
    }
    scale(what, "positions", spread(measured) / p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn millimetres_are_named_and_metres_pass() {
        let pred: Vec<Point3<f64>> = (0..10)
            .map(|i| Point3::new(0.1 * i as f64, 0.5, 0.2))
            .collect();
        let mm: Vec<Point3<f64>> = pred.iter().map(|p| p * 1000.0).collect();
        assert!(units("t", &pred, &pred).is_ok());
        let e = units("t", &mm, &pred).unwrap_err().to_string();
        assert!(e.contains("millimetres"), "{e}");
        assert!(noise(1.05, 500).is_none());
        assert!(noise(3.0, 500).is_some());
        assert!(condition(1e6).is_some() && condition(10.0).is_none());
    }
}
