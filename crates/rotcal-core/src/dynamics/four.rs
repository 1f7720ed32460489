//! Four samples per pass of the world-frame kernels, for the batch forms: the joint poses of
//! four configurations come from one four-wide pose chain ([`crate::KinematicsLanes`]) and RNEA,
//! CRBA and ABA then run in the [`FourSamples`] layout. Every output is bit for bit what the
//! one-sample function gives that sample (see [`super::layout`]).
//!
//! Inputs must have been validated. The entry points take the robot's coordinates: with mimic
//! joints they expand the four samples onto the tree, run the tree kernels and reduce each
//! sample's results as the one-sample functions do (`reduced.rs`). The outputs are four rows
//! side by side.

use std::cell::RefCell;

use nalgebra::DMatrix;

use super::aba::AbaInputs;
use super::friction::{add_friction, friction_torque};
use super::layout::{FourSamples, V4x3};
use super::packed::Spatial;
use super::rnea::RneaInputs;
use super::world::WorldWorkspace;
use super::DynamicsOptions;
use crate::error::Result;
use crate::kinematics::KinematicsLanes;
use crate::model::Robot;
use crate::quad::QUAD;
use crate::simd::{dispatch, Lanes, V4};

/// Buffers for four samples at once (the batch forms' per-thread data).
#[derive(Debug, Clone, Default)]
pub(crate) struct FourSampleData {
    /// Fingerprint of the model the buffers were made for.
    fingerprint: u64,
    poses: KinematicsLanes,
    ws: WorldWorkspace<V4x3>,
    /// Joint velocities, accelerations or torques of the four samples, one `V4` per joint.
    v: Vec<V4>,
    a: Vec<V4>,
    /// Torques or accelerations out, one `V4` per joint; or the mass matrix, one per entry.
    out: Vec<V4>,
    /// Four mass matrices (coordinates), then one sample's, its Cholesky factor and
    /// accelerations: forward dynamics solves the four samples in turn.
    masses: Vec<f64>,
    mass: DMatrix<f64>,
    chol: DMatrix<f64>,
    qdd: Vec<f64>,
    /// Mimic joints only (empty otherwise): the tree's joint values of the four samples, four
    /// rows of tree results and one tree mass matrix.
    tree: TreeRows,
}

thread_local! {
    /// The four-sample data this thread used last, kept for its next batch: making one costs
    /// a few dozen aligned allocations, more than a small batch's work.
    static SPARE: RefCell<Option<FourSampleData>> = const { RefCell::new(None) };
}

/// A [`FourSampleData`] that goes back to its thread's spare slot when dropped.
#[derive(Debug)]
pub(crate) struct Reused(FourSampleData);

impl Reused {
    /// This thread's spare data if it was made for `robot`'s model, a new one otherwise.
    pub(crate) fn for_robot(robot: &Robot) -> Self {
        let spare = SPARE
            .try_with(|s| s.borrow_mut().take())
            .ok()
            .flatten()
            .filter(|d| {
                d.fingerprint == robot.dynamics.fingerprint && d.v.len() == robot.joints().len()
            });
        Reused(spare.unwrap_or_else(|| FourSampleData::new(robot)))
    }
}

impl Drop for Reused {
    fn drop(&mut self) {
        let data = std::mem::take(&mut self.0);
        // A thread that is shutting down has no slot left: the data is dropped.
        let _ = SPARE.try_with(|s| *s.borrow_mut() = Some(data));
    }
}

impl std::ops::Deref for Reused {
    type Target = FourSampleData;
    fn deref(&self) -> &FourSampleData {
        &self.0
    }
}

impl std::ops::DerefMut for Reused {
    fn deref_mut(&mut self) -> &mut FourSampleData {
        &mut self.0
    }
}

/// The tree-side buffers of [`FourSampleData`] for a robot with mimic joints.
#[derive(Debug, Clone, Default)]
struct TreeRows {
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    out: Vec<f64>,
    mass: DMatrix<f64>,
}

