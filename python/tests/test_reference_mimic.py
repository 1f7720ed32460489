"""Mimic joints that follow their leader, against Pinocchio's ``buildModelFromUrdf(path,
mimic=True)`` on generated URDFs: a palletizer whose parallelogram (two mimic joints on the
chain) keeps the flange level, with a gripper finger mimicking the other off the chain, and a
chain with a mimic of a mimic (Pinocchio 4.1 refuses those, so its model gets the same
relation written against the root leader). FK of the tip, the frame Jacobian, RNEA, gravity,
the mass matrix and forward dynamics, all to 1e-9, in reduced coordinates."""

from __future__ import annotations

import pickle
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import rotcal
from mimic_urdfs import mimic_of_mimic, palletizer
from reference_math import erd_robots
from rotcal import dynamics

pin = pytest.importorskip("pinocchio")

class Pair:
    """rotcal and Pinocchio models of one URDF with mimic joints following, and the map from
    rotcal's coordinates to Pinocchio's."""

    def __init__(self, robot: rotcal.Robot, theirs: Path, tip: str) -> None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.model = pin.buildModelFromUrdf(str(theirs), mimic=True)
        self.data = self.model.createData()
        self.robot = robot
        self.tip = self.model.getFrameId(tip, pin.FrameType.BODY)
        assert self.model.nq == self.model.nv == self.robot.dof
        self.index = [self.model.joints[self.model.getJointId(n)].idx_v for n in self.robot.joint_names]

    def pin(self, x: np.ndarray) -> np.ndarray:
        out = np.zeros(self.model.nv)
        out[self.index] = x
        return out

    def ours(self, x: Any) -> np.ndarray:
        return np.asarray(x)[..., self.index]


def close(got: Any, ref: Any, what: str) -> None:
    got, ref = np.asarray(got), np.asarray(ref)
    assert got.shape == ref.shape, (what, got.shape, ref.shape)
    err = np.abs(got - ref)
    assert np.all(err <= 1e-9 * np.maximum(1.0, np.abs(ref))), f"{what}: max error {err.max():.3e}"


