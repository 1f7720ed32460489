"""rotcal.vision against a synthetic camera: rendered marks -> detected centroids within 0.1 px ->
board pose by solvePnP; depth image -> point cloud."""

from __future__ import annotations

import numpy as np
import pytest

import rotcal
from rotcal import RotcalError

cv2 = pytest.importorskip("cv2", reason="rotcal.vision needs OpenCV (the 'vision' extra)")
from rotcal import vision  # noqa: E402

K = np.array([[1200.0, 0.0, 639.5], [0.0, 1180.0, 479.5], [0.0, 0.0, 1.0]])
SIZE = (960, 1280)
SPACING = 0.03  # m between marks
GRID = np.array([[c * SPACING, r * SPACING, 0.0] for r in range(3) for c in range(3)])


def rot(axis: int, angle: float) -> np.ndarray:
    """3x3 rotation about coordinate axis 0, 1 or 2."""
    c, s = np.cos(angle), np.sin(angle)
    i, j = [k for k in range(3) if k != axis]
    r = np.eye(3)
    r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
    return r


def camera_from_board(tilt_x: float, tilt_y: float, spin: float, t: tuple[float, float, float]) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3] = rot(0, tilt_x) @ rot(1, tilt_y) @ rot(2, spin)
    pose[:3, 3] = t
    return pose


POSES = [
    camera_from_board(0.0, 0.0, 0.0, (-0.03, -0.03, 0.5)),
    camera_from_board(0.25, -0.15, 0.1, (-0.02, -0.04, 0.45)),
    camera_from_board(-0.2, 0.3, -0.2, (0.01, -0.02, 0.6)),
]


def test_project_points_is_the_pinhole_model() -> None:
    pose = POSES[1]
    cam = (pose[:3, :3] @ GRID.T).T + pose[:3, 3]
    expected = np.column_stack([K[0, 0] * cam[:, 0] / cam[:, 2] + K[0, 2], K[1, 1] * cam[:, 1] / cam[:, 2] + K[1, 2]])
    np.testing.assert_allclose(vision.project_points(GRID, K, pose), expected, atol=1e-9)


@pytest.mark.parametrize("pose", POSES)
def test_rendered_marks_are_detected_within_a_tenth_of_a_pixel(pose: np.ndarray) -> None:
    truth = vision.project_points(GRID, K, pose)
    image = vision.render_marks(truth, SIZE, radius=9.0)
    assert image.shape == SIZE and image.dtype == np.uint8
    found = vision.detect_marks(image)
    assert found.shape == (9, 2)
    assert np.max(np.linalg.norm(found - truth, axis=1)) < 0.1


def test_detection_with_noise_and_colour() -> None:
    truth = vision.project_points(GRID, K, POSES[2])
    image = vision.render_marks(truth, SIZE, radius=10.0).astype(float)
    image += np.random.default_rng(0).normal(scale=2.0, size=image.shape)
    grey = np.clip(np.rint(image), 0, 255).astype(np.uint8)
    bgr = np.repeat(grey[:, :, None], 3, axis=2)
    found = vision.detect_marks(bgr)
    assert np.max(np.linalg.norm(found - truth, axis=1)) < 0.1


@pytest.mark.parametrize("pose", POSES)
def test_board_pose_from_detected_marks(pose: np.ndarray) -> None:
    image = vision.render_marks(vision.project_points(GRID, K, pose), SIZE, radius=9.0)
    estimate = vision.board_pose(GRID, vision.detect_marks(image), K)
    assert np.linalg.norm(estimate[:3, 3] - pose[:3, 3]) < 1e-3  # 1 mm at 0.5 m from 9 marks
    cos = (np.trace(estimate[:3, :3].T @ pose[:3, :3]) - 1) / 2
    # a 6 cm board at 0.5 m: 0.05 px of centroid error tilts the estimate by up to ~0.6 degrees
    assert np.degrees(np.arccos(np.clip(cos, -1, 1))) < 1.0


def test_order_grid_and_detection_errors() -> None:
    truth = vision.project_points(GRID, K, POSES[0])
    shuffled = truth[np.random.default_rng(2).permutation(9)]
    np.testing.assert_array_equal(vision.order_grid(shuffled, 3, 3), truth)
    with pytest.raises(RotcalError, match="expected 9 points, got 8"):
        vision.order_grid(truth[:8], 3, 3)
    image = vision.render_marks(truth[:7], SIZE, radius=9.0)
    with pytest.raises(RotcalError, match="expected 9 marks, found 7"):
        vision.detect_marks(image)
    with pytest.raises(RotcalError, match="uint8"):
        vision.detect_marks(image.astype(float))
    with pytest.raises(RotcalError, match="at least 4"):
        vision.board_pose(GRID[:3], truth[:3], K)
    with pytest.raises(RotcalError, match="camera matrix"):
        vision.board_pose(GRID, truth, np.eye(2))


