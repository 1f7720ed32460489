//! Forward kinematics of four configurations at once: every pose entry holds the four
//! configurations' values side by side ([`crate::quad`]), so one pass of the pose chain runs
//! four-wide (AVX2 where the CPU has it). Each lane gets the bits the one-configuration
//! functions give ([`Robot::forward_kinematics_joints`], [`Robot::fk_matrix`]), on every CPU.

use nalgebra::IsometryMatrix3;

use super::fk::{joint_frame_sc, joint_sin_cos_t, with_joint_values};
use crate::error::Result;
use crate::model::Robot;
use crate::quad::{Frame, Quad, QUAD};
use crate::simd::{dispatch, Lanes};

/// World poses of every joint frame of [`QUAD`] configurations (the data of
/// [`Robot::forward_kinematics_joints_lanes`]): per joint, each rotation entry and translation
/// component holds the configurations' values in lanes 0 to 3. The default holds no joints
/// (made for a robot without joints; any other robot refuses it).
#[derive(Debug, Clone, Default)]
pub struct KinematicsLanes {
    joints: Vec<Frame<Quad>>,
}

impl KinematicsLanes {
    /// Buffers for `robot`.
    pub fn new(robot: &Robot) -> Self {
        Self {
            joints: vec![Frame::splat(&IsometryMatrix3::identity()); robot.joints().len()],
        }
    }

    /// The world rotation of joint frame `j`: `[column][row]`, one value per configuration.
    #[inline]
    pub fn rotation(&self, j: usize) -> &[[Quad; 3]; 3] {
        &self.joints[j].r
    }

    /// The world position of joint frame `j`, one value per configuration.
    #[inline]
    pub fn translation(&self, j: usize) -> &[Quad; 3] {
        &self.joints[j].t
    }

    /// Every joint's four-wide pose, in joint order.
    pub(crate) fn frames(&self) -> &[Frame<Quad>] {
        &self.joints
    }

    /// The world pose of joint frame `j` in configuration `lane`.
    pub fn joint_transform(&self, j: usize, lane: usize) -> IsometryMatrix3<f64> {
        self.joints[j].lane(lane)
    }
}

impl Robot {
    /// A workspace for [`Robot::forward_kinematics_joints_lanes`].
    pub fn kinematics_lanes(&self) -> KinematicsLanes {
        KinematicsLanes::new(self)
    }

    /// [`Robot::forward_kinematics_joints`] for [`QUAD`] configurations at once: lane `l` of
    /// `data` receives the poses of `qs[l]`, bit for bit the one-configuration result.
    pub fn forward_kinematics_joints_lanes(
        &self,
        qs: [&[f64]; QUAD],
        data: &mut KinematicsLanes,
    ) -> Result<()> {
        for q in qs {
            self.check_q(q)?;
        }
        if data.joints.len() != self.joints().len() {
            return Err(crate::CoreError::InvalidArgument(format!(
                "kinematics lanes were made for another robot ({} joints, this one has {})",
                data.joints.len(),
                self.joints().len()
            )));
        }
        self.with_joint_values_lanes(qs, |full| self.fk_joints_lanes_unchecked(full, data));
        Ok(())
    }

    /// Runs `f` on the joint positions (of the tree) of four coordinate vectors: `qs` as they
    /// are without mimic joints, expanded through the coupling ([`with_joint_values`]) with
    /// them.
    #[inline(always)]
    fn with_joint_values_lanes<R>(
        &self,
        qs: [&[f64]; QUAD],
        f: impl FnOnce([&[f64]; QUAD]) -> R,
    ) -> R {
        let Some(c) = self.coupling() else {
            return f(qs);
        };
        let [qa, qb, qc, qd] = qs;
        with_joint_values(c, qa, |a| {
            with_joint_values(c, qb, |b| {
                with_joint_values(c, qc, |cc| with_joint_values(c, qd, |d| f([a, b, cc, d])))
            })
        })
    }

    /// The TCP poses of four coordinate vectors, unchecked: lane `l` is bit for bit
    /// [`Robot::fk_matrix`] of `qs[l]`.
    pub(crate) fn tcp_lanes_unchecked(&self, qs: [&[f64]; QUAD]) -> [IsometryMatrix3<f64>; QUAD] {
        let tcp = self.with_joint_values_lanes(qs, |full| {
            let [a, b, c, d] = full;
            dispatch!(|lanes| self.walk_chain_frames::<_, Quad>(
                lanes,
                |i| Quad([a[i], b[i], c[i], d[i]]),
                |_, _| {}
            ))
        });
        std::array::from_fn(|l| tcp.lane(l))
    }

