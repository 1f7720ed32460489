"""ArUco / ChArUco boards through rotcal.vision: perspective renders with a known camera ->
detection against the projected truth -> nine-point fit -> robot coordinates; intrinsic
calibration from board images against the rendering camera; board pose by solvePnP.

Measured on these renders (OpenCV 5.1): ChArUco corners within 0.03 px without lens
distortion (up to 0.16 px with the strong distortion of the calibration test, where the
edges are bent), ArUco marker centres within 0.05 px."""

from __future__ import annotations

import numpy as np
import pytest

from rotcal import RotcalError, calib

pytest.importorskip("cv2", reason="rotcal.vision needs OpenCV (the 'vision' extra)")
from rotcal import vision  # noqa: E402

K = np.array([[1200.0, 0.0, 639.5], [0.0, 1180.0, 479.5], [0.0, 0.0, 1.0]])
SIZE = (960, 1280)


def rot(axis: int, angle: float) -> np.ndarray:
    """3x3 rotation about coordinate axis 0, 1 or 2."""
    c, s = np.cos(angle), np.sin(angle)
    i, j = [k for k in range(3) if k != axis]
    r = np.eye(3)
    r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
    return r


def view(board: object, tilt_x: float, tilt_y: float, spin: float, distance: float) -> np.ndarray:
    """Camera <- board with the board's centre on the optical axis at ``distance``."""
    centre = np.asarray(board.getRightBottomCorner(), dtype=float) / 2  # type: ignore[attr-defined]
    r = rot(0, tilt_x) @ rot(1, tilt_y) @ rot(2, spin)
    pose = np.eye(4)
    pose[:3, :3] = r
    pose[:3, 3] = np.array([0.0, 0.0, distance]) - r @ centre
    return pose


VIEWS = [(0.0, 0.0, 0.0, 0.5), (0.3, -0.2, 0.1, 0.5), (-0.4, 0.3, -0.2, 0.6), (0.1, 0.1, 0.5, 0.8)]


@pytest.mark.parametrize("angles", VIEWS)
def test_charuco_corners_within_a_tenth_of_a_pixel(angles: tuple[float, float, float, float]) -> None:
    board = vision.charuco_board()
    pose = view(board, *angles)
    image = vision.render_board(board, K, pose, SIZE)
    ids, pixels = vision.detect_charuco_corners(image, board)
    assert len(ids) == 24  # every interior corner of the 7 x 5 board
    truth = vision.project_points(np.asarray(board.getChessboardCorners(), dtype=float)[ids], K, pose)
    assert np.max(np.linalg.norm(pixels - truth, axis=1)) < 0.05


@pytest.mark.parametrize("angles", VIEWS)
def test_aruco_marker_centres(angles: tuple[float, float, float, float]) -> None:
    board = vision.aruco_grid_board()
    pose = view(board, *angles)
    image = vision.render_board(board, K, pose, SIZE)
    centres = vision.detect_aruco_marks(image)
    truth = vision.project_points(vision.marker_centres(board), K, pose)
    assert np.max(np.linalg.norm(centres - truth, axis=1)) < 0.1
    corners = vision.detect_aruco_markers(image)
    obj = np.asarray(board.getObjPoints(), dtype=float)
    for i in range(9):
        np.testing.assert_allclose(corners[i], vision.project_points(obj[i], K, pose), atol=0.1)


def _on_plane(board: object, x: float, y: float, yaw: float) -> np.ndarray:
    """Robot <- board: the board lying on the robot's work plane z = 0 with its centre at
    (x, y), turned by ``yaw`` (board z into the table, its y axis mirrored against the robot's)."""
    centre = np.asarray(board.getRightBottomCorner(), dtype=float) / 2  # type: ignore[attr-defined]
    t = np.eye(4)
    t[:3, :3] = rot(2, yaw) @ rot(0, np.pi)
    t[:3, 3] = np.array([x, y, 0.0]) - t[:3, :3] @ centre
    return t


def _camera_over(centre: tuple[float, float]) -> np.ndarray:
    """Camera <- robot: 0.35 m above ``centre``, looking straight down, turned by 0.3 rad."""
    r = rot(0, np.pi) @ rot(2, 0.3)
    pose = np.eye(4)
    pose[:3, :3] = r.T
    pose[:3, 3] = -r.T @ np.array([centre[0], centre[1], 0.35])
    return pose


def _robot_xy(robot_board: np.ndarray, points: np.ndarray) -> np.ndarray:
    return (robot_board[:3, :3] @ points.T).T[:, :2] + robot_board[:2, 3]


