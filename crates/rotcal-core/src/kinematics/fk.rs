//! Forward kinematics: every joint and link frame, the TCP, single and batch.

use nalgebra::{Isometry3, IsometryMatrix3};

use crate::error::{CoreError, Result};
use crate::math::{to_isometry, Arith, Plain};
use crate::model::{Joint, JointCoupling, JointKind, Robot};
use crate::quad::{Frame, Real, QUAD};
use crate::simd::{dispatch, Lanes};

/// Preallocated buffers for kinematic algorithms on one robot (the "data" of the
/// model/data split): world poses of every joint frame (one per joint of [`Robot::joints`],
/// mimic joints included) and link frame.
#[derive(Debug, Clone)]
pub struct KinematicsData {
    pub(crate) joints: Vec<IsometryMatrix3<f64>>,
    pub(crate) frames: Vec<IsometryMatrix3<f64>>,
}

impl KinematicsData {
    /// Buffers sized for `robot`.
    pub fn new(robot: &Robot) -> Self {
        Self {
            joints: vec![IsometryMatrix3::identity(); robot.joints().len()],
            frames: vec![IsometryMatrix3::identity(); robot.frames().len()],
        }
    }

    /// Whether these buffers fit `robot` (its numbers of joints and link frames): a robot
    /// accepts any data of its sizes, the buffers hold results only.
    pub fn is_for(&self, robot: &Robot) -> bool {
        robot.check_data(self).is_ok()
    }

    /// World pose of joint frame `j` from the last [`Robot::forward_kinematics`] call.
    pub fn joint_pose(&self, j: usize) -> Isometry3<f64> {
        to_isometry(&self.joints[j])
    }

    /// World pose of joint frame `j` as a rotation-matrix isometry (no conversion), from the
    /// last [`Robot::forward_kinematics`] or [`Robot::forward_kinematics_joints`] call.
    pub fn joint_transform(&self, j: usize) -> &IsometryMatrix3<f64> {
        &self.joints[j]
    }

    /// World pose of link frame `f` from the last [`Robot::forward_kinematics`] call.
    pub fn frame_pose(&self, f: usize) -> Isometry3<f64> {
        to_isometry(&self.frames[f])
    }
}

/// `(sin q, cos q)` of a revolute joint; `(0, 1)` (unused) for a prismatic one. A function, not
/// a closure, where it matters: closures do not inherit a caller's target features, so a closure
/// in the FMA code path would call the library `fma`.
#[inline(always)]
pub(crate) fn joint_sin_cos<A: Arith>(kind: JointKind, q: f64) -> (f64, f64) {
    joint_sin_cos_t::<A, f64>(kind, q)
}

/// [`joint_sin_cos`] lane by lane.
#[inline(always)]
pub(crate) fn joint_sin_cos_t<A: Arith, T: Real>(kind: JointKind, q: T) -> (T, T) {
    match kind {
        JointKind::Revolute => q.sin_cos::<A>(),
        JointKind::Prismatic => (T::splat(0.0), T::splat(1.0)),
    }
}

/// `m · motion(q)`: applies a joint's rotation about / translation along the local z axis of
/// the frame `m` (with `m` the joint placement, the result is the joint's pose in its parent).
#[inline(always)]
pub(crate) fn joint_motion(
    m: IsometryMatrix3<f64>,
    kind: JointKind,
    q: f64,
) -> IsometryMatrix3<f64> {
    joint_motion_frame(
        Frame::from_isometry(&m),
        kind,
        q,
        joint_sin_cos::<Plain>(kind, q),
    )
    .to_isometry()
}

/// [`joint_motion`] lane by lane, with `(sin q, cos q)` already computed (ignored for prismatic
/// joints).
#[inline(always)]
fn joint_motion_frame<T: Real>(mut m: Frame<T>, kind: JointKind, q: T, (s, c): (T, T)) -> Frame<T> {
    let [r0, r1, r2] = m.r;
    match kind {
        JointKind::Revolute => {
            m.r = [
                std::array::from_fn(|k| r0[k] * c + r1[k] * s),
                std::array::from_fn(|k| r1[k] * c - r0[k] * s),
                r2,
            ];
        }
        JointKind::Prismatic => {
            m.t = std::array::from_fn(|k| m.t[k] + r2[k] * q);
        }
    }
    m
}

