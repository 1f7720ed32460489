"""Complete-model kinematic identification (rotcal.calib.identify_robot) on URDF-loaded
robots: joint origins perturbed in all six degrees of freedom are recovered from positions and
from full poses; the fit agrees with an independent scipy.optimize.least_squares fit of an
independent numpy URDF model; gravity compliance; degenerate data raise or warn by name;
O1-selected poses; pickling."""

from __future__ import annotations

import pickle
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import rotcal
from rotcal import RotcalError, RotcalValueError
from rotcal.calib import identify_robot, model_identifiability, select_poses
from reference_math import erd_robots

ROTCAL6_URDF = Path(rotcal.data.robot("rotcal6", "urdf"))


def rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw rotation Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' rotation about the unit vector ``axis``."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def perturbed_urdf(text: str, rng: np.random.Generator, t: float, r: float) -> str:
    """The URDF with every movable joint's origin moved by up to ``t`` m and ``r`` rad in each
    of xyz and rpy."""
    root = ET.fromstring(text)
    for j in root.iter("joint"):
        if j.get("type") == "fixed":
            continue
        o = j.find("origin")
        if o is None:
            o = ET.SubElement(j, "origin")
        xyz = np.array([float(v) for v in o.get("xyz", "0 0 0").split()]) + rng.uniform(-t, t, 3)
        rpy = np.array([float(v) for v in o.get("rpy", "0 0 0").split()]) + rng.uniform(-r, r, 3)
        o.set("xyz", " ".join(repr(float(v)) for v in xyz))
        o.set("rpy", " ".join(repr(float(v)) for v in rpy))
    return ET.tostring(root, encoding="unicode")


def kinematic_urdf(text: str) -> str:
    """The URDF without visual and collision geometry (identification needs none)."""
    root = ET.fromstring(text)
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for g in link.findall(tag):
                link.remove(g)
    return ET.tostring(root, encoding="unicode")


def random_pose(rng: np.random.Generator, t: float, r: float) -> np.ndarray:
    """A pose with translation up to ``t`` and rotation up to ``r`` per component."""
    m = np.eye(4)
    m[:3, :3] = rpy_matrix(*rng.uniform(-r, r, 3))
    m[:3, 3] = rng.uniform(-t, t, 3)
    return m


def cell(urdf_text: str, seed: int, tip: str | None = None) -> tuple[rotcal.Robot, rotcal.Robot]:
    """(nominal, truth): the nominal robot in a tracker frame with an off-axis tool, and the
    same robot with perturbed joint origins, base and tool."""
    rng = np.random.default_rng(seed)
    base = np.eye(4)
    base[:3, :3] = rpy_matrix(0.0, 0.0, 0.7)
    base[:3, 3] = [1.5, -0.4, 0.2]
    tool = np.eye(4)
    tool[:3, 3] = [0.03, -0.02, 0.1]
    nominal = rotcal.Robot.from_urdf_string(urdf_text, tip=tip).with_base(base).with_tool(tool)
    truth = (
        rotcal.Robot.from_urdf_string(perturbed_urdf(urdf_text, rng, 1e-3, 1e-3), tip=tip)
        .with_base(base @ random_pose(rng, 3e-3, 3e-3))
        .with_tool(tool @ random_pose(rng, 1e-3, 1e-3))
    )
    return nominal, truth


def configs(robot: rotcal.Robot, n: int, seed: int) -> np.ndarray:
    """Random configurations within 90 % of the limits (within +-3 rad for unbounded joints)."""
    lo = np.maximum(robot.lower_limits, -3.0)
    hi = np.minimum(robot.upper_limits, 3.0)
    mid, half = (lo + hi) / 2, 0.45 * (hi - lo)
    return np.random.default_rng(seed).uniform(mid - half, mid + half, size=(n, robot.dof))


def validation_rms(a: rotcal.Robot, b: rotcal.Robot, qs: np.ndarray) -> float:
    """RMS TCP position distance between two models over ``qs``."""
    d = a.fk_batch(qs)[:, :3, 3] - b.fk_batch(qs)[:, :3, 3]
    return float(np.sqrt(np.mean(np.sum(d * d, axis=1))))


