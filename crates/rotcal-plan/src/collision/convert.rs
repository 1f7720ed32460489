//! The one place where nalgebra types become parry's glam types.

use nalgebra::{Isometry3, Point3};
use parry3d_f64::math::{Pose, Rotation, Vector};

/// An nalgebra isometry as a parry pose.
#[inline]
pub fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let q = iso.rotation.quaternion();
    let t = iso.translation.vector;
    Pose::from_parts(
        Vector::new(t.x, t.y, t.z),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// An nalgebra point as a parry vector.
#[inline]
pub fn point_to_vector(p: &Point3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}
