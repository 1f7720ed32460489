"""Bad input becomes a rotcal.RotcalError with a message naming the problem (a
RotcalValueError, RotcalTypeError or RotcalFileNotFoundError, each also the built-in kind), and
array-likes that numpy can turn into real numbers are converted, never a crash."""

from __future__ import annotations

import numpy as np
import pytest

import rotcal
from rotcal import RotcalError

Q = np.array([0.1, -0.2, 0.3, -0.4, 0.5, -0.6])


def test_each_error_is_a_rotcal_error_and_the_built_in_of_its_kind(tmp_path) -> None:
    for cls, builtin in [
        (rotcal.RotcalValueError, ValueError),
        (rotcal.RotcalTypeError, TypeError),
        (rotcal.RotcalFileNotFoundError, FileNotFoundError),
    ]:
        assert issubclass(cls, RotcalError) and issubclass(cls, builtin), cls.__mro__
        assert cls.__module__ == "rotcal"
    assert not issubclass(RotcalError, (ValueError, TypeError, OSError))

    with pytest.raises(rotcal.RotcalValueError, match="expected 6 values"):
        rotcal.robots.rotcal6().fk([0.0])
    with pytest.raises(ValueError):
        rotcal.robots.rotcal6().fk([0.0])
    with pytest.raises(rotcal.RotcalTypeError, match="joint vector"):
        rotcal.robots.rotcal6().fk(["a"] * 6)
    with pytest.raises(rotcal.RotcalTypeError, match="'a' must be a number"):
        rotcal.Robot.from_mdh([{"a": "x", "d": 0.0, "alpha": 0.0}])

    missing = tmp_path / "absent"
    for load in [
        lambda: rotcal.Robot.from_urdf(missing.with_suffix(".urdf")),
        lambda: rotcal.Robot.from_toml(missing.with_suffix(".toml")),
        lambda: rotcal.pointcloud.TriangleMesh.read(missing.with_suffix(".stl")),
        lambda: rotcal.pointcloud.read_point_cloud(missing.with_suffix(".ply")),
        lambda: rotcal.plan.World(rotcal.robots.rotcal6(), missing.with_suffix(".toml")),
    ]:
        with pytest.raises(FileNotFoundError, match="absent") as caught:
            load()
        assert isinstance(caught.value, rotcal.RotcalFileNotFoundError)
        assert "no such file" in str(caught.value)
    with pytest.raises(RotcalError, match="not a regular file"):
        rotcal.Robot.from_urdf(tmp_path)


@pytest.mark.parametrize("method", ["fk", "link_poses", "jacobian", "manipulability", "within_limits"])
def test_wrong_length(robot: rotcal.Robot, method: str) -> None:
    with pytest.raises(RotcalError, match="joint vector: expected 6 values, got 5"):
        getattr(robot, method)(np.zeros(5))


@pytest.mark.parametrize("method", ["fk", "link_poses", "jacobian", "manipulability"])
def test_nan_and_inf(robot: rotcal.Robot, method: str) -> None:
    q = Q.copy()
    q[3] = np.nan
    with pytest.raises(RotcalError, match="non-finite joint vector at index 3"):
        getattr(robot, method)(q)
    q[3] = np.inf
    with pytest.raises(RotcalError, match="non-finite"):
        getattr(robot, method)(q)


def test_fk_frame_errors(robot: rotcal.Robot) -> None:
    with pytest.raises(RotcalError, match="unknown frame 'nope'"):
        robot.fk_frame(Q, "nope")
    with pytest.raises(RotcalError, match="non-finite"):
        robot.fk_frame(np.full(6, np.nan), "link_2")


@pytest.mark.parametrize(
    "bad, message",
    [
        (np.zeros((2, 3)), r"expected a 1-D array, got shape \(2, 3\)"),
        (np.float64(1.0), r"expected a 1-D array, got shape \(\)"),
        (np.array(["a"] * 6), "expected real numbers, got an array of dtype <U1"),
        (["0.1"] * 6, "expected real numbers"),
        ("abcdef", "expected real numbers"),
        (np.zeros(6, dtype=complex), "dtype complex128"),
        (np.zeros(6, dtype=bool), "dtype bool"),
        (None, "dtype object"),
        ([object()] * 6, "dtype object"),
        ([[1.0, 2.0], [3.0]], "not a numeric array"),
        ({"a": 1}, "joint vector"),
    ],
)
def test_bad_joint_vectors(robot: rotcal.Robot, bad: object, message: str) -> None:
    with pytest.raises(RotcalError, match=message):
        robot.fk(bad)


