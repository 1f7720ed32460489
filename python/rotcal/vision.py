"""OpenCV glue for the cell's cameras: synthetic renderers of calibration marks and of ArUco /
ChArUco boards seen in perspective, mark detection with sub-pixel centroids (circle grids,
ArUco markers, ChArUco corners) in the order the nine-point calibration needs, intrinsic
calibration from board images (``cv2.calibrateCamera``), board pose by ``solvePnP`` and depth
images to point clouds.

ArUco and ChArUco use the OpenCV >= 4.7 detector classes ``cv2.aruco.ArucoDetector`` and
``cv2.aruco.CharucoDetector``. Board frames are OpenCV's: origin at the board's top-left
corner, x to the right, y down the printed board, z into it; lengths in metres.

Images: the detectors take grey or BGR(A) images of ``uint8`` or ``uint16`` (Mono12 / Mono16
cameras). OpenCV's detectors see a ``uint16`` image as 8 bits by its actual bit depth ``b``,
the bit length of its largest value (at least 8): ``value >> (b - 8)``, the top 8 of ``b``
bits, so a 12-bit image with values up to 4095 maps onto 0..255 like a full 16-bit one.
Sub-pixel steps (mark centroids, edge refinement) use the full-depth values; ``uint8`` images
are processed as before.

Conventions: pixel coordinates are ``(u, v)`` = (column, row) with the centre of the top-left
pixel at ``(0, 0)``; ``camera_matrix`` is OpenCV's 3x3 pinhole matrix ``[[fx, 0, cx], [0, fy, cy],
[0, 0, 1]]`` (no skew); poses are (4, 4) homogeneous matrices, ``camera <- object``; lengths in metres.

Needs OpenCV (``pip install "rotcal[vision]"``, which installs ``opencv-python-headless``).
"""

from __future__ import annotations

import importlib.util
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any, Optional, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._rotcal import Camera, RotcalValueError

if importlib.util.find_spec("cv2") is None:
    raise ImportError("rotcal.vision needs OpenCV: pip install 'rotcal[vision]' (opencv-python-headless)")

import cv2  # noqa: E402

__all__ = [
    "IntrinsicCalibration",
    "aruco_dictionary",
    "aruco_grid_board",
    "board_pose",
    "calibrate_intrinsics",
    "charuco_board",
    "depth_to_point_cloud",
    "detect_aruco_marks",
    "detect_aruco_markers",
    "detect_board",
    "detect_charuco_corners",
    "detect_charuco_marks",
    "detect_marks",
    "marker_centres",
    "order_grid",
    "project_points",
    "render_board",
    "render_marks",
]


def _camera(camera_matrix: ArrayLike) -> NDArray[np.float64]:
    k = np.asarray(camera_matrix, dtype=np.float64)
    if k.shape != (3, 3) or not np.all(np.isfinite(k)):
        raise RotcalValueError(f"camera matrix: expected a finite (3, 3) array, got shape {k.shape}")
    if k[0, 1] != 0 or k[1, 0] != 0 or k[2, 0] != 0 or k[2, 1] != 0 or k[2, 2] != 1:
        raise RotcalValueError(
            "camera matrix: expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (OpenCV's pinhole model has no skew)"
        )
    return k


