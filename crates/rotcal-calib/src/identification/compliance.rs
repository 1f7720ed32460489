//! Gravity compliance of the joints (the paper's torque-aware theme): an arm holding itself
//! against gravity deflects each joint elastically, `q_link = q_reading + C · τ_g(q)`, with C
//! diagonal (the inverse joint stiffness, rad/(N·m)) and `τ_g(q) = −G(q)` the torque gravity
//! exerts on each joint ([`Robot::gravity_torque`] gives `G`, the torque the drives apply to
//! hold the arm). A stiff positive C then bends the arm down under its own weight. `τ_g` is
//! evaluated at the joint readings on the nominal model (its masses), which is exact to first
//! order in C.

use nalgebra::Vector3;
use rotcal_core::{DynamicsData, DynamicsOptions, Robot};

use crate::error::Result;

/// Gravity torques `τ_g(q) = −G(q)` of one robot, with its own workspace.
#[derive(Debug, Clone)]
pub struct GravityTorques {
    robot: Robot,
    options: DynamicsOptions,
    data: DynamicsData,
}

impl GravityTorques {
    /// The torques of `robot` under `gravity` (m/s², in the robot's world frame).
    pub fn new(robot: &Robot, gravity: Vector3<f64>) -> Result<Self> {
        let mut options = DynamicsOptions::default();
        options.set_gravity(gravity)?;
        Ok(Self {
            data: robot.dynamics_data(),
            robot: robot.clone(),
            options,
        })
    }

    /// The torque gravity exerts on every joint at `q` (N·m, N for prismatic joints).
    pub fn at(&mut self, q: &[f64]) -> Result<Vec<f64>> {
        let g = self
            .robot
            .gravity_torque(q, &self.options, &mut self.data)?;
        Ok(g.iter().map(|v| -v).collect())
    }
}

/// The gravity torques of `robot` at every configuration of `qs`.
pub fn gravity_torques(
    robot: &Robot,
    gravity: Vector3<f64>,
    qs: &[&[f64]],
) -> Result<Vec<Vec<f64>>> {
    let mut t = GravityTorques::new(robot, gravity)?;
    qs.iter().map(|q| t.at(q)).collect()
}
