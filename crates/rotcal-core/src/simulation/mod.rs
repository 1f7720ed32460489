//! Simulation of the robot's motion: fixed-step integrators, joint trajectories through
//! time-stamped samples, sensor noise, closed-loop tracking with a controller and Table-7 style
//! summaries.

mod closed_loop;
mod integrators;
mod noise;
mod summary;
mod trajectory;

pub use closed_loop::{simulate, SimulationOptions, SimulationResult};
pub use integrators::{Integrator, Stepper, DEFAULT_STEP};
pub use noise::{Gaussian, SensorNoise};
pub use summary::{TrackingComparison, TrackingSummary};
pub use trajectory::JointTrajectory;