CASES = {
    "palletizer": (palletizer(), palletizer(), "tool0"),
    "mimic_of_mimic": (mimic_of_mimic(False), mimic_of_mimic(True), "tip"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_mimic_joints_match_pinocchio(case: str, tmp_path: Path) -> None:
    ours, theirs, tip = CASES[case]
    (tmp_path / "theirs.urdf").write_text(theirs)
    compare(case, Pair(rotcal.Robot.from_urdf_string(ours, tip=tip), tmp_path / "theirs.urdf", tip))


def test_the_vendor_panda_with_its_finger_mimic_matches_pinocchio() -> None:
    urdf = erd_robots() / "panda_description" / "urdf" / "panda.urdf"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = rotcal.Robot.from_urdf(urdf, package_dirs=[erd_robots()], tip="panda_hand")
    assert robot.dof == 8 and ("panda_finger_joint2", "panda_finger_joint1", 1.0, 0.0) in robot.mimic_joints
    compare("panda", Pair(robot, urdf, "panda_hand"))


def compare(case: str, pair: Pair) -> None:
    """FK and Jacobian of the tip, RNEA, gravity, the mass matrix and forward dynamics of
    ``pair`` on random states."""
    robot, model, data = pair.robot, pair.model, pair.data
    rng = np.random.default_rng(13)
    lo, hi = robot.lower_limits, robot.upper_limits
    for _ in range(8):
        q = rng.uniform(lo, hi)
        v, a, tau = rng.uniform(-2, 2, robot.dof), rng.uniform(-3, 3, robot.dof), rng.uniform(-20, 20, robot.dof)
        qp, vp, ap = pair.pin(q), pair.pin(v), pair.pin(a)
        pin.framesForwardKinematics(model, data, qp)
        close(robot.fk(q), data.oMf[pair.tip].homogeneous, f"{case} FK")
        ref = pin.computeFrameJacobian(model, data, qp, pair.tip, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        close(robot.jacobian(q), pair.ours(ref), f"{case} Jacobian")
        close(dynamics.rnea(robot, q, v, a), pair.ours(pin.rnea(model, data, qp, vp, ap)), f"{case} RNEA")
        close(dynamics.gravity_torque(robot, q), pair.ours(pin.computeGeneralizedGravity(model, data, qp)), f"{case} gravity")
        # Pinocchio 4.1's crba on a mimic model is right on fresh data only: a second call on
        # the same data keeps stale mimic entries (checked against its own rnea).
        m_ref = pin.crba(model, model.createData(), qp)
        m_ref = np.triu(m_ref) + np.triu(m_ref, 1).T
        m_ref = m_ref[np.ix_(pair.index, pair.index)]
        close(dynamics.mass_matrix(robot, q), m_ref, f"{case} CRBA")
        zero = np.zeros(model.nv)
        m_rnea = np.column_stack([pin.rnea(model, data, qp, zero, e) for e in np.eye(model.nv)])
        m_rnea -= pin.rnea(model, data, qp, zero, zero)[:, None]
        close(dynamics.mass_matrix(robot, q), m_rnea[np.ix_(pair.index, pair.index)], f"{case} M from RNEA")
        bias = pair.ours(pin.rnea(model, data, qp, vp, np.zeros(model.nv)))
        close(dynamics.forward_dynamics(robot, q, v, tau), np.linalg.solve(m_ref, tau - bias), f"{case} forward dynamics")


def test_the_palletizer_follows_its_leaders(tmp_path: Path) -> None:
    robot = rotcal.Robot.from_urdf_string(palletizer(), tip="tool0")
    assert robot.joint_names == ["j1", "j2", "j3", "j6", "finger_l"]
    assert ("j5", "j2", -1.0, 0.0) in robot.mimic_joints
    assert len(robot.tree_joint_names) == len(robot.parents) == 8
    # The joints' positions, mimic joints included, from the declarations.
    q = np.array([0.1, 0.4, -0.3, 0.7, 0.02])
    full = dict(zip(robot.tree_joint_names, robot.tree_positions(q)))
    assert full["j5"] == -q[1] and full["j4"] == -q[2] and full["finger_r"] == -q[4] and full["j6"] == q[3]
    g = robot.coupling_matrix
    assert g.shape == (8, 5)
    np.testing.assert_array_equal(g @ q, robot.tree_positions(q))  # no offsets here
    # The parallelogram keeps the flange level.
    rng = np.random.default_rng(1)
    for _ in range(20):
        pose = robot.fk(rng.uniform(robot.lower_limits, robot.upper_limits))
        np.testing.assert_allclose(pose[:3, 2], [0, 0, 1], atol=1e-12)
    # j5 = -q2 within [-1, 1.2] narrows j2's own [-1.5, 1.5].
    assert robot.lower_limits[1] > -1.5 and robot.upper_limits[1] < 1.5
    # Independent, with a warning each, as Pinocchio's default.
    with pytest.warns(UserWarning, match="'j4' mimics 'j3'.*independent"):
        independent = rotcal.Robot.from_urdf_string(palletizer(), tip="tool0", mimic=False)
    assert independent.dof == 8
    # Closed form refuses the reduced chain, the numeric solver works on it.
    with pytest.raises(rotcal.RotcalError, match="mimic.*ik_numeric"):
        robot.ik(robot.fk(robot.neutral()))
    goal = rng.uniform(robot.lower_limits, robot.upper_limits)
    result = robot.ik_numeric(robot.fk(goal))
    assert result.solved, result.status
    close(robot.fk(result.q), robot.fk(goal), "numeric IK")
    with pytest.raises(rotcal.RotcalError, match="mimic.*cholesky"):
        dynamics.forward_dynamics(robot, goal, np.zeros(5), np.zeros(5), method="aba")
    # The batch forms are the single calls, row by row, in the same coordinates.
    qs = rng.uniform(robot.lower_limits, robot.upper_limits, (70, robot.dof))
    vs, taus = rng.uniform(-1, 1, qs.shape), rng.uniform(-5, 5, qs.shape)
    np.testing.assert_array_equal(dynamics.rnea_batch(robot, qs, vs, vs), [dynamics.rnea(robot, *x) for x in zip(qs, vs, vs)])
    np.testing.assert_array_equal(dynamics.mass_matrix_batch(robot, qs), [dynamics.mass_matrix(robot, x) for x in qs])
    np.testing.assert_array_equal(robot.jacobian_batch(qs), [robot.jacobian(x) for x in qs])
    np.testing.assert_array_equal(robot.fk_batch(qs), [robot.fk(x) for x in qs])
    fd = dynamics.forward_dynamics_batch(robot, qs, vs, taus)
    np.testing.assert_array_equal(fd, [dynamics.forward_dynamics(robot, *x) for x in zip(qs, vs, taus)])
    sols, status = robot.ik_numeric_batch(robot.fk_batch(qs[:8]))
    assert (status == 0).all(), status
    close(robot.fk_batch(sols), robot.fk_batch(qs[:8]), "numeric IK batch")
    back = pickle.loads(pickle.dumps(robot))
    assert back.mimic_joints == robot.mimic_joints
    close(back.fk(goal), robot.fk(goal), "pickled FK")
    (tmp_path / "p.urdf").write_text(palletizer())
    again = rotcal.Robot.from_urdf(tmp_path / "p.urdf", tip="tool0")
    close(dynamics.rnea(again, goal, goal, goal), dynamics.rnea(robot, goal, goal, goal), "from file")
