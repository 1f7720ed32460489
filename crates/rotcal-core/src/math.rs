//! Small geometry helpers shared by every crate: elementary rotations, URDF roll-pitch-yaw,
//! conversions between the rotation-matrix isometries used in hot loops and the quaternion
//! isometries of the public API, and pose-error measures.

use nalgebra::{
    Isometry3, IsometryMatrix3, Matrix3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3,
};

use crate::error::{CoreError, Result};

/// Rotation by `angle` about the x axis.
pub fn rot_x(angle: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::x_axis(), angle)
}

/// Rotation by `angle` about the z axis.
pub fn rot_z(angle: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::z_axis(), angle)
}

/// A pure translation as a rotation-matrix isometry.
pub fn translation(x: f64, y: f64, z: f64) -> IsometryMatrix3<f64> {
    IsometryMatrix3::from_parts(Translation3::new(x, y, z), Rotation3::identity())
}

/// A pure rotation as a rotation-matrix isometry.
pub fn rotation(r: Rotation3<f64>) -> IsometryMatrix3<f64> {
    IsometryMatrix3::from_parts(Translation3::identity(), r)
}

/// URDF `rpy` (fixed axes x, then y, then z): `R = Rz(yaw) * Ry(pitch) * Rx(roll)`.
pub fn rpy(roll: f64, pitch: f64, yaw: f64) -> Rotation3<f64> {
    Rotation3::from_euler_angles(roll, pitch, yaw)
}

/// A rotation that maps the z axis onto `axis` (which must be a unit vector). Chooses the
/// smallest rotation, and a half turn about x when `axis` is -z.
pub fn align_z_to(axis: &Unit<Vector3<f64>>) -> Rotation3<f64> {
    let z = Vector3::z();
    if axis.dot(&z) < -1.0 + 1e-12 {
        rot_x(std::f64::consts::PI)
    } else {
        Rotation3::rotation_between(&z, axis).unwrap_or_else(Rotation3::identity)
    }
}

/// Converts a rotation-matrix isometry to the quaternion isometry of the public API.
pub fn to_isometry(m: &IsometryMatrix3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(
        m.translation,
        UnitQuaternion::from_rotation_matrix(&m.rotation),
    )
}

/// Converts a quaternion isometry to a rotation-matrix isometry.
pub fn to_matrix_isometry(p: &Isometry3<f64>) -> IsometryMatrix3<f64> {
    IsometryMatrix3::from_parts(p.translation, p.rotation.to_rotation_matrix())
}

/// Builds a rotation from a 3x3 matrix that is orthonormal to within `tol`, re-orthonormalised.
pub fn rotation_from_matrix(m: &Matrix3<f64>, tol: f64) -> Result<Rotation3<f64>> {
    if m.iter().any(|v| !v.is_finite()) {
        return Err(CoreError::InvalidArgument(
            "rotation matrix has non-finite entries".into(),
        ));
    }
    let err = (m.transpose() * m - Matrix3::identity()).abs().max();
    if err > tol || m.determinant() < 0.0 {
        return Err(CoreError::InvalidArgument(format!(
            "matrix is not a rotation (orthonormality error {err:.3e}, determinant {:.6})",
            m.determinant()
        )));
    }
    Ok(Rotation3::from_matrix(m))
}

/// Checks that a pose has finite translation and rotation.
pub fn check_pose(what: &'static str, pose: &Isometry3<f64>) -> Result<()> {
    let t = pose.translation.vector;
    let q = pose.rotation.coords;
    if t.iter().chain(q.iter()).any(|v| !v.is_finite()) {
        return Err(CoreError::InvalidArgument(format!(
            "{what} has non-finite entries"
        )));
    }
    Ok(())
}

/// Translation distance (m) and rotation angle (rad) between two poses, accurate down to
/// rounding (unlike `acos`-based angles, which lose precision below about 1e-8 rad).
pub fn pose_distance(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    let dp = (a.translation.vector - b.translation.vector).norm();
    let rel = a.rotation.inverse() * b.rotation;
    let q = rel.quaternion();
    let dr = 2.0 * q.imag().norm().atan2(q.w.abs());
    (dp, dr)
}

