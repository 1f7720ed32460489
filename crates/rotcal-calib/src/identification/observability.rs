//! Optimal pose selection for identification: the observability index O1 of Borm & Menq
//! (1991), `O1 = (σ₁ σ₂ ··· σ_L)^(1/L) / √m` of the column-scaled identification Jacobian of
//! the L identifiable parameters over m measurements, and a seeded greedy-then-exchange
//! search (Fedorov's exchange on `det(JᵀJ)`, which for a fixed number of poses maximises O1)
//! that picks N configurations out of a candidate set.
//!
//! Candidates outside the joint limits are rejected, and so is every candidate the caller's
//! `accept` test refuses (a collision check, for instance: rotcal-calib does not depend on the
//! planner, so the caller passes it in).

use nalgebra::DMatrix;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rotcal_core::Robot;

use super::columns;
use super::measurement::Observation;
use super::poe::{nominal_jacobian, MeasurementNoise, RobotIdentificationOptions};
use crate::error::{CalibError, Result};

const WHAT: &str = "pose selection";

/// Largest accepted candidate set.
pub const MAX_CANDIDATES: usize = 100_000;

/// Largest accepted product of the number of poses to pick and the number of candidates
/// (the greedy start and each exchange pass cost that many small solves).
pub const MAX_SELECTION_WORK: usize = 2_000_000;

/// Settings of [`select_poses`] and [`observability_index`].
#[derive(Debug, Clone, PartialEq)]
pub struct PoseSelectionOptions {
    /// Number of configurations to pick (at least 1).
    pub count: usize,
    /// Seed of the random start and of the tie-breaking order.
    pub seed: u64,
    /// The measurements will be full poses (else TCP positions).
    pub poses: bool,
    /// Measurement noise that weights orientation rows against position rows (default: both
    /// 1, i.e. 1 m per rad).
    pub noise: Option<MeasurementNoise>,
    /// Include the gravity compliances in the model.
    pub compliance: bool,
    /// Rank tolerance of the column analysis, in (0, 1) (default 1e-6).
    pub rank_tolerance: f64,
    /// Exchange passes at most (default 20).
    pub max_passes: usize,
}

impl Default for PoseSelectionOptions {
    fn default() -> Self {
        Self {
            count: 20,
            seed: 0,
            poses: false,
            noise: None,
            compliance: false,
            rank_tolerance: 1e-6,
            max_passes: 20,
        }
    }
}

/// The outcome of [`select_poses`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PoseSelection {
    /// Indices of the chosen configurations in the candidate list.
    pub indices: Vec<usize>,
    /// O1 of the chosen set.
    pub o1: f64,
    /// Candidates rejected (outside the limits or refused by `accept`).
    pub rejected: usize,
    /// Exchange passes spent.
    pub passes: usize,
}

/// Zero-residual observations (the kind the options ask for) at `qs` on the nominal model.
fn observations(
    robot: &Robot,
    qs: &[&[f64]],
    options: &PoseSelectionOptions,
) -> Result<Vec<Observation>> {
    qs.iter()
        .map(|q| {
            let tcp = robot.fk(q)?;
            Ok(if options.poses {
                Observation::pose(q.to_vec(), tcp)
            } else {
                Observation::position(q.to_vec(), tcp.translation.vector.into())
            })
        })
        .collect()
}

/// Per configuration, its rows of the scaled Jacobian of the identifiable parameters (the
/// columns scaled to an RMS of 1 per configuration over `qs`).
fn blocks(
    robot: &Robot,
    qs: &[&[f64]],
    options: &PoseSelectionOptions,
) -> Result<Vec<DMatrix<f64>>> {
    let obs = observations(robot, qs, options)?;
    let ident = RobotIdentificationOptions {
        noise: options.noise,
        compliance: options.compliance,
        rank_tolerance: options.rank_tolerance,
        ..Default::default()
    };
    let (j, _) = nominal_jacobian(robot, &obs, &ident)?;
    let a = columns::analyse(WHAT, &j, options.rank_tolerance)?;
    let n = qs.len() as f64;
    let scale: Vec<f64> = a
        .kept
        .iter()
        .map(|&c| (j.column(c).norm_squared() / n).sqrt())
        .collect();
    let k = j.nrows() / qs.len();
    Ok((0..qs.len())
        .map(|i| DMatrix::from_fn(k, a.kept.len(), |r, c| j[(i * k + r, a.kept[c])] / scale[c]))
        .collect())
}

/// O1 of stacked blocks.
fn o1_of(blocks: &[&DMatrix<f64>]) -> f64 {
    let Some(first) = blocks.first() else {
        return 0.0;
    };
    let (k, l) = (first.nrows(), first.ncols());
    let m = DMatrix::from_fn(k * blocks.len(), l, |r, c| blocks[r / k][(r % k, c)]);
    let s = m.svd(false, false).singular_values;
    let logsum: f64 = s.iter().map(|v| v.max(f64::MIN_POSITIVE).ln()).sum();
    (logsum / l as f64).exp() / (blocks.len() as f64).sqrt()
}

