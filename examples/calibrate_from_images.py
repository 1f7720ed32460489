"""Calibrate a camera and a nine-point pixel -> robot map from rendered images.

    python3 examples/calibrate_from_images.py [--quick]

1. Intrinsics: a ChArUco board is rendered in several tilted views by a camera with known
   intrinsics and lens distortion; the ChArUco corners are detected and cv2.calibrateCamera
   recovers the camera (compared with the truth).
2. Nine-point calibration (paper section 3.1.1): a 3 x 3 ArUco board lies on the robot's work
   plane under a fixed camera looking down; the nine marker centres are detected (ordered by
   marker id), fitted to the marks' robot coordinates, and the map then locates the markers of
   the board moved elsewhere on the plane (compared with their true robot coordinates).
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from rotcal import calib, vision


def rot(axis: int, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    i, j = [k for k in range(3) if k != axis]
    r = np.eye(3)
    r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
    return r


def view(board: object, angles: tuple[float, float, float], distance: float) -> np.ndarray:
    """Camera <- board with the board centre on the optical axis."""
    centre = np.asarray(board.getRightBottomCorner(), dtype=float) / 2  # type: ignore[attr-defined]
    pose = np.eye(4)
    pose[:3, :3] = rot(0, angles[0]) @ rot(1, angles[1]) @ rot(2, angles[2])
    pose[:3, 3] = [0.0, 0.0, distance] - pose[:3, :3] @ centre
    return pose


def intrinsics(quick: bool) -> None:
    k = np.array([[900.0, 0.0, 401.3], [0.0, 905.0, 297.8], [0.0, 0.0, 1.0]])
    dist = np.array([-0.12, 0.08, 0.0005, -0.0003, 0.0])
    board = vision.charuco_board((9, 7), 0.02, 0.015)
    rng = np.random.default_rng(0)
    images = []
    for _ in range(5 if quick else 12):
        angles = (rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-0.3, 0.3))
        images.append(vision.render_board(board, k, view(board, angles, rng.uniform(0.35, 0.5)), (600, 800), dist_coeffs=dist))
    cal = vision.calibrate_intrinsics(images, board)
    print(f"intrinsics from {len(images)} ChArUco views: RMS reprojection {cal.rms:.4f} px")
    for name, got, true in [("fx", cal.camera_matrix[0, 0], k[0, 0]), ("fy", cal.camera_matrix[1, 1], k[1, 1]),
                            ("cx", cal.camera_matrix[0, 2], k[0, 2]), ("cy", cal.camera_matrix[1, 2], k[1, 2]),
                            ("k1", cal.dist_coeffs[0], dist[0]), ("k2", cal.dist_coeffs[1], dist[1])]:
        print(f"  {name}: {got:10.4f} (true {true:10.4f})")
    print(f"  as a rotcal camera: {cal.camera()}")


def on_plane(board: object, x: float, y: float, yaw: float) -> np.ndarray:
    """Robot <- board lying on the plane z = 0, centred at (x, y), turned by ``yaw``."""
    centre = np.asarray(board.getRightBottomCorner(), dtype=float) / 2  # type: ignore[attr-defined]
    t = np.eye(4)
    t[:3, :3] = rot(2, yaw) @ rot(0, np.pi)
    t[:3, 3] = np.array([x, y, 0.0]) - t[:3, :3] @ centre
    return t


def nine_point() -> None:
    k = np.array([[1200.0, 0.0, 639.5], [0.0, 1180.0, 479.5], [0.0, 0.0, 1.0]])
    # Camera <- robot: 0.35 m above (0.55, 0.05), looking down, turned by 0.3 rad.
    r = rot(0, np.pi) @ rot(2, 0.3)
    camera = np.eye(4)
    camera[:3, :3] = r.T
    camera[:3, 3] = -r.T @ np.array([0.55, 0.05, 0.35])
    board = vision.aruco_grid_board(marker_length=0.02, separation=0.01)
    marks = vision.marker_centres(board)

    def robot_xy(placement: np.ndarray) -> np.ndarray:
        return (placement[:3, :3] @ marks.T).T[:, :2] + placement[:2, 3]

    placed = on_plane(board, 0.55, 0.05, 0.2)
    pixels = vision.detect_aruco_marks(vision.render_board(board, k, camera @ placed, (960, 1280)))
    fit = calib.fit_nine_point(pixels, robot_xy(placed))
    print(f"nine-point fit: RMS residual {1e3 * fit.rms:.5f} mm, mirrored axes: {fit.is_reflection}")
    moved = on_plane(board, 0.56, 0.04, -0.15)
    found = fit.apply(vision.detect_aruco_marks(vision.render_board(board, k, camera @ moved, (960, 1280))))
    error_mm = 1e3 * np.linalg.norm(found - robot_xy(moved), axis=1)
    print(f"moved board: robot coordinates of 9 markers within {error_mm.max():.4f} mm of the truth")


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="fewer calibration views")
    args = parser.parse_args(argv)
    intrinsics(args.quick)
    nine_point()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
