//! The world-frame first pass shared by the packed recursive algorithms ([`Robot::rnea`],
//! [`Robot::mass_matrix`] and [`Robot::aba`]): joint poses, motion subspaces, body inertias
//! and velocities, all in world axes about the world origin (as Pinocchio's ABA works), in the
//! padded lanes of [`super::packed`].
//!
//! The pass is split into loops whose iterations are either short (the pose and velocity
//! chains) or independent (sines and cosines, body inertias), so that the CPU overlaps joints
//! instead of waiting on one long dependency chain per joint.

use nalgebra::IsometryMatrix3;

use super::layout::{FourSamples, Layout, OneSample};
use super::packed::{BodyInertia, Inertia6, Spatial, M3};
use super::spatial::RigidInertia;
use super::{DynamicsData, DynamicsOptions};
use crate::kinematics::{joint_pose_sc, joint_sin_cos};
use crate::model::{JointKind, Robot};
use crate::quad::{Frame, Quad};
use crate::simd::{Lanes, V4};

/// Per-joint buffers of the world-frame algorithms, for one sample (`V` = [`V4`]) or four
/// ([`super::layout::V4x3`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct WorldWorkspace<V = V4> {
    /// `(sin q, cos q)` (revolute joints; the one-sample pose chain).
    pub sc: Vec<(f64, f64)>,
    /// Motion subspace `S`.
    pub s: Vec<Spatial<V>>,
    /// Spatial velocity.
    pub v: Vec<Spatial<V>>,
    /// Velocity-product acceleration `v × S q̇`.
    pub c: Vec<Spatial<V>>,
    /// Spatial acceleration (ABA: without the joint's own `S q̈` term).
    pub a: Vec<Spatial<V>>,
    /// Body inertia (CRBA: then composite inertia).
    pub body: Vec<BodyInertia<V>>,
    /// ABA: articulated inertia.
    pub ia: Vec<Inertia6<V>>,
    /// Body force (RNEA) or articulated bias force (ABA).
    pub f: Vec<Spatial<V>>,
    /// ABA: `U = IA S`, summed up from the body and the children before the joint is reached.
    pub u: Vec<Spatial<V>>,
    /// ABA: the pivot `D = Sᵀ IA S`, summed up like `u`.
    pub d: Vec<V4>,
    /// ABA: `U / D`.
    pub w: Vec<Spatial<V>>,
    /// ABA: `(τ − Sᵀ pA − cᵀ U) / D`: the joint acceleration is `k − wᵀ a_parent`.
    pub k: Vec<V4>,
    /// ABA: `wᵀ S_parent`.
    pub l: Vec<V4>,
    /// ABA: the joint acceleration.
    pub qdd: Vec<V4>,
}

impl<V: Copy + Default> WorldWorkspace<V> {
    /// Buffers for `n` joints.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            sc: vec![(0.0, 1.0); n],
            s: vec![Spatial::default(); n],
            v: vec![Spatial::default(); n],
            c: vec![Spatial::default(); n],
            a: vec![Spatial::default(); n],
            body: vec![BodyInertia::default(); n],
            ia: vec![Inertia6::default(); n],
            f: vec![Spatial::default(); n],
            u: vec![Spatial::default(); n],
            d: vec![V4::default(); n],
            w: vec![Spatial::default(); n],
            k: vec![V4::default(); n],
            l: vec![V4::default(); n],
            qdd: vec![V4::default(); n],
        }
    }
}

/// The workspace of a layout.
pub(crate) type WorkspaceOf<P> = WorldWorkspace<<P as Layout>::V>;

/// Where the joint poses of a first pass come from.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Poses<'a> {
    /// Composed from these joint positions (of the tree).
    At(&'a [f64]),
    /// Already in `data.world` (forward dynamics reuses the RNEA's poses for the CRBA).
    Placed,
}

/// A world joint pose as the layout `P` holds it: rotation by columns and translation.
pub(crate) trait PackedPose<P: Layout> {
    /// `(R, p)` in `P`'s layout.
    fn packed(&self, ln: P) -> (M3<P::V>, P::V);
}

impl<L: Lanes> PackedPose<OneSample<L>> for IsometryMatrix3<f64> {
    #[inline(always)]
    fn packed(&self, _ln: OneSample<L>) -> (M3<V4>, V4) {
        let r = self.rotation.matrix();
        let column = |c: usize| V4::new(r[(0, c)], r[(1, c)], r[(2, c)]);
        (
            M3([column(0), column(1), column(2)]),
            V4::from_vector(&self.translation.vector),
        )
    }
}

