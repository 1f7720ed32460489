"""Inverse kinematics and Cartesian paths through the Python API."""

from __future__ import annotations

import numpy as np
import pytest

import rotcal
from reference_math import SHARED_ROBOTS


def pose_error(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Translation distance and rotation angle between two homogeneous matrices."""
    r = a[:3, :3].T @ b[:3, :3]
    angle = np.arctan2(np.linalg.norm([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / 2, (np.trace(r) - 1) / 2)
    return float(np.linalg.norm(a[:3, 3] - b[:3, 3])), float(angle)


def test_closed_form_ik_round_trip() -> None:
    robot = rotcal.robots.rotcal6()
    for seed in range(50):
        q = robot.random_configuration(seed)
        target = robot.fk(q)
        sols = robot.ik(target)
        assert sols.ndim == 2 and sols.shape[1] == 6 and len(sols) >= 1
        for s in sols:
            dp, dr = pose_error(robot.fk(s), target)
            assert dp < 1e-9 and dr < 1e-9
            assert robot.within_limits(s)
        wrapped = np.angle(np.exp(1j * (sols - q)))
        assert np.any(np.all(np.abs(wrapped) < 1e-7, axis=1)), "generating configuration missing"


def test_ik_seed_sorts_solutions() -> None:
    robot = rotcal.robots.rotcal6()
    q = np.array([0.1, 0.3, 0.2, -0.6, 0.8, 1.0])
    sols = robot.ik(robot.fk(q), seed=q + 0.01, respect_limits=False)
    np.testing.assert_allclose(sols[0], q, atol=1e-9)
    assert len(sols) >= 2


def test_ik_unreachable_and_not_analytic() -> None:
    robot = rotcal.robots.rotcal6()
    far = np.eye(4)
    far[0, 3] = 5.0
    assert robot.ik(far).shape == (0, 6)
    ur5 = SHARED_ROBOTS / "example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
    if not ur5.exists():
        pytest.skip("../shared/robots is absent")
    arm = rotcal.Robot.from_urdf(ur5, skip_missing_meshes=True, tip="tool0")
    with pytest.raises(rotcal.RotcalError, match="spherical wrist"):
        arm.ik(arm.fk(arm.neutral()))


def test_numeric_ik() -> None:
    robot = rotcal.robots.rotcal6()
    q = robot.random_configuration(7)
    target = robot.fk(q)
    r = robot.ik_numeric(target, seed=3)
    assert isinstance(r, rotcal.IkResult)
    assert r.solved and r.status == "solved"
    assert r.position_error <= 1e-9 and r.orientation_error <= 1e-9
    dp, dr = pose_error(robot.fk(r.q), target)
    assert dp < 1e-9 and dr < 1e-9
    far = np.eye(4)
    far[2, 3] = 4.0
    bad = robot.ik_numeric(far)
    assert not bad.solved and bad.status == "unreachable"
    assert "unreachable" in repr(bad)
    with pytest.raises(rotcal.RotcalError):
        robot.ik_numeric(target, q0=[0.0] * 5)
    with pytest.raises(rotcal.RotcalError):
        robot.ik_numeric(np.full((4, 4), np.nan))


def test_cartesian_path() -> None:
    robot = rotcal.robots.rotcal6()
    q0 = np.array([0.1, 0.2, -0.2, 0.3, 0.6, 0.1])
    start = robot.fk(q0)
    goal = start.copy()
    goal[:3, 3] += [-0.1, 0.15, -0.05]
    qs = robot.cartesian_path(q0, goal)
    assert qs.shape[1] == 6 and len(qs) > 10
    np.testing.assert_allclose(qs[0], q0, atol=1e-9)
    dp, dr = pose_error(robot.fk(qs[-1]), goal)
    assert dp < 1e-9 and dr < 1e-9
    # Positions along the path lie on the segment from start to goal.
    d = goal[:3, 3] - start[:3, 3]
    for q in qs:
        p = robot.fk(q)[:3, 3] - start[:3, 3]
        assert np.linalg.norm(np.cross(p, d)) / np.linalg.norm(d) < 1e-9
    far = start.copy()
    far[0, 3] += 2.0
    with pytest.raises(rotcal.RotcalError, match="unreachable"):
        robot.cartesian_path(q0, far)
