//! Four samples per pass of the world-frame kernels, for the batch forms: the joint poses of
//! four configurations come from one four-wide pose chain ([`crate::KinematicsLanes`]) and RNEA,
//! CRBA and ABA then run in the [`FourSamples`] layout. Every output is bit for bit what the
//! one-sample function gives that sample (see [`super::layout`]).
//!
//! Inputs must have been validated, and the robot must have no mimic joints (the batch forms
//! run those one sample at a time). The outputs are four rows of `width` values side by side.

use super::aba::AbaInputs;
use super::friction::{add_friction, friction_torque};
use super::layout::{FourSamples, V4x3};
use super::packed::Spatial;
use super::rnea::RneaInputs;
use super::world::WorldWorkspace;
use super::{DynamicsData, DynamicsOptions};
use crate::error::Result;
use crate::kinematics::KinematicsLanes;
use crate::model::Robot;
use crate::quad::QUAD;
use crate::simd::{dispatch, V4};

/// Buffers for four samples at once (the batch forms' per-thread data).
#[derive(Debug, Clone)]
pub(crate) struct FourSampleData {
    poses: KinematicsLanes,
    ws: WorldWorkspace<V4x3>,
    /// Joint velocities, accelerations or torques of the four samples, one `V4` per joint.
    v: Vec<V4>,
    a: Vec<V4>,
    /// Torques or accelerations out, one `V4` per joint; or the mass matrix, one per entry.
    out: Vec<V4>,
}

impl FourSampleData {
    /// Buffers for `robot`.
    pub(crate) fn new(robot: &Robot) -> Self {
        let n = robot.joints().len();
        Self {
            poses: robot.kinematics_lanes(),
            ws: WorldWorkspace::new(n),
            v: vec![V4::default(); n],
            a: vec![V4::default(); n],
            out: vec![V4::default(); n * n],
        }
    }
}