/// World pose of `joint`'s frame at position `q` from its parent joint's world pose (`None`
/// for a joint hanging from the root link, whose placement already includes the base).
#[inline(always)]
pub(crate) fn joint_pose(
    parent: Option<&IsometryMatrix3<f64>>,
    joint: &Joint,
    q: f64,
) -> IsometryMatrix3<f64> {
    joint_pose_sc::<Plain>(parent, joint, q, joint_sin_cos::<Plain>(joint.kind, q))
}

/// [`joint_pose`] with `(sin q, cos q)` already computed (ignored for prismatic joints).
#[inline(always)]
pub(crate) fn joint_pose_sc<A: Arith>(
    parent: Option<&IsometryMatrix3<f64>>,
    joint: &Joint,
    q: f64,
    sc: (f64, f64),
) -> IsometryMatrix3<f64> {
    let parent = parent.map(Frame::from_isometry);
    joint_frame_sc::<A, f64>(parent.as_ref(), joint, q, sc).to_isometry()
}

/// [`joint_pose_sc`] lane by lane.
#[inline(always)]
pub(crate) fn joint_frame_sc<A: Arith, T: Real>(
    parent: Option<&Frame<T>>,
    joint: &Joint,
    q: T,
    sc: (T, T),
) -> Frame<T> {
    match parent {
        Some(p) => joint.fast.joint_frame::<A, T>(p, joint.kind, q, sc),
        None => joint_motion_frame(Frame::splat(&joint.world_placement), joint.kind, q, sc),
    }
}

/// Joints up to which [`with_joint_values`] expands on the stack (beyond, it allocates).
const STACK_JOINTS: usize = 32;

/// Runs `f` on the joint positions of coordinates `q`, expanded through `coupling` (on the
/// stack up to [`STACK_JOINTS`] joints).
#[inline(always)]
pub(crate) fn with_joint_values<R>(
    coupling: &JointCoupling,
    q: &[f64],
    f: impl FnOnce(&[f64]) -> R,
) -> R {
    let n = coupling.joint_count();
    if n <= STACK_JOINTS {
        let mut full = [0.0; STACK_JOINTS];
        coupling.expand_positions(q, &mut full[..n]);
        f(&full[..n])
    } else {
        let mut full = vec![0.0; n];
        coupling.expand_positions(q, &mut full);
        f(&full)
    }
}

impl Robot {
    /// A workspace for this robot's kinematic algorithms.
    pub fn kinematics_data(&self) -> KinematicsData {
        KinematicsData::new(self)
    }

    /// Computes the world pose of every joint and link frame into `data`.
    pub fn forward_kinematics(&self, q: &[f64], data: &mut KinematicsData) -> Result<()> {
        self.check_q(q)?;
        self.check_data(data)?;
        self.fk_all_unchecked(q, data);
        Ok(())
    }

    /// Computes the world pose of every joint frame into `data`, leaving the link frames as they
    /// were: enough for models attached to joints (collision spheres), and cheaper.
    pub fn forward_kinematics_joints(&self, q: &[f64], data: &mut KinematicsData) -> Result<()> {
        self.check_q(q)?;
        self.check_data(data)?;
        self.fk_joints_unchecked(q, data);
        Ok(())
    }

    pub(crate) fn check_data(&self, data: &KinematicsData) -> Result<()> {
        if data.joints.len() != self.joints().len() || data.frames.len() != self.frames().len() {
            return Err(CoreError::InvalidArgument(format!(
                "kinematics data was made for another robot ({} joints, {} frames)",
                data.joints.len(),
                data.frames.len()
            )));
        }
        Ok(())
    }

    fn fk_joints_unchecked(&self, q: &[f64], data: &mut KinematicsData) {
        if let Some(coupling) = self.coupling() {
            return self.fk_joints_coupled(coupling, q, data);
        }
        dispatch!(data, |lanes| self.fk_joints_with(lanes, q, data));
    }

