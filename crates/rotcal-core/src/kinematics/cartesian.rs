//! Cartesian paths (paper §2.2.3): linear interpolation of the position and spherical linear
//! interpolation (SLERP) of the orientation between poses, mapped to joint space by IK while
//! staying on one solution branch.

use nalgebra::{Isometry3, Translation3};

use super::{ClosedFormIk, IkOptions, NumericIk, NumericIkOptions};
use crate::error::{CoreError, Result};
use crate::model::Robot;

/// The pose a fraction `s` (0 to 1) of the way from `a` to `b`: linear in position, SLERP in
/// orientation (along the shorter arc).
pub fn interpolate_pose(a: &Isometry3<f64>, b: &Isometry3<f64>, s: f64) -> Isometry3<f64> {
    let p = a.translation.vector.lerp(&b.translation.vector, s);
    let r = a.rotation.slerp(&b.rotation, s);
    Isometry3::from_parts(Translation3::from(p), r)
}

/// `samples` poses evenly spaced from `a` to `b` (both included); `samples >= 2`.
pub fn linear_path(
    a: &Isometry3<f64>,
    b: &Isometry3<f64>,
    samples: usize,
) -> Result<Vec<Isometry3<f64>>> {
    crate::math::check_pose("path start", a)?;
    crate::math::check_pose("path end", b)?;
    if samples < 2 {
        return Err(CoreError::InvalidArgument(format!(
            "a linear path needs at least 2 samples, got {samples}"
        )));
    }
    let last = (samples - 1) as f64;
    // The end points are returned exactly, not re-interpolated.
    Ok((0..samples)
        .map(|i| match i {
            0 => *a,
            i if i == samples - 1 => *b,
            i => interpolate_pose(a, b, i as f64 / last),
        })
        .collect())
}

/// Evenly spaced poses from `a` to `b` with no step above `max_translation` (m) or
/// `max_rotation` (rad).
pub fn linear_path_with_resolution(
    a: &Isometry3<f64>,
    b: &Isometry3<f64>,
    max_translation: f64,
    max_rotation: f64,
) -> Result<Vec<Isometry3<f64>>> {
    if !(max_translation > 0.0 && max_rotation > 0.0) {
        return Err(CoreError::InvalidArgument(
            "path resolution must be positive".into(),
        ));
    }
    crate::math::check_pose("path start", a)?;
    crate::math::check_pose("path end", b)?;
    let (dp, dr) = crate::math::pose_distance(a, b);
    let steps = (dp / max_translation)
        .max(dr / max_rotation)
        .ceil()
        .max(1.0);
    if steps > 1e7 {
        return Err(CoreError::InvalidArgument(format!(
            "path would need {steps:.0} samples"
        )));
    }
    linear_path(a, b, steps as usize + 1)
}

/// Settings of [`joint_path`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CartesianOptions {
    /// Largest allowed change of any joint between consecutive samples (rad or m); a larger
    /// one is reported as a branch jump.
    pub max_joint_step: f64,
    /// Numeric IK settings, used when the robot has no closed-form solver.
    pub numeric: NumericIkOptions,
}

impl Default for CartesianOptions {
    fn default() -> Self {
        Self {
            max_joint_step: 0.25,
            numeric: NumericIkOptions {
                max_restarts: 0,
                ..NumericIkOptions::default()
            },
        }
    }
}

/// Maps sampled TCP poses to joint space, starting from the solution nearest `q_start`, and
/// keeping that solution branch: each sample takes the IK solution nearest the previous one,
/// which must lie on the same branch (closed-form solver) and within
/// [`CartesianOptions::max_joint_step`]. Fails with [`CoreError::CartesianPath`] at the first
/// sample that is unreachable, outside the limits, or would jump branches.
pub fn joint_path(
    robot: &Robot,
    poses: &[Isometry3<f64>],
    q_start: &[f64],
    options: &CartesianOptions,
) -> Result<Vec<Vec<f64>>> {
    robot.check_q(q_start)?;
    if options.max_joint_step.is_nan() || options.max_joint_step <= 0.0 {
        return Err(CoreError::InvalidArgument(
            "max_joint_step must be positive".into(),
        ));
    }
    let count = poses.len();
    let fail = |index: usize, reason: String| CoreError::CartesianPath {
        index,
        count,
        reason,
    };
    for (i, p) in poses.iter().enumerate() {
        crate::math::check_pose("path pose", p).map_err(|e| fail(i, e.to_string()))?;
    }
    let mut out: Vec<Vec<f64>> = Vec::with_capacity(count);
    let mut prev = q_start.to_vec();
    match ClosedFormIk::new(robot) {
        Ok(ik) => {
            let chain = *ik.chain();
            let mut branch = None;
            let mut sols = Vec::with_capacity(8);
            for (i, pose) in poses.iter().enumerate() {
                let seed: [f64; 6] = std::array::from_fn(|k| prev[chain[k]]);
                let ik_options = IkOptions {
                    seed: Some(&seed),
                    ..IkOptions::default()
                };
                ik.solve_into(pose, &ik_options, &mut sols)?;
                let Some(best) = sols.first() else {
                    return Err(fail(
                        i,
                        "no IK solution within the joint limits (unreachable)".into(),
                    ));
                };
                match branch {
                    None => branch = Some(best.branch),
                    Some(b) if b != best.branch && !best.singularity.any() => {
                        return Err(fail(
                            i,
                            format!(
                                "the nearest solution changes branch ({b:?} to {:?})",
                                best.branch
                            ),
                        ));
                    }
                    _ => {}
                }
                let mut q = prev.clone();
                for (k, &j) in chain.iter().enumerate() {
                    q[j] = best.q[k];
                }
                if i > 0 {
                    check_step(&prev, &q, options.max_joint_step).map_err(|r| fail(i, r))?;
                }
                out.push(q.clone());
                prev = q;
            }
        }
        Err(_) => {
            let mut solver = NumericIk::new(robot);
            for (i, pose) in poses.iter().enumerate() {
                let r = solver.solve(robot, pose, &prev, &options.numeric)?;
                if !r.solved() {
                    return Err(fail(
                        i,
                        format!(
                            "numeric IK failed ({:?}, residual {:.3e} m)",
                            r.status, r.position_error
                        ),
                    ));
                }
                if i > 0 {
                    check_step(&prev, &r.q, options.max_joint_step).map_err(|m| fail(i, m))?;
                }
                out.push(r.q.clone());
                prev = r.q;
            }
        }
    }
    Ok(out)
}

fn check_step(prev: &[f64], q: &[f64], max_step: f64) -> std::result::Result<(), String> {
    let (j, step) = prev
        .iter()
        .zip(q)
        .map(|(a, b)| (b - a).abs())
        .enumerate()
        .fold(
            (0, 0.0),
            |best, (j, s)| if s > best.1 { (j, s) } else { best },
        );
    if step > max_step {
        return Err(format!(
            "joint {j} would move {step:.4} in one sample (branch jump; limit {max_step})"
        ));
    }
    Ok(())
}
