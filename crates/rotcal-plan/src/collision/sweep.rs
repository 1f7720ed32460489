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
//! At a known configuration the bound tightens: over a piece of half-length `h` around a
//! measured state, a point moves at most `|ṗ| h + ½ A h²` (Taylor), with `ṗ` its velocity at
//! that state (the vector sum of the joints' contributions, computed there) and `A` a bound on
//! its second derivative anywhere, from the chain's lever arms ([`Levers::curvature`]; never
//! above the global bound, [`Levers::growth`]).
//!
//! A body whose every point moves at most `δ` stays inside its placement at the motion's
//! midpoint grown by `δ` on each side, so "the midpoint, with every body grown by its `δ`, is
//! collision-free" proves the whole motion free. The check lays pieces end to end along the
//! motion, each as long as that test allows ([`certify`]).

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
    /// Per joint (parents first): its parent, coordinate and factor from the coordinate's step.
    joints: Vec<JointRate>,
}

/// How a joint turns over a motion: its parent, and its coordinate and the (signed) factor from
/// the coordinate's step to its own.
#[derive(Debug, Clone, Copy, PartialEq)]
struct JointRate {
    parent: Option<usize>,
    coordinate: usize,
    factor: f64,
}

/// The growth scratch of one thread for the [`Levers`] it was made by ([`Levers::sweep_data`]):
/// per group, the terms fixed for a motion ([`Levers::start_sweep`]); per joint, its body's
/// motion at the placed state ([`Levers::place_sweep`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct SweepData {
    /// Per group, [`Levers::curvature`] of the motion.
    curvature: Vec<f64>,
    /// Per group, its global rate `Σ lever |θ̇|` over the motion.
    global: Vec<f64>,
    /// Per joint, the angular velocity `ω` of its body at the placed state.
    spin: Vec<Vector3<f64>>,
    /// Per joint, the velocity its body gives the world origin: a point `p` of the body moves
    /// at `ω × p + shift`.
    shift: Vec<Vector3<f64>>,
}