def _points(points: ArrayLike, dim: int, what: str) -> NDArray[np.float64]:
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != dim or not np.all(np.isfinite(p)):
        raise RotcalValueError(f"{what}: expected a finite (N, {dim}) array, got shape {p.shape}")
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
        raise RotcalValueError(f"pose: expected a (4, 4) homogeneous matrix, got shape {t.shape}")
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
        raise RotcalValueError("render_marks: radius must be positive and supersample at least 1")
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
        raise RotcalValueError(f"order_grid: expected {rows * cols} points, got {len(p)}")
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

    Marks are segmented with Otsu's threshold (on the 8-bit view of a ``uint16`` image, see
    the module docs); each centroid is weighted by how much darker than the background each
    pixel around the mark is (full-depth values), which is exact for anti-aliased marks.
    Raises :class:`rotcal.RotcalError` when the number of marks found differs.
    """
    img = _grey_image(image, "detect_marks")
    threshold, binary = cv2.threshold(_to_uint8(img), 0, 255, cv2.THRESH_BINARY_INV | cv2.THRESH_OTSU)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(binary, connectivity=8)
    marks = [i for i in range(1, count) if stats[i, cv2.CC_STAT_AREA] >= min_area]
    if len(marks) != rows * cols:
        raise RotcalValueError(f"detect_marks: expected {rows * cols} marks, found {len(marks)}")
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
        raise RotcalValueError(f"board_pose: need as many image as object points, at least 4 (got {len(obj)}, {len(img)})")
    planar = bool(np.allclose(obj[:, 2], 0.0))
    flags = cv2.SOLVEPNP_IPPE if planar else cv2.SOLVEPNP_ITERATIVE
    ok, rvec, tvec = cv2.solvePnP(obj, img, _camera(camera_matrix), _distortion(dist_coeffs), flags=flags)
    if not ok:
        raise RotcalValueError("board_pose: solvePnP found no pose")
    pose = np.eye(4)
    pose[:3, :3] = cv2.Rodrigues(rvec)[0]
    pose[:3, 3] = tvec.ravel()
    return pose


def depth_to_point_cloud(
    depth: ArrayLike,
    camera_matrix: ArrayLike,
    depth_scale: float = 1.0,
    dist_coeffs: Optional[ArrayLike] = None,
) -> NDArray[np.float64]:
    """Points ``(N, 3)`` in the camera frame from a depth image (``depth * depth_scale`` metres
    along the optical axis per pixel), row by row; pixels with no depth (0, negative or
    non-finite) are left out. With ``dist_coeffs`` (OpenCV's 4, 5, 8, 12 or 14 coefficients)
    lens distortion is undone. One implementation with :meth:`rotcal.Camera.depth_to_point_cloud`: this builds
    that camera from the matrix and calls it."""
    d = np.asarray(depth, dtype=np.float64) * depth_scale
    if d.ndim != 2:
        raise RotcalValueError(f"depth image: expected a 2-D array, got shape {d.shape}")
    k = _camera(camera_matrix)
    dist = None if dist_coeffs is None else np.asarray(dist_coeffs, dtype=np.float64).ravel()
    height, width = d.shape
    camera = Camera.from_opencv(k, dist, (width, height))
    return camera.depth_to_point_cloud(d)


# --- ArUco / ChArUco boards ---------------------------------------------------------------

Board = Any
"""An OpenCV board: ``cv2.aruco.GridBoard`` or ``cv2.aruco.CharucoBoard`` (or any ``cv2.aruco.Board``)."""

DictionaryName = Union[str, int]


def aruco_dictionary(name: DictionaryName = "DICT_4X4_50") -> Any:
    """The predefined ArUco dictionary ``name`` (e.g. ``"DICT_4X4_50"``, ``"DICT_5X5_100"`` or the
    ``cv2.aruco`` constant)."""
    if isinstance(name, str):
        code = getattr(cv2.aruco, name, None)
        if not isinstance(code, int) or not name.startswith("DICT_"):
            raise RotcalValueError(f"aruco_dictionary: unknown dictionary '{name}'")
        name = code
    return cv2.aruco.getPredefinedDictionary(name)


def aruco_grid_board(
    rows: int = 3,
    cols: int = 3,
    marker_length: float = 0.02,
    separation: float = 0.01,
    dictionary: DictionaryName = "DICT_4X4_50",
    first_id: int = 0,
) -> Any:
    """A ``rows x cols`` grid of ArUco markers (ids from ``first_id``, row by row from the top
    left) of side ``marker_length`` with ``separation`` between them (m): the ArUco version of
    the nine-point calibration's 3 x 3 marks."""
    if rows < 1 or cols < 1 or not (marker_length > 0 and separation >= 0):
        raise RotcalValueError("aruco_grid_board: need rows, cols >= 1, marker_length > 0, separation >= 0")
    ids = np.arange(first_id, first_id + rows * cols, dtype=np.int32)
    return cv2.aruco.GridBoard((cols, rows), marker_length, separation, aruco_dictionary(dictionary), ids)


def charuco_board(
    squares: tuple[int, int] = (7, 5),
    square_length: float = 0.03,
    marker_length: float = 0.022,
    dictionary: DictionaryName = "DICT_4X4_50",
) -> Any:
    """A ChArUco board of ``squares = (columns, rows)`` chessboard squares of ``square_length``
    with ArUco markers of ``marker_length`` in the white squares (m). Its chessboard corners
    (ids 0 .. (columns-1)(rows-1) - 1, row by row) are the calibration points."""
    if min(squares) < 2 or not (0 < marker_length < square_length):
        raise RotcalValueError("charuco_board: need at least 2 x 2 squares and 0 < marker_length < square_length")
    return cv2.aruco.CharucoBoard(squares, square_length, marker_length, aruco_dictionary(dictionary))


def marker_centres(board: Board) -> NDArray[np.float64]:
    """Centres ``(M, 3)`` of a board's markers in the board frame, in the order of ``board.getIds()``."""
    return np.asarray(board.getObjPoints(), dtype=np.float64).mean(axis=1)


_MAPS: dict[bytes, tuple[NDArray[np.float32], NDArray[np.float32]]] = {}


def _distortion_maps(
    k: NDArray[np.float64], dist: NDArray[np.float64], width: int, height: int
) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """For each distorted output pixel, where its undistorted ray hits the ideal image (the
    inverse of what ``cv2.initUndistortRectifyMap`` gives); the last few are cached."""
    key = k.tobytes() + dist.tobytes() + np.array([width, height]).tobytes()
    if key not in _MAPS:
        vs, us = np.mgrid[0:height, 0:width].astype(np.float64)
        grid = np.column_stack([us.ravel(), vs.ravel()]).reshape(-1, 1, 2)
        criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 50, 1e-10)
        if hasattr(cv2, "undistortPointsIter"):  # OpenCV 4
            ideal = cv2.undistortPointsIter(grid, k, dist, None, k, criteria)
        else:  # OpenCV 5 folded the iteration criteria into undistortPoints
            ideal = cv2.undistortPoints(grid, k, dist, R=None, P=k, criteria=criteria)
        ideal = np.asarray(ideal).reshape(height, width, 2)
        if len(_MAPS) >= 4:
            _MAPS.pop(next(iter(_MAPS)))
        _MAPS[key] = (ideal[..., 0].astype(np.float32), ideal[..., 1].astype(np.float32))
    return _MAPS[key]


