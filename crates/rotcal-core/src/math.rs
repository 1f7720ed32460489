//! Small geometry helpers shared by every crate: elementary rotations, URDF roll-pitch-yaw,
//! conversions between the rotation-matrix isometries used in hot loops and the quaternion
//! isometries of the public API, and pose-error measures.

use nalgebra::{
    DMatrix, Isometry3, IsometryMatrix3, Matrix3, Rotation3, Translation3, Unit, UnitQuaternion,
    Vector3,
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

/// Translation distance (m) and rotation angle (rad) between two poses.
pub fn pose_distance(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    let dp = (a.translation.vector - b.translation.vector).norm();
    let dr = a.rotation.angle_to(&b.rotation);
    (dp, dr)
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

/// Cholesky factorisation `A = L Lᵀ` of a symmetric square matrix, in place and without
/// allocating: the lower triangle (diagonal included) receives `L`, the strict upper triangle
/// is left as it was. Fails with the index of the first pivot that is not above `rel_tol`
/// times the largest diagonal entry of `A` (not positive definite, or numerically singular).
pub fn cholesky_in_place(a: &mut DMatrix<f64>, rel_tol: f64) -> std::result::Result<(), usize> {
    let n = a.nrows();
    let scale = (0..n).map(|i| a[(i, i)].abs()).fold(0.0, f64::max);
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d.is_nan() || d <= rel_tol * scale {
            return Err(j);
        }
        let l = d.sqrt();
        a[(j, j)] = l;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / l;
        }
    }
    Ok(())
}

/// Solves `L Lᵀ x = b` in place (`b` becomes `x`) for the factor `L` from
/// [`cholesky_in_place`] (only its lower triangle is read).
pub fn cholesky_solve_in_place(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = b.len();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[(k, i)] * b[k];
        }
        b[i] = s / l[(i, i)];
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
    fn cholesky_solves_and_detects_indefinite() {
        let a = DMatrix::from_row_slice(3, 3, &[4.0, 2.0, -1.0, 2.0, 5.0, 1.0, -1.0, 1.0, 3.0]);
        let mut l = a.clone();
        cholesky_in_place(&mut l, 1e-12).unwrap();
        let mut x = [1.0, -2.0, 0.5];
        cholesky_solve_in_place(&l, &mut x);
        let r = &a * nalgebra::DVector::from_column_slice(&x);
        assert!((r - nalgebra::DVector::from_column_slice(&[1.0, -2.0, 0.5])).norm() < 1e-14);
        let mut b = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert_eq!(cholesky_in_place(&mut b, 1e-12), Err(1));
    }

    #[test]
    fn rejects_non_rotation() {
        let m = Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0);
        assert!(rotation_from_matrix(&m, 1e-9).is_err());
        assert!(rotation_from_matrix(&Matrix3::identity(), 1e-9).is_ok());
    }
}
