//! The dynamics in a robot's coordinates: the entry points every public function and batch
//! kernel goes through. Without mimic joints they run the tree kernels on the inputs as they
//! are; with mimic joints they expand the coordinates onto the tree (`q_full = G q + c`,
//! `G v`, `G a`; `G` is constant, so there is no velocity-product term), run the same kernels
//! and reduce the results (`Gᵀ τ`, `Gᵀ M G`, `Gᵀ C G`) into buffers of the data.

use nalgebra::DMatrix;

use super::world::Poses;
use super::{DynamicsData, DynamicsOptions};
use crate::error::{CoreError, Result};
use crate::math::{cholesky_in_place, cholesky_solve_in_place};
use crate::model::{JointCoupling, Robot};

/// Relative size (to the largest diagonal entry of `M`) below which a Cholesky pivot counts
/// as zero.
const PIVOT_TOLERANCE: f64 = 1e-12;

/// Buffers of the reduced-coordinate forms (all empty for a robot without mimic joints).
#[derive(Debug, Clone, Default)]
pub(super) struct ReducedBuffers {
    /// Joint positions, velocities and accelerations of the tree.
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    /// Reduced results.
    tau: Vec<f64>,
    qdd: Vec<f64>,
    mass: DMatrix<f64>,
    chol: DMatrix<f64>,
    coriolis: DMatrix<f64>,
}

impl ReducedBuffers {
    /// Buffers for `robot` (empty without mimic joints).
    pub(super) fn new(robot: &Robot) -> Self {
        if robot.coupling().is_none() {
            return Self::default();
        }
        let (nj, n) = (robot.joints().len(), robot.dof());
        Self {
            q: vec![0.0; nj],
            v: vec![0.0; nj],
            a: vec![0.0; nj],
            tau: vec![0.0; n],
            qdd: vec![0.0; n],
            mass: DMatrix::zeros(n, n),
            chol: DMatrix::zeros(n, n),
            coriolis: DMatrix::zeros(n, n),
        }
    }
}