def render_board(
    board: Board,
    camera_matrix: ArrayLike,
    pose: ArrayLike,
    image_size: tuple[int, int],
    dist_coeffs: Optional[ArrayLike] = None,
    supersample: int = 4,
    quiet_zone: float = 0.01,
    background: int = 255,
) -> NDArray[np.uint8]:
    """A grey ``uint8`` image ``(height, width)`` of ``board`` seen by a pinhole camera at ``pose``
    (camera <- board, (4, 4)), in exact perspective, on a white sheet extending ``quiet_zone``
    (m) beyond the board, elsewhere ``background``.

    The printed board (``board.generateImage`` at a resolution finer than the supersampled
    image) is mapped by the plane's homography into an image ``supersample`` times larger,
    which is block-averaged (anti-aliasing). With ``dist_coeffs`` the ideal image is then
    distorted by OpenCV's model: each output pixel samples the ideal image where its
    undistorted ray lands (iterative ``cv2.undistortPoints`` + bicubic ``cv2.remap``).
    """
    k = _camera(camera_matrix)
    t = np.asarray(pose, dtype=np.float64)
    if t.shape != (4, 4) or not np.all(np.isfinite(t)):
        raise RotcalValueError(f"pose: expected a finite (4, 4) homogeneous matrix, got shape {t.shape}")
    height, width = image_size
    if supersample < 1 or height < 1 or width < 1 or quiet_zone < 0:
        raise RotcalValueError("render_board: need a positive image size, supersample >= 1 and quiet_zone >= 0")
    extent = np.asarray(board.getRightBottomCorner(), dtype=np.float64)[:2]
    # Texture resolution: at least two texels per supersampled pixel at the board's nearest point.
    depth = (t[:3, :3] @ np.array([[0, 0, 0], [extent[0], 0, 0], [0, extent[1], 0], [extent[0], extent[1], 0]]).T).T[:, 2]
    z_min = float(np.min(depth + t[2, 3]))
    if z_min <= 0:
        raise RotcalValueError("render_board: part of the board is behind the camera")
    # A whole number of texels per millimetre: boards dimensioned in whole millimetres then
    # have every square and marker edge on a texel boundary (no resampling inside OpenCV).
    ppm = 1000.0 * np.ceil(2.0 * supersample * max(k[0, 0], k[1, 1]) / z_min / 1000.0)
    margin_px = int(np.ceil(quiet_zone * ppm))
    board_px = np.maximum(np.rint(extent * ppm).astype(int), 1)
    texture = board.generateImage((int(board_px[0]) + 2 * margin_px, int(board_px[1]) + 2 * margin_px), marginSize=margin_px)
    # texel (j, i) centre -> board (x, y): x = (j + 0.5 - margin) / ppm.
    s_map = np.array([[1 / ppm, 0, (0.5 - margin_px) / ppm], [0, 1 / ppm, (0.5 - margin_px) / ppm], [0, 0, 1]])
    a = np.array([[supersample, 0, (supersample - 1) / 2], [0, supersample, (supersample - 1) / 2], [0, 0, 1]])
    h = a @ k @ np.column_stack([t[:3, 0], t[:3, 1], t[:3, 3]]) @ s_map
    big = cv2.warpPerspective(
        texture,
        h,
        (width * supersample, height * supersample),
        flags=cv2.INTER_LINEAR,
        borderMode=cv2.BORDER_CONSTANT,
        borderValue=background,
    )
    # Block average (INTER_AREA with a whole-number factor is exactly that).
    image = cv2.resize(big.astype(np.float32), (width, height), interpolation=cv2.INTER_AREA)
    if dist_coeffs is not None and np.any(_distortion(dist_coeffs) != 0):
        map_x, map_y = _distortion_maps(k, _distortion(dist_coeffs), width, height)
        image = cv2.remap(image, map_x, map_y, cv2.INTER_CUBIC, borderMode=cv2.BORDER_CONSTANT, borderValue=background)
    return np.clip(np.rint(image), 0, 255).astype(np.uint8)