@pytest.mark.parametrize("kind", ["aruco", "charuco"])
def test_nine_point_round_trip(kind: str) -> None:
    """Rendered board -> nine ordered marks -> nine-point fit -> robot coordinates of fresh
    board points in a second image within 0.05 mm of the truth."""
    camera = _camera_over((0.55, 0.05))
    if kind == "aruco":
        board = vision.aruco_grid_board(marker_length=0.02, separation=0.01)
        marks = vision.marker_centres(board)

        def detect(image: np.ndarray) -> np.ndarray:
            return vision.detect_aruco_marks(image)

    else:
        board = vision.charuco_board()
        ids = [row * 6 + col for row in (0, 2, 3) for col in (0, 3, 5)]
        marks = np.asarray(board.getChessboardCorners(), dtype=float)[ids]

        def detect(image: np.ndarray) -> np.ndarray:
            return vision.detect_charuco_marks(image, board, ids)

    placed = _on_plane(board, 0.55, 0.05, 0.2)
    image = vision.render_board(board, K, camera @ placed, SIZE)
    found = detect(image)
    truth_px = vision.project_points(marks, K, camera @ placed)
    assert np.max(np.linalg.norm(found - truth_px, axis=1)) < 0.1
    fit = calib.fit_nine_point(found, _robot_xy(placed, marks))
    # The board moved and turned on the plane: its marks are fresh points for the map.
    moved = _on_plane(board, 0.56, 0.04, -0.15)
    again = detect(vision.render_board(board, K, camera @ moved, SIZE))
    error_mm = 1e3 * np.linalg.norm(fit.apply(again) - _robot_xy(moved, marks), axis=1)
    assert error_mm.max() < 0.05, error_mm


def test_intrinsic_calibration_recovers_the_camera() -> None:
    k = np.array([[900.0, 0.0, 401.3], [0.0, 905.0, 297.8], [0.0, 0.0, 1.0]])
    dist = np.array([-0.12, 0.08, 0.0005, -0.0003, 0.0])
    size = (600, 800)
    board = vision.charuco_board((9, 7), 0.02, 0.015)
    rng = np.random.default_rng(0)
    images, poses = [], []
    for _ in range(7):
        angles = (rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-0.3, 0.3), rng.uniform(0.35, 0.5))
        pose = view(board, *angles)
        images.append(vision.render_board(board, k, pose, size, dist_coeffs=dist))
        poses.append(pose)
    cal = vision.calibrate_intrinsics(images, board)
    # Stated tolerances: focal lengths and principal point within 1 px, k1 within 0.01, p1 and
    # p2 within 5e-4 (measured: 0.4 px, 0.07 px, 0.007, 1e-4), RMS reprojection below 0.05 px.
    assert cal.rms < 0.05
    np.testing.assert_allclose(cal.camera_matrix, k, atol=1.0)
    assert abs(cal.dist_coeffs[0] - dist[0]) < 0.01
    np.testing.assert_allclose(cal.dist_coeffs[2:4], dist[2:4], atol=5e-4)
    assert cal.image_size == (800, 600) and cal.points_per_view == [48] * 7
    # Board poses per view, and the result as a rotcal camera.
    assert np.linalg.norm(cal.poses[0][:3, 3] - poses[0][:3, 3]) < 1e-3
    cam = cal.camera()
    assert cam.size == (800, 600)
    np.testing.assert_allclose(cam.camera_matrix, cal.camera_matrix)
    with pytest.raises(RotcalError, match="at least 3 views"):
        vision.calibrate_intrinsics(images[:2], board)


def test_board_pose_from_charuco_points() -> None:
    board = vision.charuco_board()
    pose = view(board, 0.25, -0.3, 0.4, 0.55)
    obj, px = vision.detect_board(vision.render_board(board, K, pose, SIZE), board)
    assert obj.shape == (24, 3) and px.shape == (24, 2)
    estimate = vision.board_pose(obj, px, K)
    assert np.linalg.norm(estimate[:3, 3] - pose[:3, 3]) < 2e-4
    cos = (np.trace(estimate[:3, :3].T @ pose[:3, :3]) - 1) / 2
    assert np.degrees(np.arccos(np.clip(cos, -1, 1))) < 0.05
    grid = vision.aruco_grid_board()
    obj, px = vision.detect_board(vision.render_board(grid, K, view(grid, 0.2, 0.1, 0.0, 0.5), SIZE), grid)
    assert obj.shape == (36, 3)


def test_board_errors() -> None:
    board = vision.aruco_grid_board()
    image = vision.render_board(board, K, view(board, 0.0, 0.0, 0.0, 0.5), SIZE)
    with pytest.raises(RotcalError, match=r"markers \[9\] not found"):
        vision.detect_aruco_marks(image, ids=range(10))
    with pytest.raises(RotcalError, match="unknown dictionary"):
        vision.aruco_dictionary("DICT_9X9_1")
    with pytest.raises(RotcalError, match="behind the camera"):
        vision.render_board(board, K, view(board, 0.0, 0.0, 0.0, -0.5), SIZE)
    blank = np.full((100, 100), 255, np.uint8)
    ids, px = vision.detect_charuco_corners(blank, vision.charuco_board())
    assert ids.shape == (0,) and px.shape == (0, 2)
    with pytest.raises(RotcalError, match="corners"):
        vision.detect_charuco_marks(blank, vision.charuco_board(), [0])
