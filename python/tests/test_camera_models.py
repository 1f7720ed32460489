"""The camera's full OpenCV distortion model (4, 5, 8, 12 and 14 coefficients) against
``cv2.projectPoints`` / ``cv2.undistortPoints``, calibration files (OpenCV FileStorage YAML and
JSON, ROS camera_info) read and written both ways, pickling, uint16 images in
:mod:`rotcal.vision`, and bad input."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

import rotcal
from rotcal.calib import Camera

K = np.array([[1210.5, 0.0, 643.25], [0.0, 1207.75, 481.5], [0.0, 0.0, 1.0]])
SIZE = (1280, 960)
LENGTHS = (4, 5, 8, 12, 14)


def random_distortion(n: int, seed: int) -> np.ndarray:
    """Realistic coefficients of an n-vector: moderate barrel distortion, small tangential,
    rational, thin-prism and tilt (about a degree) terms."""
    rng = np.random.default_rng(seed)
    d = np.zeros(14)
    d[0] = rng.uniform(-0.3, 0.05)  # k1
    d[1] = rng.uniform(-0.05, 0.15)  # k2
    d[2:4] = rng.uniform(-1e-3, 1e-3, 2)  # p1, p2
    d[4] = rng.uniform(-0.03, 0.03)  # k3
    d[5] = rng.uniform(-0.1, 0.1)  # k4
    d[6] = rng.uniform(-0.05, 0.05)  # k5
    d[7] = rng.uniform(-0.01, 0.01)  # k6
    d[8:12] = rng.uniform(-2e-3, 2e-3, 4)  # s1..s4
    d[12:14] = rng.uniform(-0.02, 0.02, 2)  # tau_x, tau_y (rad)
    return d[:n]


def field_points(seed: int, count: int = 400) -> np.ndarray:
    """Camera-frame points (count, 3) that project over the whole image."""
    rng = np.random.default_rng(seed)
    z = rng.uniform(0.4, 3.0, count)
    x = rng.uniform(-0.52, 0.52, count) * z
    y = rng.uniform(-0.39, 0.39, count) * z
    return np.column_stack([x, y, z])


def image_pixels(seed: int, count: int = 400) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(0, SIZE[0] - 1, count), rng.uniform(0, SIZE[1] - 1, count)])


def cv2_undistort(cv2, pixels: np.ndarray, dist: np.ndarray) -> np.ndarray:
    """Ideal pixels (through K) of distorted pixels, iterated to convergence."""
    criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 5000, 1e-13)
    src = pixels.reshape(-1, 1, 2)
    if hasattr(cv2, "undistortPointsIter"):  # OpenCV 4
        out = cv2.undistortPointsIter(src, K, dist, None, K, criteria)
    else:  # OpenCV 5 takes the criteria in undistortPoints
        out = cv2.undistortPoints(src, K, dist, R=None, P=K, criteria=criteria)
    return np.asarray(out, dtype=np.float64).reshape(-1, 2)


def ideal_pixels(camera: Camera, pixels: np.ndarray) -> np.ndarray:
    n = camera.unproject(pixels, 1.0)[:, :2]
    return n @ K[:2, :2].T + K[:2, 2]


@pytest.mark.parametrize("n", LENGTHS)
def test_projection_matches_opencv(n: int) -> None:
    cv2 = pytest.importorskip("cv2")
    dist = random_distortion(n, seed=100 + n)
    cam = Camera.from_opencv(K, dist, SIZE)
    assert cam.distortion.shape == (n,)
    assert np.array_equal(cam.distortion, dist)
    pts = field_points(seed=n)
    ours = cam.project(pts)
    theirs, _ = cv2.projectPoints(pts, np.zeros(3), np.zeros(3), K, dist)
    err = np.abs(ours - theirs.reshape(-1, 2)).max()
    assert err < 1e-9, f"{n} coefficients: {err:.3e} px from cv2.projectPoints"
    # The distortion is not negligible: the test would notice a missing term.
    lower = {4: np.zeros(4), 5: np.zeros(5), 8: dist[:5], 12: dist[:8], 14: dist[:12]}[n]
    plain, _ = cv2.projectPoints(pts, np.zeros(3), np.zeros(3), K, lower)
    assert np.abs(theirs.reshape(-1, 2) - plain.reshape(-1, 2)).max() > 0.05


@pytest.mark.parametrize("n", LENGTHS)
def test_undistortion_matches_opencv(n: int) -> None:
    cv2 = pytest.importorskip("cv2")
    dist = random_distortion(n, seed=200 + n)
    cam = Camera.from_opencv(K, dist, SIZE)
    px = image_pixels(seed=n)
    ours = ideal_pixels(cam, px)
    theirs = cv2_undistort(cv2, px, dist)
    err = np.abs(ours - theirs).max()
    assert err < 1e-6, f"{n} coefficients: {err:.3e} px from cv2.undistortPoints"
    # Each ideal pixel projects back onto its distorted pixel.
    back, _ = cv2.projectPoints(np.column_stack([(ours - K[:2, 2]) / np.diag(K)[:2], np.ones(len(px))]),
                                np.zeros(3), np.zeros(3), K, dist)
    assert np.abs(back.reshape(-1, 2) - px).max() < 1e-9


@pytest.mark.parametrize("n", LENGTHS)
def test_project_unproject_round_trip(n: int) -> None:
    dist = random_distortion(n, seed=300 + n)
    cam = Camera.from_opencv(K, dist, SIZE)
    pts = field_points(seed=50 + n)
    px = cam.project(pts)
    back = np.vstack([cam.unproject(px[i : i + 1], float(pts[i, 2])) for i in range(len(pts))])
    # As pixels: the normalised-coordinate error times the focal length.
    err = (np.abs(back[:, :2] - pts[:, :2]) / pts[:, 2:3] * K[0, 0]).max()
    assert err < 1e-9, f"{n} coefficients: round trip {err:.3e} px"


def test_constructor_and_default_length() -> None:
    cam = Camera(1000.0, 1001.0, 320.0, 240.0, 640, 480)
    assert cam.distortion.shape == (5,)
    assert not cam.distortion.any()
    d5 = (-0.2, 0.05, 1e-4, -2e-4, 0.01)
    assert tuple(Camera(1000.0, 1001.0, 320.0, 240.0, 640, 480, d5).distortion) == d5
    d8 = random_distortion(8, seed=1)
    assert np.array_equal(Camera(1000.0, 1001.0, 320.0, 240.0, 640, 480, d8).distortion, d8)
    # OpenCV's shapes of a distortion vector: (n,), (1, n), (n, 1).
    for shape in [(1, 5), (5, 1)]:
        assert Camera.from_opencv(K, np.reshape(d5, shape), SIZE).distortion.shape == (5,)
    assert Camera.from_opencv(K, None, SIZE).distortion.shape == (5,)
    assert np.array_equal(Camera.from_opencv(K, None, SIZE).camera_matrix, K)


# --- files ---------------------------------------------------------------------------------


def read_file_storage(cv2, path: Path) -> tuple[np.ndarray, np.ndarray, tuple[int, int]]:
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
    assert fs.isOpened()
    k = fs.getNode("camera_matrix").mat()
    d = fs.getNode("distortion_coefficients").mat()
    size = (int(fs.getNode("image_width").real()), int(fs.getNode("image_height").real()))
    fs.release()
    return k, d, size


@pytest.mark.parametrize("n", LENGTHS)
@pytest.mark.parametrize("suffix", [".yaml", ".yml", ".json"])
def test_written_files_read_in_opencv(tmp_path: Path, n: int, suffix: str) -> None:
    cv2 = pytest.importorskip("cv2")
    dist = random_distortion(n, seed=400 + n)
    cam = Camera.from_opencv(K, dist, SIZE)
    path = tmp_path / f"camera{suffix}"
    cam.write(path)
    k, d, size = read_file_storage(cv2, path)
    assert np.array_equal(k, K)
    assert np.array_equal(d.ravel(), dist)
    assert size == SIZE
    back = Camera.read(path)
    assert np.array_equal(back.camera_matrix, K) and np.array_equal(back.distortion, dist)
    assert back.size == SIZE


@pytest.mark.parametrize("n", LENGTHS)
@pytest.mark.parametrize("suffix", [".yaml", ".json"])
def test_opencv_written_files_read_back(tmp_path: Path, n: int, suffix: str) -> None:
    """A file as cv2.FileStorage writes it, with the extra keys of OpenCV's calibration sample."""
    cv2 = pytest.importorskip("cv2")
    rng = np.random.default_rng(n)
    dist = random_distortion(n, seed=500 + n)
    k = K + np.diag([rng.uniform(-5, 5), rng.uniform(-5, 5), 0.0])
    path = tmp_path / f"calibration{suffix}"
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    fs.write("calibration_time", "Thu Dec 24 01:00:00 2026")
    fs.write("nr_of_frames", 25)
    fs.write("image_width", SIZE[0])
    fs.write("image_height", SIZE[1])
    fs.write("board_width", 9)
    fs.write("board_height", 6)
    fs.write("square_size", 0.025)
    fs.writeComment("flags: +fix_principal_point")
    fs.write("flags", 4)
    fs.write("camera_matrix", k)
    fs.write("distortion_coefficients", dist.reshape(-1, 1) if n % 2 else dist.reshape(1, -1))
    fs.write("avg_reprojection_error", 0.123)
    fs.write("per_view_reprojection_errors", rng.uniform(0, 0.2, (25, 1)).astype(np.float32))
    fs.write("extrinsic_parameters", rng.normal(size=(25, 6)))
    fs.write("image_points", rng.uniform(0, 1000, (25, 54, 2)).astype(np.float32))
    fs.release()
    cam = Camera.read(path)
    assert np.array_equal(cam.camera_matrix, k)
    assert np.array_equal(cam.distortion, dist)
    assert cam.size == SIZE
    fmt = "opencv-json" if suffix == ".json" else "opencv-yaml"
    assert np.array_equal(Camera.read(path, format=fmt).distortion, dist)