    /// [`Robot::fk_joints_unchecked`] through a coupling (kept out of the plain path).
    #[inline(never)]
    fn fk_joints_coupled(&self, coupling: &JointCoupling, q: &[f64], data: &mut KinematicsData) {
        with_joint_values(coupling, q, |full| {
            dispatch!(data, |lanes| self.fk_joints_with(lanes, full, data))
        })
    }

    #[inline(always)]
    pub(crate) fn fk_joints_with<L: Lanes>(&self, _lanes: L, q: &[f64], data: &mut KinematicsData) {
        for (i, j) in self.joints().iter().enumerate() {
            let parent = j.parent.map(|p| data.joints[p]);
            let sc = joint_sin_cos::<L::Arith>(j.kind, q[i]);
            data.joints[i] = joint_pose_sc::<L::Arith>(parent.as_ref(), j, q[i], sc);
        }
    }

    pub(crate) fn fk_all_unchecked(&self, q: &[f64], data: &mut KinematicsData) {
        self.fk_joints_unchecked(q, data);
        for (f, frame) in self.frames().iter().enumerate() {
            let parent = match frame.parent_joint {
                Some(p) => &data.joints[p],
                None => &self.base_m,
            };
            data.frames[f] = parent * frame.placement;
        }
    }

    /// World poses of the chain joints into `data.joints` (other joints untouched), returning
    /// the TCP pose. No checks: `q` (coordinates) must have been validated.
    pub(crate) fn fk_chain_unchecked(
        &self,
        q: &[f64],
        data: &mut KinematicsData,
    ) -> IsometryMatrix3<f64> {
        if let Some(coupling) = self.coupling() {
            return self.fk_chain_coupled(coupling, q, data);
        }
        dispatch!(data, |lanes| self
            .walk_chain(lanes, q, |i, pose| data.joints[i] = *pose))
    }

    /// [`Robot::fk_chain_unchecked`] through a coupling (kept out of the plain path).
    #[inline(never)]
    fn fk_chain_coupled(
        &self,
        coupling: &JointCoupling,
        q: &[f64],
        data: &mut KinematicsData,
    ) -> IsometryMatrix3<f64> {
        with_joint_values(coupling, q, |full| {
            dispatch!(data, |lanes| self
                .walk_chain(lanes, full, |i, pose| data.joints[i] = *pose))
        })
    }

    /// TCP pose as a rotation-matrix isometry, without checks or buffers.
    ///
    /// On CPUs with FMA (x86-64 with AVX2 and FMA, detected at run time) the chain is composed
    /// with fused multiply-adds: about a fifth faster, and it rounds once per multiply-add, so
    /// the last bits can differ from other CPUs (well below 1e-15 m / rad).
    #[inline(always)]
    pub(crate) fn tcp_unchecked(&self, q: &[f64]) -> IsometryMatrix3<f64> {
        if let Some(coupling) = self.coupling() {
            return self.tcp_coupled(coupling, q);
        }
        dispatch!(|lanes| self.walk_chain(lanes, q, |_, _| {}))
    }

    /// [`Robot::tcp_unchecked`] through a coupling (kept out of the plain path).
    #[inline(never)]
    fn tcp_coupled(&self, coupling: &JointCoupling, q: &[f64]) -> IsometryMatrix3<f64> {
        with_joint_values(coupling, q, |full| {
            dispatch!(|lanes| self.walk_chain(lanes, full, |_, _| {}))
        })
    }

    /// Composes the chain joints root to tip, handing each joint's world pose to `visit`, and
    /// returns the TCP pose. No checks: `q` must have been validated.
    #[inline(always)]
    fn walk_chain<L: Lanes>(
        &self,
        lanes: L,
        q: &[f64],
        mut visit: impl FnMut(usize, &IsometryMatrix3<f64>),
    ) -> IsometryMatrix3<f64> {
        self.walk_chain_frames::<L, f64>(lanes, |i| q[i], |i, f| visit(i, &f.to_isometry()))
            .to_isometry()
    }