impl FourSampleData {
    /// Buffers for `robot`.
    pub(crate) fn new(robot: &Robot) -> Self {
        let (nj, n) = (robot.joints().len(), robot.dof());
        let tree = match robot.coupling() {
            None => TreeRows::default(),
            Some(_) => TreeRows {
                q: vec![0.0; QUAD * nj],
                v: vec![0.0; QUAD * nj],
                a: vec![0.0; QUAD * nj],
                out: vec![0.0; QUAD * nj * nj],
                mass: DMatrix::zeros(nj, nj),
            },
        };
        Self {
            fingerprint: robot.dynamics.fingerprint,
            poses: robot.kinematics_lanes(),
            ws: WorldWorkspace::new(nj),
            v: vec![V4::default(); nj],
            a: vec![V4::default(); nj],
            out: vec![V4::default(); nj * nj],
            masses: vec![0.0; QUAD * n * n],
            mass: DMatrix::zeros(n, n),
            chol: DMatrix::zeros(n, n),
            qdd: vec![0.0; n],
            tree,
        }
    }
}

/// The rows `samples` (of `width` values each) of `values`.
#[inline(always)]
pub(crate) fn pick4(values: &[f64], samples: [usize; QUAD], width: usize) -> [&[f64]; QUAD] {
    samples.map(|i| &values[i * width..(i + 1) * width])
}

/// The first four rows.
const FIRST_FOUR: [usize; QUAD] = [0, 1, 2, 3];

