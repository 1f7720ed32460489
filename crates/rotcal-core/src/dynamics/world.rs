//! The world-frame first pass shared by the packed recursive algorithms ([`Robot::rnea`] and
//! [`Robot::aba`]): joint poses, motion subspaces, body inertias and velocities, all in world
//! axes about the world origin (as Pinocchio's ABA works), in the padded lanes of
//! [`super::packed`].
//!
//! The pass is split into loops whose iterations are either short (the pose and velocity
//! chains) or independent (sines and cosines, body inertias), so that the CPU overlaps joints
//! instead of waiting on one long dependency chain per joint.

use super::packed::{Inertia6, Lanes, Spatial, V4};
use super::DynamicsData;
use crate::kinematics::{joint_pose_sc, joint_sin_cos};
use crate::math::Arith;
use crate::model::{JointKind, Robot};

/// Per-joint buffers of the world-frame algorithms.
#[derive(Debug, Clone)]
pub(crate) struct WorldWorkspace {
    /// `(sin q, cos q)` (revolute joints).
    pub sc: Vec<(f64, f64)>,
    /// Motion subspace `S`.
    pub s: Vec<Spatial>,
    /// Spatial velocity.
    pub v: Vec<Spatial>,
    /// Velocity-product acceleration `v × S q̇`.
    pub c: Vec<Spatial>,
    /// Spatial acceleration (ABA: without the joint's own `S q̈` term).
    pub a: Vec<Spatial>,
    /// Body inertia, then (ABA) articulated inertia.
    pub ia: Vec<Inertia6>,
    /// Body force (RNEA) or articulated bias force (ABA).
    pub f: Vec<Spatial>,
    /// ABA: `U = IA S`, summed up from the body and the children before the joint is reached.
    pub u: Vec<Spatial>,
    /// ABA: the pivot `D = Sᵀ IA S` in every lane, summed up like `u`.
    pub d: Vec<V4>,
    /// ABA: `U / D`.
    pub w: Vec<Spatial>,
    /// ABA: `(τ − Sᵀ pA − cᵀ U) / D` in every lane: the joint acceleration is
    /// `k − wᵀ a_parent`.
    pub k: Vec<V4>,
    /// ABA: `wᵀ S_parent` in every lane.
    pub l: Vec<V4>,
    /// ABA: the joint acceleration in every lane.
    pub qdd: Vec<V4>,
}

impl WorldWorkspace {
    /// Buffers for `n` joints.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            sc: vec![(0.0, 1.0); n],
            s: vec![Spatial::ZERO; n],
            v: vec![Spatial::ZERO; n],
            c: vec![Spatial::ZERO; n],
            a: vec![Spatial::ZERO; n],
            ia: vec![Inertia6::default(); n],
            f: vec![Spatial::ZERO; n],
            u: vec![Spatial::ZERO; n],
            d: vec![V4::ZERO; n],
            w: vec![Spatial::ZERO; n],
            k: vec![V4::ZERO; n],
            l: vec![V4::ZERO; n],
            qdd: vec![V4::ZERO; n],
        }
    }
}

impl Robot {
    /// World poses (into `data.world`), motion subspaces, body inertias, velocities and
    /// velocity-product accelerations of every joint at `(q, v)` (`None`: at rest). Inputs must
    /// have been validated.
    #[inline(always)]
    pub(crate) fn world_first_pass<A: Arith, L: Lanes>(
        &self,
        q: &[f64],
        v: Option<&[f64]>,
        data: &mut DynamicsData,
    ) {
        let joints = self.joints();
        let q = &q[..joints.len()];
        let ws = &mut data.world_ws;
        for ((sc, j), &qi) in ws.sc.iter_mut().zip(joints).zip(q) {
            *sc = joint_sin_cos::<A>(j.kind, qi);
        }
        for (i, j) in joints.iter().enumerate() {
            let parent_pose = j.parent.map(|p| &data.world[p]);
            let pose = joint_pose_sc::<A>(parent_pose, j, q[i], ws.sc[i]);
            let r = pose.rotation.matrix();
            let z = V4::new(r[(0, 2)], r[(1, 2)], r[(2, 2)]);
            ws.s[i] = match j.kind {
                JointKind::Revolute => Spatial {
                    lin: V4::from_vector(&pose.translation.vector).cross::<L>(z),
                    ang: z,
                },
                JointKind::Prismatic => Spatial {
                    lin: z,
                    ang: V4::ZERO,
                },
            };
            data.world[i] = pose;
        }
        for ((ia, body), pose) in ws.ia.iter_mut().zip(&data.bodies).zip(&data.world) {
            *ia = Inertia6::rigid_in_parent::<L>(body, pose);
        }
        let Some(v) = v else {
            ws.v.fill(Spatial::ZERO);
            ws.c.fill(Spatial::ZERO);
            return;
        };
        for (i, j) in joints.iter().enumerate() {
            let parent_v = match j.parent {
                Some(p) => ws.v[p],
                None => Spatial::ZERO,
            };
            let sv = ws.s[i].scale::<L>(v[i]);
            let vi = parent_v.add::<L>(sv);
            ws.v[i] = vi;
            ws.c[i] = vi.cross_motion::<L>(sv);
        }
    }

    /// The external TCP wrench, subtracted from the tip body's force in `data.world_ws.f`.
    /// Needs `data.world` to be current.
    #[inline(always)]
    pub(crate) fn subtract_tip_wrench<L: Lanes>(&self, data: &mut DynamicsData) {
        if let Some((tip, w)) = self.tip_wrench_world(data) {
            let f = &mut data.world_ws.f[tip];
            *f = f.sub::<L>(Spatial {
                lin: V4::from_vector(&w.lin),
                ang: V4::from_vector(&w.ang),
            });
        }
    }

    /// Gravity as the world-frame spatial acceleration of a fixed base (`a₀ = -g`).
    #[inline(always)]
    pub(crate) fn root_acceleration_world(&self, data: &DynamicsData) -> Spatial {
        let g = data.gravity;
        Spatial {
            lin: V4::new(-g.x, -g.y, -g.z),
            ang: V4::ZERO,
        }
    }
}