impl<L: Lanes> PackedPose<FourSamples<L>> for Frame<Quad> {
    #[inline(always)]
    fn packed(&self, _ln: FourSamples<L>) -> (M3<[V4; 3]>, [V4; 3]) {
        let (r, t) = (&self.r, &self.t);
        let column = |c: &[Quad; 3]| [V4(c[0].0), V4(c[1].0), V4(c[2].0)];
        (
            M3([column(&r[0]), column(&r[1]), column(&r[2])]),
            [V4(t[0].0), V4(t[1].0), V4(t[2].0)],
        )
    }
}

impl Robot {
    /// The one-sample first pass: world poses (into `data.world`, unless [`Poses::Placed`]),
    /// then [`Robot::first_pass`] from them. Inputs must have been validated.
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
            self.world_poses(q, ln, data);
        }
        self.first_pass(OneSample(ln), &data.world, v, payload, &mut data.world_ws);
    }

    /// Motion subspaces, body inertias, velocities and velocity-product accelerations of every
    /// joint at the world joint poses `poses` and velocities `v` (`None`: at rest), with
    /// `payload` (from [`Robot::payload_body`]) on the tip body, in the layout `P`.
    #[inline(always)]
    pub(crate) fn first_pass<P: Layout, F: PackedPose<P>>(
        &self,
        ln: P,
        poses: &[F],
        v: Option<&[P::S]>,
        payload: Option<(usize, RigidInertia)>,
        ws: &mut WorkspaceOf<P>,
    ) {
        self.subspaces_and_inertias(ln, poses, payload, ws);
        self.velocities(ln, v, ws);
    }

    /// Motion subspaces and body inertias of every joint at the world joint poses `poses`,
    /// with `payload` (from [`Robot::payload_body`]) on the tip body, in the layout `P`.
    #[inline(always)]
    pub(crate) fn subspaces_and_inertias<P: Layout, F: PackedPose<P>>(
        &self,
        ln: P,
        poses: &[F],
        payload: Option<(usize, RigidInertia)>,
        ws: &mut WorkspaceOf<P>,
    ) {
        let joints = self.joints();
        for ((s, j), pose) in ws.s.iter_mut().zip(joints).zip(poses) {
            let (r, p) = pose.packed(ln);
            let z = r.0[2];
            *s = match j.kind {
                JointKind::Revolute => Spatial {
                    lin: ln.cross(p, z),
                    ang: z,
                },
                JointKind::Prismatic => Spatial {
                    lin: z,
                    ang: P::V::default(),
                },
            };
        }
        for ((inertia, body), pose) in ws.body.iter_mut().zip(&self.dynamics.bodies).zip(poses) {
            let (r, p) = pose.packed(ln);
            *inertia = BodyInertia::rigid_in_parent(ln, body, &r, p);
        }
        if let Some((tip, _)) = payload {
            // The loaded tip body replaces the bare one (summed before moving it to the world).
            let body = self.body(tip, payload);
            let (r, p) = poses[tip].packed(ln);
            ws.body[tip] = BodyInertia::rigid_in_parent(ln, &body, &r, p);
        }
    }

    /// Velocities and velocity-product accelerations at the joint velocities `v` (`None`: at
    /// rest), after [`Robot::subspaces_and_inertias`].
    #[inline(always)]
    fn velocities<P: Layout>(&self, ln: P, v: Option<&[P::S]>, ws: &mut WorkspaceOf<P>) {
        let joints = self.joints();
        let Some(v) = v else {
            ws.v.fill(Spatial::default());
            ws.c.fill(Spatial::default());
            return;
        };
        for (i, j) in joints.iter().enumerate() {
            let parent_v = match j.parent {
                Some(p) => ws.v[p],
                None => Spatial::default(),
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
    pub(crate) fn world_poses<L: Lanes>(&self, q: &[f64], _ln: L, data: &mut DynamicsData) {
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

    /// The external TCP wrench of `options` on the tip body (see [`Robot::tip_wrench_world`])
    /// as a packed force, the tip at the pose of `data.world`.
    #[inline(always)]
    pub(crate) fn tip_wrench_one(
        &self,
        options: &DynamicsOptions,
        data: &DynamicsData,
    ) -> Option<(usize, Spatial<V4>)> {
        let (tip, w) = self.tip_wrench_world(options, |tip| data.world[tip])?;
        Some((
            tip,
            Spatial {
                lin: V4::from_vector(&w.lin),
                ang: V4::from_vector(&w.ang),
            },
        ))
    }
}

/// Gravity as the world-frame spatial acceleration of a fixed base (`a₀ = -g`).
#[inline(always)]
pub(crate) fn root_acceleration_world<P: Layout>(
    ln: P,
    options: &DynamicsOptions,
) -> Spatial<P::V> {
    let g = options.gravity();
    Spatial {
        lin: ln.vector(-g.x, -g.y, -g.z),
        ang: ln.vector(0.0, 0.0, 0.0),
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
