//! The world-frame first pass shared by the packed recursive algorithms ([`Robot::rnea`],
//! [`Robot::mass_matrix`] and [`Robot::aba`]): joint poses, motion subspaces, body inertias
//! and velocities, all in world axes about the world origin (as Pinocchio's ABA works), in the
//! padded lanes of [`super::packed`].
//!
//! The pass is split into loops whose iterations are either short (the pose and velocity
//! chains) or independent (sines and cosines, body inertias), so that the CPU overlaps joints
//! instead of waiting on one long dependency chain per joint.

use super::packed::{Inertia6, Spatial};
use super::spatial::RigidInertia;
use super::{DynamicsData, DynamicsOptions};
use crate::kinematics::{joint_pose_sc, joint_sin_cos};
use crate::model::{JointKind, Robot};
use crate::simd::{Lanes, V4};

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

/// Where the joint poses of a first pass come from.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Poses<'a> {
    /// Composed from these joint positions (of the tree).
    At(&'a [f64]),
    /// Already in `data.world` (the batch forms compose four samples' poses at once).
    Placed,
}

impl Robot {
    /// World poses (into `data.world`, unless [`Poses::Placed`]), motion subspaces, body
    /// inertias, velocities and velocity-product accelerations of every joint at `(q, v)`
    /// (`None`: at rest), with `payload` (from [`Robot::payload_body`]) on the tip body.
    /// Inputs must have been validated.
    #[inline(always)]
    pub(crate) fn world_first_pass<L: Lanes>(
        &self,
        ln: L,
        q: Poses<'_>,
        v: Option<&[f64]>,
        payload: Option<(usize, RigidInertia)>,
        data: &mut DynamicsData,
    ) {
        if let Poses::At(q) = q {
            self.world_poses(ln, q, data);
        }
        let joints = self.joints();
        let ws = &mut data.world_ws;
        for ((s, j), pose) in ws.s.iter_mut().zip(joints).zip(&data.world) {
            let r = pose.rotation.matrix();
            let z = V4::new(r[(0, 2)], r[(1, 2)], r[(2, 2)]);
            *s = match j.kind {
                JointKind::Revolute => Spatial {
                    lin: V4::from_vector(&pose.translation.vector).cross(ln, z),
                    ang: z,
                },
                JointKind::Prismatic => Spatial {
                    lin: z,
                    ang: V4::ZERO,
                },
            };
        }
        for ((ia, body), pose) in ws.ia.iter_mut().zip(&self.dynamics.bodies).zip(&data.world) {
            *ia = Inertia6::rigid_in_parent(ln, body, pose);
        }
        if let Some((tip, _)) = payload {
            // The loaded tip body replaces the bare one (summed before moving it to the world).
            let body = self.body(tip, payload);
            ws.ia[tip] = Inertia6::rigid_in_parent(ln, &body, &data.world[tip]);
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
            let sv = ws.s[i].scale(ln, v[i]);
            let vi = parent_v.add(ln, sv);
            ws.v[i] = vi;
            ws.c[i] = vi.cross_motion(ln, sv);
        }
    }

    /// The world pose of every joint at `q` into `data.world`: the one-sample pose chain, the
    /// bits [`crate::kinematics`]'s four-wide chain gives each of its lanes.
    #[inline(always)]
    fn world_poses<L: Lanes>(&self, _ln: L, q: &[f64], data: &mut DynamicsData) {
        let joints = self.joints();
        let q = &q[..joints.len()];
        let ws = &mut data.world_ws;
        for ((sc, j), &qi) in ws.sc.iter_mut().zip(joints).zip(q) {
            *sc = joint_sin_cos::<L::Arith>(j.kind, qi);
        }
        for (i, j) in joints.iter().enumerate() {
            let parent_pose = j.parent.map(|p| &data.world[p]);
            data.world[i] = joint_pose_sc::<L::Arith>(parent_pose, j, q[i], ws.sc[i]);
        }
    }

    /// The external TCP wrench, subtracted from the tip body's force in `data.world_ws.f`.
    /// Needs `data.world` to be current.
    #[inline(always)]
    pub(crate) fn subtract_tip_wrench<L: Lanes>(
        &self,
        ln: L,
        options: &DynamicsOptions,
        data: &mut DynamicsData,
    ) {
        if let Some((tip, w)) = self.tip_wrench_world(options, data) {
            let f = &mut data.world_ws.f[tip];
            *f = f.sub(
                ln,
                Spatial {
                    lin: V4::from_vector(&w.lin),
                    ang: V4::from_vector(&w.ang),
                },
            );
        }
    }
}

