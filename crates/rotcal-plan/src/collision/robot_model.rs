//! The arm's collision model: shapes attached to link frames, per-link padding, allowed pairs.

use std::collections::HashMap;

use nalgebra::{Isometry3, Point3};
use parry3d_f64::math::Pose;
use parry3d_f64::query;
use parry3d_f64::shape::SharedShape;
use rotcal_core::model::Shape;
use rotcal_core::Robot;

use super::convert::to_pose;
use super::world::{build_shape, hull, local_frame, mesh_vertices};
use crate::error::{PlanError, Result};

/// How to build a [`RobotCollisionModel`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelOptions {
    /// Padding added to every link (m).
    pub padding: f64,
    /// Per-link padding by link (frame) name, replacing `padding` for that link.
    pub link_padding: HashMap<String, f64>,
    /// Check link-versus-link collisions (pairs of non-adjacent links).
    pub self_collision: bool,
    /// Further link pairs (by name) never checked against each other.
    pub allowed_pairs: Vec<(String, String)>,
    /// Also allow every body pair that already collides at the neutral configuration (MoveIt
    /// setup assistant's "default collision" rule, for coarse envelopes that overlap by design).
    pub ignore_pairs_colliding_at_neutral: bool,
}

/// One collision shape rigidly attached to a link frame.
#[derive(Clone)]
pub(crate) struct Body {
    pub frame: usize,
    pub shape: SharedShape,
    /// Shape pose in the link frame.
    pub local: Pose,
    pub padding: f64,
    /// `Some(radius)` for a ball: its centre is the body pose's translation, which the fast
    /// sphere paths use instead of parry's general dispatch.
    pub ball: Option<f64>,
}

/// Collision bodies of a robot plus the link pairs checked for self-collision.
#[derive(Clone)]
pub struct RobotCollisionModel {
    pub(crate) bodies: Vec<Body>,
    /// Body index pairs checked for self-collision.
    pub(crate) self_pairs: Vec<(usize, usize)>,
}

impl std::fmt::Debug for RobotCollisionModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RobotCollisionModel")
            .field("bodies", &self.bodies.len())
            .field("self_pairs", &self.self_pairs.len())
            .finish()
    }
}

/// Whether two placed bodies come within the sum of their paddings plus `extra` (unsupported
/// pairs count).
pub(crate) fn pair_collides(a: &Body, pa: &Pose, b: &Body, pb: &Pose, extra: f64) -> bool {
    let pad = a.padding + b.padding + extra;
    if let (Some(ra), Some(rb)) = (a.ball, b.ball) {
        let r = ra + rb + pad;
        return pa.translation.distance_squared(pb.translation) <= r * r;
    }
    if pad > 0.0 {
        query::distance(pa, &*a.shape.0, pb, &*b.shape.0).map_or(true, |d| d.distance <= pad)
    } else {
        query::intersection_test(pa, &*a.shape.0, pb, &*b.shape.0).map_or(true, |r| r.intersecting)
    }
}

/// The rigid group a frame moves with: its parent joint (`None`: the root).
fn group(robot: &Robot, frame: usize) -> Option<usize> {
    robot.frames()[frame].parent_joint
}

fn adjacent(robot: &Robot, a: usize, b: usize) -> bool {
    let (ga, gb) = (group(robot, a), group(robot, b));
    ga == gb
        || gb.is_some_and(|j| robot.joints()[j].parent == ga)
        || ga.is_some_and(|j| robot.joints()[j].parent == gb)
}

impl RobotCollisionModel {
    /// From the links' collision geometry: primitives as they are, meshes as convex hulls of
    /// their STL vertices (other mesh formats are an error naming the file).
    pub fn from_robot(robot: &Robot, options: &ModelOptions) -> Result<Self> {
        let mut bodies = Vec::new();
        for (f, frame) in robot.frames().iter().enumerate() {
            for g in &frame.geometry.collision {
                let built = match &g.shape {
                    Shape::Mesh { path, scale, .. } => hull(&mesh_vertices(path, scale)?.0)?,
                    other => build_shape(other)?,
                };
                let local = g.origin * local_frame(&g.shape);
                bodies.push((f, built, local));
            }
        }
        Self::assemble(robot, bodies, options)
    }