/// Where the four samples' joint poses come from.
#[derive(Debug, Clone, Copy)]
pub(crate) enum FourPoses<'a> {
    /// Composed from these four joint vectors.
    At([&'a [f64]; QUAD]),
    /// Already in the data (left by the previous kernel at the same joint vectors).
    Placed,
}

impl FourSampleData {
    /// Composes the poses at `q` unless they are placed.
    #[inline(always)]
    fn place(&mut self, robot: &Robot, q: FourPoses<'_>) {
        if let FourPoses::At(q) = q {
            robot.fk_joints_lanes_unchecked(q, &mut self.poses);
        }
    }
}

/// Joint `i` of the four rows `rows` in one `V4`.
#[inline(always)]
fn gather(rows: [&[f64]; QUAD], into: &mut [V4]) {
    let [r0, r1, r2, r3] = rows;
    for (i, x) in into.iter_mut().enumerate() {
        *x = V4([r0[i], r1[i], r2[i], r3[i]]);
    }
}

/// Sample `l`'s value of `values[k]` into `out[l * width + k]`, for the four samples: four
/// entries at a time by 4 x 4 transposes (whole-vector loads and stores), the rest one by one.
/// Called inside the kernels' dispatch, so that it is compiled with their target features.
#[inline(always)]
fn scatter(values: &[V4], width: usize, out: &mut [f64]) {
    let (rows, tail) = out.split_at_mut(QUAD * width);
    debug_assert!(tail.is_empty() && values.len() == width);
    let [r0, r1, r2, r3] = split4(rows, width);
    let blocks = values.chunks_exact(QUAD);
    let rest = blocks.remainder();
    for (k, b) in blocks.enumerate() {
        let (a, c, d, e) = (b[0].0, b[1].0, b[2].0, b[3].0);
        let at = k * QUAD..(k + 1) * QUAD;
        r0[at.clone()].copy_from_slice(&[a[0], c[0], d[0], e[0]]);
        r1[at.clone()].copy_from_slice(&[a[1], c[1], d[1], e[1]]);
        r2[at.clone()].copy_from_slice(&[a[2], c[2], d[2], e[2]]);
        r3[at].copy_from_slice(&[a[3], c[3], d[3], e[3]]);
    }
    let first = width - rest.len();
    for (k, x) in rest.iter().enumerate() {
        let [x0, x1, x2, x3] = x.0;
        (r0[first + k], r1[first + k], r2[first + k], r3[first + k]) = (x0, x1, x2, x3);
    }
}

/// The four rows of `width` values of `rows`.
#[inline(always)]
fn split4(rows: &mut [f64], width: usize) -> [&mut [f64]; QUAD] {
    let (r0, rest) = rows.split_at_mut(width);
    let (r1, rest) = rest.split_at_mut(width);
    let (r2, r3) = rest.split_at_mut(width);
    [r0, r1, r2, r3]
}

impl Robot {
    /// The external TCP wrench on the tip body of each of the four samples whose poses are in
    /// `poses`.
    fn tip_wrench_four(
        &self,
        options: &DynamicsOptions,
        poses: &KinematicsLanes,
    ) -> Option<(usize, Spatial<V4x3>)> {
        options.tcp_wrench()?;
        let mut lin = [V4::default(); 3];
        let mut ang = [V4::default(); 3];
        let mut tip = 0;
        for l in 0..QUAD {
            let (t, w) = self.tip_wrench_world(options, |t| poses.joint_transform(t, l))?;
            tip = t;
            for c in 0..3 {
                lin[c].0[l] = w.lin[c];
                ang[c].0[l] = w.ang[c];
            }
        }
        Some((tip, Spatial { lin, ang }))
    }

    /// [`Robot::rnea`] (or the gravity torque without `v` and `a`; `extras` adds friction and
    /// the external wrench) of the four joint vectors `q`, into four rows of `out`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn rnea_four(
        &self,
        q: [&[f64]; QUAD],
        v: Option<[&[f64]; QUAD]>,
        a: Option<[&[f64]; QUAD]>,
        extras: bool,
        options: &DynamicsOptions,
        data: &mut FourSampleData,
        out: &mut [f64],
    ) {
        let n = self.dof();
        self.fk_joints_lanes_unchecked(q, &mut data.poses);
        if let Some(v) = v {
            gather(v, &mut data.v);
        }
        if let Some(a) = a {
            gather(a, &mut data.a);
        }
        let wrench = if extras {
            self.tip_wrench_four(options, &data.poses)
        } else {
            None
        };
        let rows = &mut *out;
        dispatch!(data, |lanes| {
            let inputs = RneaInputs {
                v: v.map(|_| &data.v[..]),
                a: a.map(|_| &data.a[..]),
                wrench,
                options,
            };
            let (ws, tau) = (&mut data.ws, &mut data.out[..n]);
            self.rnea_packed(FourSamples(lanes), data.poses.frames(), inputs, ws, tau);
            scatter(tau, n, rows);
        });
        if let (true, true, Some(v)) = (extras, options.friction(), v) {
            for (row, v) in out.chunks_exact_mut(n).zip(v) {
                add_friction(self.joints(), v, row);
            }
        }
    }

    /// [`Robot::mass_matrix`] of the four samples' joint vectors, into four rows of `out` (each
    /// matrix row-major, which for the symmetric `M` is its column-major storage; an empty
    /// `out` leaves them in the data only).
    pub(crate) fn crba_four(
        &self,
        q: FourPoses<'_>,
        options: &DynamicsOptions,
        data: &mut FourSampleData,
        out: &mut [f64],
    ) {
        let n = self.dof();
        data.place(self, q);
        dispatch!(data, |lanes| {
            let (ws, mass) = (&mut data.ws, &mut data.out[..n * n]);
            self.crba_packed(FourSamples(lanes), data.poses.frames(), options, ws, mass);
            if !out.is_empty() {
                scatter(mass, n * n, out);
            }
        });
    }

    /// [`Robot::aba`] of the four samples `(q, v, tau)`, into four rows of `out`. Fails as
    /// [`Robot::aba`] does if any of the four fails (the caller finds which).
    pub(crate) fn aba_four(
        &self,
        q: [&[f64]; QUAD],
        v: [&[f64]; QUAD],
        tau: [&[f64]; QUAD],
        options: &DynamicsOptions,
        data: &mut FourSampleData,
        out: &mut [f64],
    ) -> Result<()> {
        let n = self.dof();
        self.fk_joints_lanes_unchecked(q, &mut data.poses);
        gather(v, &mut data.v);
        gather(tau, &mut data.a);
        if options.friction() {
            // The torque left after friction, as the one-sample ABA computes it.
            for (l, v) in v.iter().enumerate() {
                for ((t, j), &vi) in data.a.iter_mut().zip(self.joints()).zip(*v) {
                    t.0[l] -= friction_torque(j, vi);
                }
            }
        }
        let wrench = self.tip_wrench_four(options, &data.poses);
        dispatch!(data, |lanes| {
            let inputs = AbaInputs {
                v: &data.v,
                tau: &data.a,
                wrench,
                options,
            };
            let (ws, qdd) = (&mut data.ws, &mut data.out[..n]);
            self.aba_packed(FourSamples(lanes), data.poses.frames(), inputs, ws, qdd)?;
            scatter(qdd, n, out);
            Ok(())
        })
    }

    /// [`Robot::forward_dynamics`] (by Cholesky) of the four samples `(q, v, tau)`, into four
    /// rows of `out`; `single` holds each sample's factorisation in turn. Fails as
    /// [`Robot::forward_dynamics`] does if any of the four fails (the caller finds which).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn forward_dynamics_four(
        &self,
        q: [&[f64]; QUAD],
        v: [&[f64]; QUAD],
        tau: [&[f64]; QUAD],
        options: &DynamicsOptions,
        data: &mut FourSampleData,
        single: &mut DynamicsData,
        out: &mut [f64],
    ) -> Result<()> {
        let n = self.dof();
        // The bias torques first, as the one-sample function computes them, in `out`.
        self.rnea_four(q, Some(v), None, true, options, data, out);
        self.crba_four(FourPoses::Placed, options, data, &mut []);
        for (l, (row, tau)) in out.chunks_exact_mut(n).zip(tau).enumerate() {
            for (m, x) in single.mass.as_mut_slice().iter_mut().zip(&data.out) {
                *m = x.0[l];
            }
            single.tau.copy_from_slice(row);
            let d = &mut *single;
            self.solve_forward(&d.mass, &d.tau, tau, &mut d.chol, &mut d.qdd)?;
            row.copy_from_slice(&single.qdd);
        }
        Ok(())
    }
}