def test_array_likes_are_converted(robot: rotcal.Robot) -> None:
    expected = robot.fk(Q)
    wide = np.zeros((6, 3))
    wide[:, 1] = Q
    reversed_view = Q[::-1].copy()[::-1]
    readonly = Q.copy()
    readonly.flags.writeable = False
    for like in [list(Q), tuple(Q), wide[:, 1], reversed_view, readonly,
                 Q.astype(">f8")]:
        np.testing.assert_array_equal(robot.fk(like), expected)
    np.testing.assert_allclose(robot.fk(Q.astype(np.float32)), expected, atol=1e-6)
    ints = np.array([1, 0, 0, -1, 1, 2])
    for like in [ints, ints.astype(np.int32), ints.tolist(), ints.astype(np.uint8).clip(0)]:
        np.testing.assert_array_equal(robot.fk(like), robot.fk(np.asarray(like, dtype=float)))


def test_batch_shapes_and_layouts(robot: rotcal.Robot) -> None:
    qs = np.random.default_rng(1).uniform(-1, 1, size=(7, 6))
    expected = robot.fk_batch(qs)
    for like in [np.asfortranarray(qs), np.repeat(qs, 2, axis=0)[::2], np.hstack([qs, qs])[:, :6], qs.tolist()]:
        np.testing.assert_array_equal(robot.fk_batch(like), expected)
    with pytest.raises(RotcalError, match=r"joint batch: expected shape \(N, 6\), got \(7, 5\)"):
        robot.fk_batch(qs[:, :5])
    with pytest.raises(RotcalError, match=r"expected shape \(N, 6\), got \(6,\)"):
        robot.fk_batch(Q)
    with pytest.raises(RotcalError, match=r"got \(7, 6, 1\)"):
        robot.fk_batch(qs[..., None])
    bad = qs.copy()
    bad[4, 2] = np.nan
    with pytest.raises(RotcalError, match="non-finite"):
        robot.fk_batch(bad)
    with pytest.raises(RotcalError, match="dtype <U"):
        robot.fk_batch(np.full((2, 6), "x"))


def test_jacobian_frame_name(robot: rotcal.Robot) -> None:
    with pytest.raises(RotcalError, match="'world' or 'local', got 'base'"):
        robot.jacobian(Q, "base")
    with pytest.raises(RotcalError, match="unknown frame 'x'"):
        robot.frame_jacobian(Q, "x")


@pytest.mark.parametrize(
    "bad, message",
    [
        (np.eye(3), r"tool: expected a \(4, 4\) homogeneous matrix, got shape \(3, 3\)"),
        (np.diag([1.0, 1.0, 2.0, 1.0]), "not a rotation"),
        (np.diag([1.0, 1.0, -1.0, 1.0]), "not a rotation"),
        (np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]), "bottom row"),
        (np.full((4, 4), np.nan), "bottom row|non-finite"),
        (np.where(np.eye(4) == 1, 1.0, 0.0) + np.pad(np.full((3, 1), np.inf), ((0, 1), (3, 0))), "non-finite"),
        (np.full((4, 4), "a"), "dtype <U1"),
    ],
)
def test_bad_poses(robot: rotcal.Robot, bad: object, message: str) -> None:
    with pytest.raises(RotcalError, match=message):
        robot.with_tool(bad)


def test_pose_inputs_accept_lists_and_views(robot: rotcal.Robot) -> None:
    t = np.eye(4)
    t[:3, 3] = [0.1, 0.2, 0.3]
    np.testing.assert_array_equal(robot.with_tool(t.tolist()).tool, t)
    np.testing.assert_array_equal(robot.with_base(np.asfortranarray(t)).base, t)
    with pytest.raises(RotcalError, match="base: expected a \\(4, 4\\)"):
        robot.with_base(np.eye(4)[:3])


