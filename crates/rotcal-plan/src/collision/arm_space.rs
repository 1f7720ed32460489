//! Joint space of an arm in a scene: a [`ConfigurationSpace`] whose validity is collision
//! freedom of the robot's collision model against the world (and itself).

use std::cell::RefCell;
use std::sync::Arc;

use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::math::Vector;
use rotcal_core::spec::Named;
use rotcal_core::{KinematicsData, KinematicsLanes, Robot};

use super::convert::to_pose;
use super::robot_model::{pair_collides, RobotCollisionModel};
use super::spheres::{Placed, PlacedLanes, SphereChecker, LANES};
use super::sweep::{certify, Group, Levers, SweepData};
use super::world::CollisionWorld;
use crate::error::{PlanError, Result};
use crate::space::{discrete_motion_valid, interpolate, Bounds, ConfigurationSpace};

/// How an [`ArmSpace`] checks straight joint-space motions between two states.
///
/// The certified check proves a motion collision-free: every body's displacement over the
/// motion is bounded by the joint steps times its lever arms (a Lipschitz bound on forward
/// kinematics, tightened at each checked state), and the motion is cut into pieces such that,
/// for every piece, the piece's midpoint with every body grown by its displacement over half
/// the piece is free (see `collision::sweep`). A motion that passes within 1 µm of an obstacle is
/// refused. It works on the sphere fast path and the parry path alike; padding is added on top.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotionCheck {
    /// The default: the search and post-processing sample motions (fast), and every segment of
    /// a returned path is certified; when one fails, the planner plans again with every motion
    /// certified, and reports "not solved" if that path cannot be certified either. Returned
    /// paths are proven collision-free; tree edges that are never executed are not.
    #[default]
    CertifiedPath,
    /// Every motion the planners and post-processing accept is certified (several times slower
    /// in clutter).
    Certified,
    /// States at most the space's resolution apart, and nothing else: the earlier check, kept
    /// for comparison. It can miss an obstacle thinner than a step between two samples.
    Discrete,
}

/// The names are serde's (`snake_case`).
impl Named for MotionCheck {
    const WHAT: &'static str = "motion_check";
    const NAMES: &'static [(&'static str, Self)] = &[
        ("certified_path", Self::CertifiedPath),
        ("certified", Self::Certified),
        ("discrete", Self::Discrete),
    ];
}

/// An `N`-joint arm, its collision model and a scene: the immutable, shareable (`Send + Sync`)
/// half of the arm's joint space, as a Pinocchio `Model`. Queries go through an [`ArmSpace`]
/// (model + per-thread scratch); any number of spaces, on any threads, can share one model
/// through an `Arc`.
///
/// Two validity paths that give the same verdicts:
/// - the sphere fast path, used automatically when every body of the model is a ball and every
///   obstacle a box, sphere, capsule or cylinder (MotionBenchMaker's case): exact closed-form
///   sphere tests on structure-of-arrays data with per-link bounding spheres in front (see
///   `collision::spheres`);
/// - the general parry path: every body's world box (loosened by its padding) is queried against
///   the scene's BVH; only overlapping obstacles reach parry's narrow phase. Self-collision pairs
///   are box-tested first as well.
pub struct ArmModel<const N: usize> {
    robot: Robot,
    model: RobotCollisionModel,
    world: CollisionWorld,
    bounds: Bounds<N>,
    resolution: f64,
    /// Distinct link frames carrying bodies, and each body's index into them: a frame's pose is
    /// converted once per query however many bodies it carries (40 spheres on 9 UR5 links).
    frames: Vec<usize>,
    slots: Vec<usize>,
    spheres: Option<SphereChecker>,
    /// Lever arms of the model's bodies (parry path), for certified motions; `None` when a
    /// prismatic joint of unbounded travel carries other joints.
    levers: Option<Levers>,
}

/// The per-thread scratch of an [`ArmSpace`]: FK buffers, body poses, sphere positions.
struct ArmData {
    kinematics: KinematicsData,
    frame_poses: Vec<parry3d_f64::math::Pose>,
    poses: Vec<parry3d_f64::math::Pose>,
    placed: Option<Placed>,
    /// The growth scratch of the motion being certified (parry path: one lever group per body).
    sweep: SweepData,
    /// FK buffers and sphere scratch of the lane checks (sphere path).
    lanes: Option<(KinematicsLanes, PlacedLanes)>,
}

/// The joint space of an [`ArmModel`] as a [`ConfigurationSpace`]: the shared model plus this
/// space's own scratch. A space is used by one thread at a time (it is `Send`, not `Sync`); make
/// one per thread with [`ArmSpace::from_model`], which is cheap.
pub struct ArmSpace<const N: usize> {
    model: Arc<ArmModel<N>>,
    data: RefCell<ArmData>,
    use_spheres: bool,
    motion_check: MotionCheck,
    /// Set by a planner re-planning after a path failed certification (see
    /// [`ConfigurationSpace::certify_every_motion`]).
    certify_all: std::cell::Cell<bool>,
}