ROS_SAMPLE = """image_width: {w}
image_height: {h}
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [{k}]
distortion_model: {model}
distortion_coefficients:
  rows: 1
  cols: {n}
  data: [{d}]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1., 0., 0.,
         0., 1., 0.,
         0., 0., 1.]
projection_matrix:
  rows: 3
  cols: 4
  data: [{p}]
"""


def ros_sample(k: np.ndarray, d: np.ndarray, model: str) -> str:
    """A camera_info file as ROS camera_calibration writes it (numpy.array2string rows over
    several lines, coefficients with %8f)."""

    def mat(x: np.ndarray, precision: int) -> str:
        text = np.array2string(x, precision=precision, suppress_small=True, separator=", ")
        return text.replace("[", "").replace("]", "").replace("\n", "\n        ")

    p = np.hstack([k, np.zeros((3, 1))])
    return ROS_SAMPLE.format(
        w=SIZE[0], h=SIZE[1], k=mat(k, 5), model=model, n=d.size,
        d=", ".join("%8f" % x for x in d.flat), p=mat(p, 5),
    )


@pytest.mark.parametrize(("n", "model"), [(5, "plumb_bob"), (8, "rational_polynomial")])
def test_ros_camera_info(tmp_path: Path, n: int, model: str) -> None:
    dist = np.round(random_distortion(n, seed=600 + n), 6)
    k = np.round(K, 5)
    path = tmp_path / "camera_info.yaml"
    path.write_text(ros_sample(k, dist, model))
    cam = Camera.read(path)
    assert np.array_equal(cam.camera_matrix, k)
    assert np.allclose(cam.distortion, dist, rtol=0, atol=1e-12)
    assert cam.size == SIZE
    # Write as ROS and read back: exact, with the model named.
    out = tmp_path / "written.yaml"
    cam.write(out, format="ros", camera_name="narrow_stereo")
    text = out.read_text()
    assert f"distortion_model: {model}" in text and "camera_name: narrow_stereo" in text
    again = Camera.read(out)
    assert np.array_equal(again.camera_matrix, cam.camera_matrix)
    assert np.array_equal(again.distortion, cam.distortion)
    assert Camera.read(out, format="ros").size == SIZE


