"""OpenCV glue for the cell's cameras: a synthetic renderer of calibration marks, mark
detection with sub-pixel centroids, board pose by ``solvePnP`` and depth images to point
clouds.

Conventions: pixel coordinates are ``(u, v)`` = (column, row) with the centre of the top-left
pixel at ``(0, 0)``; ``camera_matrix`` is OpenCV's 3x3 pinhole matrix ``[[fx, 0, cx], [0, fy, cy],
[0, 0, 1]]`` (no skew); poses are (4, 4) homogeneous matrices, ``camera <- object``; lengths in metres.

Needs OpenCV (``pip install "rotcal[vision]"``, which installs ``opencv-python-headless``).
"""

from __future__ import annotations

import importlib.util
from typing import Optional

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._rotcal import RotcalError

if importlib.util.find_spec("cv2") is None:
    raise ImportError("rotcal.vision needs OpenCV: pip install 'rotcal[vision]' (opencv-python-headless)")

import cv2  # noqa: E402

__all__ = [
    "board_pose",
    "depth_to_point_cloud",
    "detect_marks",
    "order_grid",
    "project_points",
    "render_marks",
]


def _camera(camera_matrix: ArrayLike) -> NDArray[np.float64]:
    k = np.asarray(camera_matrix, dtype=np.float64)
    if k.shape != (3, 3) or not np.all(np.isfinite(k)):
        raise RotcalError(f"camera matrix: expected a finite (3, 3) array, got shape {k.shape}")
    if k[0, 1] != 0 or k[1, 0] != 0 or k[2, 0] != 0 or k[2, 1] != 0 or k[2, 2] != 1:
        raise RotcalError(
            "camera matrix: expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (OpenCV's pinhole model has no skew)"
        )
    return k


def _points(points: ArrayLike, dim: int, what: str) -> NDArray[np.float64]:
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != dim or not np.all(np.isfinite(p)):
        raise RotcalError(f"{what}: expected a finite (N, {dim}) array, got shape {p.shape}")
    return p


def _distortion(dist_coeffs: Optional[ArrayLike]) -> NDArray[np.float64]:
    return np.zeros(5) if dist_coeffs is None else np.asarray(dist_coeffs, dtype=np.float64).ravel()


def project_points(
    points: ArrayLike,
    camera_matrix: ArrayLike,
    pose: ArrayLike,
    dist_coeffs: Optional[ArrayLike] = None,
) -> NDArray[np.float64]:
    """Pixel coordinates ``(N, 2)`` of object points ``(N, 3)`` seen by a camera at ``pose``
    (camera <- object, (4, 4)), with optional OpenCV distortion coefficients."""
    p = _points(points, 3, "object points")
    t = np.asarray(pose, dtype=np.float64)
    if t.shape != (4, 4):
        raise RotcalError(f"pose: expected a (4, 4) homogeneous matrix, got shape {t.shape}")
    rvec, _ = cv2.Rodrigues(t[:3, :3])
    uv, _ = cv2.projectPoints(p, rvec, t[:3, 3], _camera(camera_matrix), _distortion(dist_coeffs))
    return np.asarray(uv, dtype=np.float64).reshape(-1, 2)


def render_marks(
    centers: ArrayLike,
    image_size: tuple[int, int],
    radius: float,
    background: int = 230,
    foreground: int = 20,
    supersample: int = 8,
) -> NDArray[np.uint8]:
    """A grey ``uint8`` image of ``(height, width)`` with a dark disc of ``radius`` pixels at each
    ``(u, v)`` of ``centers`` (N, 2), anti-aliased by ``supersample``² samples per pixel.

    Marks are drawn as discs in the image plane at their (projected) centres; the perspective
    distortion of a mark's shape is not modelled.
    """
    c = _points(centers, 2, "mark centres")
    height, width = image_size
    if radius <= 0 or supersample < 1:
        raise RotcalError("render_marks: radius must be positive and supersample at least 1")
    coverage = np.zeros((height, width))
    offsets = (np.arange(supersample) + 0.5) / supersample - 0.5
    for u, v in c:
        u0, u1 = max(int(np.floor(u - radius)) - 1, 0), min(int(np.ceil(u + radius)) + 2, width)
        v0, v1 = max(int(np.floor(v - radius)) - 1, 0), min(int(np.ceil(v + radius)) + 2, height)
        if u0 >= u1 or v0 >= v1:
            continue
        su = np.arange(u0, u1)[:, None] + offsets[None, :]  # (cols, s) sample abscissae
        sv = np.arange(v0, v1)[:, None] + offsets[None, :]  # (rows, s) sample ordinates
        inside = (sv[:, None, :, None] - v) ** 2 + (su[None, :, None, :] - u) ** 2 <= radius**2
        coverage[v0:v1, u0:u1] = np.maximum(coverage[v0:v1, u0:u1], inside.mean(axis=(2, 3)))
    image = background + (foreground - background) * coverage
    return np.clip(np.rint(image), 0, 255).astype(np.uint8)


