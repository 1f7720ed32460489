//! Bounds on how far the robot's bodies move over a straight joint-space motion: the basis of
//! the certified motion check of [`ArmSpace`](super::ArmSpace).
//!
//! A point `p` carried by joint `k` moves, when the joints turn at rates `q̇`, with velocity
//! `Σ_i ω_i × (p − o_i)` over the joints `i` from the root to `k` (prismatic joints add their
//! rate along their axis), so its speed is at most `Σ_i ρ_i |q̇_i|` with `ρ_i` any bound on the
//! distance of `p` from joint `i`'s axis, and over a straight motion `Δq` its displacement is at
//! most `Σ_i ρ_i |Δq_i|`: a Lipschitz bound on forward kinematics. `ρ_i` is bounded without
//! knowing the configuration by the triangle inequality along the chain: the body's reach from
//! its own joint origin plus the lengths of the joint placements between joint `i` and it (plus
//! the largest travel of any prismatic joint in between).
//!
//! At a known configuration the bound tightens: the distance of a group's points from joint
//! `i`'s axis is measured there (the group's centre, plus its spread), and can change over a
//! piece of the motion only by the motion of the joints between `i` and the group, so over a
//! piece of half-length `h` around the measured state a point moves at most
//! `Σ_i |Δq_i| (ρ_i h + ½ W_i h²)`, with `W_i` the global bound of that inner motion per unit
//! of the piece parameter ([`Levers::growth`], never above the global bound).
//!
//! A body whose every point moves at most `δ` stays inside its placement at the motion's
//! midpoint grown by `δ` on each side, so "the midpoint, with every body grown by its `δ`, is
//! collision-free" proves the whole motion free. The check bisects the motion until that holds
//! for every piece, or a piece's midpoint collides.

use nalgebra::{Point3, Vector3};
use rotcal_core::model::JointKind;
use rotcal_core::{KinematicsData, Robot};

/// One rigid group of points (a body, or all spheres one joint carries): the joint that moves
/// it, its centre in that joint's frame and how far its points lie from the centre.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Group {
    /// The joint that moves the group (`None`: fixed to the root).
    pub joint: Option<usize>,
    /// Centre of the group in the joint's frame (world frame for a group fixed to the root).
    pub centre: Vector3<f64>,
    /// Largest distance of the group's points from the centre.
    pub spread: f64,
}

/// Lever arms of the rigid groups of a robot: for group `g`, `levers[g * dof + i]` bounds the
/// distance from joint `i`'s axis to any point of the group (1 for a prismatic joint; 0 for a
/// joint that does not move the group), plus what [`Levers::growth`] needs to tighten it.
///
/// The levers are per coordinate: with mimic joints, joint `j` turns by `|m_j|` times its
/// coordinate's step, so its lever arm, times `|m_j|`, adds to its coordinate's.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Levers {
    dof: usize,
    levers: Vec<f64>,
    groups: Vec<Group>,
    /// Per group, the range of `path` holding the joints from its own up to the root.
    paths: Vec<(usize, usize)>,
    path: Vec<PathJoint>,
    prismatic: Vec<bool>,
}

/// A joint on a group's path to the root: its coordinate, the factor from the coordinate's
/// step to its own, and its lever arm for the group.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PathJoint {
    joint: usize,
    coordinate: usize,
    factor: f64,
    lever: f64,
}

impl Levers {
    /// Lever arms of `groups`. `None` when a prismatic joint with unbounded travel carries
    /// another joint: the bound does not exist and motions can only be checked by samples.
    pub(crate) fn new(robot: &Robot, groups: Vec<Group>) -> Option<Self> {
        let dof = robot.dof();
        let prismatic: Vec<bool> = robot
            .joints()
            .iter()
            .map(|j| j.kind == JointKind::Prismatic)
            .collect();
        let mut levers = vec![0.0; groups.len() * dof];
        let (mut paths, mut path) = (Vec::with_capacity(groups.len()), Vec::new());
        for (g, group) in groups.iter().enumerate() {
            let row = &mut levers[g * dof..(g + 1) * dof];
            let first = path.len();
            let mut distance = group.centre.norm() + group.spread;
            let mut current = group.joint;
            while let Some(j) = current {
                let joint = &robot.joints()[j];
                let (coordinate, factor) = robot
                    .coupling()
                    .map_or((j, 1.0), |c| (c.coordinate(j), c.multiplier(j).abs()));
                let (lever, travel) = if prismatic[j] {
                    // The coordinate limits keep every joint within its own.
                    let travel = joint.limits.lower.abs().max(joint.limits.upper.abs());
                    if !travel.is_finite() && joint.parent.is_some() {
                        return None;
                    }
                    (1.0, travel)
                } else {
                    (distance, 0.0)
                };
                row[coordinate] += factor * lever;
                path.push(PathJoint {
                    joint: j,
                    coordinate,
                    factor,
                    lever,
                });
                distance += joint.placement.translation.vector.norm() + travel;
                current = joint.parent;
            }
            paths.push((first, path.len()));
        }
        Some(Self {
            dof,
            levers,
            groups,
            paths,
            path,
            prismatic,
        })
    }