/// A joint on a group's path to the root: its coordinate, the (signed) factor from the
/// coordinate's step to its own, and its lever arm for the group.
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
        let joints = robot
            .joints()
            .iter()
            .enumerate()
            .map(|(j, joint)| {
                let (coordinate, factor) = robot
                    .coupling()
                    .map_or((j, 1.0), |c| (c.coordinate(j), c.multiplier(j)));
                JointRate {
                    parent: joint.parent,
                    coordinate,
                    factor,
                }
            })
            .collect();
        for (g, group) in groups.iter().enumerate() {
            let row = &mut levers[g * dof..(g + 1) * dof];
            let first = path.len();
            let mut distance = group.centre.norm() + group.spread;
            let mut current = group.joint;
            while let Some(j) = current {
                let joint = &robot.joints()[j];
                let (coordinate, factor) = robot
                    .coupling()
                    .map_or((j, 1.0), |c| (c.coordinate(j), c.multiplier(j)));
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
                row[coordinate] += factor.abs() * lever;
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
            joints,
        })
    }

    /// A growth scratch for these levers (one per thread).
    pub(crate) fn sweep_data(&self) -> SweepData {
        let (groups, joints) = (self.groups.len(), self.joints.len());
        SweepData {
            curvature: vec![0.0; groups],
            global: vec![0.0; groups],
            spin: vec![Vector3::zeros(); joints],
            shift: vec![Vector3::zeros(); joints],
        }
    }

    /// Prepares `sweep` for the straight motion of signed joint steps `delta`: every group's
    /// [`Levers::curvature`] and global rate.
    pub(crate) fn start_sweep(&self, delta: &[f64], sweep: &mut SweepData) {
        for g in 0..self.groups.len() {
            sweep.curvature[g] = self.curvature(g, delta);
            let (first, end) = self.paths[g];
            sweep.global[g] = self.path[first..end]
                .iter()
                .map(|p| p.lever * (delta[p.coordinate] * p.factor).abs())
                .sum();
        }
    }

    /// Every joint body's motion at the state placed in `data`, along the motion `delta` that
    /// [`Levers::start_sweep`] prepared, into `sweep`: the spin `ω = Σ θ̇_i a_i` over the
    /// revolute joints from the root, and the shift `Σ θ̇_i a_i` (prismatic) `− Σ θ̇_i a_i × o_i`
    /// (revolute), so that a point `p` of the body moves at `ω × p + shift`. One pass over the
    /// joints, shared by all the groups a joint carries.
    pub(crate) fn place_sweep(&self, data: &KinematicsData, delta: &[f64], sweep: &mut SweepData) {
        for (j, rate) in self.joints.iter().enumerate() {
            let (mut spin, mut shift) = match rate.parent {
                Some(p) => (sweep.spin[p], sweep.shift[p]),
                None => (Vector3::zeros(), Vector3::zeros()),
            };
            let theta = delta[rate.coordinate] * rate.factor;
            let pose = data.joint_transform(j);
            let axis = pose.rotation.matrix().column(2).into_owned();
            if self.prismatic[j] {
                shift += theta * axis;
            } else {
                spin += theta * axis;
                shift -= theta * axis.cross(&pose.translation.vector);
            }
            sweep.spin[j] = spin;
            sweep.shift[j] = shift;
        }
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

    /// A bound on the second derivative `|p̈|` of any point `p` of group `g` along the straight
    /// motion of signed joint steps `delta` (per unit of the motion parameter), for every
    /// configuration: `Σ_ij |θ̇_i| |θ̇_j| B_ij` over the joints of the group's path, where
    /// `∂²p/∂θ_i∂θ_j` is bounded by `B_ij` = the downstream joint's lever arm for two revolute
    /// joints (`a_i × (a_j × (p − o_j))`, `j` downstream), 1 for a revolute joint upstream of a
    /// prismatic one (`a_i × a_j`), and 0 when the upstream joint is prismatic (a translation
    /// upstream moves `p` and the downstream axes alike). Computed once per motion.
    fn curvature(&self, g: usize, delta: &[f64]) -> f64 {
        let (first, end) = self.paths[g];
        let path = &self.path[first..end];
        // `path` runs from the group's own joint up to the root: the joints after `x` are
        // upstream of it. `upstream`: the revolute rates above the current joint.
        let mut upstream: f64 = path
            .iter()
            .filter(|p| !self.prismatic[p.joint])
            .map(|p| (delta[p.coordinate] * p.factor).abs())
            .sum();
        let mut total = 0.0;
        for p in path {
            let s = (delta[p.coordinate] * p.factor).abs();
            if self.prismatic[p.joint] {
                total += 2.0 * s * upstream;
            } else {
                upstream -= s;
                total += s * p.lever * (s + 2.0 * upstream.max(0.0));
            }
        }
        total
    }

    /// How far any point of group `g` moves over the piece of half-length `h` (a fraction of
    /// the whole motion) around the state [`Levers::place_sweep`] placed in `sweep`:
    /// `(|ṗ_c| + |ω| spread) h + ½ A h²`, with `ṗ_c = ω × c + shift` the velocity of the group's
    /// centre `c` at the placed state, `ω` the group's angular velocity and `A` the group's
    /// [`Levers::curvature`] for this motion (Taylor's bound about the placed state); never
    /// above `h` times the global rate ([`Levers::displacement`] of the motion).
    pub(crate) fn growth(&self, g: usize, data: &KinematicsData, sweep: &SweepData, h: f64) -> f64 {
        let group = &self.groups[g];
        let Some(k) = group.joint else {
            return 0.0;
        };
        let centre = data.joint_transform(k) * Point3::from(group.centre);
        let omega = sweep.spin[k];
        let velocity = omega.cross(&centre.coords) + sweep.shift[k];
        let linear = velocity.norm() + omega.norm() * group.spread;
        (linear * h + 0.5 * sweep.curvature[g] * h * h).min(sweep.global[g] * h)
    }

    /// How far each of the points `(xs[i], ys[i], zs[i])` (world, at the state placed in
    /// `sweep`) of group `g` moves over the piece of half-length `h`, into `out[i]`:
    /// [`Levers::growth`] with the point's own velocity `ω × p + shift` in place of the
    /// centre's plus `|ω|` times the spread (never more). One pass the compiler vectorises;
    /// returns the largest bound (0 for no points).
    #[inline]
    pub(crate) fn points_growth(
        &self,
        g: usize,
        [xs, ys, zs]: [&[f64]; 3],
        sweep: &SweepData,
        h: f64,
        out: &mut [f64],
    ) -> f64 {
        let Some(k) = self.groups[g].joint else {
            out.fill(0.0);
            return 0.0;
        };
        let (w, v) = (sweep.spin[k], sweep.shift[k]);
        let (curve, cap) = (0.5 * sweep.curvature[g] * h * h, sweep.global[g] * h);
        let mut largest: f64 = 0.0;
        for (((o, &x), &y), &z) in out.iter_mut().zip(xs).zip(ys).zip(zs) {
            // ω × p + shift
            let vx = w.y * z - w.z * y + v.x;
            let vy = w.z * x - w.x * z + v.y;
            let vz = w.x * y - w.y * x + v.z;
            *o = ((vx * vx + vy * vy + vz * vz).sqrt() * h + curve).min(cap);
            largest = largest.max(*o);
        }
        largest
    }

    /// Number of groups.
    pub(crate) fn len(&self) -> usize {
        self.groups.len()
    }
}

