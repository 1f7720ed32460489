"""Calibration through the Python API, on synthetic data with known truth."""

from __future__ import annotations

import numpy as np
import pytest

import rotcal
from rotcal import calib


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q @ np.diag(np.sign(np.diag(r)))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1
    return q


def homogeneous(r: np.ndarray, t: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = t
    return m


def test_nine_point_recovers_a_mirrored_affine_map() -> None:
    truth = np.array([[0.0, -2e-4, 0.6], [-2.1e-4, 0.0, 0.1]])  # swapped and mirrored axes
    grid = np.array([[u, v] for u in (200.0, 1000.0, 1800.0) for v in (300.0, 1024.0, 1700.0)])
    robot = grid @ truth[:, :2].T + truth[:, 2]
    fit = calib.fit_nine_point(grid, robot)
    assert fit.rms < 1e-12 and fit.max < 1e-12
    np.testing.assert_allclose(fit.matrix[:2], truth, atol=1e-12)
    assert fit.is_reflection
    np.testing.assert_allclose(fit.apply(grid), robot, atol=1e-12)
    np.testing.assert_allclose(fit.apply_inverse(robot), grid, atol=1e-6)
    # One gross outlier: RANSAC names it.
    bad = robot.copy()
    bad[4] += [0.01, -0.02]
    robust = calib.fit_nine_point(grid, bad, robust="ransac", threshold=1e-5, seed=3)
    assert list(np.flatnonzero(~robust.inliers)) == [4]
    with pytest.raises(rotcal.RotcalError, match="collinear|line"):
        calib.fit_nine_point(grid[[0, 3, 6]], robot[[0, 3, 6]])
    with pytest.raises(rotcal.RotcalError, match="model"):
        calib.fit_nine_point(grid, robot, model="cubic")


def test_pivot_calibration_recovers_tool_and_point() -> None:
    rng = np.random.default_rng(4)
    tool = np.array([0.01, -0.02, 0.15])
    point = np.array([0.5, 0.2, 0.1])
    flanges = []
    for _ in range(10):
        r = random_rotation(rng)
        flanges.append(homogeneous(r, point - r @ tool))
    result = calib.pivot_calibration(np.stack(flanges))
    np.testing.assert_allclose(result["tool_offset"], tool, atol=1e-9)
    np.testing.assert_allclose(result["pivot_point"], point, atol=1e-9)
    assert result["rms"] < 1e-9 and result["warnings"] == [] and not result["weak"]
    assert result["dof"] == 3 * 10 - 6 and result["coverage_factor"] > 1.0
    with pytest.raises(rotcal.RotcalError):
        calib.pivot_calibration(np.stack(flanges[:3]))


def test_pivot_calibration_warns_on_weak_poses() -> None:
    rng = np.random.default_rng(6)
    tool = np.array([0.0, 0.0, 0.12])
    point = np.array([0.5, 0.0, 0.3])
    flanges = []
    for _ in range(4):
        r = random_rotation(rng)
        flanges.append(homogeneous(r, point - r @ tool + rng.normal(0.0, 5e-5, 3)))
    with pytest.warns(UserWarning, match="only 4 poses"):
        result = calib.pivot_calibration(np.stack(flanges))
    assert result["weak"] and result["dof"] == 6
    # Six degrees of freedom: the Student-t factor for 99.73 % at 3 sigma is about 1.63.
    assert 1.5 < result["coverage_factor"] < 1.8
    # sigma = k * sqrt(SSE / (3n - 6)) * sqrt(diag((A^T A)^-1)) with A = [R_i, -I] stacked.
    a = np.concatenate([np.hstack([f[:3, :3], -np.eye(3)]) for f in flanges])
    diag = np.sqrt(np.diag(np.linalg.inv(a.T @ a)))
    sigma = np.sqrt(np.sum(result["residuals"] ** 2) / 6.0)
    np.testing.assert_allclose(result["residual_sigma"], sigma, rtol=1e-9)
    np.testing.assert_allclose(result["tool_offset_std"], result["coverage_factor"] * sigma * diag[:3], rtol=1e-6)
    np.testing.assert_allclose(result["pivot_point_std"], result["coverage_factor"] * sigma * diag[3:], rtol=1e-6)
    bad = np.stack(flanges)
    bad[1, 0, 3] = np.nan
    with pytest.raises(rotcal.RotcalError, match="finite"):
        calib.pivot_calibration(bad)


@pytest.mark.parametrize("method", ["tsai_lenz", "park_martin", "daniilidis"])
def test_hand_eye_recovers_x(method: str) -> None:
    rng = np.random.default_rng(5)
    x = homogeneous(random_rotation(rng), np.array([0.03, -0.01, 0.08]))  # gripper <- camera
    target = homogeneous(random_rotation(rng), np.array([0.6, 0.1, 0.0]))  # base <- target
    robot_poses, target_poses = [], []
    for _ in range(8):
        h = homogeneous(random_rotation(rng), rng.uniform(-0.3, 0.3, size=3) + [0.5, 0.0, 0.5])
        robot_poses.append(h)
        target_poses.append(np.linalg.inv(x) @ np.linalg.inv(h) @ target)  # camera <- target
    r = calib.hand_eye_calibration(np.stack(robot_poses), np.stack(target_poses), method=method)
    np.testing.assert_allclose(r["x"], x, atol=1e-9)
    assert r["translation_rms"] < 1e-9
    with pytest.raises(rotcal.RotcalError, match="setup"):
        calib.hand_eye_calibration(np.stack(robot_poses), np.stack(target_poses), setup="eye_on_hand")


def test_camera_round_trip_and_depth() -> None:
    cam = calib.Camera.paper_local()
    assert cam.size == (2048, 2048)
    assert abs(cam.camera_matrix[0, 0] - 9e-3 / 3.45e-6) < 1e-6
    pts = np.array([[0.01, -0.02, 0.5], [-0.03, 0.01, 0.8]])
    px = cam.project(pts)
    back = np.stack([cam.unproject(px[i : i + 1], pts[i, 2])[0] for i in range(2)])
    np.testing.assert_allclose(back, pts, atol=1e-12)
    distorted = calib.Camera(1000.0, 1000.0, 320.0, 240.0, 640, 480, distortion=(-0.1, 0.01, 1e-4, -1e-4, 0.0))
    px = distorted.project(pts)
    np.testing.assert_allclose(distorted.unproject(px[:1], 0.5)[0], pts[0], atol=1e-9)
    depth = np.full((480, 640), 0.7)
    depth[0, 0] = 0.0
    cloud = distorted.depth_to_point_cloud(depth)
    assert cloud.shape == (480 * 640 - 1, 3)
    np.testing.assert_allclose(cloud[:, 2], 0.7)
    with pytest.raises(rotcal.RotcalError):
        distorted.depth_to_point_cloud(np.zeros((10, 10)))
    with pytest.raises(rotcal.RotcalError, match="focal"):
        calib.Camera(-1.0, 1.0, 0.0, 0.0, 10, 10)