def test_ros_cannot_hold_prism_or_tilt(tmp_path: Path) -> None:
    cam = Camera.from_opencv(K, random_distortion(14, seed=7), SIZE)
    with pytest.raises(rotcal.RotcalError, match="thin-prism or tilt"):
        cam.write(tmp_path / "c.yaml", format="ros")


# --- pickle ----------------------------------------------------------------------------------


@pytest.mark.parametrize("n", LENGTHS)
def test_pickle_round_trip(n: int) -> None:
    dist = random_distortion(n, seed=700 + n)
    cam = Camera.from_opencv(K, dist, SIZE)
    back = pickle.loads(pickle.dumps(cam))
    assert isinstance(back, Camera)
    assert np.array_equal(back.camera_matrix, cam.camera_matrix)
    assert np.array_equal(back.distortion, cam.distortion)
    assert back.size == cam.size
    pts = field_points(seed=n, count=50)
    assert np.array_equal(back.project(pts), cam.project(pts))
    old_style = Camera(1000.0, 1001.0, 320.5, 240.5, 640, 480, (-0.1, 0.01, 0.0, 0.0, 0.0))
    assert np.array_equal(pickle.loads(pickle.dumps(old_style)).distortion, old_style.distortion)


# --- uint16 images ---------------------------------------------------------------------------