def test_urdf_robot_perturbed_in_six_dof_is_recovered_from_positions() -> None:
    nominal, truth = cell(ROTCAL6_URDF.read_text(), 1)
    sigma = 10e-6
    qs = configs(nominal, 80, 2)
    rng = np.random.default_rng(3)
    measured = truth.fk_batch(qs)[:, :3, 3] + rng.normal(0.0, sigma, (80, 3))
    res = identify_robot(nominal, qs, measured, position_noise=sigma)
    assert res.converged and res.warnings == [], (res.stop_reason, res.warnings)
    assert res.before["position"]["rms"] > 2e-3
    assert abs(res.noise_ratio - 1.0) < 0.2
    fresh = configs(nominal, 200, 4)
    val = validation_rms(res.robot, truth, fresh)
    assert val < 3 * sigma * np.sqrt(3), val
    assert validation_rms(nominal, truth, fresh) > 100 * val
    # The identified robot is a real Robot: names and limits kept, FK reproduces the fit.
    assert res.robot.joint_names == nominal.joint_names
    fit = np.sqrt(np.mean(np.sum((res.robot.fk_batch(qs)[:, :3, 3] - measured) ** 2, axis=1)))
    assert fit == pytest.approx(res.after["position"]["rms"], rel=1e-9)
    assert len(res.estimated) == len(res.values) == len(res.std) == res.identifiability["rank"]
    assert "joint_3 rz" in res.estimated  # the offset between parallel axes 2 and 3
    assert res.screws.shape == (6, 6)
    np.testing.assert_allclose(np.linalg.norm(res.screws[:, :3], axis=1), 1.0, atol=1e-12)


def test_ur5_from_example_robot_data_with_full_poses() -> None:
    urdf = erd_robots() / "ur_description" / "urdf" / "ur5_robot.urdf"
    if not urdf.is_file():
        pytest.skip(f"{urdf} is not in this example-robot-data release")
    nominal, truth = cell(kinematic_urdf(urdf.read_text()), 5, tip="tool0")
    sp, sr = 10e-6, 20e-6
    qs = configs(nominal, 60, 6)
    rng = np.random.default_rng(7)
    poses = truth.fk_batch(qs)
    for m in poses:
        m[:3, 3] += rng.normal(0.0, sp, 3)
        w = rng.normal(0.0, sr, 3)
        m[:3, :3] = axis_angle(w / np.linalg.norm(w), np.linalg.norm(w)) @ m[:3, :3]
    res = identify_robot(nominal, qs, poses=poses, position_noise=sp, orientation_noise=sr)
    assert res.converged and res.warnings == [], (res.stop_reason, res.warnings)
    assert res.identifiability["rank"] == 30
    fresh = configs(nominal, 200, 8)
    assert validation_rms(res.robot, truth, fresh) < 3 * sp * np.sqrt(3)
    ra, rb = res.robot.fk_batch(fresh)[:, :3, :3], truth.fk_batch(fresh)[:, :3, :3]
    cos = (np.einsum("nij,nij->n", ra, rb) - 1) / 2
    angles = np.arccos(np.clip(cos, -1, 1))
    assert np.sqrt(np.mean(angles**2)) < 3 * sr * np.sqrt(3)


