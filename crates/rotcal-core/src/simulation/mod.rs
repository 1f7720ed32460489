//! Simulation of the robot's motion: fixed-step integrators for `q̈ = f(q, q̇)`.

mod integrators;

pub use integrators::{Integrator, Stepper, DEFAULT_STEP};
