//! What the dynamics algorithms read from the model, derived once when a [`Robot`] is
//! assembled: the body inertias in spatial form, the inertia scale of the singularity tests
//! and the model's fingerprint, against which every [`super::DynamicsData`] is checked.

use std::hash::{Hash, Hasher};

use nalgebra::IsometryMatrix3;

use super::spatial::RigidInertia;
use crate::model::{Joint, JointCoupling, JointKind};

/// The dynamics part of a compiled model (immutable, part of the [`Robot`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct DynamicsModel {
    /// Per joint: the inertia of everything it moves, in its joint frame.
    pub bodies: Vec<RigidInertia>,
    /// Largest body mass + rotational inertia trace: scale for singularity tests.
    pub inertia_scale: f64,
    /// A hash of everything the dynamics depend on (tree, placements, inertias, friction,
    /// base and TCP): data made for a model is only accepted by a model with the same one.
    pub fingerprint: u64,
}

impl DynamicsModel {
    /// The dynamics part of a model with these joints, root-link-to-world pose `base` and
    /// TCP placement (in the last chain joint's frame) `tcp` and mimic coupling `coupling`.
    pub fn new(
        joints: &[Joint],
        base: &IsometryMatrix3<f64>,
        tcp: &IsometryMatrix3<f64>,
        coupling: Option<&JointCoupling>,
    ) -> Self {
        let bodies = joints
            .iter()
            .map(|j| RigidInertia::from_inertia(&j.inertia))
            .collect();
        let inertia_scale = joints
            .iter()
            .map(|j| j.inertia.mass + j.inertia.inertia_com.trace())
            .fold(0.0, f64::max);
        let mut h = std::collections::hash_map::DefaultHasher::new();
        let mut bits = |values: &[f64]| values.iter().for_each(|v| v.to_bits().hash(&mut h));
        bits(base.to_homogeneous().as_slice());
        bits(tcp.to_homogeneous().as_slice());
        for j in joints {
            bits(j.placement.to_homogeneous().as_slice());
            bits(&[j.inertia.mass, j.damping, j.friction]);
            bits(j.inertia.com.as_slice());
            bits(j.inertia.inertia_com.as_slice());
            bits(&[
                j.parent.map_or(-1.0, |p| p as f64),
                match j.kind {
                    JointKind::Revolute => 0.0,
                    JointKind::Prismatic => 1.0,
                },
            ]);
        }
        bits(&[joints.len() as f64]);
        if let Some(c) = coupling {
            for j in 0..joints.len() {
                bits(&[c.coordinate(j) as f64, c.multiplier(j), c.offset(j)]);
            }
        }
        Self {
            bodies,
            inertia_scale,
            fingerprint: h.finish(),
        }
    }
}
