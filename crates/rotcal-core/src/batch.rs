//! Batch forms of the dynamics and kinematics queries: many samples in one call, for learning
//! and data-generation pipelines (torque datasets, Jacobians of a million configurations).
//!
//! Every function takes row-major slices (`N x dof` joint values, one sample per row, in the
//! robot's coordinates: see [`crate::model::coupling`] for mimic joints) and
//! writes row-major results into a caller's slice: torques and accelerations `N x dof`, mass
//! matrices `N x dof x dof`, Jacobians `N x 6 x dof` (rows `vx vy vz wx wy wz`, as
//! [`Robot::jacobian`]). Inputs are checked whole before any work (lengths, finite values, the
//! settings), after which each sample runs the single-sample kernel without re-checking; a
//! sample that fails during the work (a singular mass matrix) stops the call with
//! [`CoreError::BatchSample`], naming the first such sample.
//!
//! The batch is cut into chunks of [`BATCH_CHUNK`] samples, independent of the number of
//! threads, and the chunks run on rayon's pool (bounded by `RAYON_NUM_THREADS`) with one work
//! buffer per worker; no call allocates per sample. Each sample's result depends on that
//! sample alone, so it is bit for bit the single-sample function's on any thread count. The
//! dynamics batches run four samples per pass of the kernels (`crate::dynamics::four`; with
//! mimic joints on the tree, each sample then reduced), with the same bits.

use nalgebra::Matrix6xX;
use rayon::prelude::*;

use crate::dynamics::four::{pick4, FourPoses, FourSampleData, Reused};
use crate::dynamics::rnea::overflow_check;
use crate::dynamics::world::Poses;
use crate::dynamics::{DynamicsData, DynamicsOptions};
use crate::error::{CoreError, Result};
use crate::kinematics::JacobianFrame;
use crate::model::Robot;
use crate::quad::QUAD;
use crate::simd::prefetch;
use crate::spec::Named;

/// Samples per unit of parallel work.
pub const BATCH_CHUNK: usize = 64;

/// How [`Robot::forward_dynamics_batch`] solves for the accelerations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ForwardMethod {
    /// Cholesky factorisation of the mass matrix ([`Robot::forward_dynamics`]).
    #[default]
    Cholesky,
    /// The articulated-body algorithm ([`Robot::aba`]).
    Aba,
}

impl Named for ForwardMethod {
    const WHAT: &'static str = "method";
    const NAMES: &'static [(&'static str, Self)] =
        &[("cholesky", Self::Cholesky), ("aba", Self::Aba)];
}

/// Checks a batch input of `rows x width` values: length and finite entries (named by sample
/// and column).
fn check_rows(what: &'static str, values: &[f64], rows: usize, width: usize) -> Result<()> {
    if values.len() != rows * width {
        return Err(CoreError::WrongLength {
            what,
            expected: rows * width,
            got: values.len(),
        });
    }
    match first_non_finite(values) {
        Some(k) => Err(CoreError::InvalidArgument(format!(
            "{what}: non-finite value at sample {}, column {}",
            k / width.max(1),
            k % width.max(1)
        ))),
        None => Ok(()),
    }
}

/// Values per block of the finite-value scan.
const SCAN_BLOCK: usize = 4096;

/// The index of the first non-finite value, if any. Blocks of [`SCAN_BLOCK`] values are
/// scanned without early exit (so the test runs in SIMD lanes), on rayon's pool when the
/// input spans several blocks; the exact index is then found in the first failing block.
/// The input check of a large batch was otherwise the serial part of a parallel call.
fn first_non_finite(values: &[f64]) -> Option<usize> {
    let finite = |block: &[f64]| block.iter().fold(true, |ok, v| ok & v.is_finite());
    let block = if values.len() > SCAN_BLOCK && rayon::current_num_threads() > 1 {
        values.par_chunks(SCAN_BLOCK).position_first(|b| !finite(b))
    } else {
        values.chunks(SCAN_BLOCK).position(|b| !finite(b))
    }?;
    let start = block * SCAN_BLOCK;
    values[start..]
        .iter()
        .position(|v| !v.is_finite())
        .map(|k| start + k)
}

