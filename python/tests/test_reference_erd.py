"""rotcal against Pinocchio on every 6- and 7-joint arm of example-robot-data (both from PyPI,
so these checks run on any clone): FK of every link frame, frame Jacobians, RNEA, CRBA, ABA,
gravity and the kinetic and potential energy on random states, to 1e-9, with the robots loaded
from the package's own files and ``package://`` paths resolved by rotcal."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import rotcal
from rotcal import dynamics
from reference_math import erd_robots

pin = pytest.importorskip("pinocchio")


def arm_urdfs() -> list[Path]:
    """Every URDF of example-robot-data whose model has 6 or 7 revolute (or continuous) joints,
    besides any prismatic gripper fingers."""
    try:
        root = erd_robots()
    except pytest.skip.Exception:
        return []
    found = []
    for urdf in sorted(root.glob("*/**/*.urdf")):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                model = pin.buildModelFromUrdf(str(urdf))
        except Exception:  # noqa: BLE001 - files Pinocchio itself cannot read are not references
            continue
        prismatic = sum(1 for j in model.joints[1:] if j.shortname().startswith("JointModelP"))
        if model.nv - prismatic in (6, 7):
            found.append(urdf)
    return found


ARMS = arm_urdfs()


def test_the_arm_set_covers_the_common_arms() -> None:
    if not ARMS:
        pytest.skip("example-robot-data is not installed (pip install '.[test]')")
    names = {p.name for p in ARMS}
    # UR3/5/10, the Panda, the xArm7 and the Z1 are in every recent release of the package.
    for expected in ["ur5_robot.urdf", "ur10_robot.urdf", "ur3_robot.urdf", "panda.urdf", "xarm7.urdf", "z1.urdf"]:
        assert expected in names, sorted(names)


class Pair:
    """A rotcal robot and the Pinocchio model of one URDF, with the joint-order mapping."""

    def __init__(self, urdf: Path) -> None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.model = pin.buildModelFromUrdf(str(urdf))
            # package:// paths resolved from the package's own robots folder. Pinocchio's
            # default model has mimic joints (the Panda's second finger) independent: so has
            # this one (test_reference_mimic.py checks mimic=True against Pinocchio's).
            self.robot = rotcal.Robot.from_urdf(urdf, package_dirs=[erd_robots()], mimic=False)
        self.data = self.model.createData()
        names = [self.model.names[i] for i in range(1, self.model.njoints)]
        assert sorted(names) == sorted(self.robot.joint_names), (names, self.robot.joint_names)
        # rotcal joint k is Pinocchio velocity index v_index[k].
        self.v_index = [self.model.joints[self.model.getJointId(n)].idx_v for n in self.robot.joint_names]

    def pin_v(self, x: np.ndarray) -> np.ndarray:
        out = np.zeros(self.model.nv)
        out[self.v_index] = x
        return out

    def pin_q(self, q: np.ndarray) -> np.ndarray:
        # From the neutral configuration: a revolute joint's angle is q, a continuous joint's
        # (cos q, sin q).
        return pin.integrate(self.model, pin.neutral(self.model), self.pin_v(q))

    def ours(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x)[self.v_index]


def states(robot: rotcal.Robot, n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(robot.lower_limits), robot.lower_limits, -np.pi)
    hi = np.where(np.isfinite(robot.upper_limits), robot.upper_limits, np.pi)
    return rng.uniform(lo, hi, (n, robot.dof)), rng.uniform(-2, 2, (n, robot.dof)), rng.uniform(-5, 5, (n, robot.dof))


def close(got: Any, ref: Any, what: str) -> None:
    ref = np.asarray(ref)
    err = np.abs(np.asarray(got) - ref)
    assert np.all(err <= 1e-9 * np.maximum(1.0, np.abs(ref))), f"{what}: max error {err.max():.3e}"


@pytest.mark.parametrize("urdf", ARMS, ids=[p.stem for p in ARMS])
def test_kinematics_and_dynamics_match_pinocchio(urdf: Path) -> None:
    pair = Pair(urdf)
    robot, model, data = pair.robot, pair.model, pair.data
    body = pin.FrameType.BODY
    frames = [f for f in robot.frame_names if model.existFrame(f, body)]
    assert robot.tip in frames and len(frames) >= robot.dof
    q, v, a = states(robot, 6, seed=len(urdf.name))
    for k in range(len(q)):
        qp, vp, ap = pair.pin_q(q[k]), pair.pin_v(v[k]), pair.pin_v(a[k])
        pin.framesForwardKinematics(model, data, qp)
        poses = robot.link_poses(q[k])
        for f in frames:
            close(poses[f], data.oMf[model.getFrameId(f, body)].homogeneous, f"{urdf.stem} FK {f}")
        for f in frames if k < 2 else [robot.tip]:
            ref = pin.computeFrameJacobian(model, data, qp, model.getFrameId(f, body), pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            close(robot.frame_jacobian(q[k], f), ref[:, pair.v_index], f"{urdf.stem} Jacobian {f}")
            ref_local = pin.computeFrameJacobian(model, data, qp, model.getFrameId(f, body), pin.ReferenceFrame.LOCAL)
            close(robot.frame_jacobian(q[k], f, "local"), ref_local[:, pair.v_index], f"{urdf.stem} local Jacobian {f}")
        tau = dynamics.rnea(robot, q[k], v[k], a[k])
        close(tau, pair.ours(pin.rnea(model, data, qp, vp, ap)), f"{urdf.stem} RNEA")
        m_ref = pin.crba(model, data, qp)
        m_ref = np.triu(m_ref) + np.triu(m_ref, 1).T
        close(dynamics.mass_matrix(robot, q[k]), m_ref[np.ix_(pair.v_index, pair.v_index)], f"{urdf.stem} CRBA")
        close(dynamics.gravity_torque(robot, q[k]), pair.ours(pin.computeGeneralizedGravity(model, data, qp)), f"{urdf.stem} gravity")
        a_ref = pair.ours(pin.aba(model, data, qp, vp, pair.pin_v(tau)))
        close(dynamics.forward_dynamics(robot, q[k], v[k], tau, method="aba"), a_ref, f"{urdf.stem} ABA")
        close(dynamics.forward_dynamics(robot, q[k], v[k], tau), a_ref, f"{urdf.stem} forward dynamics")
        kinetic, potential = dynamics.mechanical_energy(robot, q[k], v[k])
        close(np.array([kinetic]), np.array([pin.computeKineticEnergy(model, data, qp, vp)]), f"{urdf.stem} kinetic energy")
        close(np.array([potential]), np.array([pin.computePotentialEnergy(model, data, qp)]), f"{urdf.stem} potential energy")