def order_grid(points: ArrayLike, rows: int, cols: int) -> NDArray[np.float64]:
    """Orders ``rows * cols`` image points of a grid row by row (top to bottom), each row left to
    right. The grid's rows must run roughly horizontally in the image (tilted by well under
    the angle between neighbouring rows)."""
    p = _points(points, 2, "grid points")
    if len(p) != rows * cols:
        raise RotcalError(f"order_grid: expected {rows * cols} points, got {len(p)}")
    by_row = p[np.argsort(p[:, 1], kind="stable")].reshape(rows, cols, 2)
    return np.stack([r[np.argsort(r[:, 0], kind="stable")] for r in by_row]).reshape(-1, 2)


def detect_marks(
    image: ArrayLike,
    rows: int = 3,
    cols: int = 3,
    min_area: int = 12,
) -> NDArray[np.float64]:
    """Sub-pixel centroids ``(rows * cols, 2)`` of dark round marks on a light background,
    ordered as :func:`order_grid` does (the nine-point calibration's default is 3 x 3).

    Marks are segmented with Otsu's threshold; each centroid is weighted by how much darker
    than the background each pixel around the mark is, which is exact for anti-aliased marks.
    Raises :class:`rotcal.RotcalError` when the number of marks found differs.
    """
    img = np.asarray(image)
    if img.ndim == 3 and img.shape[2] in (3, 4):
        img = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY if img.shape[2] == 3 else cv2.COLOR_BGRA2GRAY)
    if img.ndim != 2 or img.dtype != np.uint8:
        raise RotcalError(f"detect_marks: expected a uint8 grey or BGR image, got {img.dtype} {img.shape}")
    threshold, binary = cv2.threshold(img, 0, 255, cv2.THRESH_BINARY_INV | cv2.THRESH_OTSU)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(binary, connectivity=8)
    marks = [i for i in range(1, count) if stats[i, cv2.CC_STAT_AREA] >= min_area]
    if len(marks) != rows * cols:
        raise RotcalError(f"detect_marks: expected {rows * cols} marks, found {len(marks)}")
    background = float(np.median(img[binary == 0]))
    centres = []
    for i in marks:
        x, y, w, h = (int(stats[i, k]) for k in (cv2.CC_STAT_LEFT, cv2.CC_STAT_TOP, cv2.CC_STAT_WIDTH, cv2.CC_STAT_HEIGHT))
        x0, y0 = max(x - 2, 0), max(y - 2, 0)
        patch = img[y0 : y + h + 2, x0 : x + w + 2].astype(np.float64)
        own = labels[y0 : y + h + 2, x0 : x + w + 2]
        weight = np.clip(background - patch, 0.0, None) * ((own == i) | (own == 0))
        vs, us = np.mgrid[y0 : y0 + patch.shape[0], x0 : x0 + patch.shape[1]]
        centres.append([np.sum(weight * us) / weight.sum(), np.sum(weight * vs) / weight.sum()])
    return order_grid(centres, rows, cols)


def board_pose(
    object_points: ArrayLike,
    image_points: ArrayLike,
    camera_matrix: ArrayLike,
    dist_coeffs: Optional[ArrayLike] = None,
) -> NDArray[np.float64]:
    """Pose of a board (camera <- board, (4, 4)) from its points ``(N, 3)`` in the board frame and
    their pixels ``(N, 2)``, by ``cv2.solvePnP`` (IPPE for planar boards, N >= 4)."""
    obj = _points(object_points, 3, "object points")
    img = _points(image_points, 2, "image points")
    if len(obj) != len(img) or len(obj) < 4:
        raise RotcalError(f"board_pose: need as many image as object points, at least 4 (got {len(obj)}, {len(img)})")
    planar = bool(np.allclose(obj[:, 2], 0.0))
    flags = cv2.SOLVEPNP_IPPE if planar else cv2.SOLVEPNP_ITERATIVE
    ok, rvec, tvec = cv2.solvePnP(obj, img, _camera(camera_matrix), _distortion(dist_coeffs), flags=flags)
    if not ok:
        raise RotcalError("board_pose: solvePnP found no pose")
    pose = np.eye(4)
    pose[:3, :3] = cv2.Rodrigues(rvec)[0]
    pose[:3, 3] = tvec.ravel()
    return pose


def depth_to_point_cloud(
    depth: ArrayLike,
    camera_matrix: ArrayLike,
    depth_scale: float = 1.0,
) -> NDArray[np.float64]:
    """Points ``(N, 3)`` in the camera frame from a depth image (``depth * depth_scale`` metres
    along the optical axis per pixel), row by row; pixels with no depth (0, negative or
    non-finite) are left out. Lens distortion is not undone."""
    d = np.asarray(depth, dtype=np.float64) * depth_scale
    if d.ndim != 2:
        raise RotcalError(f"depth image: expected a 2-D array, got shape {d.shape}")
    k = _camera(camera_matrix)
    v, u = np.nonzero(np.isfinite(d) & (d > 0))
    z = d[v, u]
    x = (u - k[0, 2]) * z / k[0, 0]
    y = (v - k[1, 2]) * z / k[1, 1]
    return np.column_stack([x, y, z])
