//! Batches of closed-form solves: row-major homogeneous targets in, a padded solution array
//! and a count per target out, in parallel over the batch (rayon; each target is solved
//! independently, so the result does not depend on the thread count).

use rayon::prelude::*;

use super::{ClosedFormIk, IkOptions, IkSolution};
use crate::error::{CoreError, Result};
use crate::math::matrix_pose_from_row_major;

/// Most solutions any family has for one pose (three two-way subproblems), without
/// `all_turns`: the padding of [`ClosedFormIk::solve_batch_into`].
pub const MAX_SOLUTIONS: usize = 8;

/// Orthonormality tolerance of the rotation blocks of batch targets (that of the bindings).
pub const ROTATION_TOLERANCE: f64 = 1e-6;

/// Where a batch's joint vectors start from: values for the joints off the TCP chain and,
/// if `seeded`, the IK seed.
#[derive(Debug, Clone, Copy)]
pub struct BatchStart<'a> {
    /// One full joint vector (n values, shared by every target) or, with `per_target`, one
    /// per target (N · n values, row-major).
    pub values: &'a [f64],
    /// Whether `values` holds one vector per target.
    pub per_target: bool,
    /// Whether the vectors are also the IK seeds (solutions sorted nearest first, 2π-turns
    /// and free angles picked near them).
    pub seeded: bool,
}

impl ClosedFormIk {
    /// Solves every target of `targets` (N row-major 4x4 homogeneous matrices, 16 values
    /// each) into `out` (N · [`MAX_SOLUTIONS`] · n values: for target i, solution s, the full
    /// joint vector at `(i · MAX_SOLUTIONS + s) · n`; unused rows are NaN) and `counts` (N).
    /// Joints off the chain take the start's values. `options.seed` and `options.all_turns`
    /// are ignored (seeds come from `start`; every solution has one row). Targets are
    /// validated before any is solved; an invalid one is an error naming its index.
    pub fn solve_batch_into(
        &self,
        targets: &[f64],
        start: BatchStart<'_>,
        options: &IkOptions,
        out: &mut [f64],
        counts: &mut [u32],
    ) -> Result<()> {
        let n = start.values.len();
        let rows = targets.len() / 16;
        if !targets.len().is_multiple_of(16) {
            return Err(CoreError::InvalidArgument(format!(
                "IK targets: {} values is not a whole number of 4x4 matrices",
                targets.len()
            )));
        }
        let per_target = start.per_target;
        let dof = if per_target { n / rows.max(1) } else { n };
        if per_target && n != rows * dof {
            return Err(CoreError::WrongLength {
                what: "IK batch starts (one joint vector per target)",
                expected: rows * dof.max(1),
                got: n,
            });
        }
        if dof < 6 || out.len() != rows * MAX_SOLUTIONS * dof {
            return Err(CoreError::WrongLength {
                what: "IK batch output (N x 8 x dof)",
                expected: rows * MAX_SOLUTIONS * dof,
                got: out.len(),
            });
        }
        if counts.len() != rows {
            return Err(CoreError::WrongLength {
                what: "IK batch counts (N)",
                expected: rows,
                got: counts.len(),
            });
        }
        crate::error::check_finite("IK batch start / seed value", start.values)?;
        let mut poses = Vec::with_capacity(rows);
        for (i, m) in targets.chunks_exact(16).enumerate() {
            let pose = matrix_pose_from_row_major(m, ROTATION_TOLERANCE, "IK target")
                .map_err(|e| CoreError::InvalidArgument(format!("target {i}: {e}")))?;
            poses.push(pose);
        }
        let chain = self.chain;
        poses
            .par_iter()
            .zip(
                out.par_chunks_mut(MAX_SOLUTIONS * dof)
                    .zip(counts.par_iter_mut()),
            )
            .enumerate()
            .with_min_len(64)
            .for_each_init(
                || Vec::<IkSolution>::with_capacity(MAX_SOLUTIONS),
                |sols, (i, (pose, (block, count)))| {
                    let base = if per_target {
                        &start.values[i * dof..(i + 1) * dof]
                    } else {
                        start.values
                    };
                    let seed: [f64; 6] = std::array::from_fn(|k| base[chain[k]]);
                    let opts = IkOptions {
                        seed: start.seeded.then_some(&seed),
                        all_turns: false,
                        ..*options
                    };
                    // Validated above, so solving cannot fail.
                    if self.solve_matrix_into(pose, &opts, sols).is_err() {
                        sols.clear();
                    }
                    block.fill(f64::NAN);
                    for (row, sol) in block.chunks_exact_mut(dof).zip(sols.iter()) {
                        row.copy_from_slice(base);
                        for (k, &j) in chain.iter().enumerate() {
                            row[j] = sol.q[k];
                        }
                    }
                    *count = sols.len().min(MAX_SOLUTIONS) as u32;
                },
            );
        Ok(())
    }
}