    /// [`Robot::walk_chain`] lane by lane: joint `i` at `q(i)`.
    #[inline(always)]
    pub(crate) fn walk_chain_frames<L: Lanes, T: Real>(
        &self,
        _lanes: L,
        q: impl Fn(usize) -> T,
        mut visit: impl FnMut(usize, &Frame<T>),
    ) -> Frame<T> {
        const BATCH: usize = 8;
        let joints = self.joints();
        let chain = self.chain();
        let Some((&root, rest)) = chain.split_first() else {
            return self
                .tcp_fast
                .fixed_frame::<L::Arith, T>(&Frame::splat(&self.base_m));
        };
        let mut last;
        if chain.len() <= BATCH {
            // All sines and cosines first: they are independent, so they pipeline, while the
            // pose products below form a dependent chain.
            let mut sc = [(T::splat(0.0), T::splat(1.0)); BATCH];
            for (slot, &i) in sc.iter_mut().zip(chain) {
                *slot = joint_sin_cos_t::<L::Arith, T>(joints[i].kind, q(i));
            }
            last = joint_frame_sc::<L::Arith, T>(None, &joints[root], q(root), sc[0]);
            visit(root, &last);
            for (&i, &sc) in rest.iter().zip(&sc[1..]) {
                last = joints[i]
                    .fast
                    .joint_frame::<L::Arith, T>(&last, joints[i].kind, q(i), sc);
                visit(i, &last);
            }
        } else {
            let sc = joint_sin_cos_t::<L::Arith, T>(joints[root].kind, q(root));
            last = joint_frame_sc::<L::Arith, T>(None, &joints[root], q(root), sc);
            visit(root, &last);
            for &i in rest {
                let sc = joint_sin_cos_t::<L::Arith, T>(joints[i].kind, q(i));
                last = joints[i]
                    .fast
                    .joint_frame::<L::Arith, T>(&last, joints[i].kind, q(i), sc);
                visit(i, &last);
            }
        }
        self.tcp_fast.fixed_frame::<L::Arith, T>(&last)
    }

    /// World pose of the TCP (tip frame · tool). Does not allocate.
    pub fn fk(&self, q: &[f64]) -> Result<Isometry3<f64>> {
        self.check_q(q)?;
        Ok(to_isometry(&self.tcp_unchecked(q)))
    }

    /// World pose of the TCP as a rotation-matrix isometry, as computed (no conversion to a
    /// quaternion): the values [`Robot::fk_batch_homogeneous_into`] writes. Does not allocate.
    pub fn fk_matrix(&self, q: &[f64]) -> Result<IsometryMatrix3<f64>> {
        self.check_q(q)?;
        Ok(self.tcp_unchecked(q))
    }

    /// World pose of the link frame `frame`.
    pub fn fk_frame(&self, q: &[f64], frame: usize) -> Result<Isometry3<f64>> {
        self.check_q(q)?;
        let f = self.frames().get(frame).ok_or_else(|| {
            CoreError::InvalidArgument(format!(
                "frame index {frame} out of range ({} frames)",
                self.frames().len()
            ))
        })?;
        let mut pose = f.placement;
        let mut j = f.parent_joint;
        while let Some(i) = j {
            let joint = &self.joints()[i];
            let qi = self.coupling().map_or_else(|| q[i], |c| c.position(i, q));
            pose = joint_motion(joint.placement, joint.kind, qi) * pose;
            j = joint.parent;
        }
        Ok(to_isometry(&(self.base_m * pose)))
    }

    /// World poses of every link frame, in [`Robot::frames`] order.
    pub fn link_poses(&self, q: &[f64]) -> Result<Vec<Isometry3<f64>>> {
        let mut data = self.kinematics_data();
        self.forward_kinematics(q, &mut data)?;
        Ok(data.frames.iter().map(to_isometry).collect())
    }