GreyImage = Union[NDArray[np.uint8], NDArray[np.uint16]]


def _grey_image(image: ArrayLike, what: str) -> GreyImage:
    """A 2-D ``uint8`` or ``uint16`` grey image (BGR and BGRA converted), C-contiguous."""
    img = np.asarray(image)
    if img.ndim == 3 and img.shape[2] in (3, 4) and img.dtype in (np.uint8, np.uint16):
        img = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY if img.shape[2] == 3 else cv2.COLOR_BGRA2GRAY)
    if img.ndim != 2 or img.dtype not in (np.uint8, np.uint16):
        raise RotcalValueError(f"{what}: expected a uint8 or uint16 grey or BGR image, got {img.dtype} {img.shape}")
    return np.ascontiguousarray(img)


def _bit_shift(img: GreyImage) -> int:
    """``b - 8`` for an image of bit depth ``b``: 0 for ``uint8``; for ``uint16`` the bit length of
    the largest value (at least 8) less 8."""
    if img.dtype == np.uint8 or img.size == 0:
        return 0
    return max(int(img.max()).bit_length(), 8) - 8


def _to_uint8(img: GreyImage) -> NDArray[np.uint8]:
    """The 8-bit view of a grey image for OpenCV's detectors: the top 8 bits of its bit depth."""
    if img.dtype == np.uint8:
        return img.astype(np.uint8, copy=False)
    return np.ascontiguousarray(img >> _bit_shift(img)).astype(np.uint8)


