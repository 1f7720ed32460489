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


def test_pose_arguments_in_any_memory_order_give_the_same_solutions() -> None:
    """C-ordered float64 poses take a copy-out fast path; Fortran-ordered, strided, integer or
    list poses the general one: all give the same solutions."""
    robot = rotcal.robots.rotcal6()
    target = robot.fk(robot.random_configuration(3))
    expected = robot.ik(target)
    strided = np.zeros((4, 8))
    strided[:, ::2] = target
    for variant in [np.asfortranarray(target), strided[:, ::2], target.tolist(), target.T.copy().T]:
        assert np.array_equal(robot.ik(variant), expected)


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
    panda = SHARED_ROBOTS / "example-robot-data/robots/panda_description/urdf/panda.urdf"
    if not panda.exists():
        pytest.skip("../shared/robots is absent")
    arm = rotcal.Robot.from_urdf(panda, skip_missing_meshes=True, tip="panda_hand")
    with pytest.raises(rotcal.RotcalError, match="7 movable joints"):
        arm.ik(arm.fk(arm.neutral()))


def test_ik_rejects_bad_targets_and_seeds() -> None:
    robot = rotcal.robots.rotcal6()
    good = robot.fk(robot.neutral())
    bad_targets = []
    for value in (np.nan, np.inf, -np.inf):
        t = good.copy()
        t[1, 2] = value
        bad_targets.append(t)
        t = good.copy()
        t[0, 3] = value
        bad_targets.append(t)
    scaled = good.copy()
    scaled[:3, :3] *= 1e300  # huge: not a rotation
    mirrored = good.copy()
    mirrored[:3, 0] *= -1.0  # determinant -1
    bottom = good.copy()
    bottom[3, 0] = 0.5
    bad_targets += [scaled, mirrored, bottom, good[:3], np.eye(3), np.zeros(16)]
    for target in bad_targets:
        with pytest.raises(rotcal.RotcalError):
            robot.ik(target)
    with pytest.raises(rotcal.RotcalError):
        robot.ik("not a pose")
    with pytest.raises(rotcal.RotcalError):
        robot.ik([[1.0, 0.0], [0.0]])
    far = good.copy()
    far[0, 3] = 1e300  # finite but out of reach: no solution, no error
    assert robot.ik(far).shape == (0, 6)
    for seed in (np.full(6, np.nan), np.full(6, np.inf), np.zeros(5), np.zeros((2, 6))):
        with pytest.raises(rotcal.RotcalError):
            robot.ik(good, seed=seed)


def test_ur5_closed_form_round_trip() -> None:
    ur5 = SHARED_ROBOTS / "example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
    if not ur5.exists():
        pytest.skip("../shared/robots is absent")
    arm = rotcal.Robot.from_urdf(ur5, skip_missing_meshes=True, tip="tool0")
    for seed in range(200):
        q = arm.random_configuration(seed)
        target = arm.fk(q)
        sols = arm.ik(target)
        assert 1 <= len(sols) <= 8
        for s in sols:
            dp, dr = pose_error(arm.fk(s), target)
            assert dp < 1e-9 and dr < 1e-9
        wrapped = np.angle(np.exp(1j * (sols - q)))
        assert np.any(np.all(np.abs(wrapped) < 1e-7, axis=1)), "generating configuration missing"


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


STATUS_CODES = {"solved": 0, "unreachable": 1, "joint_limits": 2, "iteration_limit": 3}


def _targets(robot: rotcal.Robot, count: int) -> np.ndarray:
    return np.stack([robot.fk(robot.random_configuration(s)) for s in range(count)])


def test_ik_family_is_reported() -> None:
    assert rotcal.robots.rotcal6().ik_family == "axes 4, 5, 6 meet (spherical wrist); axes 2 ∥ 3 parallel"


