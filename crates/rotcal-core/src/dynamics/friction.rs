//! Joint friction: viscous plus Coulomb, from the joint's `damping` and `friction` fields.

use crate::model::Joint;

/// The friction torque a joint needs to overcome at velocity `v`:
/// `damping · v + friction · sign(v)`, with `sign(0) = 0` (no break-away model).
#[inline(always)]
pub(crate) fn friction_torque(joint: &Joint, v: f64) -> f64 {
    let sign = if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    };
    joint.damping * v + joint.friction * sign
}

/// Adds the friction torque of every joint at velocities `v` to `tau`.
#[inline(always)]
pub(crate) fn add_friction(joints: &[Joint], v: &[f64], tau: &mut [f64]) {
    for ((t, j), &vi) in tau.iter_mut().zip(joints).zip(v) {
        *t += friction_torque(j, vi);
    }
}