    /// How far any point of group `g` moves over the straight motion of joint-space length
    /// `|Δq_i| = step[i]` (the global bound).
    #[inline]
    pub(crate) fn displacement(&self, g: usize, step: &[f64]) -> f64 {
        self.levers[g * self.dof..(g + 1) * self.dof]
            .iter()
            .zip(step)
            .map(|(l, s)| l * s)
            .sum()
    }

    /// How far any point of group `g` moves over the piece of half-length `h` (a fraction of
    /// the whole motion, whose joint steps are `step`) around the state placed in `data`: the
    /// tightened bound of the module docs, never above `h` times [`Levers::displacement`].
    pub(crate) fn growth(&self, g: usize, data: &KinematicsData, step: &[f64], h: f64) -> f64 {
        let group = &self.groups[g];
        let Some(k) = group.joint else {
            return 0.0;
        };
        let centre = data.joint_transform(k) * Point3::from(group.centre);
        let (first, end) = self.paths[g];
        // `inner`: how fast the joints between joint i and the group can move its points
        // relative to joint i's frame (global bound), accumulated from the group upwards.
        let (mut inner, mut total, mut global) = (0.0, 0.0, 0.0);
        for p in &self.path[first..end] {
            let (i, s) = (p.joint, step[p.coordinate] * p.factor);
            global += p.lever * s;
            let rho = if self.prismatic[i] {
                1.0
            } else {
                let pose = data.joint_transform(i);
                let arm = centre - Point3::from(pose.translation.vector);
                pose.rotation.matrix().column(2).cross(&arm).norm() + group.spread
            };
            let inner_term = if self.prismatic[i] {
                0.0
            } else {
                0.5 * inner * h
            };
            total += s * h * (rho + inner_term);
            inner += p.lever * s;
        }
        total.min(global * h)
    }

    /// Number of groups.
    pub(crate) fn len(&self) -> usize {
        self.groups.len()
    }
}

/// Smallest growth (m) the bisection goes down to: a motion that passes closer than this to an
/// obstacle (or to another link) without touching it is reported as colliding.
pub(crate) const MIN_GROWTH: f64 = 1e-6;

/// Most midpoint checks one certified motion may take before it is reported as colliding (a
/// motion grazing an obstacle along a long stretch).
pub(crate) const MAX_CHECKS: usize = 100_000;

/// Proves the straight motion over `[0, 1]` free by bisection (see the module docs):
/// `free_grown(t, scale)` must say whether the state at `t`, with every group grown by `scale`
/// times its displacement over the whole motion, is free; `scale` is half the piece's length.
/// `largest` is the largest displacement of any group over the whole motion.
pub(crate) fn certify(largest: f64, mut free_grown: impl FnMut(f64, f64) -> bool) -> bool {
    let mut stack: Vec<(f64, f64)> = Vec::with_capacity(64);
    stack.push((0.0, 1.0));
    let mut checks = 0;
    while let Some((t0, t1)) = stack.pop() {
        let half = 0.5 * (t1 - t0);
        let mid = t0 + half;
        checks += 1;
        if free_grown(mid, half) {
            continue;
        }
        if largest * half < MIN_GROWTH || checks >= MAX_CHECKS || !free_grown(mid, 0.0) {
            return false;
        }
        stack.push((mid, t1));
        stack.push((t0, mid));
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 1-D "robot": a point moving from `a` to `b`, obstacles as intervals, and a displacement
    /// bound twice the true one (lever arms overestimate, as on a real arm).
    fn free_between(obstacles: &[(f64, f64)], a: f64, b: f64) -> bool {
        let at = |t: f64| a + (b - a) * t;
        let bound = 2.0 * (b - a).abs();
        certify(bound, |t, scale| {
            let (p, g) = (at(t), bound * scale);
            obstacles.iter().all(|&(lo, hi)| p + g < lo || p - g > hi)
        })
    }

    #[test]
    fn a_thin_obstacle_between_samples_is_found() {
        // 1e-4 wide, between the samples a 0.02 step would take.
        assert!(!free_between(&[(0.5101, 0.5102)], 0.0, 1.0));
        assert!(free_between(&[(1.2, 1.3)], 0.0, 1.0));
        // A clearance of 1e-5 is proven, 1e-7 is below the resolution and refused.
        assert!(free_between(&[(1.00001, 1.1)], 0.0, 1.0));
        assert!(!free_between(&[(1.0000001, 1.1)], 0.0, 1.0));
    }
}