def test_with_tip_unknown(robot: rotcal.Robot) -> None:
    with pytest.raises(RotcalError, match="unknown frame 'flange'"):
        robot.with_tip("flange")


def test_missing_files(tmp_path) -> None:
    with pytest.raises(RotcalError, match="cannot read"):
        rotcal.Robot.from_urdf(tmp_path / "absent.urdf")
    with pytest.raises(RotcalError, match="absent.toml"):
        rotcal.Robot.from_toml(tmp_path / "absent.toml")


def test_malformed_files(tmp_path) -> None:
    urdf = tmp_path / "broken.urdf"
    urdf.write_text("<robot name='x'><link name='a'></robot>")
    with pytest.raises(RotcalError, match="broken.urdf"):
        rotcal.Robot.from_urdf(urdf)
    toml = tmp_path / "broken.toml"
    toml.write_text("name = 'x'\nconvention = 'sideways'\n")
    with pytest.raises(RotcalError, match="broken.toml"):
        rotcal.Robot.from_toml(toml)


URDF_WITH_MESH = """<?xml version="1.0"?>
<robot name="two">
  <link name="base"/>
  <link name="arm">
    <collision><geometry><mesh filename="package://nowhere/meshes/arm.stl"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/><origin xyz="0 0 0.5"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
</robot>
"""


def test_missing_mesh_policy(tmp_path) -> None:
    urdf = tmp_path / "two.urdf"
    urdf.write_text(URDF_WITH_MESH)
    with pytest.raises(RotcalError, match="missing mesh 'package://nowhere/meshes/arm.stl' of link 'arm'"):
        rotcal.Robot.from_urdf(urdf, package_dirs=[tmp_path], strict=True)
    with pytest.raises(RotcalError, match="missing mesh 'package://nowhere/meshes/arm.stl' of link 'arm'"):
        rotcal.Robot.from_urdf(urdf, package_dirs=[tmp_path], skip_missing_meshes=False)
    with pytest.warns(UserWarning, match="collision mesh not found.*arm: package://nowhere/meshes/arm.stl"):
        r = rotcal.Robot.from_urdf(urdf, package_dirs=[tmp_path])
    assert r.joint_names == ["j1"]
    np.testing.assert_allclose(r.fk([0.0])[:3, 3], [0, 0, 0.5])
    with pytest.raises(RotcalError, match="unknown"):
        rotcal.Robot.from_urdf(urdf, skip_missing_meshes=True, tip="hand")


@pytest.mark.parametrize(
    "rows, message",
    [
        ([], "D-H"),
        ([{"a": 0.0, "alpha": 0.0}], "D-H row 1: missing key 'd'"),
        ([{"a": 0.0, "alpha": 0.0, "d": 0.1}, {"a": 0.0, "alpah": 0.0, "d": 0.1}], "D-H row 2: unknown key 'alpah'"),
        ([{"a": "x", "alpha": 0.0, "d": 0.1}], "'a' must be a number"),
        ([{"a": 0.0, "alpha": 0.0, "d": 0.1, "type": "ball"}], "'type' must be 'revolute' or 'prismatic'"),
        ([{"a": 0.0, "alpha": 0.0, "d": 0.1, "lower": 1.0, "upper": -1.0}], "lower limit 1 exceeds upper limit -1"),
        ([{"a": np.nan, "alpha": 0.0, "d": 0.1}], "non-finite parameter"),
        (np.zeros((3, 5)), r"got shape \(3, 5\)"),
        (np.zeros(4), r"got shape \(4,\)"),
        ([[0.0, 0.0, 0.1, 0.0], {"a": 0.0}], "D-H rows"),
    ],
)
def test_bad_dh_rows(rows: object, message: str) -> None:
    with pytest.raises(RotcalError, match=message):
        rotcal.Robot.from_mdh(rows)


def test_bad_dh_tool() -> None:
    with pytest.raises(RotcalError, match="tool: expected a \\(4, 4\\)"):
        rotcal.Robot.from_dh(np.zeros((2, 4)), tool=np.eye(3))