@pytest.mark.parametrize(("scale", "label"), [(16, "Mono12"), (257, "Mono16")])
def test_uint16_images_give_the_same_marks(scale: int, label: str) -> None:
    pytest.importorskip("cv2")
    from rotcal import vision

    rng = np.random.default_rng(3)
    centres = np.array([[u, v] for v in (90.0, 200.0, 310.0) for u in (110.0, 240.0, 370.0)])
    centres += rng.uniform(-0.5, 0.5, centres.shape)
    img8 = vision.render_marks(centres, (400, 480), radius=9.0)
    img16 = img8.astype(np.uint16) * scale
    assert img16.max() > 255
    m8 = vision.detect_marks(img8)
    m16 = vision.detect_marks(img16)
    assert np.abs(m8 - centres).max() < 0.05
    assert np.abs(m16 - m8).max() < 1e-9, label


def board_view(board: object, distance: float) -> np.ndarray:
    """Camera <- board, the board's centre on the optical axis, tilted a little."""
    centre = np.asarray(board.getRightBottomCorner(), dtype=float) / 2  # type: ignore[attr-defined]
    c, s = np.cos(0.2), np.sin(0.2)
    r = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    pose = np.eye(4)
    pose[:3, :3] = r
    pose[:3, 3] = np.array([0.0, 0.0, distance]) - r @ centre
    return pose


@pytest.mark.parametrize("scale", [16, 257])
def test_uint16_aruco_and_charuco(scale: int) -> None:
    pytest.importorskip("cv2")
    from rotcal import vision

    grid = vision.aruco_grid_board()
    img8 = vision.render_board(grid, K, board_view(grid, 0.3), (SIZE[1], SIZE[0]))
    a = vision.detect_aruco_marks(img8)
    b = vision.detect_aruco_marks(img8.astype(np.uint16) * scale)
    assert np.abs(a - b).max() < 1e-4
    board = vision.charuco_board()
    img8 = vision.render_board(board, K, board_view(board, 0.45), (SIZE[1], SIZE[0]))
    ids8, px8 = vision.detect_charuco_corners(img8, board)
    ids16, px16 = vision.detect_charuco_corners(img8.astype(np.uint16) * scale, board)
    assert len(ids8) == 24 and np.array_equal(ids8, ids16)
    assert np.abs(px8 - px16).max() < 1e-4