    /// One capsule per chain joint, from that joint's origin to the next one's (the last to the
    /// TCP), of the given radius, attached to the link the joint moves. Zero-length segments
    /// become balls.
    pub fn capsules(robot: &Robot, radius: f64, options: &ModelOptions) -> Result<Self> {
        if !(radius > 0.0 && radius.is_finite()) {
            return Err(PlanError::InvalidGeometry(format!(
                "capsule radius {radius} must be > 0"
            )));
        }
        let q0 = robot.neutral();
        let mut data = robot.kinematics_data();
        robot.forward_kinematics(&q0, &mut data)?;
        let chain = robot.chain();
        let tcp = robot.fk(&q0)?;
        let mut bodies = Vec::new();
        for (k, &j) in chain.iter().enumerate() {
            let frame = robot.joints()[j].link;
            let link_pose = data.frame_pose(frame);
            let a = data.joint_pose(j).translation.vector;
            let b = match chain.get(k + 1) {
                Some(&next) => data.joint_pose(next).translation.vector,
                None => tcp.translation.vector,
            };
            let inv = link_pose.inverse();
            let (pa, pb) = (inv * Point3::from(a), inv * Point3::from(b));
            let shape = if (pb - pa).norm() < 1e-9 {
                SharedShape::ball(radius)
            } else {
                SharedShape::capsule(
                    super::convert::point_to_vector(&pa),
                    super::convert::point_to_vector(&pb),
                    radius,
                )
            };
            bodies.push((frame, shape, Isometry3::identity()));
        }
        Self::assemble(robot, bodies, options)
    }

    fn assemble(
        robot: &Robot,
        raw: Vec<(usize, SharedShape, Isometry3<f64>)>,
        options: &ModelOptions,
    ) -> Result<Self> {
        let names: HashMap<&str, usize> = robot
            .frames()
            .iter()
            .enumerate()
            .map(|(i, f)| (f.name.as_str(), i))
            .collect();
        for name in options.link_padding.keys() {
            if !names.contains_key(name.as_str()) {
                return Err(PlanError::InvalidSetting {
                    name: "link_padding",
                    message: format!("unknown link '{name}'"),
                });
            }
        }
        let mut allowed = Vec::new();
        for (a, b) in &options.allowed_pairs {
            let ia = *names
                .get(a.as_str())
                .ok_or_else(|| PlanError::InvalidSetting {
                    name: "allowed_pairs",
                    message: format!("unknown link '{a}'"),
                })?;
            let ib = *names
                .get(b.as_str())
                .ok_or_else(|| PlanError::InvalidSetting {
                    name: "allowed_pairs",
                    message: format!("unknown link '{b}'"),
                })?;
            allowed.push((ia.min(ib), ia.max(ib)));
        }
        let bodies: Vec<Body> = raw
            .into_iter()
            .map(|(frame, shape, local)| {
                let padding = options
                    .link_padding
                    .get(&robot.frames()[frame].name)
                    .copied()
                    .unwrap_or(options.padding);
                let ball = shape.as_ball().map(|b| b.radius);
                Body {
                    frame,
                    shape,
                    local: to_pose(&local),
                    padding,
                    ball,
                }
            })
            .collect();
        if bodies
            .iter()
            .any(|b| !(b.padding >= 0.0 && b.padding.is_finite()))
        {
            return Err(PlanError::InvalidSetting {
                name: "padding",
                message: "must be finite and >= 0".into(),
            });
        }
        let mut self_pairs = Vec::new();
        if options.self_collision {
            for i in 0..bodies.len() {
                for j in i + 1..bodies.len() {
                    let (fa, fb) = (bodies[i].frame, bodies[j].frame);
                    if adjacent(robot, fa, fb) || allowed.contains(&(fa.min(fb), fa.max(fb))) {
                        continue;
                    }
                    self_pairs.push((i, j));
                }
            }
        }
        if options.ignore_pairs_colliding_at_neutral && !self_pairs.is_empty() {
            let mut data = robot.kinematics_data();
            robot.forward_kinematics(&robot.neutral(), &mut data)?;
            let poses: Vec<Pose> = bodies
                .iter()
                .map(|b| to_pose(&data.frame_pose(b.frame)) * b.local)
                .collect();
            self_pairs.retain(|&(i, j)| {
                !pair_collides(&bodies[i], &poses[i], &bodies[j], &poses[j], 0.0)
            });
        }
        Ok(Self { bodies, self_pairs })
    }

    /// Number of collision bodies.
    pub fn len(&self) -> usize {
        self.bodies.len()
    }

    /// Whether the model has no bodies.
    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }

    /// Number of body pairs checked for self-collision.
    pub fn self_pair_count(&self) -> usize {
        self.self_pairs.len()
    }
}