def _levels(img: GreyImage) -> NDArray[np.float32]:
    """Grey levels as ``float32`` on the 8-bit scale (``uint16`` divided by ``2**(b - 8)``, keeping
    the fraction): the thresholds of the sub-pixel refinement are in 8-bit grey levels."""
    levels = img.astype(np.float32)
    shift = _bit_shift(img)
    return levels / np.float32(2**shift) if shift else levels


def _grey(image: ArrayLike, what: str) -> NDArray[np.uint8]:
    """The 8-bit grey image OpenCV's detectors take (see :func:`_to_uint8`)."""
    return _to_uint8(_grey_image(image, what))


def _detector_parameters(refine: bool) -> Any:
    params = cv2.aruco.DetectorParameters()
    if refine:
        params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
        params.cornerRefinementWinSize = 4
        params.cornerRefinementMaxIterations = 100
        params.cornerRefinementMinAccuracy = 1e-3
    return params


def _edge_points(image: NDArray[np.float32], starts: NDArray[np.float64], ends: NDArray[np.float64]) -> NDArray[np.float64]:
    """Sub-pixel points of a straight step edge crossed by each segment ``starts[i] -> ends[i]``
    (one end on each side of the edge): where the bilinearly sampled intensity profile crosses
    halfway between its two ends. This is exact for a straight edge under a symmetric blur.
    Profiles without a clear step (contrast < 20 grey levels) are skipped."""
    samples = 64
    w = np.linspace(0.0, 1.0, samples)
    pts = starts[:, None, :] + w[None, :, None] * (ends - starts)[:, None, :]
    prof = cv2.remap(image, pts[..., 0].astype(np.float32), pts[..., 1].astype(np.float32), cv2.INTER_LINEAR)
    prof = prof.astype(np.float64).reshape(len(starts), samples)
    q = samples // 8
    first, last = prof[:, :q].mean(axis=1), prof[:, -q:].mean(axis=1)
    level = (first + last) / 2
    above = (prof - level[:, None]) * np.sign(last - first)[:, None] >= 0
    j = np.argmax(above, axis=1)
    rows = np.arange(len(starts))
    ok = (np.abs(last - first) >= 20) & (j > 0) & above[rows, j]
    rows, j = rows[ok], j[ok]
    lo, hi = prof[rows, j - 1], prof[rows, j]
    frac = w[j - 1] + (w[j] - w[j - 1]) * (level[rows] - lo) / (hi - lo)
    return starts[rows] + frac[:, None] * (ends[rows] - starts[rows])