/// Smallest growth (m) the certification goes down to: a motion that passes closer than this to
/// an obstacle (or to another link) without touching it is reported as colliding.
pub(crate) const MIN_GROWTH: f64 = 1e-6;

/// Most midpoint checks one certified motion may take before it is reported as colliding (a
/// motion grazing an obstacle along a long stretch).
pub(crate) const MAX_CHECKS: usize = 100_000;

/// Proven pieces in a row after which the next piece is tried longer, and by what factor.
/// Certifying the returned paths of the UR5 MotionBenchMaker `box` problems took the fewest
/// checks when pieces never grow (clearance along a path segment changes slowly); growing by
/// 1.5 after two proven pieces costs 6 % more checks there and keeps a motion that leaves a
/// tight spot from crawling on at the tight spot's piece length.
const GROW_AFTER: u32 = 2;
/// See [`GROW_AFTER`].
const GROW_BY: f64 = 1.5;

/// Proves the straight motion over `[0, 1]` free (see the module docs) by pieces laid end to end
/// from `t = 0`: `free_grown(t, scale)` must say whether the state at `t`, with every group
/// grown by `scale` times its displacement over the whole motion, is free; `scale` is half the
/// piece's length. The first piece is the whole motion; a piece whose midpoint check fails is
/// halved, down to a growth of [`MIN_GROWTH`], and after [`GROW_AFTER`] proven pieces in a row
/// the next is tried [`GROW_BY`] times longer. `largest` is the largest displacement of any
/// group over the whole motion.
///
/// Against bisection of the whole motion (which proves pieces of the same kind, but tests every
/// failed parent as well, and then its midpoint without growth), certifying the returned paths
/// of the UR5 MotionBenchMaker `box` problems takes 2.1x fewer checks. A colliding motion is
/// refused where the pieces shrink to nothing, so callers that expect collisions check samples
/// first ([`MotionCheck::Certified`](super::MotionCheck)).
pub(crate) fn certify(largest: f64, mut free_grown: impl FnMut(f64, f64) -> bool) -> bool {
    let (mut t, mut half) = (0.0f64, 0.5f64);
    let (mut checks, mut proven) = (0, 0);
    while t < 1.0 {
        let rest = 0.5 * (1.0 - t);
        let last = half >= rest;
        let h = if last { rest } else { half };
        checks += 1;
        if free_grown(t + h, h) {
            if last {
                return true;
            }
            t += 2.0 * h;
            proven += 1;
            half = if proven > GROW_AFTER {
                proven = 0;
                GROW_BY * h
            } else {
                h
            };
        } else {
            if largest * h < MIN_GROWTH || checks >= MAX_CHECKS {
                return false;
            }
            proven = 0;
            half = 0.5 * h;
        }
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

    /// An arm with axes along x, y and z of its links, a prismatic joint carrying two revolute
    /// ones, and a mimic joint (the last joint follows joint 2 at -1.5 times its angle).
    fn mixed_arm() -> Robot {
        let urdf = r#"<robot name="mixed">
          <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/><link name="l5"/>
          <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
            <origin xyz="0 0 0.3" rpy="0.2 0 0"/><axis xyz="0 0 1"/>
            <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
          <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
            <origin xyz="0.1 0 0.2"/><axis xyz="0 1 0"/>
            <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
          <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/>
            <origin xyz="0.4 0 0" rpy="0 0.3 0.1"/><axis xyz="1 0 0"/>
            <limit lower="-0.2" upper="0.3" effort="1" velocity="1"/></joint>
          <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/>
            <origin xyz="0.3 0.05 0"/><axis xyz="0.6 0 0.8"/>
            <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
          <joint name="j5" type="revolute"><parent link="l4"/><child link="l5"/>
            <origin xyz="0 0.2 0.1"/><axis xyz="1 0 0"/>
            <mimic joint="j2" multiplier="-1.5" offset="0.1"/>
            <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
        </robot>"#;
        rotcal_core::model::urdf::load_urdf_str(
            urdf,
            "mixed.urdf",
            None,
            &rotcal_core::model::urdf::UrdfOptions::default(),
        )
        .unwrap()
        .robot
    }

    #[test]
    fn growth_bounds_every_point_over_its_piece() {
        use rand::{Rng, SeedableRng};
        let robot = mixed_arm();
        let (n, joints) = (robot.dof(), robot.joints().len());
        assert_eq!((n, joints), (4, 5), "the mimic joint follows j2");
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        // A group on every joint: a centre off its axis, points up to `spread` from it.
        let groups: Vec<Group> = (0..joints)
            .map(|j| Group {
                joint: Some(j),
                centre: Vector3::new(0.15, -0.1, 0.25 + 0.05 * j as f64),
                spread: 0.05,
            })
            .collect();
        let levers = Levers::new(&robot, groups.clone()).unwrap();
        let (lo, hi) = robot.position_limits();
        let mut data = robot.kinematics_data();
        let mut sweep = levers.sweep_data();
        let (mut worst, mut worst_point): (f64, f64) = (0.0, 0.0);
        for _ in 0..300 {
            let mid: Vec<f64> = (0..n).map(|i| rng.random_range(lo[i]..hi[i])).collect();
            let delta: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
            let h = rng.random_range(0.001..0.5);
            robot.forward_kinematics_joints(&mid, &mut data).unwrap();
            // Points at the spread and (the last two) inside it.
            let offsets: Vec<Vector3<f64>> = (0..6)
                .map(|k| {
                    let v = Vector3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    );
                    let length = if k < 4 {
                        1.0
                    } else {
                        rng.random_range(0.0..1.0)
                    };
                    v.normalize() * 0.05 * length
                })
                .collect();
            let point = |d: &KinematicsData, g: &Group, r: &Vector3<f64>| {
                d.joint_transform(g.joint.unwrap()) * Point3::from(g.centre + r)
            };
            let at_mid: Vec<Vec<Point3<f64>>> = groups
                .iter()
                .map(|g| offsets.iter().map(|r| point(&data, g, r)).collect())
                .collect();
            levers.start_sweep(&delta, &mut sweep);
            levers.place_sweep(&data, &delta, &mut sweep);
            let bounds: Vec<f64> = (0..groups.len())
                .map(|g| levers.growth(g, &data, &sweep, h))
                .collect();
            // Each point's own bound, never above its group's.
            let point_bounds: Vec<Vec<f64>> = at_mid
                .iter()
                .enumerate()
                .map(|(g, points)| {
                    let coordinate = |k: usize| points.iter().map(|p| p[k]).collect::<Vec<_>>();
                    let (xs, ys, zs) = (coordinate(0), coordinate(1), coordinate(2));
                    let mut b = vec![0.0; points.len()];
                    levers.points_growth(g, [&xs, &ys, &zs], &sweep, h, &mut b);
                    assert!(b.iter().all(|&b| b <= bounds[g] * (1.0 + 1e-12) + 1e-15));
                    b
                })
                .collect();
            let mut moved = robot.kinematics_data();
            for k in 0..=40 {
                let t = -h + 2.0 * h * k as f64 / 40.0;
                let q: Vec<f64> = (0..n).map(|i| mid[i] + delta[i] * t).collect();
                // Beyond the limits is fine for the bound; FK checks them, so clamp the test.
                if (0..n).any(|i| q[i] < lo[i] || q[i] > hi[i]) {
                    continue;
                }
                robot.forward_kinematics_joints(&q, &mut moved).unwrap();
                for (g, group) in groups.iter().enumerate() {
                    for ((r, m), &pb) in offsets.iter().zip(&at_mid[g]).zip(&point_bounds[g]) {
                        let d = (point(&moved, group, r) - m).norm();
                        assert!(
                            d <= pb * (1.0 + 1e-9) + 1e-12,
                            "group {g}: moved {d}, point bound {pb}, group bound {}",
                            bounds[g]
                        );
                        worst = worst.max(d / bounds[g].max(1e-300));
                        worst_point = worst_point.max(d / pb.max(1e-300));
                    }
                }
            }
        }
        // The bounds are not vacuous: some point comes within a factor 3 of its group's bound,
        // and closer still to its own.
        assert!(worst > 1.0 / 3.0, "loosest case {worst}");
        assert!(
            worst_point >= worst,
            "point bounds {worst_point}, group bounds {worst}"
        );
    }
}
