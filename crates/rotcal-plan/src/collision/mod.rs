//! Collision checking for the arm on parry (`parry3d-f64`): scene obstacles with a BVH broad
//! phase, the robot's collision model, the joint-space [`ArmSpace`], and pose-to-pose planning.
//!
//! | module | what it holds |
//! |---|---|
//! | `convert` | nalgebra → parry (glam) conversions, the only place they happen |
//! | `world` | [`Obstacle`] (a core `Geometry` placed in the world, of any core [`Shape`]), [`CollisionWorld`] |
//! | `robot_model` | [`RobotCollisionModel`] from link geometry or per-link capsules, [`ModelOptions`] |
//! | `spheres` | the sphere-model fast path: closed-form sphere vs primitive tests, SoA, bounding-sphere culling |
//! | `arm_space` | [`ArmModel`] (immutable, `Sync`) and [`ArmSpace`] (model + per-thread scratch): validity, certified or sampled motion checks ([`MotionCheck`]), distance, batch validity in joint space |
//! | `sweep` | Lipschitz bounds on how far bodies move over a joint-space motion, and the pieces that certify a motion |
//! | `arm_planning` | [`plan_between_poses`]: IK on both ends (all branches), plan, smooth |
//! | `plan_batch` | [`plan_batch`]: many problems in one world, in parallel over the problems |
//! | `scene_file` | TOML arm scenes ([`load_scene`], files in `data/scenes/`) |
//! | `scenes` | built-in arm scenes ([`three_workstations`]) |

mod arm_planning;
mod arm_space;
mod convert;
mod plan_batch;
mod robot_model;
mod scene_file;
mod scenes;
mod spheres;
mod sweep;
mod world;

pub use arm_planning::{plan_between_poses, ArmPlan};
pub use arm_space::{ArmModel, ArmSpace, MotionCheck};
pub use plan_batch::plan_batch;
pub use robot_model::{ModelOptions, RobotCollisionModel};
pub use rotcal_core::model::Shape;
pub use scene_file::load_scene;
pub use scenes::three_workstations;
pub use world::{CollisionWorld, Obstacle};
