//! [`PoseSpec`]: a rigid placement as written in files and dicts.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use super::SpecError;
use crate::math::rpy;

/// A placement in one of the forms users write:
///
/// - `matrix`: a 4 x 4 homogeneous matrix, row major (what Python passes as a `(4, 4)` array);
/// - `xyz` (m, default zero) with at most one orientation: `rpy` (rad) or `rpy_deg` (degrees),
///   roll-pitch-yaw about fixed x-y-z axes as in URDF, or `quat_xyzw`, a unit quaternion
///   written (x, y, z, w).
///
/// All fields absent is the identity. `matrix` excludes the other fields; the rotation block
/// must be orthonormal with determinant +1 to 1e-6 and the last row (0, 0, 0, 1).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// A 4 x 4 homogeneous matrix, row major.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub matrix: Option<[[f64; 4]; 4]>,
    /// Translation (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub xyz: Option<[f64; 3]>,
    /// Roll, pitch, yaw (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy: Option<[f64; 3]>,
    /// Roll, pitch, yaw (degrees).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy_deg: Option<[f64; 3]>,
    /// Unit quaternion (x, y, z, w).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quat_xyzw: Option<[f64; 4]>,
}

/// Tolerance on the orthonormality of a matrix's rotation block and on a quaternion's norm.
const ROTATION_TOLERANCE: f64 = 1e-6;

impl PoseSpec {
    /// The spec of `pose` as translation and quaternion (exact round trip up to rounding).
    pub fn from_isometry(pose: &Isometry3<f64>) -> Self {
        let t = pose.translation.vector;
        let q = pose.rotation.quaternion();
        Self {
            xyz: Some([t.x, t.y, t.z]),
            quat_xyzw: Some([q.i, q.j, q.k, q.w]),
            ..Self::default()
        }
    }

    /// Whether no field is given (the identity).
    pub fn is_identity_spec(&self) -> bool {
        *self == Self::default()
    }

    /// The placement; `what` names it in errors ("obstacle 3 pose").
    pub fn to_isometry(&self, what: &str) -> Result<Isometry3<f64>, SpecError> {
        let err = |m: String| SpecError::new(what, m);
        let finite = |name: &str, v: &[f64]| match v.iter().position(|x| !x.is_finite()) {
            Some(i) => Err(err(format!("non-finite {name} value at index {i}"))),
            None => Ok(()),
        };
        if let Some(m) = &self.matrix {
            if self.xyz.is_some()
                || self.rpy.is_some()
                || self.rpy_deg.is_some()
                || self.quat_xyzw.is_some()
            {
                return Err(err(
                    "give either a 4x4 matrix or xyz with rpy / rpy_deg / quat_xyzw, not both"
                        .into(),
                ));
            }
            finite("matrix", m.as_flattened())?;
            return matrix_pose(m).map_err(err);
        }
        let xyz = self.xyz.unwrap_or([0.0; 3]);
        finite("xyz", &xyz)?;
        let rotation = match (self.rpy, self.rpy_deg, self.quat_xyzw) {
            (None, None, None) => UnitQuaternion::identity(),
            (Some(r), None, None) => {
                finite("rpy", &r)?;
                UnitQuaternion::from_rotation_matrix(&rpy(r[0], r[1], r[2]))
            }
            (None, Some(d), None) => {
                finite("rpy_deg", &d)?;
                let r = d.map(f64::to_radians);
                UnitQuaternion::from_rotation_matrix(&rpy(r[0], r[1], r[2]))
            }
            (None, None, Some(q)) => {
                finite("quat_xyzw", &q)?;
                let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
                if (norm - 1.0).abs() > ROTATION_TOLERANCE {
                    return Err(err(format!(
                        "quat_xyzw must be a unit quaternion, its norm is {norm}"
                    )));
                }
                UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]))
            }
            _ => return Err(err("give one orientation: rpy, rpy_deg or quat_xyzw".into())),
        };
        Ok(Isometry3::from_parts(
            Translation3::new(xyz[0], xyz[1], xyz[2]),
            rotation,
        ))
    }
}

/// A homogeneous matrix as an isometry, checking its rotation block and last row.
fn matrix_pose(m: &[[f64; 4]; 4]) -> Result<Isometry3<f64>, String> {
    if m[3] != [0.0, 0.0, 0.0, 1.0] {
        return Err(format!(
            "the last row of a homogeneous matrix must be (0, 0, 0, 1), got {:?}",
            m[3]
        ));
    }
    let r = Matrix3::from_fn(|i, j| m[i][j]);
    let gram_error = (r.transpose() * r - Matrix3::identity()).abs().max();
    if gram_error > ROTATION_TOLERANCE || r.determinant() <= 0.0 {
        return Err(format!(
            "the rotation block is not a rotation (|RᵀR - I| = {gram_error:.2e}, det = {:.6})",
            r.determinant()
        ));
    }
    Ok(Isometry3::from_parts(
        Translation3::from(Vector3::new(m[0][3], m[1][3], m[2][3])),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r)),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_form_gives_the_same_pose() {
        let rpy_rad = [0.3, -0.2, 1.1];
        let from_rpy = PoseSpec {
            xyz: Some([0.1, -0.2, 0.3]),
            rpy: Some(rpy_rad),
            ..PoseSpec::default()
        }
        .to_isometry("p")
        .unwrap();
        let from_deg = PoseSpec {
            xyz: Some([0.1, -0.2, 0.3]),
            rpy_deg: Some(rpy_rad.map(f64::to_degrees)),
            ..PoseSpec::default()
        }
        .to_isometry("p")
        .unwrap();
        let h = from_rpy.to_homogeneous();
        let matrix = std::array::from_fn(|i| std::array::from_fn(|j| h[(i, j)]));
        let from_matrix = PoseSpec {
            matrix: Some(matrix),
            ..PoseSpec::default()
        }
        .to_isometry("p")
        .unwrap();
        let from_quat = PoseSpec::from_isometry(&from_rpy).to_isometry("p").unwrap();
        for other in [from_deg, from_matrix, from_quat] {
            assert!((other.to_homogeneous() - h).abs().max() < 1e-12);
        }
    }

    #[test]
    fn bad_poses_are_refused_by_name() {
        let nan = PoseSpec {
            xyz: Some([0.0, f64::NAN, 0.0]),
            ..PoseSpec::default()
        };
        let e = nan.to_isometry("obstacle 2 pose").unwrap_err().to_string();
        assert!(e.contains("obstacle 2 pose") && e.contains("xyz"), "{e}");
        let both = PoseSpec {
            rpy: Some([0.0; 3]),
            quat_xyzw: Some([0.0, 0.0, 0.0, 1.0]),
            ..PoseSpec::default()
        };
        assert!(both.to_isometry("p").is_err());
        let mut skew = [[0.0; 4]; 4];
        skew[0][0] = 2.0;
        skew[1][1] = 1.0;
        skew[2][2] = 1.0;
        skew[3][3] = 1.0;
        let e = PoseSpec {
            matrix: Some(skew),
            ..PoseSpec::default()
        }
        .to_isometry("p")
        .unwrap_err()
        .to_string();
        assert!(e.contains("not a rotation"), "{e}");
        let quat = PoseSpec {
            quat_xyzw: Some([0.0, 0.0, 0.0, 2.0]),
            ..PoseSpec::default()
        };
        assert!(quat.to_isometry("p").is_err());
    }
}
