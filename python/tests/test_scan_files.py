"""PLY and PCD scan files against Open3D: files Open3D writes read back as Open3D reads them,
and files rotcal writes read back in Open3D as the arrays that were written."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from rotcal import RotcalError
from rotcal.pointcloud import read_point_cloud, write_point_cloud

# open3d needs libusb at import time: the helper loads it from the libusb-package wheel (a
# test extra) first. Without either the module is there but cannot load.
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts" / "compare"))
from open3d_import import import_open3d  # noqa: E402

try:
    o3d = import_open3d()
except ImportError as e:
    pytest.skip(f"open3d cannot be imported: {e}", allow_module_level=True)

# (suffix, write_ascii, compressed) for Open3D; (suffix, encoding) for rotcal.
O3D_FORMATS = [(".ply", True, False), (".ply", False, False), (".pcd", True, False), (".pcd", False, False), (".pcd", False, True)]
ROTCAL_FORMATS = [(".ply", "ascii"), (".ply", "binary"), (".pcd", "ascii"), (".pcd", "binary"), (".pcd", "binary_compressed")]


def _cloud(n: int = 500, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    # float32-representable coordinates: PCD files store float32.
    points = (rng.uniform(-0.2, 0.2, size=(n, 3)) + [0.0, 0.0, 0.6]).astype(np.float32).astype(np.float64)
    normals = rng.normal(size=(n, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    colors = rng.integers(0, 256, size=(n, 3)).astype(np.uint8)
    return points, normals, colors


@pytest.mark.parametrize(("suffix", "ascii", "compressed"), O3D_FORMATS)
def test_files_written_by_open3d_read_as_open3d_reads_them(tmp_path: Path, suffix: str, ascii: bool, compressed: bool) -> None:
    points, normals, colors = _cloud()
    pcd = o3d.geometry.PointCloud()
    pcd.points = o3d.utility.Vector3dVector(points)
    pcd.normals = o3d.utility.Vector3dVector(normals)
    pcd.colors = o3d.utility.Vector3dVector(colors / 255.0)
    path = tmp_path / f"cloud{suffix}"
    assert o3d.io.write_point_cloud(str(path), pcd, write_ascii=ascii, compressed=compressed)
    ref = o3d.io.read_point_cloud(str(path))
    got_p, got_n, got_c = read_point_cloud(path)
    np.testing.assert_array_equal(got_p, np.asarray(ref.points))
    assert got_n is not None and got_c is not None
    # rotcal normalises normals; Open3D keeps them as stored (float32 in its PCD files).
    np.testing.assert_allclose(got_n, np.asarray(ref.normals), atol=1e-6)
    np.testing.assert_array_equal(got_c / 255.0, np.asarray(ref.colors))
    # The same file in mm comes back scaled to m.
    mm_p, _, _ = read_point_cloud(path, unit="mm")
    np.testing.assert_allclose(mm_p, np.asarray(ref.points) * 1e-3, rtol=1e-15)


@pytest.mark.parametrize(("suffix", "encoding"), ROTCAL_FORMATS)
def test_files_written_by_rotcal_read_back_in_open3d(tmp_path: Path, suffix: str, encoding: str) -> None:
    points, normals, colors = _cloud(seed=1)
    path = tmp_path / f"cloud{suffix}"
    write_point_cloud(path, points, normals, colors, encoding=encoding)
    ref = o3d.io.read_point_cloud(str(path))
    np.testing.assert_array_equal(np.asarray(ref.points), points)
    np.testing.assert_allclose(np.asarray(ref.normals), normals, atol=1e-7)
    np.testing.assert_array_equal(np.asarray(ref.colors), colors / 255.0)
    back_p, back_n, back_c = read_point_cloud(path)
    np.testing.assert_array_equal(back_p, points)
    assert back_n is not None and back_c is not None
    np.testing.assert_allclose(back_n, normals, atol=1e-7)
    np.testing.assert_array_equal(back_c, colors)


def test_array_layouts_units_and_bad_input(tmp_path: Path) -> None:
    points, normals, _ = _cloud(50, seed=2)
    # (N, 6) float32 points with normals; a mm file.
    both = np.hstack([points, normals]).astype(np.float32)
    path = tmp_path / "a.ply"
    write_point_cloud(path, both, unit="mm")
    p, n, c = read_point_cloud(path, unit="mm")
    np.testing.assert_allclose(p, both[:, :3].astype(np.float64), rtol=1e-12)
    assert n is not None and c is None
    raw, _, _ = read_point_cloud(path)
    np.testing.assert_allclose(raw, p * 1e3, rtol=1e-12)
    # Float colours are 0..1.
    write_point_cloud(tmp_path / "c.pcd", points, colors=np.full((50, 3), 0.5))
    assert np.all(read_point_cloud(tmp_path / "c.pcd")[2] == 128)
    with pytest.raises(RotcalError, match="colors"):
        write_point_cloud(tmp_path / "d.pcd", points, colors=np.full((50, 3), 300))
    with pytest.raises(RotcalError, match=r"\(N, 3\) or \(N, 6\)"):
        write_point_cloud(tmp_path / "e.ply", points[:, :2])
    with pytest.raises(RotcalError, match="encoding"):
        write_point_cloud(tmp_path / "f.ply", points, encoding="binary_compressed")
    with pytest.raises(RotcalError, match=r"\.ply or \.pcd"):
        write_point_cloud(tmp_path / "g.xyz", points)
    with pytest.raises(RotcalError, match="unit"):
        read_point_cloud(path, unit="inch")
    with pytest.raises(RotcalError, match="regular file"):
        read_point_cloud(tmp_path)
    (tmp_path / "bad.ply").write_bytes(path.read_bytes()[:-100])
    with pytest.raises(RotcalError, match="truncated"):
        read_point_cloud(tmp_path / "bad.ply")
    with pytest.raises(RotcalError, match="finite"):
        write_point_cloud(tmp_path / "h.ply", np.array([[0.0, np.nan, 1.0]]))