impl<const N: usize> std::fmt::Debug for ArmModel<N> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ArmModel")
            .field("robot", &self.robot.name())
            .field("model", &self.model)
            .field("world", &self.world)
            .field("resolution", &self.resolution)
            .field("spheres", &self.spheres)
            .finish()
    }
}

impl<const N: usize> std::fmt::Debug for ArmSpace<N> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ArmSpace")
            .field("model", &self.model)
            .field("use_spheres", &self.use_spheres)
            .finish()
    }
}

impl<const N: usize> ArmModel<N> {
    /// The model; `N` must equal the robot's DOF, all joints need finite limits, and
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
        let mut frames: Vec<usize> = model.bodies.iter().map(|b| b.frame).collect();
        frames.sort_unstable();
        frames.dedup();
        let slots = model
            .bodies
            .iter()
            .map(|b| frames.binary_search(&b.frame).unwrap_or(0))
            .collect();
        let spheres = SphereChecker::new(&robot, &model, world.obstacles());
        let groups = model
            .bodies
            .iter()
            .map(|b| {
                let frame = &robot.frames()[b.frame];
                // The body in its joint's frame: a ball's centre (its radius is grown, not
                // moved), or the box around any other shape.
                let local = to_pose(&rotcal_core::math::to_isometry(&frame.placement)) * b.local;
                let (centre, spread) = match b.ball {
                    Some(_) => (local.translation, 0.0),
                    None => {
                        let aabb = b.shape.compute_aabb(&local);
                        (aabb.center(), aabb.half_extents().length())
                    }
                };
                let centre = nalgebra::Vector3::new(centre.x, centre.y, centre.z);
                let centre = match frame.parent_joint {
                    Some(_) => centre,
                    None => robot.base() * centre,
                };
                Group {
                    joint: frame.parent_joint,
                    centre,
                    spread,
                }
            })
            .collect();
        let levers = Levers::new(&robot, groups);
        Ok(Self {
            spheres,
            levers,
            robot,
            model,
            world,
            bounds,
            resolution,
            frames,
            slots,
        })
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The scene.
    pub fn world(&self) -> &CollisionWorld {
        &self.world
    }

    /// The configuration-space bounds (the joint limits).
    pub fn bounds(&self) -> &Bounds<N> {
        &self.bounds
    }

    /// Largest joint-space step (rad) between checked states of a motion.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// Whether the model and scene allow the sphere fast path (see the type docs).
    pub fn sphere_checker_available(&self) -> bool {
        self.spheres.is_some()
    }

    fn data(&self) -> ArmData {
        ArmData {
            kinematics: self.robot.kinematics_data(),
            frame_poses: vec![parry3d_f64::math::Pose::IDENTITY; self.frames.len()],
            poses: Vec::with_capacity(self.model.bodies.len()),
            placed: self.spheres.as_ref().map(SphereChecker::scratch),
            sweep: self
                .levers
                .as_ref()
                .map(Levers::sweep_data)
                .unwrap_or_default(),
            lanes: self
                .spheres
                .as_ref()
                .map(|s| (self.robot.kinematics_lanes(), s.lanes_scratch())),
        }
    }
}

impl<const N: usize> ArmSpace<N> {
    /// A space over a new model (see [`ArmModel::new`]).
    pub fn new(
        robot: Robot,
        model: RobotCollisionModel,
        world: CollisionWorld,
        resolution: f64,
    ) -> Result<Self> {
        Ok(Self::from_model(Arc::new(ArmModel::new(
            robot, model, world, resolution,
        )?)))
    }

    /// A space over a shared model, with its own scratch.
    pub fn from_model(model: Arc<ArmModel<N>>) -> Self {
        let data = RefCell::new(model.data());
        Self {
            use_spheres: model.spheres.is_some(),
            model,
            data,
            motion_check: MotionCheck::default(),
            certify_all: std::cell::Cell::new(false),
        }
    }

    /// The shared model.
    pub fn model(&self) -> &Arc<ArmModel<N>> {
        &self.model
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.model.robot
    }

    /// Whether validity checks take the sphere fast path (see [`ArmModel`]).
    pub fn sphere_checker_active(&self) -> bool {
        self.use_spheres
    }

    /// Switch the sphere fast path on or off (on only takes effect when the model and scene
    /// allow it); returns whether it is active. Off forces the parry path, e.g. to compare both.
    pub fn set_sphere_checker(&mut self, enabled: bool) -> bool {
        self.use_spheres = enabled && self.model.spheres.is_some();
        self.use_spheres
    }

