//! A revolute modified-D-H arm with its geometric parameters as plain numbers, for the
//! calibration solvers that change or differentiate them (rotcal-core's [`Robot`] is an
//! immutable compiled model).
//!
//! Row *i* links frame *i-1* to frame *i* (Craig):
//! `T = RotX(alpha_{i-1}) · TransX(a_{i-1}) · RotZ(theta_offset_i + q_i) · TransZ(d_i)`,
//! the convention of `rotcal_core::model::dh`. The world pose of the TCP is
//! `base · T_1 ··· T_n · tool`.

use nalgebra::{Isometry3, IsometryMatrix3, Point3};
use rotcal_core::math::{rot_x, rot_z, rotation, to_isometry, translation};
use rotcal_core::model::dh::{DhConvention, DhTable};
use rotcal_core::{JointKind, Robot};

use crate::error::{CalibError, Result};

/// The geometric parameters of one modified-D-H row (m, rad).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct MdhRow {
    /// Link length a_{i-1}.
    pub a: f64,
    /// Link twist alpha_{i-1}.
    pub alpha: f64,
    /// Link offset d_i.
    pub d: f64,
    /// Joint angle offset: theta_i = theta_offset + q_i.
    pub theta_offset: f64,
}

/// A serial arm of revolute joints in modified D-H form, with base and tool.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MdhArm {
    /// The rows, base to tip.
    pub rows: Vec<MdhRow>,
    /// World ← link_0.
    pub base: Isometry3<f64>,
    /// Flange (link_n) ← TCP.
    pub tool: Isometry3<f64>,
}

impl MdhArm {
    /// The arm of a modified-D-H table with revolute joints only.
    pub fn from_table(table: &DhTable) -> Result<Self> {
        if table.convention != DhConvention::Modified {
            return Err(CalibError::InvalidArgument(format!(
                "'{}' is a standard D-H table; the calibration solvers use modified D-H",
                table.name
            )));
        }
        if let Some(r) = table.rows.iter().find(|r| r.kind != JointKind::Revolute) {
            return Err(CalibError::InvalidArgument(format!(
                "joint '{}' is prismatic; the calibration solvers handle revolute arms",
                r.name
            )));
        }
        Ok(Self {
            rows: table
                .rows
                .iter()
                .map(|r| MdhRow {
                    a: r.a,
                    alpha: r.alpha,
                    d: r.d,
                    theta_offset: r.theta_offset,
                })
                .collect(),
            base: table.base,
            tool: table.tool,
        })
    }

    /// `template` with this arm's parameters, base and tool (names, limits and inertia kept).
    pub fn to_table(&self, template: &DhTable) -> Result<DhTable> {
        if template.rows.len() != self.rows.len() {
            return Err(CalibError::WrongLength {
                what: "D-H table rows",
                expected: self.rows.len(),
                got: template.rows.len(),
            });
        }
        let mut t = template.clone();
        for (dst, src) in t.rows.iter_mut().zip(&self.rows) {
            dst.a = src.a;
            dst.alpha = src.alpha;
            dst.d = src.d;
            dst.theta_offset = src.theta_offset;
        }
        t.base = self.base;
        t.tool = self.tool;
        Ok(t)
    }

    /// Compiles the arm into a [`Robot`] using `template` for everything but the geometry.
    pub fn to_robot(&self, template: &DhTable) -> Result<Robot> {
        Ok(self.to_table(template)?.to_robot()?)
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.rows.len()
    }

    fn check_q(&self, q: &[f64]) -> Result<()> {
        if q.len() != self.rows.len() {
            return Err(CalibError::WrongLength {
                what: "joint vector",
                expected: self.rows.len(),
                got: q.len(),
            });
        }
        crate::error::check_finite("joint value", q, 1)
    }

    /// World poses of the frames link_0 … link_n (without the tool) into `out` (cleared first).
    pub fn frames_into(&self, q: &[f64], out: &mut Vec<IsometryMatrix3<f64>>) -> Result<()> {
        self.check_q(q)?;
        out.clear();
        let mut t = rotcal_core::math::to_matrix_isometry(&self.base);
        out.push(t);
        for (r, &qi) in self.rows.iter().zip(q) {
            t = t
                * rotation(rot_x(r.alpha))
                * translation(r.a, 0.0, 0.0)
                * rotation(rot_z(r.theta_offset + qi))
                * translation(0.0, 0.0, r.d);
            out.push(t);
        }
        Ok(())
    }

    /// World pose of the flange (link_n).
    pub fn flange(&self, q: &[f64]) -> Result<Isometry3<f64>> {
        let mut f = Vec::with_capacity(self.rows.len() + 1);
        self.frames_into(q, &mut f)?;
        Ok(to_isometry(&f[self.rows.len()]))
    }

    /// World pose of the TCP.
    pub fn tcp(&self, q: &[f64]) -> Result<Isometry3<f64>> {
        Ok(self.flange(q)? * self.tool)
    }

    /// World position of a point given in the flange frame.
    pub fn flange_point(&self, q: &[f64], p: &Point3<f64>) -> Result<Point3<f64>> {
        Ok(self.flange(q)? * p)
    }
}