/// The number of samples in a joint batch `q` (`N x dof`), checked whole.
fn batch_rows(robot: &Robot, q: &[f64]) -> Result<usize> {
    let n = robot.dof();
    if n == 0 {
        return Err(CoreError::InvalidModel("the robot has no joints".into()));
    }
    if !q.len().is_multiple_of(n) {
        return Err(CoreError::InvalidArgument(format!(
            "joint batch: {} values is not a whole number of rows of {n}",
            q.len()
        )));
    }
    let rows = q.len() / n;
    check_rows("joint batch", q, rows, n)?;
    Ok(rows)
}

/// Checks that `out` holds `rows x width` values.
fn check_out(out: &[f64], rows: usize, width: usize) -> Result<()> {
    if out.len() != rows * width {
        return Err(CoreError::WrongLength {
            what: "batch output",
            expected: rows * width,
            got: out.len(),
        });
    }
    Ok(())
}

/// Runs `work(scratch, sample, out_row)` for every sample, `out` cut into rows of `width`
/// values, in chunks of [`BATCH_CHUNK`] samples on rayon's pool with one `init()` scratch per
/// chunk run. The first failing sample (lowest index) is reported, on any thread count.
pub(crate) fn for_each_sample<S, I, W>(
    out: &mut [f64],
    width: usize,
    init: I,
    work: W,
) -> Result<()>
where
    I: Fn() -> S + Sync + Send,
    W: Fn(&mut S, usize, &mut [f64]) -> Result<()> + Sync + Send,
{
    for_each_row(out, width, 1, init, |scratch, sample, row| {
        work(scratch, sample, row).map_err(|e| (0, e))
    })
}

/// [`for_each_sample`] over rows of `per_row` samples each (`width` values per row):
/// `work(scratch, row, out_row)` fails with the offset of the failing sample within its row,
/// and the lowest failing sample index is reported.
fn for_each_row<S, I, W>(
    out: &mut [f64],
    width: usize,
    per_row: usize,
    init: I,
    work: W,
) -> Result<()>
where
    I: Fn() -> S + Sync + Send,
    W: Fn(&mut S, usize, &mut [f64]) -> std::result::Result<(), (usize, CoreError)> + Sync + Send,
{
    let chunk = |scratch: &mut S, c: usize, block: &mut [f64]| -> Option<(usize, CoreError)> {
        for (k, out_row) in block.chunks_exact_mut(width).enumerate() {
            let row = c * BATCH_CHUNK + k;
            prefetch(out_row);
            if let Err((offset, e)) = work(scratch, row, out_row) {
                return Some((row * per_row + offset, e));
            }
        }
        None
    };
    if width == 0 {
        return Ok(());
    }
    // One chunk, or a pool of one thread: on the calling thread (handing the work to a single
    // worker and waiting for it only adds the wake-up).
    let failed = if out.len() <= BATCH_CHUNK * width || rayon::current_num_threads() == 1 {
        chunk(&mut init(), 0, out)
    } else {
        out.par_chunks_mut(BATCH_CHUNK * width)
            .enumerate()
            .map_init(&init, |scratch, (c, block)| chunk(scratch, c, block))
            .flatten()
            .min_by_key(|(sample, _)| *sample)
    };
    match failed {
        Some((index, source)) => Err(CoreError::BatchSample {
            index,
            source: Box::new(source),
        }),
        None => Ok(()),
    }
}

/// [`for_each_sample`] for the world-frame dynamics kernels, four samples per pass
/// ([`crate::dynamics::four`]): `four(data, samples, block)` writes the results of the four
/// samples `samples` into the four rows of `block` at once (bit for bit the one-sample
/// results). A failure among them runs them again one at a time with `one(data, sample, row)`
/// (on a one-sample data made on first use), which names the failing sample. The last rows
/// (fewer than four) run as one group with the last row repeated, of which only the rows that
/// exist are kept.
fn for_each_four<F, O>(
    robot: &Robot,
    rows: usize,
    out: &mut [f64],
    width: usize,
    four: F,
    one: O,
) -> Result<()>
where
    F: Fn(&mut FourSampleData, [usize; QUAD], &mut [f64]) -> Result<()> + Sync + Send,
    O: Fn(&mut DynamicsData, usize, &mut [f64]) -> Result<()> + Sync + Send,
{
    let init = || DynamicsData::new(robot);
    if width == 0 {
        return Ok(());
    }
    let groups = rows / QUAD;
    let (head, tail) = out.split_at_mut(groups * QUAD * width);
    let grouped = for_each_row(
        head,
        QUAD * width,
        QUAD,
        || (Reused::for_robot(robot), None),
        |(data, single): &mut (Reused, Option<DynamicsData>), g, block| {
            let first = g * QUAD;
            // The one-sample data is made when first needed (on a failure).
            if four(data, std::array::from_fn(|l| first + l), block).is_err() {
                let single = single.get_or_insert_with(init);
                for (l, row) in block.chunks_exact_mut(width).enumerate() {
                    one(single, first + l, row).map_err(|e| (l, e))?;
                }
            }
            Ok(())
        },
    );
    // A failure among the groups comes first.
    grouped?;
    let (first, last) = (groups * QUAD, tail.len() / width);
    if last == 0 {
        return Ok(());
    }
    let mut block = vec![0.0; QUAD * width];
    let samples = std::array::from_fn(|l| first + l.min(last - 1));
    if four(&mut Reused::for_robot(robot), samples, &mut block).is_ok() {
        tail.copy_from_slice(&block[..tail.len()]);
        return Ok(());
    }
    one_by_one(first, tail, width, init(), one)
}

