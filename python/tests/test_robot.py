"""The Robot bindings against independent numpy math: construction, properties, FK, Jacobians."""

from __future__ import annotations

import threading
from pathlib import Path

import numpy as np
import pytest
from reference_math import (
    REPO_ROOT,
    ROTCAL6_A,
    ROTCAL6_ALPHA_DEG,
    ROTCAL6_D,
    ROTCAL6_LIMITS_DEG,
    ROTCAL6_OFFSET,
    mdh_fk,
    random_pose,
    sdh_fk,
)

import rotcal
from rotcal import RotcalError

ROTCAL6_ALPHA = np.radians(ROTCAL6_ALPHA_DEG)


def test_package_exports() -> None:
    assert isinstance(rotcal.__version__, str) and rotcal.__version__
    assert issubclass(rotcal.RotcalValueError, ValueError)
    assert rotcal.Robot.__module__ == "rotcal"
    from rotcal.robots import rotcal6

    assert isinstance(rotcal6(), rotcal.Robot)


def test_rotcal6_properties(robot: rotcal.Robot) -> None:
    assert robot.name == "rotcal6"
    assert robot.dof == 6
    assert robot.joint_names == [f"joint_{i}" for i in range(1, 7)]
    assert robot.frame_names == [f"link_{i}" for i in range(7)]
    assert robot.tip == "link_6"
    np.testing.assert_allclose(robot.lower_limits, -np.radians(ROTCAL6_LIMITS_DEG))
    np.testing.assert_allclose(robot.upper_limits, np.radians(ROTCAL6_LIMITS_DEG))
    assert robot.lower_limits.dtype == np.float64
    np.testing.assert_array_equal(robot.tool, np.eye(4))
    np.testing.assert_array_equal(robot.base, np.eye(4))
    assert repr(robot) == "Robot(name='rotcal6', dof=6, tip='link_6')"


def test_rotcal6_fk_matches_modified_dh_product(robot: rotcal.Robot, configs: np.ndarray) -> None:
    for q in [np.zeros(6), *configs]:
        expected = mdh_fk(ROTCAL6_A, ROTCAL6_ALPHA, ROTCAL6_D, q + ROTCAL6_OFFSET)
        t = robot.fk(q)
        assert t.shape == (4, 4) and t.dtype == np.float64
        np.testing.assert_allclose(t, expected, atol=1e-12)