/// Each of the four rows `rows` expanded by `expand` into a row of `width` values of `into`.
#[inline(always)]
fn expand(
    rows: [&[f64]; QUAD],
    width: usize,
    into: &mut [f64],
    expand: impl Fn(&[f64], &mut [f64]),
) {
    for (row, out) in rows.iter().zip(into.chunks_exact_mut(width)) {
        expand(row, out);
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
fn scatter<L: Lanes>(ln: L, values: &[V4], width: usize, out: &mut [f64]) {
    let (rows, tail) = out.split_at_mut(QUAD * width);
    debug_assert!(tail.is_empty() && values.len() == width);
    let [r0, r1, r2, r3] = split4(rows, width);
    let blocks = values.chunks_exact(QUAD);
    let rest = blocks.remainder();
    for (k, b) in blocks.enumerate() {
        let [a, c, d, e] = ln.transpose([b[0], b[1], b[2], b[3]]);
        let at = k * QUAD..(k + 1) * QUAD;
        r0[at.clone()].copy_from_slice(&a.0);
        r1[at.clone()].copy_from_slice(&c.0);
        r2[at.clone()].copy_from_slice(&d.0);
        r3[at].copy_from_slice(&e.0);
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
    /// the external wrench) of the four samples `q` (coordinates), into four rows of `out`.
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
        let Some(c) = self.coupling() else {
            return self.rnea_four_tree(q, v, a, extras, options, data, out);
        };
        let (nj, n) = (self.joints().len(), self.dof());
        let mut t = std::mem::take(&mut data.tree);
        expand(q, nj, &mut t.q, |q, o| c.expand_positions(q, o));
        if let Some(v) = v {
            expand(v, nj, &mut t.v, |v, o| c.expand_rates(v, o));
        }
        if let Some(a) = a {
            expand(a, nj, &mut t.a, |a, o| c.expand_rates(a, o));
        }
        let (tv, ta) = (
            v.map(|_| pick4(&t.v, FIRST_FOUR, nj)),
            a.map(|_| pick4(&t.a, FIRST_FOUR, nj)),
        );
        let tree_out = &mut t.out[..QUAD * nj];
        self.rnea_four_tree(
            pick4(&t.q, FIRST_FOUR, nj),
            tv,
            ta,
            extras,
            options,
            data,
            tree_out,
        );
        for (tau, row) in tree_out.chunks_exact(nj).zip(out.chunks_exact_mut(n)) {
            c.reduce_forces(tau, row);
        }
        data.tree = t;
    }

    /// [`Robot::rnea_four`] on the tree's joint values.
    #[allow(clippy::too_many_arguments)]
    fn rnea_four_tree(
        &self,
        q: [&[f64]; QUAD],
        v: Option<[&[f64]; QUAD]>,
        a: Option<[&[f64]; QUAD]>,
        extras: bool,
        options: &DynamicsOptions,
        data: &mut FourSampleData,
        out: &mut [f64],
    ) {
        let n = self.joints().len();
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
            scatter(lanes, tau, n, rows);
        });
        if let (true, true, Some(v)) = (extras, options.friction(), v) {
            for (row, v) in out.chunks_exact_mut(n).zip(v) {
                add_friction(self.joints(), v, row);
            }
        }
    }

    /// [`Robot::mass_matrix`] of the four samples `q` (coordinates), into four rows of `out`
    /// (each matrix row-major, which for the symmetric `M` is its column-major storage).
    pub(crate) fn crba_four(
        &self,
        q: FourPoses<'_>,
        options: &DynamicsOptions,
        data: &mut FourSampleData,
        out: &mut [f64],
    ) {
        let Some(c) = self.coupling() else {
            return self.crba_four_tree(q, options, data, out);
        };
        let (nj, n) = (self.joints().len(), self.dof());
        let mut t = std::mem::take(&mut data.tree);
        let q = match q {
            FourPoses::At(q) => {
                expand(q, nj, &mut t.q, |q, o| c.expand_positions(q, o));
                FourPoses::At(pick4(&t.q, FIRST_FOUR, nj))
            }
            FourPoses::Placed => FourPoses::Placed,
        };
        self.crba_four_tree(q, options, data, &mut t.out);
        for (full, row) in t.out.chunks_exact(nj * nj).zip(out.chunks_exact_mut(n * n)) {
            t.mass.as_mut_slice().copy_from_slice(full);
            c.reduce_matrix(&t.mass, &mut data.mass);
            row.copy_from_slice(data.mass.as_slice());
        }
        data.tree = t;
    }

    /// [`Robot::crba_four`] on the tree's joint values.
    fn crba_four_tree(
        &self,
        q: FourPoses<'_>,
        options: &DynamicsOptions,
        data: &mut FourSampleData,
        out: &mut [f64],
    ) {
        let n = self.joints().len();
        data.place(self, q);
        dispatch!(data, |lanes| {
            let (ws, mass) = (&mut data.ws, &mut data.out[..n * n]);
            self.crba_packed(FourSamples(lanes), data.poses.frames(), options, ws, mass);
            scatter(lanes, mass, n * n, out);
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
            scatter(lanes, qdd, n, out);
            Ok(())
        })
    }

    /// [`Robot::forward_dynamics`] (by Cholesky) of the four samples `(q, v, tau)`
    /// (coordinates), into four rows of `out`. Fails as [`Robot::forward_dynamics`] does if any
    /// of the four fails (the caller finds which).
    pub(crate) fn forward_dynamics_four(
        &self,
        q: [&[f64]; QUAD],
        v: [&[f64]; QUAD],
        tau: [&[f64]; QUAD],
        options: &DynamicsOptions,
        data: &mut FourSampleData,
        out: &mut [f64],
    ) -> Result<()> {
        let n = self.dof();
        // The bias torques first, as the one-sample function computes them, in `out`, then the
        // mass matrices at the poses the RNEA left.
        self.rnea_four(q, Some(v), None, true, options, data, out);
        let mut masses = std::mem::take(&mut data.masses);
        self.crba_four(FourPoses::Placed, options, data, &mut masses);
        let rows = out.chunks_exact_mut(n).zip(masses.chunks_exact(n * n));
        let solved = rows.zip(tau).try_for_each(|((row, mass), tau)| {
            data.mass.as_mut_slice().copy_from_slice(mass);
            let d = &mut *data;
            self.solve_forward(&d.mass, row, tau, &mut d.chol, &mut d.qdd)?;
            row.copy_from_slice(&d.qdd);
            Ok(())
        });
        data.masses = masses;
        solved
    }
}