def test_bad_image_dtype_is_an_error() -> None:
    pytest.importorskip("cv2")
    from rotcal import vision

    with pytest.raises(rotcal.RotcalError, match="uint8 or uint16"):
        vision.detect_marks(np.zeros((20, 20), dtype=np.float32))


# --- bad input -------------------------------------------------------------------------------


@pytest.mark.parametrize("n", [0, 1, 3, 6, 7, 9, 13, 15])
def test_wrong_distortion_length(n: int) -> None:
    with pytest.raises(rotcal.RotcalError, match="expected 4, 5, 8, 12 or 14 values.*got %d" % n):
        Camera.from_opencv(K, np.zeros(n), SIZE)
    with pytest.raises(rotcal.RotcalError, match="got %d" % n):
        Camera(1000.0, 1000.0, 320.0, 240.0, 640, 480, [0.0] * n)


def test_non_finite_values() -> None:
    d = np.zeros(8)
    d[6] = np.nan
    with pytest.raises(rotcal.RotcalError, match="value 6 is not finite"):
        Camera.from_opencv(K, d, SIZE)
    k = K.copy()
    k[0, 2] = np.inf
    with pytest.raises(rotcal.RotcalError, match=r"entry \[0\]\[2\] is not finite"):
        Camera.from_opencv(k, np.zeros(5), SIZE)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ((0, 1), "skew"),
        ((1, 0), r"K\[1\]\[0\]"),
        ((2, 0), "last row"),
        ((2, 2), "last row"),
    ],
)
def test_bad_camera_matrix(change: tuple[int, int], message: str) -> None:
    k = K.copy()
    k[change] += 0.5
    with pytest.raises(rotcal.RotcalError, match=message):
        Camera.from_opencv(k, np.zeros(5), SIZE)


def test_bad_focal_length_shape_and_size() -> None:
    for f in (0.0, -1.0):
        k = K.copy()
        k[1, 1] = f
        with pytest.raises(rotcal.RotcalError, match="focal lengths must be positive"):
            Camera.from_opencv(k, np.zeros(5), SIZE)
    with pytest.raises(rotcal.RotcalError, match=r"expected shape \(3, 3\)"):
        Camera.from_opencv(K[:2], np.zeros(5), SIZE)
    for size in [(0, 480), (640, -480), (640,), "640x480", (640.5, 480)]:
        with pytest.raises(rotcal.RotcalError, match="image size"):
            Camera.from_opencv(K, np.zeros(5), size)
    assert Camera.from_opencv(K, None, [640, 480]).size == (640, 480)
    assert Camera.from_opencv(K, None, np.array([640, 480])).size == (640, 480)
    with pytest.raises(rotcal.RotcalError, match="tilt must be below 90"):
        Camera.from_opencv(K, np.r_[np.zeros(12), 2.0, 0.0], SIZE)