    /// TCP poses for a batch of configurations stored row-major (`N x dof`).
    pub fn fk_batch(&self, qs: &[f64]) -> Result<Vec<Isometry3<f64>>> {
        let n = self.dof();
        if n == 0 || !qs.len().is_multiple_of(n) {
            return Err(CoreError::WrongLength {
                what: "joint batch (row-major N x dof)",
                expected: n * (qs.len() / n.max(1)).max(1),
                got: qs.len(),
            });
        }
        let mut out = vec![Isometry3::identity(); qs.len() / n];
        self.fk_batch_into(qs, &mut out)?;
        Ok(out)
    }

    /// TCP poses of a row-major batch (`N x dof`) as row-major 4x4 homogeneous matrices into
    /// `out` (16 values per configuration), the layout numpy and most array libraries use.
    /// Large batches run in parallel (see [`crate::batch`]); the result does not depend on it.
    pub fn fk_batch_homogeneous_into(&self, qs: &[f64], out: &mut [f64]) -> Result<()> {
        let n = self.dof();
        if n == 0 || !qs.len().is_multiple_of(n) || out.len() != 16 * (qs.len() / n) {
            return Err(CoreError::WrongLength {
                what: "homogeneous batch output (16 per configuration)",
                expected: 16 * (qs.len() / n.max(1)),
                got: out.len(),
            });
        }
        crate::error::check_finite("joint value in batch", qs)?;
        // Four configurations per pass of the chain (the same bits as one at a time), the last
        // rows that do not fill a group one by one.
        let groups = qs.len() / n / QUAD;
        let (head, tail) = out.split_at_mut(groups * QUAD * 16);
        crate::batch::for_each_sample(
            head,
            QUAD * 16,
            || (),
            |_, g, block| {
                let rows: [&[f64]; QUAD] =
                    std::array::from_fn(|l| &qs[(g * QUAD + l) * n..(g * QUAD + l + 1) * n]);
                let poses = self.tcp_lanes_unchecked(rows);
                for (pose, m) in poses.iter().zip(block.chunks_exact_mut(16)) {
                    write_homogeneous(pose, m);
                }
                Ok(())
            },
        )?;
        let rest = &qs[groups * QUAD * n..];
        for (q, m) in rest.chunks_exact(n).zip(tail.chunks_exact_mut(16)) {
            write_homogeneous(&self.tcp_unchecked(q), m);
        }
        Ok(())
    }

    /// TCP poses for a row-major batch into `out` (one pose per row). Does not allocate.
    pub fn fk_batch_into(&self, qs: &[f64], out: &mut [Isometry3<f64>]) -> Result<()> {
        let n = self.dof();
        if qs.len() != out.len() * n {
            return Err(CoreError::WrongLength {
                what: "joint batch (row-major N x dof)",
                expected: out.len() * n,
                got: qs.len(),
            });
        }
        crate::error::check_finite("joint value in batch", qs)?;
        let grouped = out.len() / QUAD * QUAD;
        let (head, tail) = out.split_at_mut(grouped);
        for (group, poses) in head.chunks_exact_mut(QUAD).enumerate() {
            let block: [&[f64]; QUAD] =
                std::array::from_fn(|l| &qs[(group * QUAD + l) * n..(group * QUAD + l + 1) * n]);
            for (pose, m) in poses.iter_mut().zip(self.tcp_lanes_unchecked(block)) {
                *pose = to_isometry(&m);
            }
        }
        for (row, pose) in qs[grouped * n..].chunks_exact(n).zip(tail) {
            *pose = to_isometry(&self.tcp_unchecked(row));
        }
        Ok(())
    }
}

/// `pose` as a row-major 4x4 homogeneous matrix into `m` (16 values).
#[inline(always)]
fn write_homogeneous(pose: &IsometryMatrix3<f64>, m: &mut [f64]) {
    let r = pose.rotation.matrix();
    let p = pose.translation.vector;
    m.copy_from_slice(&[
        r[(0, 0)],
        r[(0, 1)],
        r[(0, 2)],
        p.x,
        r[(1, 0)],
        r[(1, 1)],
        r[(1, 2)],
        p.y,
        r[(2, 0)],
        r[(2, 1)],
        r[(2, 2)],
        p.z,
        0.0,
        0.0,
        0.0,
        1.0,
    ]);
}