/// The rotation vector ω (axis · angle, angle in [0, π]) with `exp([ω]×) = r`, accurate for
/// small and near-π angles alike.
pub fn rotation_log(r: &Rotation3<f64>) -> Vector3<f64> {
    let m = r.matrix();
    let v = 0.5
        * Vector3::new(
            m[(2, 1)] - m[(1, 2)],
            m[(0, 2)] - m[(2, 0)],
            m[(1, 0)] - m[(0, 1)],
        );
    let s = v.norm();
    let c = 0.5 * (m.trace() - 1.0);
    let angle = s.atan2(c);
    if angle < 1e-4 {
        // θ / sin θ = 1 + θ²/6 + O(θ⁴)
        return v * (1.0 + angle * angle / 6.0);
    }
    if angle < std::f64::consts::PI - 1e-4 {
        return v * (angle / s);
    }
    // Near π, sin θ carries no precision: use the symmetric part instead,
    // (R + Rᵀ)/2 - cos θ · I = (1 - cos θ) a aᵀ, and read the axis off its largest column.
    let b = (m + m.transpose()) * 0.5 - Matrix3::identity() * c;
    let k = (0..3)
        .max_by(|&i, &j| b[(i, i)].total_cmp(&b[(j, j)]))
        .unwrap_or(0);
    let mut axis: Vector3<f64> = b.column(k).into_owned();
    axis /= axis.norm().max(f64::MIN_POSITIVE);
    if axis.dot(&v) < 0.0 {
        axis = -axis;
    }
    axis * angle
}

/// The skew-symmetric cross-product matrix of `v`.
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Wraps an angle into `[-pi, pi)`.
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let r = (a + std::f64::consts::PI).rem_euclid(two_pi) - std::f64::consts::PI;
    if r >= std::f64::consts::PI {
        r - two_pi
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn align_z_maps_z_onto_axis() {
        for axis in [
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(0.0, 0.0, -1.0),
            Vector3::new(-1.0, 0.0, 0.0),
            Vector3::new(0.3, -0.2, 0.9),
        ] {
            let a = Unit::new_normalize(axis);
            let r = align_z_to(&a);
            assert!((r * Vector3::z() - a.into_inner()).norm() < 1e-15);
        }
    }

    #[test]
    fn wrap_angle_range() {
        for a in [-10.0, -3.2, -1.0, 0.0, 3.2, 7.0, std::f64::consts::PI] {
            let w = wrap_angle(a);
            assert!((-std::f64::consts::PI..std::f64::consts::PI).contains(&w));
            assert!(
                ((a - w) / std::f64::consts::TAU).fract().abs() < 1e-12
                    || ((a - w) / std::f64::consts::TAU).fract().abs() > 1.0 - 1e-12
            );
        }
    }

    #[test]
    fn rotation_log_inverts_exp() {
        for angle in [
            0.0,
            1e-12,
            1e-9,
            1e-6,
            0.3,
            2.0,
            3.1,
            std::f64::consts::PI - 1e-7,
        ] {
            let axis = Vector3::new(0.3, -0.4, 0.5).normalize();
            let r = Rotation3::from_scaled_axis(axis * angle);
            let w = rotation_log(&r);
            assert!(
                (w - axis * angle).norm() <= 1e-12 * angle.max(1.0),
                "angle {angle}: {w:?}"
            );
        }
    }

    #[test]
    fn pose_distance_resolves_tiny_rotations() {
        let a = Isometry3::identity();
        let b = Isometry3::rotation(Vector3::new(0.0, 0.0, 3e-12));
        let (_, dr) = pose_distance(&a, &b);
        assert!((dr - 3e-12).abs() < 1e-15, "{dr}");
    }

    #[test]
    fn rejects_non_rotation() {
        let m = Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0);
        assert!(rotation_from_matrix(&m, 1e-9).is_err());
        assert!(rotation_from_matrix(&Matrix3::identity(), 1e-9).is_ok());
    }
}