impl Robot {
    /// RNEA in coordinates (see [`Robot::rnea_unchecked`] for the arguments): the torques, in
    /// `data`. Inputs must have been validated.
    pub(crate) fn rnea_coords<'d>(
        &self,
        q: &[f64],
        v: Option<&[f64]>,
        a: Option<&[f64]>,
        extras: bool,
        options: &DynamicsOptions,
        data: &'d mut DynamicsData,
    ) -> &'d [f64] {
        if let Some(c) = self.coupling() {
            return self.rnea_coupled(c, q, v, a, extras, options, data);
        }
        self.rnea_unchecked(Poses::At(q), v, a, extras, options, data);
        &data.tau
    }

    /// [`Robot::rnea_coords`] through a coupling (kept out of the plain path).
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn rnea_coupled<'d>(
        &self,
        c: &JointCoupling,
        q: &[f64],
        v: Option<&[f64]>,
        a: Option<&[f64]>,
        extras: bool,
        options: &DynamicsOptions,
        data: &'d mut DynamicsData,
    ) -> &'d [f64] {
        let mut r = std::mem::take(&mut data.reduced);
        c.expand_positions(q, &mut r.q);
        if let Some(v) = v {
            c.expand_rates(v, &mut r.v);
        }
        if let Some(a) = a {
            c.expand_rates(a, &mut r.a);
        }
        let (fv, fa) = (v.map(|_| &r.v[..]), a.map(|_| &r.a[..]));
        self.rnea_unchecked(Poses::At(&r.q), fv, fa, extras, options, data);
        c.reduce_forces(&data.tau, &mut r.tau);
        data.reduced = r;
        &data.reduced.tau
    }

    /// The mass matrix in coordinates, in `data`. `q` must have been validated.
    pub(crate) fn crba_coords<'d>(
        &self,
        q: &[f64],
        options: &DynamicsOptions,
        data: &'d mut DynamicsData,
    ) -> &'d DMatrix<f64> {
        if let Some(c) = self.coupling() {
            return self.crba_coupled(c, q, options, data);
        }
        self.crba_unchecked(Poses::At(q), options, data);
        &data.mass
    }

    /// [`Robot::crba_coords`] through a coupling (kept out of the plain path).
    #[inline(never)]
    fn crba_coupled<'d>(
        &self,
        c: &JointCoupling,
        q: &[f64],
        options: &DynamicsOptions,
        data: &'d mut DynamicsData,
    ) -> &'d DMatrix<f64> {
        let mut r = std::mem::take(&mut data.reduced);
        c.expand_positions(q, &mut r.q);
        self.crba_unchecked(Poses::At(&r.q), options, data);
        c.reduce_matrix(&data.mass, &mut r.mass);
        data.reduced = r;
        &data.reduced.mass
    }

    /// Forward dynamics by Cholesky in coordinates. Inputs must have been validated.
    pub(crate) fn forward_dynamics_unchecked<'d>(
        &self,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        options: &DynamicsOptions,
        data: &'d mut DynamicsData,
    ) -> Result<&'d [f64]> {
        if self.coupling().is_some() {
            return self.forward_dynamics_coupled(q, v, tau, options, data);
        }
        self.forward_dynamics_plain(q, v, tau, options, data)
    }

    /// [`Robot::forward_dynamics_unchecked`] of a robot without mimic joints.
    fn forward_dynamics_plain<'d>(
        &self,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        options: &DynamicsOptions,
        data: &'d mut DynamicsData,
    ) -> Result<&'d [f64]> {
        self.rnea_unchecked(Poses::At(q), Some(v), None, true, options, data);
        // The RNEA left the poses at `q` in `data`: the CRBA starts from them.
        self.crba_unchecked(Poses::Placed, options, data);
        let d = &mut *data;
        self.solve_forward(&d.mass, &d.tau, tau, &mut d.chol, &mut d.qdd)?;
        super::rnea::overflow_check("forward dynamics", &data.qdd)
    }

    /// [`Robot::forward_dynamics_unchecked`] with mimic joints (kept out of the plain path).
    #[inline(never)]
    fn forward_dynamics_coupled<'d>(
        &self,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        options: &DynamicsOptions,
        data: &'d mut DynamicsData,
    ) -> Result<&'d [f64]> {
        self.rnea_coords(q, Some(v), None, true, options, data);
        self.crba_coords(q, options, data);
        let r = &mut data.reduced;
        self.solve_forward(&r.mass, &r.tau, tau, &mut r.chol, &mut r.qdd)?;
        super::rnea::overflow_check("forward dynamics", &data.reduced.qdd)
    }

    /// `qdd = M⁻¹ (tau − bias)` by a Cholesky factorisation of `mass` into `chol`.
    #[inline(always)]
    pub(super) fn solve_forward(
        &self,
        mass: &DMatrix<f64>,
        bias: &[f64],
        tau: &[f64],
        chol: &mut DMatrix<f64>,
        qdd: &mut [f64],
    ) -> Result<()> {
        for ((out, t), b) in qdd.iter_mut().zip(tau).zip(bias) {
            *out = t - b;
        }
        chol.copy_from(mass);
        if let Err(k) = cholesky_in_place(chol, PIVOT_TOLERANCE) {
            return Err(CoreError::InvalidModel(format!(
                "mass matrix is not positive definite (Cholesky pivot {k}, joint '{}'): \
                 a joint moves no mass or inertia about its axis",
                self.coordinate_joint(k).name
            )));
        }
        cholesky_solve_in_place(chol, qdd);
        Ok(())
    }

    /// The error of the algorithms that have no reduced form (ABA), naming the mimic joints.
    #[inline(always)]
    pub(crate) fn refuse_mimic(&self, what: &str, instead: &str) -> Result<()> {
        match self.coupling() {
            None => Ok(()),
            Some(c) => Err(mimic_error(c, what, instead)),
        }
    }

    /// Runs `f` on the tree state of coordinates `(q, v)`: as they are without mimic joints,
    /// expanded into the data's buffers with them. `f` gets the joint positions, velocities
    /// and the data.
    pub(crate) fn with_tree_state<R>(
        &self,
        q: &[f64],
        v: &[f64],
        data: &mut DynamicsData,
        f: impl FnOnce(&[f64], &[f64], &mut DynamicsData) -> R,
    ) -> R {
        let Some(c) = self.coupling() else {
            return f(q, v, data);
        };
        let mut r = std::mem::take(&mut data.reduced);
        c.expand_positions(q, &mut r.q);
        c.expand_rates(v, &mut r.v);
        let out = f(&r.q, &r.v, data);
        data.reduced = r;
        out
    }

    /// The Coriolis matrix of the tree (in `data.coriolis`) reduced to coordinates: itself
    /// without mimic joints, `Gᵀ C G` in the data's buffer with them.
    pub(crate) fn reduce_coriolis<'d>(&self, data: &'d mut DynamicsData) -> &'d DMatrix<f64> {
        match self.coupling() {
            None => &data.coriolis,
            Some(c) => {
                c.reduce_matrix(&data.coriolis, &mut data.reduced.coriolis);
                &data.reduced.coriolis
            }
        }
    }
}

/// The error of [`Robot::refuse_mimic`].
#[cold]
#[inline(never)]
fn mimic_error(c: &JointCoupling, what: &str, instead: &str) -> CoreError {
    let names: Vec<String> = c
        .mimics()
        .iter()
        .map(|m| format!("'{}' follows '{}'", m.joint, m.leader))
        .collect();
    CoreError::InvalidArgument(format!(
        "{what} does not support mimic joints ({}); use {instead}",
        names.join(", ")
    ))
}