def test_fk_at_zero_is_the_paper_geometry(robot: rotcal.Robot) -> None:
    # q = 0: upper arm vertical (d1 + a2 + a3 high), forearm and flange forward a1 + d4 + d6,
    # the tool z axis pointing along world x.
    t = robot.fk([0, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(t[:3, 3], [0.150 + 0.420 + 0.080, 0.0, 0.400 + 0.450 + 0.035], atol=1e-12)
    np.testing.assert_allclose(t[:3, 2], [1.0, 0.0, 0.0], atol=1e-12)


def test_fk_batch_equals_looped_fk(robot: rotcal.Robot, configs: np.ndarray) -> None:
    batch = robot.fk_batch(configs)
    assert batch.shape == (len(configs), 4, 4) and batch.dtype == np.float64
    looped = np.stack([robot.fk(q) for q in configs])
    np.testing.assert_allclose(batch, looped, rtol=0, atol=1e-14)


def test_fk_batch_empty(robot: rotcal.Robot) -> None:
    assert robot.fk_batch(np.zeros((0, 6))).shape == (0, 4, 4)


def test_fk_batch_into_out(robot: rotcal.Robot) -> None:
    # Above the core's threading threshold, so the split batch is checked too.
    qs = np.random.default_rng(4).uniform(robot.lower_limits, robot.upper_limits, size=(5000, 6))
    out = np.full((5000, 4, 4), np.nan)
    assert robot.fk_batch(qs, out=out) is out
    np.testing.assert_allclose(out[::499], np.stack([robot.fk(q) for q in qs[::499]]), rtol=0, atol=1e-14)
    with pytest.raises(RotcalError, match="dtype float32"):
        robot.fk_batch(qs, out=np.empty((5000, 4, 4), np.float32))
    with pytest.raises(RotcalError, match=r"shape \(5000, 4, 4\), got \(9, 4, 4\)"):
        robot.fk_batch(qs, out=np.empty((9, 4, 4)))
    with pytest.raises(RotcalError, match="C-contiguous"):
        robot.fk_batch(qs, out=np.empty((5000, 4, 4))[:, :, ::-1])
    frozen = np.empty((5000, 4, 4))
    frozen.flags.writeable = False
    with pytest.raises(RotcalError, match="writeable"):
        robot.fk_batch(qs, out=frozen)


def test_fk_batch_from_threads(robot: rotcal.Robot) -> None:
    qs = np.random.default_rng(3).uniform(-1, 1, size=(2000, 6))
    expected = robot.fk_batch(qs)
    results: list[np.ndarray] = []
    threads = [threading.Thread(target=lambda: results.append(robot.fk_batch(qs))) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 4
    for r in results:
        np.testing.assert_array_equal(r, expected)


def test_link_poses_and_fk_frame(robot: rotcal.Robot, configs: np.ndarray) -> None:
    q = configs[0]
    poses = robot.link_poses(q)
    assert list(poses) == robot.frame_names
    for i, name in enumerate(robot.frame_names):
        expected = mdh_fk(ROTCAL6_A[:i], ROTCAL6_ALPHA[:i], ROTCAL6_D[:i], (q + ROTCAL6_OFFSET)[:i])
        np.testing.assert_allclose(poses[name], expected, atol=1e-12)
        np.testing.assert_allclose(robot.fk_frame(q, name), expected, atol=1e-12)


def numeric_jacobian(fk, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """World-aligned geometric Jacobian about the frame origin, by central differences."""
    t = fk(q)
    jac = np.zeros((6, len(q)))
    for i in range(len(q)):
        dq = np.zeros(len(q))
        dq[i] = h
        tp, tm = fk(q + dq), fk(q - dq)
        jac[:3, i] = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
        w = (tp[:3, :3] - tm[:3, :3]) / (2 * h) @ t[:3, :3].T
        jac[3:, i] = [w[2, 1], w[0, 2], w[1, 0]]
    return jac


def test_jacobian_world_and_local(robot: rotcal.Robot, configs: np.ndarray) -> None:
    for q in configs[:5]:
        expected = numeric_jacobian(robot.fk, q)
        jw = robot.jacobian(q)
        assert jw.shape == (6, 6)
        np.testing.assert_allclose(jw, expected, atol=1e-7)
        np.testing.assert_array_equal(robot.jacobian(q, frame="world"), jw)
        r = robot.fk(q)[:3, :3]
        local = np.vstack([r.T @ jw[:3], r.T @ jw[3:]])
        np.testing.assert_allclose(robot.jacobian(q, "local"), local, atol=1e-12)


def test_frame_jacobian(robot: rotcal.Robot, configs: np.ndarray) -> None:
    q = configs[1]
    j3 = robot.frame_jacobian(q, "link_3")
    np.testing.assert_allclose(j3, numeric_jacobian(lambda x: robot.fk_frame(x, "link_3"), q), atol=1e-7)
    np.testing.assert_array_equal(j3[:, 3:], 0.0)
    np.testing.assert_allclose(robot.frame_jacobian(q, "link_6", "local"), robot.jacobian(q, "local"), atol=1e-12)


def test_manipulability(robot: rotcal.Robot, configs: np.ndarray) -> None:
    for q in configs[:5]:
        j = robot.jacobian(q)
        assert robot.manipulability(q) == pytest.approx(np.sqrt(np.linalg.det(j @ j.T)), rel=1e-9)
    # Wrist singularity (q5 = 0): joints 4 and 6 are aligned.
    assert robot.manipulability([0.1, 0.2, 0.3, 0.4, 0.0, 0.5]) == pytest.approx(0.0, abs=1e-9)


def test_random_configuration_and_neutral(robot: rotcal.Robot) -> None:
    a = robot.random_configuration(42)
    assert a.shape == (6,)
    np.testing.assert_array_equal(a, robot.random_configuration(42))
    assert not np.array_equal(a, robot.random_configuration(43))
    for seed in range(50):
        q = robot.random_configuration(seed)
        assert np.all(q >= robot.lower_limits) and np.all(q <= robot.upper_limits)
        assert robot.within_limits(q)
    np.testing.assert_allclose(robot.neutral(), 0.5 * (robot.lower_limits + robot.upper_limits))
    assert not robot.within_limits(robot.upper_limits + 0.01)


def test_with_tool_base_tip(robot: rotcal.Robot, configs: np.ndarray) -> None:
    rng = np.random.default_rng(11)
    tool, base = random_pose(rng), random_pose(rng)
    moved = robot.with_tool(tool).with_base(base)
    np.testing.assert_allclose(moved.tool, tool, atol=1e-12)
    np.testing.assert_allclose(moved.base, base, atol=1e-12)
    np.testing.assert_array_equal(robot.tool, np.eye(4))  # the original is unchanged
    for q in configs[:5]:
        np.testing.assert_allclose(moved.fk(q), base @ robot.fk(q) @ tool, atol=1e-12)
        np.testing.assert_allclose(moved.fk_batch(q[None])[0], moved.fk(q), atol=1e-15)
    short = robot.with_tip("link_3")
    assert short.tip == "link_3"
    np.testing.assert_allclose(short.fk(configs[0]), robot.fk_frame(configs[0], "link_3"), atol=1e-12)
    np.testing.assert_array_equal(short.jacobian(configs[0])[:, 3:], 0.0)


def test_urdf_round_trip(robot: rotcal.Robot, configs: np.ndarray, tmp_path) -> None:
    text = robot.to_urdf()
    assert text.lstrip().startswith("<?xml") or text.lstrip().startswith("<robot")
    path = tmp_path / "rotcal6.urdf"
    path.write_text(text)
    loaded = rotcal.Robot.from_urdf(path, tip="link_6")
    assert loaded.joint_names == robot.joint_names
    np.testing.assert_allclose(loaded.lower_limits, robot.lower_limits)
    np.testing.assert_allclose(loaded.fk_batch(configs), robot.fk_batch(configs), atol=1e-12)
    # str paths work as well as pathlib paths
    np.testing.assert_allclose(rotcal.Robot.from_urdf(str(path)).fk(configs[0]), robot.fk(configs[0]), atol=1e-12)


def test_from_toml_is_rotcal6(robot: rotcal.Robot, configs: np.ndarray) -> None:
    loaded = rotcal.Robot.from_toml(REPO_ROOT / "data" / "rotcal6.toml")
    assert loaded.name == "rotcal6"
    np.testing.assert_array_equal(loaded.fk_batch(configs), robot.fk_batch(configs))


def test_from_mdh_dicts_and_arrays_agree(robot: rotcal.Robot, configs: np.ndarray) -> None:
    lim = np.radians(ROTCAL6_LIMITS_DEG)
    dicts = [
        {"a": a, "alpha": al, "d": d, "theta_offset": o, "lower": -l, "upper": l, "name": f"j{i}"}
        for i, (a, al, d, o, l) in enumerate(zip(ROTCAL6_A, ROTCAL6_ALPHA, ROTCAL6_D, ROTCAL6_OFFSET, lim))
    ]
    from_dicts = rotcal.Robot.from_mdh(dicts, name="arm")
    assert from_dicts.name == "arm"
    assert from_dicts.joint_names == [f"j{i}" for i in range(6)]
    np.testing.assert_allclose(from_dicts.upper_limits, lim)
    table = np.column_stack([ROTCAL6_A, ROTCAL6_ALPHA, ROTCAL6_D, ROTCAL6_OFFSET, -lim, lim])
    from_array = rotcal.Robot.from_mdh(table)
    assert from_array.name == "robot"
    assert from_array.joint_names == robot.joint_names
    np.testing.assert_allclose(from_array.lower_limits, -lim)
    unlimited = rotcal.Robot.from_mdh(table[:, :4])
    assert np.all(np.isinf(unlimited.upper_limits))
    for r in (from_dicts, from_array, unlimited):
        np.testing.assert_allclose(r.fk_batch(configs), robot.fk_batch(configs), atol=1e-12)


def test_from_mdh_offsets_tool_base_prismatic() -> None:
    rng = np.random.default_rng(5)
    a, alpha, d, off = rng.normal(size=(4, 3))
    tool, base = random_pose(rng), random_pose(rng)
    r = rotcal.Robot.from_mdh(np.column_stack([a, alpha, d, off]), tool=tool, base=base)
    q = rng.normal(size=3)
    np.testing.assert_allclose(r.fk(q), base @ mdh_fk(a, alpha, d, q + off) @ tool, atol=1e-12)
    slider = rotcal.Robot.from_mdh(
        [{"a": 0.1, "alpha": 0.0, "d": 0.2}, {"a": 0.0, "alpha": 0.5, "d": 0.3, "type": "prismatic", "theta_offset": 0.4}]
    )
    qs = np.array([0.7, 0.25])
    expected = mdh_fk([0.1, 0.0], [0.0, 0.5], [0.2, 0.3 + qs[1]], [qs[0], 0.4])
    np.testing.assert_allclose(slider.fk(qs), expected, atol=1e-12)


def test_from_dh_standard() -> None:
    rng = np.random.default_rng(9)
    a, alpha, d, off = rng.normal(size=(4, 4))
    r = rotcal.Robot.from_dh(np.column_stack([a, alpha, d, off]), name="sdh")
    assert r.dof == 4 and r.name == "sdh"
    for _ in range(5):
        q = rng.normal(size=4)
        np.testing.assert_allclose(r.fk(q), sdh_fk(a, alpha, d, q + off), atol=1e-12)
        np.testing.assert_allclose(r.jacobian(q), numeric_jacobian(r.fk, q), atol=1e-7)


def test_limits_and_model_getters_match_the_description(robot: rotcal.Robot) -> None:
    tomllib = pytest.importorskip("tomllib")
    root = Path(__file__).resolve().parents[2]
    with open(root / "data" / "rotcal6.toml", "rb") as f:
        desc = tomllib.load(f)
    joints = desc["joints"]
    np.testing.assert_array_equal(robot.velocity_limits, [j["velocity"] for j in joints])
    np.testing.assert_array_equal(robot.effort_limits, [j["effort"] for j in joints])
    masses = [j["inertial"]["mass"] for j in joints]
    assert robot.mass == pytest.approx(desc["base_inertial"]["mass"] + sum(masses))
    np.testing.assert_allclose(robot.link_masses, masses)
    dh = robot.dh_parameters
    assert dh is not None
    np.testing.assert_allclose(dh[:, 2], [j["d"] for j in joints])
    np.testing.assert_allclose(dh[:, 1], np.radians([j["alpha_deg"] for j in joints]))
    assert robot.joint_types == ["revolute"] * 6 and robot.nq == robot.nv == 6
    np.testing.assert_array_equal(robot.parents, [-1, 0, 1, 2, 3, 4])
    assert robot.joint_placements.shape == (6, 4, 4) and not robot.continuous.any()
    # A copy with other limits keeps the D-H table (identification still works on it).
    narrow = robot.with_position_limits(robot.lower_limits / 2, robot.upper_limits / 2)
    np.testing.assert_allclose(narrow.upper_limits, robot.upper_limits / 2)
    assert narrow.dh_parameters is not None
    assert robot.with_tip("link_5").dh_parameters is None