    /// The joint poses of four joint vectors (of the tree, mimic joints expanded), unchecked.
    pub(crate) fn fk_joints_lanes_unchecked(&self, qs: [&[f64]; QUAD], data: &mut KinematicsLanes) {
        let [a, b, c, d] = qs;
        let n = self.joints().len();
        let (a, b, c, d) = (&a[..n], &b[..n], &c[..n], &d[..n]);
        let out = &mut data.joints[..n];
        dispatch!(out, |lanes| self.fk_joints_quad(lanes, [a, b, c, d], out));
    }

    /// The loop of [`Robot::fk_joints_lanes_unchecked`] (parents before children, as
    /// [`Robot::joints`] orders them).
    #[inline(always)]
    fn fk_joints_quad<L: Lanes>(&self, _lanes: L, qs: [&[f64]; QUAD], out: &mut [Frame<Quad>]) {
        let [a, b, c, d] = qs;
        for (i, j) in self.joints().iter().enumerate() {
            let qi = Quad([a[i], b[i], c[i], d[i]]);
            let sc = joint_sin_cos_t::<L::Arith, Quad>(j.kind, qi);
            out[i] = joint_frame_sc::<L::Arith, Quad>(j.parent.map(|p| &out[p]), j, qi, sc);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robots;

    fn bits(p: &IsometryMatrix3<f64>) -> Vec<u64> {
        p.to_homogeneous().iter().map(|v| v.to_bits()).collect()
    }

    /// Every lane equals the one-configuration poses bit for bit, on a D-H arm and on a tree
    /// with a prismatic joint (at exactly zero in one lane) and a general placement.
    /// Lane `l` of `robot`'s four-wide joint poses at `qs` equals the one-configuration poses of
    /// `qs[l]` bit for bit, read as isometries and through the lane accessors.
    fn assert_lanes_match(robot: &Robot, qs: &[Vec<f64>]) {
        let mut lanes = robot.kinematics_lanes();
        let mut one = robot.kinematics_data();
        robot
            .forward_kinematics_joints_lanes(std::array::from_fn(|l| &qs[l][..]), &mut lanes)
            .unwrap();
        for (l, q) in qs.iter().enumerate() {
            robot.forward_kinematics_joints(q, &mut one).unwrap();
            for j in 0..robot.joints().len() {
                let pose = one.joint_transform(j);
                assert_eq!(
                    bits(&lanes.joint_transform(j, l)),
                    bits(pose),
                    "joint {j}, lane {l}"
                );
                let m = pose.rotation.matrix();
                assert_eq!(lanes.rotation(j)[1][2].0[l].to_bits(), m[(2, 1)].to_bits());
                assert_eq!(
                    lanes.translation(j)[0].0[l].to_bits(),
                    pose.translation.x.to_bits()
                );
            }
        }
    }

    #[test]
    fn lanes_give_the_one_configuration_bits() {
        let robot = robots::rotcal6();
        let qs: Vec<Vec<f64>> = (0..QUAD)
            .map(|l| (0..6).map(|k| 0.37 * (l * 6 + k) as f64 - 2.0).collect())
            .collect();
        assert_lanes_match(&robot, &qs);
    }

    /// A tree: revolute joints on tilted and nearly-aligned (general, unfactored) placements,
    /// a prismatic branch and a mimic joint, on a moved base.
    fn tree() -> Robot {
        use crate::model::{JointLimits, JointSpec, JointSpecKind, LinkSpec, Mimic, ModelBuilder};
        use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
        let mut b = ModelBuilder::new("tree");
        for name in ["base", "l1", "l2", "l3a", "l3b", "l4"] {
            b.link(LinkSpec::new(name));
        }
        let limits = JointLimits {
            lower: -3.0,
            upper: 3.0,
            velocity: 2.0,
            effort: 100.0,
        };
        let pose = |xyz: [f64; 3], rpy: [f64; 3]| {
            Isometry3::from_parts(
                Translation3::new(xyz[0], xyz[1], xyz[2]),
                UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
            )
        };
        #[rustfmt::skip]
        let joints = [
            ("j1", JointSpecKind::Revolute, "base", "l1", pose([0.0, 0.0, 0.2], [0.0, 0.0, 0.3]), [0.0, 0.0, 1.0]),
            ("j2", JointSpecKind::Revolute, "l1", "l2", pose([0.1, 0.0, 0.3], [1e-5, 0.0, 0.4]), [0.0, 1.0, 0.2]),
            ("j3a", JointSpecKind::Revolute, "l2", "l3a", pose([0.3, 0.1, 0.0], [0.7, -0.2, 1.1]), [1.0, 0.0, 0.3]),
            ("j3b", JointSpecKind::Prismatic, "l2", "l3b", pose([0.0, -0.2, 0.1], [0.0, 0.5, 0.0]), [0.2, 0.1, 1.0]),
            ("j4", JointSpecKind::Revolute, "l3a", "l4", pose([0.05, 0.0, 0.1], [0.0, 0.0, 0.0]), [0.0, 0.0, 1.0]),
        ];
        for (name, kind, parent, child, origin, axis) in joints {
            b.joint(JointSpec {
                name: name.into(),
                kind,
                parent: parent.into(),
                child: child.into(),
                origin,
                axis: Vector3::from(axis),
                limits,
                damping: 0.0,
                friction: 0.0,
            });
        }
        b.mimic(Mimic {
            joint: "j4".into(),
            leader: "j1".into(),
            multiplier: -0.5,
            offset: 0.1,
        });
        b.base(pose([0.4, -0.3, 0.1], [0.1, 0.2, -0.3]));
        b.tip("l4");
        b.build().unwrap()
    }

    #[test]
    fn lanes_give_the_one_configuration_bits_on_a_tree() {
        let robot = tree();
        let n = robot.dof();
        let mut qs: Vec<Vec<f64>> = (0..QUAD)
            .map(|l| (0..n).map(|k| 0.41 * (l * n + k) as f64 - 1.9).collect())
            .collect();
        let prismatic = robot
            .joint_names()
            .iter()
            .position(|name| *name == "j3b")
            .unwrap();
        qs[2][prismatic] = 0.0; // a slide of exactly zero in one lane
        assert_lanes_match(&robot, &qs);
    }

    /// The portable lanes (the code every CPU without AVX2 and FMA runs) give the portable
    /// one-configuration bits too.
    #[test]
    fn portable_lanes_give_the_portable_bits() {
        use crate::simd::Portable;
        let robot = tree();
        let mut qs: Vec<Vec<f64>> = (0..QUAD)
            .map(|l| {
                (0..robot.joints().len())
                    .map(|k| 0.29 * (l * 7 + k) as f64 - 1.3)
                    .collect()
            })
            .collect();
        qs[1][3] = 0.0;
        let mut frames = vec![Frame::splat(&IsometryMatrix3::identity()); robot.joints().len()];
        robot.fk_joints_quad(Portable, std::array::from_fn(|l| &qs[l][..]), &mut frames);
        let mut one = robot.kinematics_data();
        for (l, q) in qs.iter().enumerate() {
            robot.fk_joints_with(Portable, q, &mut one);
            for (j, frame) in frames.iter().enumerate() {
                assert_eq!(
                    bits(&frame.lane(l)),
                    bits(one.joint_transform(j)),
                    "joint {j}"
                );
            }
        }
    }

    #[test]
    fn lanes_refuse_bad_input() {
        let robot = robots::rotcal6();
        let mut lanes = robot.kinematics_lanes();
        let good = [0.0; 6];
        let short = [0.0; 5];
        let nan = [0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0];
        let inf = [0.0, 0.0, 0.0, f64::NEG_INFINITY, 0.0, 0.0];
        assert!(robot
            .forward_kinematics_joints_lanes([&good, &good, &short, &good], &mut lanes)
            .is_err());
        assert!(robot
            .forward_kinematics_joints_lanes([&good, &nan, &good, &good], &mut lanes)
            .is_err());
        assert!(robot
            .forward_kinematics_joints_lanes([&good, &good, &good, &inf], &mut lanes)
            .is_err());
        // Huge but finite angles fall back to the library's sine and cosine, lane by lane.
        let huge = [1e300, -1e200, 0.0, 3e5, 0.0, 0.0];
        robot
            .forward_kinematics_joints_lanes([&huge, &good, &huge, &good], &mut lanes)
            .unwrap();
        let mut one = robot.kinematics_data();
        robot.forward_kinematics_joints(&huge, &mut one).unwrap();
        assert_eq!(
            bits(&lanes.joint_transform(5, 2)),
            bits(one.joint_transform(5))
        );
        let mut wrong = tree().kinematics_lanes();
        assert!(robot
            .forward_kinematics_joints_lanes([&good; QUAD], &mut wrong)
            .is_err());
    }
}