    /// How straight motions are checked (see [`MotionCheck`]).
    pub fn motion_check(&self) -> MotionCheck {
        self.motion_check
    }

    /// Choose how straight motions are checked.
    pub fn set_motion_check(&mut self, check: MotionCheck) {
        self.motion_check = check;
    }

    /// The certified motion check (see [`MotionCheck::Certified`]); `None` when no lever bound
    /// exists (a prismatic joint of unbounded travel), where callers fall back to samples.
    fn certified_motion_valid(&self, a: &[f64; N], b: &[f64; N]) -> Option<bool> {
        let spheres = self.model.spheres.as_ref().filter(|_| self.use_spheres);
        let levers = match spheres {
            Some(spheres) => spheres.levers(),
            None => self.model.levers.as_ref(),
        };
        let levers = levers?;
        let delta: [f64; N] = std::array::from_fn(|i| b[i] - a[i]);
        let step = delta.map(f64::abs);
        let largest = (0..levers.len())
            .map(|g| levers.displacement(g, &step))
            .fold(0.0, f64::max);
        {
            let data = &mut *self.data.borrow_mut();
            match (spheres, data.placed.as_mut()) {
                (Some(spheres), Some(placed)) => {
                    spheres.start_sweep(placed, &delta);
                }
                _ => levers.start_sweep(&delta, &mut data.sweep),
            }
        }
        Some(certify(largest, |t, scale| {
            self.valid_grown(&interpolate(a, b, t), &delta, scale)
        }))
    }

    /// Validity at `q` with every body grown by `scale` times its displacement over the motion
    /// of signed joint steps `delta` that [`ArmSpace::certified_motion_valid`] prepared (plain
    /// validity for `scale = 0`).
    fn valid_grown(&self, q: &[f64; N], delta: &[f64; N], scale: f64) -> bool {
        match (&self.model.spheres, self.use_spheres) {
            (Some(spheres), true) => self.sphere_valid(spheres, q, Some((delta, scale))),
            _ => self.parry_valid(q, Some((delta, scale))),
        }
    }

    /// Validity on the sphere fast path, grown as in [`ArmSpace::parry_valid`].
    fn sphere_valid(
        &self,
        spheres: &SphereChecker,
        q: &[f64; N],
        grow: Option<(&[f64; N], f64)>,
    ) -> bool {
        let data = &mut *self.data.borrow_mut();
        if self
            .model
            .robot
            .forward_kinematics_joints(q, &mut data.kinematics)
            .is_err()
        {
            return false;
        }
        match (data.placed.as_mut(), grow) {
            (Some(placed), None) => spheres.is_free(&data.kinematics, placed),
            (Some(placed), Some((delta, scale))) => {
                spheres.is_free_grown(&data.kinematics, placed, delta, scale)
            }
            (None, _) => false,
        }
    }

    /// Validity of up to [`LANES`] states at once on the sphere fast path (a shorter group is
    /// padded with its last state).
    fn sphere_lanes_valid(&self, spheres: &SphereChecker, states: &[[f64; N]]) -> bool {
        let data = &mut *self.data.borrow_mut();
        let Some((kinematics, placed)) = data.lanes.as_mut() else {
            return false;
        };
        let qs: [&[f64]; LANES] = std::array::from_fn(|l| &states[l.min(states.len() - 1)][..]);
        if self
            .model
            .robot
            .forward_kinematics_joints_lanes(qs, kinematics)
            .is_err()
        {
            return false;
        }
        spheres.all_free_lanes(kinematics, placed)
    }

