//! Simulation of the robot's motion: fixed-step integrators, joint trajectories through
//! time-stamped samples, sensor noise, closed-loop tracking with a controller, Table-7 style
//! summaries and the paper's CTC-versus-PID experiment.

mod closed_loop;
mod energy_balance;
mod experiment;
mod integrators;
mod noise;
mod summary;
mod trajectory;

pub use closed_loop::{simulate, SimulationOptions, SimulationResult};
pub use energy_balance::MAX_CREATED_ENERGY_SHARE;
pub use experiment::{TrackingExperiment, TrackingExperimentResult};
pub use integrators::{Integrator, Stepper, DEFAULT_STEP};
pub use noise::{Gaussian, SensorNoise};
pub use summary::{TrackingComparison, TrackingSummary};
pub use trajectory::JointTrajectory;
