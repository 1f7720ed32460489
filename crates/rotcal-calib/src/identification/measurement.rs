//! What a measuring device reports for the complete-model identification: TCP positions
//! (laser tracker, CMM), full TCP poses (tracker with a 6-DOF probe, camera), or the distance
//! between the TCP at two configurations (ball-bar, calibrated length artefact); each with a
//! weight.

use nalgebra::{Isometry3, Point3};

use crate::error::{CalibError, Result};

/// The measured quantity of one [`Observation`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Measured {
    /// TCP position in the measuring frame (m).
    Position(Point3<f64>),
    /// TCP pose in the measuring frame.
    Pose(Isometry3<f64>),
    /// Distance (m) between the TCP at this observation's configuration and at `other`.
    Distance {
        /// The second configuration.
        other: Vec<f64>,
        /// The measured distance, m (positive).
        distance: f64,
    },
}

impl Measured {
    /// Residual rows this measurement contributes: 3, 6 or 1.
    pub fn rows(&self) -> usize {
        match self {
            Measured::Position(_) => 3,
            Measured::Pose(_) => 6,
            Measured::Distance { .. } => 1,
        }
    }
}

/// One measurement at the joint readings `q`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Observation {
    /// Joint readings (every joint of the robot, joint-vector order).
    pub q: Vec<f64>,
    /// What was measured.
    pub measured: Measured,
    /// Relative weight (inverse relative variance), positive; 1 for ordinary measurements.
    pub weight: f64,
}

impl Observation {
    /// A TCP position measurement with weight 1.
    pub fn position(q: Vec<f64>, position: Point3<f64>) -> Self {
        Self {
            q,
            measured: Measured::Position(position),
            weight: 1.0,
        }
    }

    /// A TCP pose measurement with weight 1.
    pub fn pose(q: Vec<f64>, pose: Isometry3<f64>) -> Self {
        Self {
            q,
            measured: Measured::Pose(pose),
            weight: 1.0,
        }
    }

    /// A distance measurement between the TCP at `q` and at `other`, weight 1.
    pub fn distance(q: Vec<f64>, other: Vec<f64>, distance: f64) -> Self {
        Self {
            q,
            measured: Measured::Distance { other, distance },
            weight: 1.0,
        }
    }
}

/// Checks lengths and values of every observation against a robot of `dof` joints.
pub(crate) fn check(observations: &[Observation], dof: usize) -> Result<()> {
    for (i, o) in observations.iter().enumerate() {
        let mut qs = vec![&o.q];
        if let Measured::Distance { other, .. } = &o.measured {
            qs.push(other);
        }
        for q in qs {
            if q.len() != dof {
                return Err(CalibError::WrongLength {
                    what: "measurement joint vector",
                    expected: dof,
                    got: q.len(),
                });
            }
            if q.iter().any(|v| !v.is_finite()) {
                return Err(CalibError::NonFinite {
                    what: "measurement joint value",
                    index: i,
                });
            }
        }
        let finite = match &o.measured {
            Measured::Position(p) => p.coords.iter().all(|v| v.is_finite()),
            Measured::Pose(p) => p
                .translation
                .vector
                .iter()
                .chain(p.rotation.coords.iter())
                .all(|v| v.is_finite()),
            Measured::Distance { distance, .. } => distance.is_finite(),
        };
        if !finite {
            return Err(CalibError::NonFinite {
                what: "measured value",
                index: i,
            });
        }
        if let Measured::Distance { distance, .. } = &o.measured {
            if *distance <= 0.0 {
                return Err(CalibError::InvalidArgument(format!(
                    "measurement {i}: a measured distance must be positive, got {distance}"
                )));
            }
        }
        if !(o.weight.is_finite() && o.weight > 0.0) {
            return Err(CalibError::InvalidArgument(format!(
                "measurement {i}: the weight must be finite and positive, got {}",
                o.weight
            )));
        }
    }
    Ok(())
}