    /// Validity on the parry path, with every body grown by `scale` times its displacement
    /// over the prepared motion of signed joint steps `delta` when `grow` is given.
    fn parry_valid(&self, q: &[f64; N], grow: Option<(&[f64; N], f64)>) -> bool {
        let mut data = self.data.borrow_mut();
        if !self.place(q, &mut data) {
            return false;
        }
        let m = &*self.model;
        if let (Some((delta, scale)), Some(levers)) = (grow, &m.levers) {
            if scale > 0.0 {
                let data = &mut *data;
                levers.place_sweep(&data.kinematics, delta, &mut data.sweep);
            }
        }
        let growth = |bi: usize| match (grow, &m.levers) {
            (Some((_, scale)), Some(levers)) if scale > 0.0 => {
                levers.growth(bi, &data.kinematics, &data.sweep, scale)
            }
            _ => 0.0,
        };
        let poses = &data.poses;
        let mut boxes = Vec::with_capacity(poses.len());
        // Each body's growth once, for its scene test and its self-collision pairs (empty: none).
        let growths: Vec<f64> = match grow {
            Some(_) => (0..poses.len()).map(growth).collect(),
            None => Vec::new(),
        };
        let growth_of = |bi: usize| growths.get(bi).copied().unwrap_or(0.0);
        for (bi, (b, p)) in m.model.bodies.iter().zip(poses.iter()).enumerate() {
            let grown = b.padding + growth_of(bi);
            let aabb = match b.ball {
                Some(r) => {
                    let r = r + grown;
                    let aabb = Aabb::new(
                        p.translation - Vector::splat(r),
                        p.translation + Vector::splat(r),
                    );
                    if m.world.collides_ball(p.translation, r, &aabb) {
                        return false;
                    }
                    aabb
                }
                None => {
                    let aabb = b.shape.compute_aabb(p).loosened(grown);
                    if m.world.collides(&*b.shape.0, p, &aabb, grown) {
                        return false;
                    }
                    aabb
                }
            };
            boxes.push(aabb);
        }
        for &(i, j) in &m.model.self_pairs {
            if !boxes[i].intersects(&boxes[j]) {
                continue;
            }
            let extra = growth_of(i) + growth_of(j);
            if pair_collides(
                &m.model.bodies[i],
                &poses[i],
                &m.model.bodies[j],
                &poses[j],
                extra,
            ) {
                return false;
            }
        }
        true
    }

    /// FK of every body into the pose buffer.
    fn place(&self, q: &[f64; N], data: &mut ArmData) -> bool {
        let m = &*self.model;
        if m.robot.forward_kinematics(q, &mut data.kinematics).is_err() {
            return false;
        }
        for (slot, &f) in data.frame_poses.iter_mut().zip(&m.frames) {
            *slot = to_pose(&data.kinematics.frame_pose(f));
        }
        data.poses.clear();
        for (b, &slot) in m.model.bodies.iter().zip(&m.slots) {
            data.poses.push(data.frame_poses[slot] * b.local);
        }
        true
    }

    /// Minimum distance between the robot and the scene at `q` (0 when in contact; `+inf` for an
    /// empty scene; `NaN` for a configuration FK rejects). Self-distance is not included.
    pub fn distance(&self, q: &[f64; N]) -> f64 {
        let mut data = self.data.borrow_mut();
        if !self.place(q, &mut data) {
            return f64::NAN;
        }
        let m = &*self.model;
        m.model
            .bodies
            .iter()
            .zip(data.poses.iter())
            .map(|(b, p)| (m.world.distance(&*b.shape.0, p) - b.padding).max(0.0))
            .fold(f64::INFINITY, f64::min)
    }

    /// Validity of many configurations.
    pub fn batch_valid(&self, qs: &[[f64; N]]) -> Vec<bool> {
        qs.iter().map(|q| self.is_valid(q)).collect()
    }
}

impl<const N: usize> ConfigurationSpace<N> for ArmSpace<N> {
    fn bounds(&self) -> &Bounds<N> {
        &self.model.bounds
    }

    fn is_valid(&self, q: &[f64; N]) -> bool {
        match (&self.model.spheres, self.use_spheres) {
            (Some(spheres), true) => self.sphere_valid(spheres, q, None),
            _ => self.parry_valid(q, None),
        }
    }

    fn states_valid(&self, states: &[[f64; N]]) -> bool {
        match (&self.model.spheres, self.use_spheres, states.len()) {
            (_, _, 0) => true,
            (Some(spheres), true, 2..) => states
                .chunks(LANES)
                .all(|group| self.sphere_lanes_valid(spheres, group)),
            _ => states.iter().all(|s| self.is_valid(s)),
        }
    }

    fn resolution(&self) -> f64 {
        self.model.resolution
    }

    fn motion_valid(&self, a: &[f64; N], b: &[f64; N]) -> bool {
        match (self.motion_check, self.certify_all.get()) {
            // Samples first: most motions the search tries collide, and samples refuse those
            // quickly; the certificate is then only computed for free-looking motions.
            (MotionCheck::Certified, _) | (MotionCheck::CertifiedPath, true) => {
                // Without a lever bound the samples are the whole check (not taken twice).
                discrete_motion_valid(self, a, b)
                    && self.certified_motion_valid(a, b) != Some(false)
            }
            _ => discrete_motion_valid(self, a, b),
        }
    }

    fn certify_motion(&self, a: &[f64; N], b: &[f64; N]) -> Option<bool> {
        match (self.motion_check, self.certify_all.get()) {
            (MotionCheck::CertifiedPath, false) => Some(
                self.certified_motion_valid(a, b)
                    .unwrap_or_else(|| discrete_motion_valid(self, a, b)),
            ),
            _ => None,
        }
    }

    fn certify_every_motion(&self, on: bool) -> bool {
        if self.motion_check != MotionCheck::CertifiedPath {
            return false;
        }
        self.certify_all.set(on);
        true
    }
}