def test_depth_to_point_cloud() -> None:
    # A plane z = 0.8 + 0.1 x seen by the camera; every pixel's ray hits it at a known depth.
    h, w = 48, 64
    k = np.array([[60.0, 0.0, 31.5], [0.0, 58.0, 23.5], [0.0, 0.0, 1.0]])
    v, u = np.mgrid[0:h, 0:w].astype(float)
    ray_x = (u - k[0, 2]) / k[0, 0]
    depth = 0.8 / (1 - 0.1 * ray_x)
    depth_mm = np.rint(depth * 1000).astype(np.uint16)
    depth_mm[5, 7] = 0  # no reading
    points = vision.depth_to_point_cloud(depth_mm, k, depth_scale=1e-3)
    assert points.shape == (h * w - 1, 3)
    np.testing.assert_allclose(points[:, 2], 0.8 + 0.1 * points[:, 0], atol=1e-3)
    # every point projects back to its pixel
    uv = vision.project_points(points, k, np.eye(4))
    pixels = np.column_stack([u.ravel(), v.ravel()])
    pixels = np.delete(pixels, 5 * w + 7, axis=0)
    np.testing.assert_allclose(uv, pixels, atol=1e-9)
    skewed = k.copy()
    skewed[0, 1] = 0.5
    with pytest.raises(RotcalError, match="no skew"):
        vision.depth_to_point_cloud(depth_mm, skewed)


def test_depth_to_point_cloud_undoes_distortion_as_opencv_does() -> None:
    # One name, one behaviour: with distortion coefficients the vision helper gives
    # Camera.depth_to_point_cloud's points, and their directions are OpenCV's undistortPoints.
    h, w = 40, 52
    k = np.array([[70.0, 0.0, 25.5], [0.0, 68.0, 19.5], [0.0, 0.0, 1.0]])
    dist = np.array([-0.21, 0.05, 0.001, -0.002, 0.01])
    depth = np.full((h, w), 0.9)
    points = vision.depth_to_point_cloud(depth, k, dist_coeffs=dist)
    camera = rotcal.calib.Camera(70.0, 68.0, 25.5, 19.5, w, h, tuple(dist))
    np.testing.assert_array_equal(points, camera.depth_to_point_cloud(depth))
    v, u = np.mgrid[0:h, 0:w].astype(float)
    pixels = np.column_stack([u.ravel(), v.ravel()]).reshape(-1, 1, 2)
    rays = cv2.undistortPoints(pixels, k, dist, criteria=(cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-14)).reshape(-1, 2)
    np.testing.assert_allclose(points[:, :2] / points[:, 2:], rays, atol=1e-6)
    with pytest.raises(RotcalError, match="expected 4, 5, 8, 12 or 14 values"):
        vision.depth_to_point_cloud(depth, k, dist_coeffs=[0.1, 0.2])


def test_nine_point_round_trip_from_rendered_images() -> None:
    """Rendered image -> detected centroids (0.1 px) -> nine-point fit -> robot coordinates of
    fresh marks within 0.05 mm of the truth (fixed camera looking down at the work plane)."""
    from rotcal import calib

    # Camera 0.35 m above the plane, looking down (image axes mirrored against the robot's),
    # turned by 0.3 rad about the vertical.
    centre = np.array([0.55, 0.05, 0.35])
    r = rot(0, np.pi) @ rot(2, 0.3)
    pose = np.eye(4)
    pose[:3, :3] = r.T
    pose[:3, 3] = -r.T @ centre
    robot_xy = np.array([[0.55 + c * SPACING, 0.05 + rr * SPACING] for rr in (-1, 0, 1) for c in (-1, 0, 1)])
    marks = np.column_stack([robot_xy, np.zeros(9)])
    truth_px = vision.project_points(marks, K, pose)
    found = vision.detect_marks(vision.render_marks(truth_px, SIZE, radius=9.0))
    # Match detections to marks by the nearest projected truth (detection order is the image's).
    order = [int(np.argmin(np.linalg.norm(truth_px - f, axis=1))) for f in found]
    assert sorted(order) == list(range(9))
    assert np.max(np.linalg.norm(found - truth_px[order], axis=1)) < 0.1
    fit = calib.fit_nine_point(found, robot_xy[order])
    assert fit.is_reflection
    # Fresh marks elsewhere in the calibrated area, detected in a second image.
    test_xy = np.array([[0.55 + dx, 0.05 + dy] for dy in (-0.02, 0.0, 0.025) for dx in (-0.025, 0.01, 0.02)])
    test_px = vision.project_points(np.column_stack([test_xy, np.zeros(9)]), K, pose)
    detected = vision.detect_marks(vision.render_marks(test_px, SIZE, radius=9.0))
    idx = [int(np.argmin(np.linalg.norm(test_px - d, axis=1))) for d in detected]
    error_mm = 1e3 * np.linalg.norm(fit.apply(detected) - test_xy[idx], axis=1)
    assert error_mm.max() < 0.05, error_mm