/// Gravity as the world-frame spatial acceleration of a fixed base (`a₀ = -g`).
#[inline(always)]
pub(crate) fn root_acceleration_world(options: &DynamicsOptions) -> Spatial {
    let g = options.gravity();
    Spatial {
        lin: V4::new(-g.x, -g.y, -g.z),
        ang: V4::ZERO,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Inertia, JointLimits};
    use crate::model::{JointSpec, JointSpecKind, LinkSpec, ModelBuilder};
    use crate::simd::{dispatch, Portable};
    use nalgebra::{DMatrix, DVector, Isometry3, Vector3, Vector6};

    /// A small tree: two revolute joints, then a revolute and a prismatic branch off the same
    /// link (so pass 2 sums two children into one parent), with offset, tilted axes.
    fn branched() -> Robot {
        let mut b = ModelBuilder::new("branched");
        for (k, name) in ["base", "l1", "l2", "l3a", "l3b"].iter().enumerate() {
            let mut link = LinkSpec::new(*name);
            let m = 1.0 + k as f64;
            link.inertia = Some(
                Inertia::from_components(
                    m,
                    Vector3::new(0.05 * m, -0.02, 0.1),
                    [0.02 + 0.005 * m, 0.03, 0.025, 0.002, -0.001, 0.0015],
                )
                .unwrap(),
            );
            b.link(link);
        }
        let limits = JointLimits {
            lower: -3.0,
            upper: 3.0,
            velocity: 2.0,
            effort: 100.0,
        };
        #[rustfmt::skip]
        let joints = [
            ("j1", JointSpecKind::Revolute, "base", "l1", [0.0, 0.0, 0.2], [0.0, 0.0, 1.0]),
            ("j2", JointSpecKind::Revolute, "l1", "l2", [0.1, 0.0, 0.3], [0.0, 1.0, 0.2]),
            ("j3a", JointSpecKind::Revolute, "l2", "l3a", [0.3, 0.1, 0.0], [1.0, 0.0, 0.3]),
            ("j3b", JointSpecKind::Prismatic, "l2", "l3b", [0.0, -0.2, 0.1], [0.2, 0.1, 1.0]),
        ];
        for (name, kind, parent, child, xyz, axis) in joints {
            b.joint(JointSpec {
                name: name.into(),
                kind,
                parent: parent.into(),
                child: child.into(),
                origin: Isometry3::translation(xyz[0], xyz[1], xyz[2]),
                axis: Vector3::from(axis),
                limits,
                damping: 0.3,
                friction: 0.2,
            });
        }
        b.tip("l3a");
        b.build().unwrap()
    }

    /// RNEA, CRBA and ABA on one lane implementation at one state, every option on.
    fn run<L: Lanes>(
        ln: L,
        robot: &Robot,
        (o, data): (&DynamicsOptions, &mut DynamicsData),
        (q, v, tau): (&[f64], &[f64], &[f64]),
    ) -> (Vec<f64>, DMatrix<f64>, Vec<f64>, Vec<f64>) {
        robot.aba_with(ln, Poses::At(q), v, tau, o, data).unwrap();
        let qdd = data.qdd.clone();
        robot.rnea_with(ln, Poses::At(q), Some(v), Some(&qdd), true, o, data);
        let back = data.tau.clone();
        robot.rnea_with(ln, Poses::At(q), Some(v), None, true, o, data);
        let bias = data.tau.clone();
        robot.crba_with(ln, Poses::At(q), o, data);
        (qdd, data.mass.clone(), back, bias)
    }

    fn options() -> DynamicsOptions {
        let mut data = DynamicsOptions::default();
        let payload = Inertia::from_components(
            0.7,
            Vector3::new(0.0, 0.01, 0.04),
            [0.002, 0.003, 0.004, 0.0, 0.0, 0.0001],
        );
        data.set_payload(Some(payload.unwrap())).unwrap();
        data.set_friction(true);
        data.set_tcp_wrench(Some(Vector6::new(2.0, -1.0, 3.0, 0.2, -0.1, 0.3)))
            .unwrap();
        data.set_gravity(Vector3::new(0.3, -0.5, -9.7)).unwrap();
        data
    }

    const STATES: [([f64; 4], [f64; 4], [f64; 4]); 2] = [
        (
            [0.3, -0.7, 1.1, 0.05],
            [0.5, -1.2, 0.8, -0.3],
            [4.0, -2.0, 1.0, 3.0],
        ),
        (
            [-1.9, 2.2, -0.4, -0.1],
            [-2.0, 0.1, 1.5, 0.6],
            [-6.0, 5.0, -0.5, -8.0],
        ),
    ];

    fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
        a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= tol * y.abs().max(1.0))
    }

    /// On a tree (a link with two children): ABA, RNEA and CRBA agree with each other on the
    /// portable lanes, `rnea(aba(τ)) = τ` and `M q̈ + bias = τ`.
    #[test]
    fn portable_lanes_are_consistent_on_a_tree() {
        let robot = branched();
        let (o, mut data) = (options(), robot.dynamics_data());
        for (q, v, tau) in STATES {
            let (qdd, mass, back, bias) = run(Portable, &robot, (&o, &mut data), (&q, &v, &tau));
            assert!(
                close(&back, &tau, 1e-11),
                "rnea(aba(tau)) {back:?} vs {tau:?}"
            );
            let lhs = &mass * DVector::from_column_slice(&qdd) + DVector::from_column_slice(&bias);
            assert!(
                close(lhs.as_slice(), &tau, 1e-11),
                "M qdd + bias {lhs} vs {tau:?}"
            );
            assert!((&mass - mass.transpose()).norm() < 1e-12);
        }
    }

    /// The best lanes of this CPU (AVX2 + FMA where it has them) give the portable lanes'
    /// results to rounding.
    #[test]
    fn best_lanes_agree_with_portable_lanes() {
        let robot = branched();
        let (o, mut data) = (options(), robot.dynamics_data());
        for (q, v, tau) in STATES {
            let state = (&q[..], &v[..], &tau[..]);
            let p = run(Portable, &robot, (&o, &mut data), state);
            let (r, opts, d) = (&robot, &o, &mut data);
            let f = dispatch!(d, |lanes| run(lanes, r, (opts, d), state));

            assert!(close(&f.0, &p.0, 1e-12) && close(&f.2, &p.2, 1e-12));
            assert!(close(&f.3, &p.3, 1e-12));
            assert!(close(f.1.as_slice(), p.1.as_slice(), 1e-12));
        }
    }
}