def opencv_yaml(dist: str = "[ -0.1, 0.01, 0., 0., 0. ]", rows: int = 5) -> str:
    return f"""%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1000., 0., 320., 0., 1000., 240., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: {rows}
   cols: 1
   dt: d
   data: {dist}
"""


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (opencv_yaml()[: opencv_yaml().index("320.,")], "line 9: a '\\[' that is never closed"),  # truncated
        (opencv_yaml().replace("image_height: 480\n", ""), "missing key 'image_height'"),
        (opencv_yaml(rows=6), "line 14: 'distortion_coefficients.data': a 6 x 1 matrix needs 6"),
        (opencv_yaml("[ -0.1, 0.01, 0., 0., abc ]"), r"line 14: 'distortion_coefficients.data\[4\]': not a number"),
        (opencv_yaml("[ -0.1, 0.01, 0., 0., .Nan ]"), r"'distortion_coefficients.data\[4\]': not a number"),
        (opencv_yaml("[ -0.1, 0.01, 0., 0., 0., 0. ]", rows=6), "expected 4, 5, 8, 12 or 14 values"),
        (opencv_yaml().replace("1000., 0., 320.", "1000., 2., 320."), "line 5: 'camera_matrix'.*skew"),
        (opencv_yaml().replace("image_width: 640", "image_width: -640"), "line 3: 'image_width': expected a non-negative integer"),
        (opencv_yaml().replace("   dt: d\n   data: [ -0.1", "     dt: d\n   data: [ -0.1"), "line 13: unexpected indentation"),
        (opencv_yaml() + "image_width: 10\n", "line 15: duplicate key 'image_width'"),
        (opencv_yaml().replace("dt: d\n   data: [ -0.1", 'dt: "2f"\n   data: [ -0.1'), "element type '2f'"),
    ],
)
def test_malformed_opencv_yaml(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(rotcal.RotcalError, match=message) as e:
        Camera.read(path)
    assert "bad.yaml" in str(e.value)


def test_malformed_ros_and_json(tmp_path: Path) -> None:
    d = np.array([-0.1, 0.01, 0.0, 0.0, 0.0])
    ros = ros_sample(K, d, "plumb_bob")
    path = tmp_path / "ros.yaml"
    path.write_text(ros.replace("plumb_bob", "equidistant"))
    with pytest.raises(rotcal.RotcalError, match="line 10: 'distortion_model': unsupported distortion model 'equidistant'"):
        Camera.read(path)
    path.write_text(ros.replace("plumb_bob", "rational_polynomial"))
    with pytest.raises(rotcal.RotcalError, match="rational_polynomial needs 8"):
        Camera.read(path)
    path.write_text(ros.replace("  cols: 4\n", "  cols: 3\n"))
    with pytest.raises(rotcal.RotcalError, match="projection_matrix"):
        Camera.read(path)
    path.write_text(ros.split("distortion_model")[0])
    with pytest.raises(rotcal.RotcalError, match="missing key 'distortion_model'"):
        Camera.read(path, format="ros")
    js = tmp_path / "c.json"
    js.write_text('{"image_width": 640, "image_height": 480, "camera_matrix": {"type_id": "opencv-matrix", "rows": 3,')
    with pytest.raises(rotcal.RotcalError, match="c.json.*the text ends before"):
        Camera.read(js)
    js.write_text('{"image_width": 640, "image_height": 480, "camera_matrix": {"rows": 3, "cols": 3, "dt": "d", '
                  '"data": [1, 0, 0, 0, 1, 0, 0, 0, 1]}}')
    with pytest.raises(rotcal.RotcalError, match="opencv-matrix"):
        Camera.read(js)


def test_missing_file_format_and_path(tmp_path: Path) -> None:
    with pytest.raises(rotcal.RotcalError, match="nope.yaml") as missing:
        Camera.read(tmp_path / "nope.yaml")
    assert isinstance(missing.value, FileNotFoundError)
    with pytest.raises(rotcal.RotcalError, match="path: expected a str or os.PathLike") as wrong:
        Camera.read(42)  # type: ignore[arg-type]
    assert isinstance(wrong.value, TypeError)
    with pytest.raises(rotcal.RotcalError, match="not a regular file"):
        Camera.read(tmp_path, format="opencv-yaml")
    (tmp_path / "c.txt").write_text(opencv_yaml())
    with pytest.raises(rotcal.RotcalError, match="unknown calibration file extension"):
        Camera.read(tmp_path / "c.txt")
    assert Camera.read(tmp_path / "c.txt", format="opencv-yaml").size == (640, 480)
    with pytest.raises(rotcal.RotcalError, match="unknown camera file format 'xml'"):
        Camera.read(tmp_path / "c.txt", format="xml")
    cam = Camera.from_opencv(K, None, SIZE)
    with pytest.raises(rotcal.RotcalError, match="unknown calibration file extension"):
        cam.write(tmp_path / "c.xml")
    with pytest.raises(rotcal.RotcalError, match="missing"):
        cam.write(tmp_path / "missing" / "c.yaml")
    (tmp_path / "empty.yaml").write_text("")
    with pytest.raises(rotcal.RotcalError, match="empty"):
        Camera.read(tmp_path / "empty.yaml")
