//! Joint space of an arm in a scene: a [`ConfigurationSpace`] whose validity is collision
//! freedom of the robot's collision model against the world (and itself).

use std::cell::RefCell;

use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::math::Vector;
use rotcal_core::{KinematicsData, Robot};

use super::convert::to_pose;
use super::robot_model::{pair_collides, RobotCollisionModel};
use super::spheres::SphereChecker;
use super::world::CollisionWorld;
use crate::error::{PlanError, Result};
use crate::space::{Bounds, ConfigurationSpace};

/// An `N`-joint arm, its collision model and a scene.
///
/// Two validity paths that give the same verdicts:
/// - the sphere fast path, used automatically when every body of the model is a ball and every
///   obstacle a box, sphere, capsule or cylinder (MotionBenchMaker's case): exact closed-form
///   sphere tests on structure-of-arrays data with per-link bounding spheres in front (see
///   `collision::spheres`);
/// - the general parry path: every body's world box (loosened by its padding) is queried against
///   the scene's BVH; only overlapping obstacles reach parry's narrow phase. Self-collision pairs
///   are box-tested first as well.
///
/// The space is single-threaded (it keeps one FK buffer); build one per thread.
pub struct ArmSpace<const N: usize> {
    robot: Robot,
    model: RobotCollisionModel,
    world: CollisionWorld,
    bounds: Bounds<N>,
    resolution: f64,
    data: RefCell<KinematicsData>,
    /// Distinct link frames carrying bodies, and each body's index into them: a frame's pose is
    /// converted once per query however many bodies it carries (40 spheres on 9 UR5 links).
    frames: Vec<usize>,
    slots: Vec<usize>,
    frame_poses: RefCell<Vec<parry3d_f64::math::Pose>>,
    poses: RefCell<Vec<parry3d_f64::math::Pose>>,
    spheres: Option<SphereChecker>,
    use_spheres: bool,
}

impl<const N: usize> std::fmt::Debug for ArmSpace<N> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ArmSpace")
            .field("robot", &self.robot.name())
            .field("model", &self.model)
            .field("world", &self.world)
            .field("resolution", &self.resolution)
            .field("spheres", &self.spheres)
            .field("use_spheres", &self.use_spheres)
            .finish()
    }
}