/// `work(data, first + k, row)` for the rows `k` of `rows` in turn, a failure named by its
/// sample index.
fn one_by_one<W>(
    first: usize,
    rows: &mut [f64],
    width: usize,
    mut data: DynamicsData,
    work: W,
) -> Result<()>
where
    W: Fn(&mut DynamicsData, usize, &mut [f64]) -> Result<()>,
{
    for (k, row) in rows.chunks_exact_mut(width).enumerate() {
        let i = first + k;
        work(&mut data, i, row).map_err(|source| CoreError::BatchSample {
            index: i,
            source: Box::new(source),
        })?;
    }
    Ok(())
}

impl Robot {
    /// [`Robot::rnea`] for every row of `q`, `v`, `a` (`N x dof` each) into `out` (`N x dof`).
    pub fn rnea_batch(
        &self,
        q: &[f64],
        v: &[f64],
        a: &[f64],
        options: &DynamicsOptions,
        out: &mut [f64],
    ) -> Result<()> {
        let (rows, n) = (batch_rows(self, q)?, self.dof());
        check_rows("velocity batch", v, rows, n)?;
        check_rows("acceleration batch", a, rows, n)?;
        check_out(out, rows, n)?;
        options.check_for(self)?;
        for_each_four(
            self,
            rows,
            out,
            n,
            |data, samples, block| {
                let (v, a) = (Some(pick4(v, samples, n)), Some(pick4(a, samples, n)));
                self.rnea_four(pick4(q, samples, n), v, a, true, options, data, block);
                overflow_check("RNEA", block).map(|_| ())
            },
            |data, i, row| {
                let r = i * n..(i + 1) * n;
                let (q, v, a) = (&q[r.clone()], Some(&v[r.clone()]), Some(&a[r]));
                let tau = self.rnea_coords(q, v, a, true, options, data);
                row.copy_from_slice(overflow_check("RNEA", tau)?);
                Ok(())
            },
        )
    }

    /// [`Robot::gravity_torque`] for every row of `q` (`N x dof`) into `out` (`N x dof`).
    pub fn gravity_batch(
        &self,
        q: &[f64],
        options: &DynamicsOptions,
        out: &mut [f64],
    ) -> Result<()> {
        let (rows, n) = (batch_rows(self, q)?, self.dof());
        check_out(out, rows, n)?;
        options.check_for(self)?;
        for_each_four(
            self,
            rows,
            out,
            n,
            |data, samples, block| {
                self.rnea_four(
                    pick4(q, samples, n),
                    None,
                    None,
                    false,
                    options,
                    data,
                    block,
                );
                Ok(())
            },
            |data, i, row| {
                let q = &q[i * n..(i + 1) * n];
                row.copy_from_slice(self.rnea_coords(q, None, None, false, options, data));
                Ok(())
            },
        )
    }

    /// [`Robot::mass_matrix`] for every row of `q` (`N x dof`) into `out` (`N x dof x dof`,
    /// each matrix row-major).
    pub fn mass_matrix_batch(
        &self,
        q: &[f64],
        options: &DynamicsOptions,
        out: &mut [f64],
    ) -> Result<()> {
        let (rows, n) = (batch_rows(self, q)?, self.dof());
        check_out(out, rows, n * n)?;
        options.check_for(self)?;
        // M is symmetric with both halves written from the same value: its column-major
        // storage is its row-major one.
        for_each_four(
            self,
            rows,
            out,
            n * n,
            |data, samples, block| {
                self.crba_four(FourPoses::At(pick4(q, samples, n)), options, data, block);
                Ok(())
            },
            |data, i, block| {
                let q = &q[i * n..(i + 1) * n];
                block.copy_from_slice(self.crba_coords(q, options, data).as_slice());
                Ok(())
            },
        )
    }

