//! The serialized form of a compiled [`Robot`]: everything it is made of, without the caches
//! derived from it (recomputed on reading). A robot read back is equal to the one written and
//! computes the same values bit for bit; this is what pickling a Python `Robot` and sending
//! one to another process use. TOML text keeps infinite limits and every bit of a float.

use nalgebra::Isometry3;
use serde::{Deserialize, Serialize};

use super::{Frame, Inertia, Joint, Mimic, Robot};
use crate::error::{CoreError, Result};

/// The fields of a [`Robot`] that are not caches (see the module docs).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RobotState {
    name: String,
    joints: Vec<Joint>,
    frames: Vec<Frame>,
    root_inertia: Inertia,
    base: Isometry3<f64>,
    tool: Isometry3<f64>,
    tip: usize,
    /// The mimic relations as declared (absent without mimic joints).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    mimics: Vec<Mimic>,
}

impl From<Robot> for RobotState {
    fn from(r: Robot) -> Self {
        let mimics = r.mimics().to_vec();
        Self {
            name: r.name,
            joints: r.joints,
            frames: r.frames,
            root_inertia: r.root_inertia,
            base: r.base,
            tool: r.tool,
            tip: r.tip,
            mimics,
        }
    }
}

impl TryFrom<RobotState> for Robot {
    type Error = CoreError;

    /// Checks the indices that tie the tree together and the values, then rebuilds the caches.
    fn try_from(s: RobotState) -> Result<Self> {
        let bad = |m: String| CoreError::InvalidModel(format!("robot state: {m}"));
        if s.tip >= s.frames.len() {
            return Err(bad(format!(
                "tip frame {} of {} frames",
                s.tip,
                s.frames.len()
            )));
        }
        for (i, j) in s.joints.iter().enumerate() {
            if j.parent.is_some_and(|p| p >= i) {
                return Err(bad(format!(
                    "joint {i} has parent {:?}, not an earlier joint",
                    j.parent
                )));
            }
            if j.link >= s.frames.len() {
                return Err(bad(format!(
                    "joint {i} moves frame {} of {}",
                    j.link,
                    s.frames.len()
                )));
            }
            j.inertia.validate()?;
            let m = j.placement.to_homogeneous();
            if m.iter().any(|v| !v.is_finite())
                || !(j.damping.is_finite() && j.friction.is_finite())
            {
                return Err(bad(format!("joint {i} has non-finite values")));
            }
        }
        for (f, frame) in s.frames.iter().enumerate() {
            if frame.parent_joint.is_some_and(|j| j >= s.joints.len()) {
                return Err(bad(format!(
                    "frame {f} hangs from joint {:?}",
                    frame.parent_joint
                )));
            }
        }
        crate::math::check_pose("base pose", &s.base)?;
        crate::math::check_pose("tool transform", &s.tool)?;
        Robot::assemble(
            s.name,
            s.joints,
            s.frames,
            s.root_inertia,
            s.base,
            s.tool,
            s.tip,
            s.mimics,
        )
        .map_err(|e| bad(e.to_string()))
    }
}

impl Robot {
    /// The robot as TOML text ([`RobotState`]), read back exactly by [`Robot::from_state_toml`].
    #[allow(
        clippy::expect_used,
        reason = "a robot state is plain data: serialising it cannot fail"
    )]
    pub fn to_state_toml(&self) -> String {
        toml::to_string(self).expect("a robot state is plain data")
    }

    /// A robot from the text [`Robot::to_state_toml`] wrote; malformed or inconsistent text is
    /// an error that says what is wrong.
    pub fn from_state_toml(text: &str) -> Result<Self> {
        toml::from_str(text).map_err(|e| CoreError::InvalidModel(format!("robot state: {e}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::DynamicsOptions;

    #[test]
    fn a_robot_reads_back_exactly() {
        let robot = crate::robots::rotcal6()
            .with_tool(Isometry3::translation(0.01, -0.02, 0.13))
            .unwrap()
            .with_base(Isometry3::rotation(nalgebra::Vector3::new(0.1, 0.2, 0.3)))
            .unwrap()
            .with_position_limits(&[-1.0; 6], &[f64::INFINITY; 6])
            .unwrap();
        let back = Robot::from_state_toml(&robot.to_state_toml()).unwrap();
        assert_eq!(back, robot);
        let q = [0.3, -0.5, 0.8, 1.1, -0.4, 0.9];
        let o = DynamicsOptions::default();
        let (mut d1, mut d2) = (robot.dynamics_data(), back.dynamics_data());
        let t1 = robot.rnea(&q, &q, &q, &o, &mut d1).unwrap().to_vec();
        let t2 = back.rnea(&q, &q, &q, &o, &mut d2).unwrap().to_vec();
        assert!(t1.iter().zip(&t2).all(|(a, b)| a.to_bits() == b.to_bits()));
        // Data made for one is accepted by the other: they are the same model.
        assert!(back.gravity_torque(&q, &o, &mut d1).is_ok());
    }

    #[test]
    fn bad_state_text_is_an_error() {
        let text = crate::robots::rotcal6().to_state_toml();
        assert!(Robot::from_state_toml("name = 3").is_err());
        let broken = text.replacen("tip = ", "tip = 9", 1);
        let err = Robot::from_state_toml(&broken).unwrap_err().to_string();
        assert!(err.contains("tip frame"), "{err}");
    }
}
