//! Tracking-error summaries and the CTC-versus-PID comparison table (paper Table 7).

use std::fmt;

/// Maximum and final absolute tracking error per joint of one run (rad or m).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrackingSummary {
    /// The controller's name.
    pub controller: String,
    /// Joint names.
    pub joint_names: Vec<String>,
    /// Largest `|q_d − q|` over the run, per joint.
    pub max_error: Vec<f64>,
    /// `|q_d − q|` at the last sample, per joint.
    pub final_error: Vec<f64>,
}

impl TrackingSummary {
    /// Summarises row-major errors (`samples x joint_names.len()`).
    pub fn from_errors(controller: &str, joint_names: &[String], errors: &[f64]) -> Self {
        let n = joint_names.len();
        let mut max_error = vec![0.0f64; n];
        let mut final_error = vec![0.0; n];
        for row in errors.chunks_exact(n.max(1)) {
            for (m, e) in max_error.iter_mut().zip(row) {
                *m = m.max(e.abs());
            }
            for (f, e) in final_error.iter_mut().zip(row) {
                *f = e.abs();
            }
        }
        Self {
            controller: controller.to_string(),
            joint_names: joint_names.to_vec(),
            max_error,
            final_error,
        }
    }
}

/// A controller's errors against a baseline's, joint by joint, as in the paper's Table 7.
/// Displays as a text table in degrees.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrackingComparison {
    /// The controller under test (e.g. CTC).
    pub candidate: TrackingSummary,
    /// The baseline (e.g. PID).
    pub baseline: TrackingSummary,
}

/// `100 (1 − candidate / baseline)`, 0 when the baseline error is 0.
fn reduction(candidate: &[f64], baseline: &[f64]) -> Vec<f64> {
    candidate
        .iter()
        .zip(baseline)
        .map(|(c, b)| if *b > 0.0 { 100.0 * (1.0 - c / b) } else { 0.0 })
        .collect()
}

impl TrackingComparison {
    /// Reduction of the maximum error per joint, in %.
    pub fn max_reduction_percent(&self) -> Vec<f64> {
        reduction(&self.candidate.max_error, &self.baseline.max_error)
    }

    /// Reduction of the final error per joint, in %.
    pub fn final_reduction_percent(&self) -> Vec<f64> {
        reduction(&self.candidate.final_error, &self.baseline.final_error)
    }
}

impl fmt::Display for TrackingComparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (c, b) = (&self.candidate.controller, &self.baseline.controller);
        writeln!(
            f,
            "{:<10} {:>12} {:>12} {:>10} {:>12} {:>12} {:>10}",
            "joint",
            format!("{c} max °"),
            format!("{b} max °"),
            "reduct. %",
            format!("{c} final °"),
            format!("{b} final °"),
            "reduct. %"
        )?;
        let (rm, rf) = (self.max_reduction_percent(), self.final_reduction_percent());
        for (i, name) in self.candidate.joint_names.iter().enumerate() {
            writeln!(
                f,
                "{:<10} {:>12.5} {:>12.5} {:>10.1} {:>12.5} {:>12.5} {:>10.1}",
                name,
                self.candidate.max_error[i].to_degrees(),
                self.baseline.max_error[i].to_degrees(),
                rm[i],
                self.candidate.final_error[i].to_degrees(),
                self.baseline.final_error[i].to_degrees(),
                rf[i]
            )?;
        }
        Ok(())
    }
}