def test_ik_batch_equals_single_calls() -> None:
    robot = rotcal.robots.rotcal6()
    targets = _targets(robot, 64)
    targets[5, 0, 3] = 5.0  # unreachable: no solution
    sols, counts = robot.ik_batch(targets)
    assert sols.shape == (64, 8, 6) and counts.shape == (64,) and counts.dtype == np.uint32
    seeds = np.stack([robot.random_configuration(100 + s) for s in range(64)])
    seeded, seeded_counts = robot.ik_batch(targets, seed=seeds)
    for i, t in enumerate(targets):
        single = robot.ik(t)
        assert counts[i] == len(single)
        np.testing.assert_array_equal(sols[i, : counts[i]], single)
        assert np.isnan(sols[i, counts[i] :]).all()
        one_seed = robot.ik(t, seed=seeds[i])
        assert seeded_counts[i] == len(one_seed)
        np.testing.assert_array_equal(seeded[i, : seeded_counts[i]], one_seed)
    assert counts[5] == 0
    out = np.zeros((64, 8, 6))
    again, _ = robot.ik_batch(targets, out=out)
    assert again is out
    np.testing.assert_array_equal(out, sols)


def test_ik_batch_rejects_bad_input() -> None:
    robot = rotcal.robots.rotcal6()
    targets = _targets(robot, 4)
    with pytest.raises(rotcal.RotcalError, match=r"expected shape \(N, 4, 4\)"):
        robot.ik_batch(targets[:, :3, :])
    bad = targets.copy()
    bad[2, 1, 1] = np.nan
    with pytest.raises(rotcal.RotcalError, match="target 2"):
        robot.ik_batch(bad)
    with pytest.raises(rotcal.RotcalError, match="target 2"):
        robot.ik_numeric_batch(bad)
    with pytest.raises(rotcal.RotcalError, match="float64"):
        robot.ik_batch(targets, out=np.zeros((4, 8, 6), dtype=np.float32))
    with pytest.raises(rotcal.RotcalError, match="expected shape"):
        robot.ik_batch(targets, out=np.zeros((4, 7, 6)))
    with pytest.raises(rotcal.RotcalError, match="C-contiguous"):
        robot.ik_batch(targets, out=np.zeros((4, 8, 12))[:, :, ::2])
    with pytest.raises(rotcal.RotcalError, match="C-contiguous"):
        robot.ik_numeric_batch(targets, out=np.zeros((4, 6), order="F"))
    with pytest.raises(rotcal.RotcalError, match="IK seed"):
        robot.ik_batch(targets, seed=np.zeros((3, 6)))
    with pytest.raises(rotcal.RotcalError):
        robot.ik_numeric_batch(targets, q0=np.full(6, np.nan))


def test_ik_numeric_batch_equals_single_calls() -> None:
    robot = rotcal.robots.rotcal6()
    targets = _targets(robot, 24)
    targets[3, 2, 3] = 4.0  # unreachable
    q, status = robot.ik_numeric_batch(targets, seed=11)
    assert q.shape == (24, 6) and status.dtype == np.uint8
    for i, t in enumerate(targets):
        single = robot.ik_numeric(t, seed=11 + i)
        np.testing.assert_array_equal(q[i], single.q)
        assert status[i] == STATUS_CODES[single.status]
    assert status[3] == STATUS_CODES["unreachable"]
    assert (status == 0).sum() >= 20


def test_batches_do_not_depend_on_the_thread_count() -> None:
    import os
    import subprocess
    import sys

    script = (
        "import hashlib, numpy as np, rotcal\n"
        "r = rotcal.robots.rotcal6()\n"
        "t = np.stack([r.fk(r.random_configuration(s)) for s in range(300)])\n"
        "a, c = r.ik_batch(t)\n"
        "q, s = r.ik_numeric_batch(t[:60], seed=5)\n"
        "print(hashlib.sha256(a.tobytes() + c.tobytes() + q.tobytes() + s.tobytes()).hexdigest())\n"
    )
    digests = []
    for threads in ("1", "2", "3"):
        env = dict(os.environ, RAYON_NUM_THREADS=threads)
        run = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True)
        digests.append(run.stdout.strip())
    assert len(set(digests)) == 1, digests