impl<const N: usize> ArmSpace<N> {
    /// The space; `N` must equal the robot's DOF, all joints need finite limits, and
    /// `resolution` (rad, the largest joint-space step between checked states of a motion)
    /// must be positive.
    pub fn new(
        robot: Robot,
        model: RobotCollisionModel,
        world: CollisionWorld,
        resolution: f64,
    ) -> Result<Self> {
        if robot.dof() != N {
            return Err(PlanError::WrongLength {
                what: "arm space joints",
                expected: N,
                got: robot.dof(),
            });
        }
        if !(resolution > 0.0 && resolution.is_finite()) {
            return Err(PlanError::InvalidSetting {
                name: "resolution",
                message: format!("must be > 0, got {resolution}"),
            });
        }
        let (lo, hi) = robot.position_limits();
        let bounds = Bounds::new(
            std::array::from_fn(|i| lo[i]),
            std::array::from_fn(|i| hi[i]),
        )?;
        let data = RefCell::new(robot.kinematics_data());
        let poses = RefCell::new(Vec::with_capacity(model.bodies.len()));
        let mut frames: Vec<usize> = model.bodies.iter().map(|b| b.frame).collect();
        frames.sort_unstable();
        frames.dedup();
        let slots = model
            .bodies
            .iter()
            .map(|b| frames.binary_search(&b.frame).unwrap_or(0))
            .collect();
        let frame_poses = RefCell::new(vec![parry3d_f64::math::Pose::IDENTITY; frames.len()]);
        let spheres = SphereChecker::new(&robot, &model, world.obstacles());
        Ok(Self {
            use_spheres: spheres.is_some(),
            spheres,
            robot,
            model,
            world,
            bounds,
            resolution,
            data,
            frames,
            slots,
            frame_poses,
            poses,
        })
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Whether validity checks take the sphere fast path (see the type docs).
    pub fn sphere_checker_active(&self) -> bool {
        self.use_spheres
    }

    /// Switch the sphere fast path on or off (on only takes effect when the model and scene
    /// allow it); returns whether it is active. Off forces the parry path, e.g. to compare both.
    pub fn set_sphere_checker(&mut self, enabled: bool) -> bool {
        self.use_spheres = enabled && self.spheres.is_some();
        self.use_spheres
    }

    /// Validity on the parry path.
    fn parry_valid(&self, q: &[f64; N]) -> bool {
        if !self.place(q) {
            return false;
        }
        let poses = self.poses.borrow();
        let mut boxes = Vec::with_capacity(poses.len());
        for (b, p) in self.model.bodies.iter().zip(poses.iter()) {
            let aabb = match b.ball {
                Some(r) => {
                    let r = r + b.padding;
                    let aabb = Aabb::new(
                        p.translation - Vector::splat(r),
                        p.translation + Vector::splat(r),
                    );
                    if self.world.collides_ball(p.translation, r, &aabb) {
                        return false;
                    }
                    aabb
                }
                None => {
                    let aabb = b.shape.compute_aabb(p).loosened(b.padding);
                    if self.world.collides(&*b.shape.0, p, &aabb, b.padding) {
                        return false;
                    }
                    aabb
                }
            };
            boxes.push(aabb);
        }
        for &(i, j) in &self.model.self_pairs {
            if !boxes[i].intersects(&boxes[j]) {
                continue;
            }
            if pair_collides(
                &self.model.bodies[i],
                &poses[i],
                &self.model.bodies[j],
                &poses[j],
            ) {
                return false;
            }
        }
        true
    }

    /// FK of every body into the pose buffer.
    fn place(&self, q: &[f64; N]) -> bool {
        let mut data = self.data.borrow_mut();
        if self.robot.forward_kinematics(q, &mut data).is_err() {
            return false;
        }
        let mut frame_poses = self.frame_poses.borrow_mut();
        for (slot, &f) in frame_poses.iter_mut().zip(&self.frames) {
            *slot = to_pose(&data.frame_pose(f));
        }
        let mut poses = self.poses.borrow_mut();
        poses.clear();
        for (b, &slot) in self.model.bodies.iter().zip(&self.slots) {
            poses.push(frame_poses[slot] * b.local);
        }
        true
    }

    /// Minimum distance between the robot and the scene at `q` (0 when in contact; `+inf` for an
    /// empty scene; `NaN` for a configuration FK rejects). Self-distance is not included.
    pub fn distance(&self, q: &[f64; N]) -> f64 {
        if !self.place(q) {
            return f64::NAN;
        }
        let poses = self.poses.borrow();
        self.model
            .bodies
            .iter()
            .zip(poses.iter())
            .map(|(b, p)| (self.world.distance(&*b.shape.0, p) - b.padding).max(0.0))
            .fold(f64::INFINITY, f64::min)
    }

    /// Validity of many configurations.
    pub fn batch_valid(&self, qs: &[[f64; N]]) -> Vec<bool> {
        qs.iter().map(|q| self.is_valid(q)).collect()
    }
}

impl<const N: usize> ConfigurationSpace<N> for ArmSpace<N> {
    fn bounds(&self) -> &Bounds<N> {
        &self.bounds
    }

    fn is_valid(&self, q: &[f64; N]) -> bool {
        match (&self.spheres, self.use_spheres) {
            (Some(spheres), true) => {
                let mut data = self.data.borrow_mut();
                if self.robot.forward_kinematics_joints(q, &mut data).is_err() {
                    return false;
                }
                spheres.is_free(&data)
            }
            _ => self.parry_valid(q),
        }
    }

    fn resolution(&self) -> f64 {
        self.resolution
    }
}
