//! Rigid-body inertial parameters: mass, centre of mass and rotational inertia.

use nalgebra::{IsometryMatrix3, Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{CoreError, Result};

/// Inertial parameters of a rigid body expressed in some body frame: mass (kg), centre of mass
/// (m, in that frame) and the inertia tensor about the centre of mass (kg m², in that frame's
/// axes).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Inertia {
    /// Mass in kg.
    pub mass: f64,
    /// Centre of mass in the body frame.
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in the body frame's axes.
    pub inertia_com: Matrix3<f64>,
}

impl Inertia {
    /// A body with no mass.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia_com: Matrix3::zeros(),
        }
    }

    /// Builds and validates inertial parameters: finite values, mass ≥ 0, a symmetric positive
    /// semi-definite tensor that satisfies the triangle inequalities of its principal moments.
    pub fn new(mass: f64, com: Vector3<f64>, inertia_com: Matrix3<f64>) -> Result<Self> {
        let inertia = Self {
            mass,
            com,
            inertia_com,
        };
        inertia.validate()?;
        Ok(inertia)
    }

    /// Inertia from the six URDF-style entries about the centre of mass.
    pub fn from_components(
        mass: f64,
        com: Vector3<f64>,
        [ixx, iyy, izz, ixy, ixz, iyz]: [f64; 6],
    ) -> Result<Self> {
        let i = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
        Self::new(mass, com, i)
    }

    /// The six URDF-style entries as written, without any check (see
    /// [`Inertia::validate`]); for descriptions that are loaded despite inconsistencies.
    pub fn from_components_unchecked(
        mass: f64,
        com: Vector3<f64>,
        [ixx, iyy, izz, ixy, ixz, iyz]: [f64; 6],
    ) -> Self {
        Self {
            mass,
            com,
            inertia_com: Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
        }
    }

    /// Checks what no policy can accept: finite values and a non-negative mass.
    pub fn check_finite_and_mass(&self) -> Result<()> {
        let finite = self.mass.is_finite()
            && self.com.iter().all(|v| v.is_finite())
            && self.inertia_com.iter().all(|v| v.is_finite());
        if !finite {
            return Err(CoreError::InvalidModel(
                "inertial parameters are not finite".into(),
            ));
        }
        if self.mass < 0.0 {
            return Err(CoreError::InvalidModel(format!(
                "negative mass {}",
                self.mass
            )));
        }
        Ok(())
    }

    /// The same body with its principal moments replaced by their mean when they violate the
    /// triangle inequality or are negative, principal axes kept (MuJoCo's `balanceinertia`);
    /// unchanged otherwise. The tensor is symmetrised first.
    pub fn balanced(&self) -> Self {
        let sym = 0.5 * (self.inertia_com + self.inertia_com.transpose());
        let eig = sym.symmetric_eigen();
        let [a, b, c] = [eig.eigenvalues[0], eig.eigenvalues[1], eig.eigenvalues[2]];
        let tol = 1e-9 * sym.abs().max().max(1e-12);
        let consistent = a >= -tol
            && b >= -tol
            && c >= -tol
            && a + b >= c - tol
            && a + c >= b - tol
            && b + c >= a - tol;
        if consistent {
            return Self {
                inertia_com: sym,
                ..*self
            };
        }
        let mean = (a + b + c) / 3.0;
        let v = eig.eigenvectors;
        Self {
            inertia_com: v * Matrix3::from_diagonal_element(mean) * v.transpose(),
            ..*self
        }
    }

    /// Checks physical consistency; see [`Inertia::new`].
    pub fn validate(&self) -> Result<()> {
        self.check_finite_and_mass()?;
        let i = &self.inertia_com;
        let scale = i.abs().max().max(1e-12);
        if (i - i.transpose()).abs().max() > 1e-9 * scale {
            return Err(CoreError::InvalidModel(
                "inertia tensor is not symmetric".into(),
            ));
        }
        let eig = i.symmetric_eigenvalues();
        let tol = 1e-9 * scale;
        if eig.iter().any(|&e| e < -tol) {
            return Err(CoreError::InvalidModel(format!(
                "inertia tensor is not positive semi-definite (eigenvalues {:.3e}, {:.3e}, {:.3e})",
                eig[0], eig[1], eig[2]
            )));
        }
        let (a, b, c) = (eig[0], eig[1], eig[2]);
        if a + b < c - tol || a + c < b - tol || b + c < a - tol {
            return Err(CoreError::InvalidModel(format!(
                "principal moments {a:.3e}, {b:.3e}, {c:.3e} violate the triangle inequality"
            )));
        }
        Ok(())
    }

    /// The same body expressed in a parent frame, where `pose` maps body coordinates to parent
    /// coordinates.
    pub fn transformed(&self, pose: &IsometryMatrix3<f64>) -> Self {
        let r = pose.rotation.matrix();
        Self {
            mass: self.mass,
            com: (pose * nalgebra::Point3::from(self.com)).coords,
            inertia_com: r * self.inertia_com * r.transpose(),
        }
    }

    /// The composite body of `self` and `other`, both in the same frame.
    pub fn combined(&self, other: &Self) -> Self {
        let m = self.mass + other.mass;
        if m <= 0.0 {
            return Self::zero();
        }
        let com = (self.com * self.mass + other.com * other.mass) / m;
        let shift = |body: &Self| {
            let d = body.com - com;
            body.inertia_com
                + body.mass * (Matrix3::identity() * d.norm_squared() - d * d.transpose())
        };
        Self {
            mass: m,
            com,
            inertia_com: shift(self) + shift(other),
        }
    }

    /// Inertia tensor about the frame origin (parallel-axis theorem).
    pub fn inertia_at_origin(&self) -> Matrix3<f64> {
        let c = self.com;
        self.inertia_com + self.mass * (Matrix3::identity() * c.norm_squared() - c * c.transpose())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combining_two_point_masses() {
        let a = Inertia::new(1.0, Vector3::new(1.0, 0.0, 0.0), Matrix3::zeros()).unwrap();
        let b = Inertia::new(1.0, Vector3::new(-1.0, 0.0, 0.0), Matrix3::zeros()).unwrap();
        let c = a.combined(&b);
        assert_eq!(c.mass, 2.0);
        assert!(c.com.norm() < 1e-15);
        assert!((c.inertia_com[(1, 1)] - 2.0).abs() < 1e-15);
        assert!((c.inertia_com[(2, 2)] - 2.0).abs() < 1e-15);
        assert!(c.inertia_com[(0, 0)].abs() < 1e-15);
    }

    #[test]
    fn transforming_moves_the_centre_of_mass() {
        let body = Inertia::new(2.0, Vector3::new(0.1, 0.0, 0.0), Matrix3::identity()).unwrap();
        let pose = IsometryMatrix3::from_parts(
            nalgebra::Translation3::new(0.0, 0.5, 0.0),
            crate::math::rot_z(std::f64::consts::FRAC_PI_2),
        );
        let moved = body.transformed(&pose);
        assert!((moved.com - Vector3::new(0.0, 0.6, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn balancing_repairs_the_triangle_inequality_and_keeps_the_axes() {
        // The xArm6 link2 moments, rotated off the frame axes.
        let r = crate::math::rot_z(0.4) * crate::math::rot_x(-0.7);
        let d = Matrix3::from_diagonal(&Vector3::new(2.690e-2, 3.058e-3, 2.364e-2));
        let tensor = r.matrix() * d * r.matrix().transpose();
        let bad = Inertia {
            mass: 1.7,
            com: Vector3::zeros(),
            inertia_com: tensor,
        };
        assert!(bad.validate().is_err());
        let fixed = bad.balanced();
        fixed.validate().unwrap();
        let mean = (2.690e-2 + 3.058e-3 + 2.364e-2) / 3.0;
        assert!((fixed.inertia_com - Matrix3::identity() * mean).abs().max() < 1e-15);
        assert!((fixed.inertia_com.trace() - tensor.trace()).abs() < 1e-15);
        let good = Inertia::from_components(1.0, Vector3::zeros(), [1.0, 1.2, 1.4, 0.1, 0.0, 0.0])
            .unwrap();
        assert!((good.balanced().inertia_com - good.inertia_com).abs().max() < 1e-15);
    }

    #[test]
    fn rejects_unphysical_inertia() {
        let z = Vector3::zeros();
        assert!(Inertia::from_components(-1.0, z, [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]).is_err());
        assert!(Inertia::from_components(1.0, z, [1.0, 1.0, 3.0, 0.0, 0.0, 0.0]).is_err());
        assert!(Inertia::from_components(1.0, z, [-1.0, 1.0, 1.0, 0.0, 0.0, 0.0]).is_err());
        assert!(Inertia::from_components(f64::NAN, z, [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]).is_err());
        assert!(Inertia::from_components(1.0, z, [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]).is_ok());
    }
}