def _line(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """The total-least-squares line through ``points`` (N, 2) as homogeneous coefficients."""
    mean = points.mean(axis=0)
    direction = np.linalg.svd(points - mean)[2][0]
    return np.cross([*mean, 1.0], [*(mean + direction), 1.0])


def _meet(l1: NDArray[np.float64], l2: NDArray[np.float64]) -> NDArray[np.float64]:
    x = np.cross(l1, l2)
    return x[:2] / x[2]


def _refine_quad(image: NDArray[np.float32], quad: NDArray[np.float64], border: float) -> NDArray[np.float64]:
    """Corners of a marker's outer edge from straight lines fitted to sub-pixel edge points
    (:func:`_edge_points`) along the middle 70 % of each side (away from the rounded corners),
    profiles reaching ``border`` times the side length either side of the edge (inside the
    black border, outside into the white quiet zone); adjacent lines are intersected."""
    centre = quad.mean(axis=0)
    lines = []
    for k in range(4):
        a, b = quad[k], quad[(k + 1) % 4]
        d = b - a
        length = float(np.hypot(*d))
        n = np.array([-d[1], d[0]]) / length
        if np.dot(n, (a + b) / 2 - centre) < 0:
            n = -n  # outward
        reach = max(1.5, border * length)
        base = a[None, :] + np.linspace(0.15, 0.85, max(8, int(0.7 * length)))[:, None] * d[None, :]
        edge = _edge_points(image, base - reach * n, base + reach * n)
        if len(edge) < 4:
            return quad
        lines.append(_line(edge))
    return np.array([_meet(lines[(k - 1) % 4], lines[k]) for k in range(4)])


def detect_aruco_markers(
    image: ArrayLike,
    dictionary: DictionaryName = "DICT_4X4_50",
    refine: bool = True,
) -> dict[int, NDArray[np.float64]]:
    """ArUco markers found in ``image`` (``cv2.aruco.ArucoDetector``): a dict id -> corners
    ``(4, 2)`` in OpenCV's order (top-left, top-right, bottom-right, bottom-left of the printed
    marker). With ``refine`` each corner is the intersection of straight lines fitted to
    sub-pixel points of the marker's outer edges (more accurate than corner refinement, which
    is biased at the marker's L-shaped corners)."""
    d = aruco_dictionary(dictionary)
    grey = _grey_image(image, "detect_aruco_markers")
    detector = cv2.aruco.ArucoDetector(d, _detector_parameters(refine))
    corners, ids, _ = detector.detectMarkers(_to_uint8(grey))
    if ids is None:
        return {}
    found = {int(i): np.asarray(c, dtype=np.float64).reshape(4, 2) for i, c in zip(ids.ravel(), corners)}
    if refine:
        img = _levels(grey)
        border = 0.7 / (d.markerSize + 2)  # 70 % of the black border's width
        for _ in range(2):
            found = {i: _refine_quad(img, q, border) for i, q in found.items()}
    return found


def _quad_centre(c: NDArray[np.float64]) -> NDArray[np.float64]:
    """The image of a square's centre: the intersection of the diagonals of its corners (exact
    under perspective, unlike the corners' mean)."""
    p = np.column_stack([c, np.ones(4)])
    x = np.cross(np.cross(p[0], p[2]), np.cross(p[1], p[3]))
    return x[:2] / x[2]


def detect_aruco_marks(
    image: ArrayLike,
    ids: Iterable[int] = range(9),
    dictionary: DictionaryName = "DICT_4X4_50",
) -> NDArray[np.float64]:
    """Pixel centres ``(len(ids), 2)`` of the ArUco markers ``ids``, in that order: the marks of
    the nine-point calibration when they are ArUco markers (ids identify the marks, so no grid
    ordering is needed). Each centre is the intersection of the marker's refined diagonals.
    Raises :class:`rotcal.RotcalError` naming the ids not found."""
    wanted = list(ids)
    found = detect_aruco_markers(image, dictionary)
    missing = [i for i in wanted if i not in found]
    if missing:
        raise RotcalValueError(f"detect_aruco_marks: markers {missing} not found (found {sorted(found)})")
    return np.array([_quad_centre(found[i]) for i in wanted])


def _refine_charuco(
    image: NDArray[np.float32], board: Board, ids: NDArray[np.int64], pixels: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Each ChArUco corner as the intersection of the two chessboard edge lines through it.

    The board -> image homography of the detected corners maps the edges x = X and y = Y of
    the corner's four squares (their middle 70 %) into the image; edge points are found on
    profiles across them (:func:`_edge_points`) that stay within the white margin around the
    markers, lines are fitted and intersected. Under perspective this is unbiased, unlike
    ``cornerSubPix`` on a skewed saddle (about 0.1 px at 30 degrees of tilt)."""
    if len(ids) < 4:
        return pixels
    corners = np.asarray(board.getChessboardCorners(), dtype=np.float64)[:, :2]
    obj = corners[ids]
    h, _ = cv2.findHomography(obj, pixels, 0)
    if h is None:
        return pixels
    sq = board.getSquareLength()
    reach = 0.7 * (sq - board.getMarkerLength()) / 2  # inside the white margin, board units
    along = np.linspace(0.15, 0.85, 24) * sq
    offsets = np.concatenate([-along, along])

    def to_image(p: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(cv2.perspectiveTransform(p.reshape(-1, 1, 2), h), dtype=np.float64).reshape(-1, 2)

    out = pixels.copy()
    for k, (x, y) in enumerate(obj):
        # A homography of the neighbouring corners only: lens distortion bends the board's
        # image, so a global one can miss the edges by pixels near the image border.
        near = np.argsort(np.hypot(*(obj - obj[k]).T))[:9]
        if len(near) >= 6:
            h_local, _ = cv2.findHomography(obj[near], pixels[near], 0)
            if h_local is not None:
                h = h_local
        lines = []
        for horizontal in (True, False):
            if horizontal:  # the edge y = Y: profiles along board y
                base = np.column_stack([x + offsets, np.full_like(offsets, y)])
                step = np.array([0.0, reach])
            else:
                base = np.column_stack([np.full_like(offsets, x), y + offsets])
                step = np.array([reach, 0.0])
            edge = _edge_points(image, to_image(base - step), to_image(base + step))
            if len(edge) < 8:
                break
            lines.append(_line(edge))
        if len(lines) == 2:
            out[k] = _meet(lines[0], lines[1])
    return out


def detect_charuco_corners(image: ArrayLike, board: Board) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """ChArUco corners of ``board`` found in ``image``: ``(ids (M,), pixels (M, 2))`` sorted by id
    (empty arrays when none is found). Detected by ``cv2.aruco.CharucoDetector``, then each
    corner refined as the intersection of the chessboard edge lines through it."""
    grey = _grey_image(image, "detect_charuco_corners")
    detector = cv2.aruco.CharucoDetector(board, cv2.aruco.CharucoParameters(), _detector_parameters(True))
    corners, found, _, _ = detector.detectBoard(_to_uint8(grey))
    if found is None or len(found) == 0:
        return np.zeros(0, dtype=np.int64), np.zeros((0, 2))
    raw: NDArray[np.int64] = np.asarray(found, dtype=np.int64).ravel()
    order = np.argsort(raw)
    ids, pixels = raw[order], np.asarray(corners, dtype=np.float64).reshape(-1, 2)[order]
    image_f = _levels(grey)
    for _ in range(2):
        pixels = _refine_charuco(image_f, board, ids, pixels)
    return ids, pixels


def detect_charuco_marks(image: ArrayLike, board: Board, ids: Sequence[int]) -> NDArray[np.float64]:
    """Pixels ``(len(ids), 2)`` of the ChArUco corners ``ids`` of ``board``, in that order (e.g.
    nine corners spread over the board for the nine-point calibration). Raises
    :class:`rotcal.RotcalError` naming the corners not found."""
    found_ids, pixels = detect_charuco_corners(image, board)
    where = {int(i): k for k, i in enumerate(found_ids)}
    missing = [i for i in ids if i not in where]
    if missing:
        raise RotcalValueError(f"detect_charuco_marks: corners {missing} not found")
    return pixels[[where[i] for i in ids]]


def detect_board(image: ArrayLike, board: Board) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Matched points of ``board`` in ``image``: ``(object points (N, 3) in the board frame,
    pixels (N, 2))`` — ChArUco corners for a ``CharucoBoard``, marker corners otherwise. Feed
    them to :func:`board_pose` or :func:`calibrate_intrinsics`."""
    if isinstance(board, cv2.aruco.CharucoBoard):
        ids, pixels = detect_charuco_corners(image, board)
        if len(ids) == 0:
            return np.zeros((0, 3)), np.zeros((0, 2))
        obj = np.asarray(board.getChessboardCorners(), dtype=np.float64)[ids]
        return obj, pixels
    dictionary = board.getDictionary()
    detector = cv2.aruco.ArucoDetector(dictionary, _detector_parameters(True))
    corners, marker_ids, _ = detector.detectMarkers(_grey(image, "detect_board"))
    if marker_ids is None:
        return np.zeros((0, 3)), np.zeros((0, 2))
    obj, img = board.matchImagePoints(corners, marker_ids)
    return np.asarray(obj, dtype=np.float64).reshape(-1, 3), np.asarray(img, dtype=np.float64).reshape(-1, 2)


@dataclass(frozen=True)
class IntrinsicCalibration:
    """Camera intrinsics from board images (:func:`calibrate_intrinsics`)."""

    camera_matrix: NDArray[np.float64]
    """OpenCV's ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]``."""
    dist_coeffs: NDArray[np.float64]
    """Distortion ``(k1, k2, p1, p2, k3)`` (the model of :class:`rotcal.calib.Camera`)."""
    rms: float
    """RMS reprojection error over all points, px."""
    image_size: tuple[int, int]
    """``(width, height)`` in pixels."""
    poses: list[NDArray[np.float64]] = field(default_factory=list)
    """Camera <- board pose of each image used, (4, 4)."""
    points_per_view: list[int] = field(default_factory=list)
    """Number of board points detected in each image used."""

    def camera(self) -> Camera:
        """The calibrated :class:`rotcal.calib.Camera`."""
        return Camera.from_opencv(self.camera_matrix, self.dist_coeffs, self.image_size)


def calibrate_intrinsics(
    images: Sequence[ArrayLike],
    board: Board,
    min_points: int = 8,
    fix_k3: bool = True,
) -> IntrinsicCalibration:
    """Intrinsic calibration from images of ``board`` (``cv2.calibrateCamera`` on the points of
    :func:`detect_board`): camera matrix, distortion ``(k1, k2, p1, p2, k3)`` (``k3`` held at 0
    unless ``fix_k3`` is false), RMS reprojection error and the board pose per view. Views with
    fewer than ``min_points`` points are skipped; at least three tilted views are needed to
    fix the focal length. Raises :class:`rotcal.RotcalError` when too few views remain."""
    obj_points, img_points, used = [], [], []
    size: Optional[tuple[int, int]] = None
    for k, image in enumerate(images):
        grey = _grey_image(image, f"calibrate_intrinsics image {k}")
        if size is None:
            size = (grey.shape[1], grey.shape[0])
        elif size != (grey.shape[1], grey.shape[0]):
            raise RotcalValueError(f"calibrate_intrinsics: image {k} is {grey.shape[1]}x{grey.shape[0]}, the first {size[0]}x{size[1]}")
        obj, img = detect_board(grey, board)
        if len(obj) >= min_points:
            obj_points.append(obj.astype(np.float32))
            img_points.append(img.astype(np.float32))
            used.append(len(obj))
    if size is None or len(obj_points) < 3:
        raise RotcalValueError(f"calibrate_intrinsics: need at least 3 views with {min_points} board points, got {len(obj_points)}")
    flags = cv2.CALIB_FIX_K3 if fix_k3 else 0
    criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 200, 1e-12)
    rms, matrix, d, rvecs, tvecs = cv2.calibrateCamera(obj_points, img_points, size, None, None, flags=flags, criteria=criteria)
    poses = []
    for r, t in zip(rvecs, tvecs):
        pose = np.eye(4)
        pose[:3, :3] = cv2.Rodrigues(r)[0]
        pose[:3, 3] = np.asarray(t).ravel()
        poses.append(pose)
    dist = np.zeros(5)
    flat = np.asarray(d, dtype=np.float64).ravel()
    dist[: min(5, len(flat))] = flat[:5]
    return IntrinsicCalibration(np.asarray(matrix, dtype=np.float64), dist, float(rms), size, poses, used)