/// The observability index O1 of the configurations `qs` for `robot`'s complete model (the
/// column scaling taken from `qs` themselves).
pub fn observability_index(
    robot: &Robot,
    qs: &[&[f64]],
    options: &PoseSelectionOptions,
) -> Result<f64> {
    if qs.is_empty() {
        return Err(CalibError::TooFew {
            what: WHAT,
            unit: "configurations",
            needed: 1,
            got: 0,
        });
    }
    let b = blocks(robot, qs, options)?;
    Ok(o1_of(&b.iter().collect::<Vec<_>>()))
}

/// `log det(I + B A⁻¹ Bᵀ)`: the gain in `log det(A)` from adding block B.
fn gain(b: &DMatrix<f64>, a_inv: &DMatrix<f64>) -> f64 {
    let mut s = b * a_inv * b.transpose();
    for i in 0..s.nrows() {
        s[(i, i)] += 1.0;
    }
    match s.cholesky() {
        Some(ch) => 2.0 * ch.l().diagonal().iter().map(|v| v.ln()).sum::<f64>(),
        None => f64::NEG_INFINITY,
    }
}

fn inverse(a: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    a.clone()
        .try_inverse()
        .ok_or_else(|| CalibError::Degenerate {
            what: WHAT,
            reason: "the information matrix is singular".into(),
        })
}

/// Picks `options.count` configurations of `candidates` that maximise O1: a seeded greedy
/// start, then exchange passes until no swap raises `det(JᵀJ)`. Candidates outside the joint
/// limits, and those `accept` refuses, are not used.
pub fn select_poses(
    robot: &Robot,
    candidates: &[Vec<f64>],
    options: &PoseSelectionOptions,
    accept: impl Fn(&[f64]) -> bool,
) -> Result<PoseSelection> {
    if options.count == 0 {
        return Err(CalibError::InvalidArgument(
            "count must be at least 1".into(),
        ));
    }
    if candidates.len() > MAX_CANDIDATES {
        return Err(CalibError::InvalidArgument(format!(
            "at most {MAX_CANDIDATES} candidate configurations, got {}",
            candidates.len()
        )));
    }
    if options.max_passes > 10_000 {
        return Err(CalibError::InvalidArgument(format!(
            "max_passes must be at most 10000, got {}",
            options.max_passes
        )));
    }
    for q in candidates {
        robot.check_q(q)?;
    }
    let valid: Vec<usize> = (0..candidates.len())
        .filter(|&i| robot.within_limits(&candidates[i]) && accept(&candidates[i]))
        .collect();
    let rejected = candidates.len() - valid.len();
    if valid.len() < options.count {
        return Err(CalibError::TooFew {
            what: WHAT,
            unit: "valid candidate configurations (within limits, accepted)",
            needed: options.count,
            got: valid.len(),
        });
    }
    if options.count.saturating_mul(valid.len()) > MAX_SELECTION_WORK {
        return Err(CalibError::InvalidArgument(format!(
            "picking {} of {} candidates exceeds the limit of {MAX_SELECTION_WORK} (count x candidates)",
            options.count,
            valid.len()
        )));
    }
    let qs: Vec<&[f64]> = valid.iter().map(|&i| candidates[i].as_slice()).collect();
    let b = blocks(robot, &qs, options)?;
    let l = b[0].ncols();
    let mut order: Vec<usize> = (0..b.len()).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    order.shuffle(&mut rng);
    // Greedy from a small ridge; the first pose is the seed's.
    let ridge = 1e-6;
    let mut a = DMatrix::<f64>::identity(l, l) * ridge;
    let mut chosen: Vec<usize> = Vec::with_capacity(options.count);
    let mut used = vec![false; b.len()];
    for step in 0..options.count {
        let pick = if step == 0 {
            order[0]
        } else {
            let a_inv = inverse(&a)?;
            let mut best = (f64::NEG_INFINITY, order[0]);
            for &c in order.iter().filter(|&&c| !used[c]) {
                let g = gain(&b[c], &a_inv);
                if g > best.0 {
                    best = (g, c);
                }
            }
            best.1
        };
        used[pick] = true;
        chosen.push(pick);
        a += b[pick].transpose() * &b[pick];
    }
    // Exchange passes.
    let mut passes = 0;
    while passes < options.max_passes {
        passes += 1;
        let mut improved = false;
        for slot in chosen.iter_mut() {
            let x = *slot;
            let without = &a - b[x].transpose() * &b[x];
            let inv = inverse(&without)?;
            let keep = gain(&b[x], &inv);
            let mut best = (keep, x);
            for &c in order.iter().filter(|&&c| !used[c]) {
                let g = gain(&b[c], &inv);
                if g > best.0 + 1e-9 * best.0.abs().max(1.0) {
                    best = (g, c);
                }
            }
            if best.1 != x {
                used[x] = false;
                used[best.1] = true;
                *slot = best.1;
                a = without + b[best.1].transpose() * &b[best.1];
                improved = true;
            }
        }
        if !improved {
            break;
        }
    }
    let o1 = o1_of(&chosen.iter().map(|&c| &b[c]).collect::<Vec<_>>());
    Ok(PoseSelection {
        indices: chosen.iter().map(|&c| valid[c]).collect(),
        o1,
        rejected,
        passes,
    })
}