def _urdf_chain(text: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """(origin 4x4, axis) of every joint of a serial URDF from its root, movable or not
    (axis None for fixed)."""
    root = ET.fromstring(text)
    joints = {j.find("parent").get("link"): j for j in root.iter("joint")}
    children = {j.find("child").get("link") for j in root.iter("joint")}
    link = next(l.get("name") for l in root.iter("link") if l.get("name") not in children)
    chain = []
    while link in joints:
        j = joints[link]
        o = j.find("origin")
        m = np.eye(4)
        m[:3, :3] = rpy_matrix(*[float(v) for v in o.get("rpy", "0 0 0").split()])
        m[:3, 3] = [float(v) for v in o.get("xyz", "0 0 0").split()]
        axis = None
        if j.get("type") != "fixed":
            axis = np.array([float(v) for v in j.find("axis").get("xyz").split()])
            axis /= np.linalg.norm(axis)
        chain.append((m, axis))
        link = j.find("child").get("link")
    return chain


def test_agrees_with_an_independent_scipy_least_squares_fit() -> None:
    optimize = pytest.importorskip("scipy.optimize")
    text = ROTCAL6_URDF.read_text()
    nominal, truth = cell(text, 11)
    sigma = 20e-6
    qs = configs(nominal, 50, 12)
    measured = truth.fk_batch(qs)[:, :3, 3] + np.random.default_rng(13).normal(0.0, sigma, (50, 3))
    chain = _urdf_chain(text)
    movable = [k for k, (_, a) in enumerate(chain) if a is not None]
    base0, tool0 = nominal.base, nominal.tool

    def increment(x: np.ndarray) -> np.ndarray:
        m = np.eye(4)
        m[:3, :3] = rpy_matrix(*x[3:])
        m[:3, 3] = x[:3]
        return m

    def rotations(axis: np.ndarray, angles: np.ndarray) -> np.ndarray:
        """(M, 4, 4) homogeneous rotations about ``axis`` (Rodrigues)."""
        k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        s, c = np.sin(angles)[:, None, None], np.cos(angles)[:, None, None]
        r = np.tile(np.eye(4), (len(angles), 1, 1))
        r[:, :3, :3] = np.eye(3) + s * k + (1 - c) * (k @ k)
        return r

    def predict(x: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Independent model, all configurations (M, n) at once: base, each joint origin and
        the tool point, each with its own six (three for the tool point) additive parameters."""
        t = np.tile(base0 @ increment(x[0:6]), (len(q), 1, 1))
        for k, (origin, axis) in enumerate(chain):
            t = t @ origin
            if axis is not None:
                i = movable.index(k)
                t = t @ increment(x[6 + 6 * i : 12 + 6 * i]) @ rotations(axis, q[:, i])
        tip = np.append(tool0[:3, 3] + x[-3:], 1.0)
        return (t @ tip)[:, :3]

    def residual(x: np.ndarray) -> np.ndarray:
        return (measured - predict(x, qs)).ravel()

    x0 = np.zeros(6 + 6 * len(movable) + 3)
    ref = optimize.least_squares(residual, x0, method="trf", x_scale="jac", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    ours = identify_robot(nominal, qs, measured)
    assert ours.converged
    cost_ref = float(np.sum(ref.fun**2))
    cost_ours = float(np.sum((ours.robot.fk_batch(qs)[:, :3, 3] - measured) ** 2))
    assert cost_ours == pytest.approx(cost_ref, rel=1e-6)
    # Both optima predict the same TCP on fresh configurations, far below the noise.
    fresh = configs(nominal, 50, 14)
    theirs = predict(ref.x, fresh)
    diff = np.linalg.norm(ours.robot.fk_batch(fresh)[:, :3, 3] - theirs, axis=1)
    assert diff.max() < 0.05 * sigma, diff.max()


def test_gravity_compliance_is_identified() -> None:
    nominal, truth = cell(ROTCAL6_URDF.read_text(), 21)
    compliance = np.array([0.0, 4e-5, 4e-5, 1e-4, 1e-4, 0.0])
    sigma = 5e-6
    qs = configs(nominal, 120, 22)
    tau = -np.array([rotcal.dynamics.gravity_torque(nominal, q) for q in qs])
    measured = truth.fk_batch(qs + compliance * tau)[:, :3, 3]
    measured += np.random.default_rng(23).normal(0.0, sigma, measured.shape)
    res = identify_robot(nominal, qs, measured, position_noise=sigma, compliance=True)
    assert res.converged and res.warnings == [], res.warnings
    for j in (1, 2):
        k = res.estimated.index(f"joint_{j + 1} compliance")
        assert abs(res.values[k] - compliance[j]) < 4 * res.std[k]
        assert res.compliance[j] == pytest.approx(compliance[j], rel=0.05)
    fresh = configs(nominal, 100, 24)
    tau = -np.array([rotcal.dynamics.gravity_torque(nominal, q) for q in fresh])
    err = res.predict(fresh)[:, :3, 3] - truth.fk_batch(fresh + compliance * tau)[:, :3, 3]
    assert np.sqrt(np.mean(np.sum(err**2, axis=1))) < 3 * sigma * np.sqrt(3)


def test_degenerate_data_warn_or_raise_by_name() -> None:
    nominal, truth = cell(ROTCAL6_URDF.read_text(), 31)
    rng = np.random.default_rng(32)
    centre = (np.maximum(nominal.lower_limits, -3.0) + np.minimum(nominal.upper_limits, 3.0)) / 2
    tiny = centre + rng.uniform(-5e-4, 5e-4, (60, 6))
    measured = truth.fk_batch(tiny)[:, :3, 3]
    with pytest.warns(UserWarning) as caught:
        res = identify_robot(nominal, tiny, measured)
    assert any("joint_coverage: joint 'joint_1'" in str(w.message) for w in caught)
    assert len(caught) == len(res.warnings) == 7
    assert any(w.startswith("condition_number") for w in res.warnings)
    with pytest.raises(RotcalValueError, match="joint_coverage"):
        identify_robot(nominal, tiny, measured, strict=True)
    one = np.tile(centre, (60, 1))
    one[:, 1] = configs(nominal, 60, 33)[:, 1]
    with pytest.warns(UserWarning) as caught:
        identify_robot(nominal, one, truth.fk_batch(one)[:, :3, 3])
    named = sorted(str(w.message).split("'")[1] for w in caught if "joint_coverage" in str(w.message))
    assert named == ["joint_1", "joint_3", "joint_4", "joint_5", "joint_6"]
    qs = configs(nominal, 40, 34)
    good = truth.fk_batch(qs)[:, :3, 3]
    with pytest.raises(RotcalError, match="millimetres"):
        identify_robot(nominal, qs, good * 1000.0)
    for bad in (0.0, 1.0, -1e-6, float("nan")):
        with pytest.raises(RotcalValueError, match="rank_tolerance"):
            identify_robot(nominal, qs, good, rank_tolerance=bad)
    with pytest.raises(RotcalValueError, match="position noise"):
        identify_robot(nominal, qs, good, position_noise=-1.0)
    with pytest.raises(RotcalValueError, match="weight"):
        identify_robot(nominal, qs, good, weights=np.zeros(40))
    with pytest.raises(RotcalValueError, match="exactly one"):
        identify_robot(nominal, qs)
    none = identify_robot(nominal, qs, good, max_iterations=0)
    assert not none.converged and "nothing was fitted" in none.stop_reason
    assert none.after == none.before
    # The model's identifiability: positions cannot see the tool's rotation.
    rep = model_identifiability(nominal, qs)
    assert rep["fixed"]["tool rx"] == [] and rep["rank"] == 27


def test_ball_bar_distances_and_pickling() -> None:
    nominal, truth = cell(ROTCAL6_URDF.read_text(), 41)
    a, b = configs(nominal, 120, 42), configs(nominal, 120, 43)
    d = np.linalg.norm(truth.fk_batch(a)[:, :3, 3] - truth.fk_batch(b)[:, :3, 3], axis=1)
    res = identify_robot(nominal, a, distances=d, q_other=b, weights=np.ones(120))
    assert res.converged and "distance" in res.after and "position" not in res.after
    assert res.after["distance"]["rms"] < 1e-9 < res.before["distance"]["rms"]
    copy = pickle.loads(pickle.dumps(res))
    assert copy.estimated == res.estimated and copy.converged == res.converged
    np.testing.assert_array_equal(copy.robot.fk_batch(a), res.robot.fk_batch(a))
    with pytest.raises(RotcalValueError, match="q_other"):
        identify_robot(nominal, a, distances=d)


def test_o1_selected_poses_respect_the_world_and_beat_random_ones() -> None:
    nominal, _ = cell(ROTCAL6_URDF.read_text(), 51)
    candidates = configs(nominal, 300, 52)
    idx, o1 = select_poses(nominal, candidates, 15, seed=3)
    assert len(set(idx.tolist())) == 15
    rng = np.random.default_rng(53)
    rand_o1 = []
    for _ in range(5):
        pick = rng.choice(len(candidates), 15, replace=False)
        rand_o1.append(select_poses(nominal, candidates[pick], 15, max_passes=0)[1])
    assert o1 > max(rand_o1)
    # Same seed, same selection.
    assert np.array_equal(select_poses(nominal, candidates, 15, seed=3)[0], idx)
    world = rotcal.plan.World(nominal.with_base(np.eye(4)).with_tool(np.eye(4)), rotcal.data.scene("three_workstations"))
    valid = world.is_valid_batch(candidates)
    if valid.all():
        pytest.skip("no candidate collides in this scene")
    idx, _ = select_poses(nominal, candidates, 10, world=world)
    assert valid[idx].all()


def test_dh_identify_is_honest_too(robot: rotcal.Robot) -> None:
    """The D-H entry point: warnings by name, no panic on a bad rank tolerance, and
    max_iterations=0 is not a success."""
    from rotcal.calib import identify

    rng = np.random.default_rng(61)
    tiny = rng.uniform(-5e-4, 5e-4, (40, 6)) + 0.2
    with pytest.warns(UserWarning, match="joint_coverage"):
        res = identify(robot, tiny, robot.fk_batch(tiny)[:, :3, 3])
    assert sum(w.startswith("joint_coverage") for w in res.warnings) == 6
    qs = configs(robot, 40, 62)
    good = robot.fk_batch(qs)[:, :3, 3]
    for bad in (1.0, 2.0, 0.0, -1.0):
        with pytest.raises(RotcalValueError, match="rank_tolerance"):
            identify(robot, qs, good, rank_tolerance=bad)
    none = identify(robot, qs, good, max_iterations=0)
    assert not none.converged and none.iterations == 0
    assert identify(robot, qs, good).converged