    /// Forward dynamics ([`Robot::forward_dynamics`] or [`Robot::aba`], by `method`) for every
    /// row of `q`, `v`, `tau` (`N x dof` each) into `out` (`N x dof`).
    #[allow(clippy::too_many_arguments)]
    pub fn forward_dynamics_batch(
        &self,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        method: ForwardMethod,
        options: &DynamicsOptions,
        out: &mut [f64],
    ) -> Result<()> {
        let (rows, n) = (batch_rows(self, q)?, self.dof());
        check_rows("velocity batch", v, rows, n)?;
        check_rows("torque batch", tau, rows, n)?;
        check_out(out, rows, n)?;
        options.check_for(self)?;
        if method == ForwardMethod::Aba {
            self.refuse_mimic("ABA", "ForwardMethod::Cholesky")?;
        }
        // ABA has no reduced form: mimic joints are refused above.
        for_each_four(
            self,
            rows,
            out,
            n,
            |data, samples, block| {
                let (q, v, tau) = (
                    pick4(q, samples, n),
                    pick4(v, samples, n),
                    pick4(tau, samples, n),
                );
                match method {
                    ForwardMethod::Cholesky => {
                        self.forward_dynamics_four(q, v, tau, options, data, block)?
                    }
                    ForwardMethod::Aba => self.aba_four(q, v, tau, options, data, block)?,
                }
                overflow_check("forward dynamics", block).map(|_| ())
            },
            |data, i, row| {
                let r = i * n..(i + 1) * n;
                let (q, v, tau) = (&q[r.clone()], &v[r.clone()], &tau[r]);
                match method {
                    ForwardMethod::Cholesky => row.copy_from_slice(
                        self.forward_dynamics_unchecked(q, v, tau, options, data)?,
                    ),
                    ForwardMethod::Aba => {
                        self.aba_unchecked(Poses::At(q), v, tau, options, data)?;
                        row.copy_from_slice(&data.qdd);
                    }
                }
                Ok(())
            },
        )
    }

    /// [`Robot::jacobian`] of the TCP for every row of `q` (`N x dof`) into `out`
    /// (`N x 6 x dof`, each Jacobian row-major).
    pub fn jacobian_batch(
        &self,
        q: &[f64],
        reference: JacobianFrame,
        out: &mut [f64],
    ) -> Result<()> {
        let (rows, n) = (batch_rows(self, q)?, self.dof());
        check_out(out, rows, 6 * n)?;
        let init = || (self.kinematics_data(), Matrix6xX::zeros(n));
        for_each_sample(out, 6 * n, init, |(data, j), i, block| {
            self.jacobian_into(&q[i * n..(i + 1) * n], reference, data, j)?;
            write_row_major(j, block);
            Ok(())
        })
    }

    /// [`Robot::frame_jacobian`] of link frame `frame` for every row of `q` (`N x dof`) into
    /// `out` (`N x 6 x dof`, each Jacobian row-major).
    pub fn frame_jacobian_batch(
        &self,
        q: &[f64],
        frame: usize,
        reference: JacobianFrame,
        out: &mut [f64],
    ) -> Result<()> {
        let (rows, n) = (batch_rows(self, q)?, self.dof());
        check_out(out, rows, 6 * n)?;
        self.check_frame(frame)?;
        let init = || (self.kinematics_data(), Matrix6xX::zeros(n));
        for_each_sample(out, 6 * n, init, |(data, j), i, block| {
            self.frame_jacobian_into(&q[i * n..(i + 1) * n], frame, reference, data, j)?;
            write_row_major(j, block);
            Ok(())
        })
    }
}

/// A `6 x n` matrix into `out`, row-major.
fn write_row_major(j: &Matrix6xX<f64>, out: &mut [f64]) {
    let n = j.ncols();
    for (r, row) in out.chunks_exact_mut(n).enumerate() {
        for (c, x) in row.iter_mut().enumerate() {
            *x = j[(r, c)];
        }
    }
}
