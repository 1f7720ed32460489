//! Which columns of an identification Jacobian the data can estimate: column scaling,
//! Gram–Schmidt in parameter order, the condition number of what is kept and, for every
//! dropped column, the kept columns it merges with. Shared by the D-H and the
//! product-of-exponentials models.

use nalgebra::{DMatrix, DVector};

use crate::error::{CalibError, Result};

/// The outcome of [`analyse`], as column indices of the Jacobian.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ColumnAnalysis {
    /// Columns that are estimated, in order.
    pub kept: Vec<usize>,
    /// Dropped columns and the kept columns whose combination reproduces each (empty: the
    /// column is (nearly) zero, the parameter does not move the measurement).
    pub dropped: Vec<(usize, Vec<usize>)>,
    /// Condition number of the column-scaled Jacobian of the kept columns.
    pub condition_number: f64,
}

/// A parameter fixed at its nominal value because the data cannot tell it apart.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FixedParameter<P> {
    /// The parameter.
    pub parameter: P,
    /// The estimated parameters whose combination reproduces its effect (empty: the
    /// parameter does not change the measurements, e.g. theta6 with the TCP on axis 6).
    pub merges_with: Vec<P>,
}

/// Rank and conditioning of an identification problem.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Identifiability<P> {
    /// Number of parameters that can be estimated (rank of the Jacobian).
    pub rank: usize,
    /// Condition number of the column-scaled Jacobian of the estimated parameters.
    pub condition_number: f64,
    /// The estimated parameters.
    pub estimated: Vec<P>,
    /// The fixed (unidentifiable) parameters.
    pub fixed: Vec<FixedParameter<P>>,
}

impl ColumnAnalysis {
    /// The report with column `c` named `params[c]`.
    pub(crate) fn report<P: Copy>(&self, params: &[P]) -> Identifiability<P> {
        Identifiability {
            rank: self.kept.len(),
            condition_number: self.condition_number,
            estimated: self.kept.iter().map(|&c| params[c]).collect(),
            fixed: self
                .dropped
                .iter()
                .map(|(c, m)| FixedParameter {
                    parameter: params[*c],
                    merges_with: m.iter().map(|&j| params[j]).collect(),
                })
                .collect(),
        }
    }
}

/// Checks a rank tolerance: the fraction of new direction a column must add, in (0, 1).
pub(crate) fn check_rank_tolerance(rank_tolerance: f64) -> Result<()> {
    if !(rank_tolerance > 0.0 && rank_tolerance < 1.0) {
        return Err(CalibError::InvalidArgument(format!(
            "rank_tolerance must lie in (0, 1), got {rank_tolerance}"
        )));
    }
    Ok(())
}

/// Scales every column of `jac` to unit norm, then keeps, in column order, each column that
/// adds at least `rank_tolerance` of new direction to those kept before it (a column whose
/// norm is below `rank_tolerance` times the largest is dropped as having no effect).
pub(crate) fn analyse(
    what: &'static str,
    jac: &DMatrix<f64>,
    rank_tolerance: f64,
) -> Result<ColumnAnalysis> {
    check_rank_tolerance(rank_tolerance)?;
    if jac.iter().any(|v| !v.is_finite()) {
        return Err(CalibError::NonFinite {
            what: "identification Jacobian entry",
            index: jac.iter().position(|v| !v.is_finite()).unwrap_or(0),
        });
    }
    let norms: Vec<f64> = jac.column_iter().map(|c| c.norm()).collect();
    let largest = norms.iter().cloned().fold(0.0, f64::max);
    let mut scaled = jac.clone();
    for (mut c, &n) in scaled.column_iter_mut().zip(&norms) {
        if n > 0.0 {
            c /= n;
        }
    }
    // Gram–Schmidt in parameter order (twice, for orthogonality in floating point).
    let mut basis: Vec<DVector<f64>> = Vec::new();
    let mut kept = Vec::new();
    let mut dropped = Vec::new();
    for (c, &norm) in norms.iter().enumerate() {
        let mut v = scaled.column(c).into_owned();
        if norm <= rank_tolerance * largest || largest == 0.0 {
            dropped.push(c);
            continue;
        }
        for _ in 0..2 {
            for b in &basis {
                let d = b.dot(&v);
                v.axpy(-d, b, 1.0);
            }
        }
        let n = v.norm();
        if n < rank_tolerance {
            dropped.push(c);
        } else {
            basis.push(v / n);
            kept.push(c);
        }
    }
    if kept.is_empty() {
        return Err(CalibError::Degenerate {
            what,
            reason: "no parameter changes the predicted measurements".into(),
        });
    }
    let k = DMatrix::from_fn(scaled.nrows(), kept.len(), |r, j| scaled[(r, kept[j])]);
    let svd = k.svd(true, true);
    let s = &svd.singular_values;
    let condition_number = s.max() / s.min();
    let dropped = dropped
        .iter()
        .map(|&c| {
            if norms[c] <= rank_tolerance * largest {
                return (c, Vec::new());
            }
            let coeff = svd
                .solve(&scaled.column(c).into_owned(), 1e-12 * s.max())
                .unwrap_or_else(|_| DVector::zeros(kept.len()));
            let big = coeff.amax();
            let merges = kept
                .iter()
                .zip(coeff.iter())
                .filter(|(_, v)| big > 0.0 && v.abs() > 1e-3 * big)
                .map(|(&j, _)| j)
                .collect();
            (c, merges)
        })
        .collect();
    Ok(ColumnAnalysis {
        kept,
        dropped,
        condition_number,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dependent_and_zero_columns_are_dropped_with_their_partners() {
        // Columns: a, b, a + b (dependent), 0 (no effect), c.
        let jac = DMatrix::from_row_slice(
            4,
            5,
            &[
                1.0, 0.0, 1.0, 0.0, 0.0, //
                0.0, 2.0, 2.0, 0.0, 0.0, //
                0.0, 0.0, 0.0, 0.0, 3.0, //
                1.0, 1.0, 2.0, 0.0, 1.0,
            ],
        );
        let a = analyse("test", &jac, 1e-6).unwrap();
        assert_eq!(a.kept, vec![0, 1, 4]);
        assert_eq!(a.dropped, vec![(2, vec![0, 1]), (3, vec![])]);
        assert!(a.condition_number >= 1.0 && a.condition_number.is_finite());
    }

    #[test]
    fn tolerances_outside_the_unit_interval_are_errors() {
        let jac = DMatrix::identity(3, 2);
        for t in [0.0, -1e-6, 1.0, 2.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                analyse("test", &jac, t),
                Err(CalibError::InvalidArgument(m)) if m.contains("rank_tolerance")
            ));
        }
        assert!(matches!(
            analyse("test", &DMatrix::zeros(3, 2), 1e-6),
            Err(CalibError::Degenerate { .. })
        ));
    }
}
