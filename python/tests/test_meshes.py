"""The one mesh reader (STL, OBJ, Collada, PLY) against trimesh, on generated parts and on the
vendor meshes example-robot-data ships (UR5 Collada visuals and STL collisions, Panda, laikago
OBJ), and a URDF whose collision meshes are .dae, .obj and .stl building a collision world."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import rotcal
from reference_math import erd_robots
from rotcal import RotcalError
from rotcal.pointcloud import TriangleMesh

trimesh = pytest.importorskip("trimesh")


def reference(path: Path):
    """trimesh's reading of a file, all geometry in the scene placed and merged."""
    loaded = trimesh.load(str(path), force="mesh", process=False)
    return loaded


def compare(path: Path, rtol: float = 1e-4) -> None:
    ours = TriangleMesh.read(path)
    ref = reference(path)
    lo, hi = ref.bounds
    v = ours.vertices
    scale = float(np.max(hi - lo))
    np.testing.assert_allclose(v.min(axis=0), lo, atol=rtol * scale, err_msg=str(path))
    np.testing.assert_allclose(v.max(axis=0), hi, atol=rtol * scale, err_msg=str(path))
    np.testing.assert_allclose(ours.area, ref.area, rtol=rtol, err_msg=str(path))
    # The divergence-theorem volume, as trimesh computes it for any mesh (closed or not).
    np.testing.assert_allclose(ours.volume, ref.volume, rtol=rtol, atol=rtol * scale**3,
                               err_msg=str(path))


def parts():
    """Seeded parts as a cell has them: a bored block, a cylinder, a sphere, in odd poses."""
    rng = np.random.default_rng(4)
    block = trimesh.creation.box(extents=[0.08, 0.06, 0.03])
    bore = trimesh.creation.cylinder(radius=0.009, height=0.05, sections=48)
    shapes = [block, trimesh.creation.cylinder(radius=0.02, height=0.15, sections=64),
              trimesh.creation.icosphere(subdivisions=3, radius=0.04), bore]
    out = []
    for s in shapes:
        m = s.copy()
        m.apply_transform(trimesh.transformations.random_rotation_matrix(rng.random(3)))
        m.apply_translation(rng.uniform(-0.5, 0.5, 3))
        out.append(m)
    return out


@pytest.mark.parametrize("ext,kwargs", [(".stl", {}), (".stl", {"file_type": "stl_ascii"}),
                                        (".obj", {}), (".ply", {}),
                                        (".ply", {"encoding": "ascii"}), (".dae", {})])
def test_generated_parts_read_as_trimesh_reads_them(tmp_path: Path, ext: str, kwargs) -> None:
    if ext == ".dae":
        pytest.importorskip("collada", reason="trimesh writes Collada through pycollada")
    for i, part in enumerate(parts()):
        path = tmp_path / f"part{i}{ext}"
        part.export(str(path), **kwargs)
        compare(path)
        assert TriangleMesh.read(path).volume == pytest.approx(part.volume, rel=1e-4)


def test_vendor_meshes_as_shipped() -> None:
    root = erd_robots()
    files = sorted((root / "ur_description" / "meshes" / "ur5").rglob("*.*"))
    files += sorted((root / "panda_description" / "meshes").rglob("*.*"))[:8]
    files += sorted((root / "laikago_description" / "meshes").glob("*.obj"))[:3]
    files = [f for f in files if f.suffix.lower() in {".stl", ".dae", ".obj"}]
    if any(f.suffix == ".dae" for f in files):
        pytest.importorskip("collada", reason="trimesh reads Collada through pycollada")
    assert len(files) >= 14, files
    for f in files:
        compare(f, rtol=2e-4)


def test_collision_meshes_of_every_format_build_a_world(tmp_path: Path) -> None:
    pytest.importorskip("collada", reason="trimesh writes Collada through pycollada")
    box = trimesh.creation.box(extents=[0.1, 0.1, 0.2])
    box.apply_translation([0.0, 0.0, 0.1])
    formats = ["stl", "obj", "dae", "stl", "obj", "dae", "dae"]
    for ext in set(formats):
        box.export(str(tmp_path / f"link.{ext}"))
    links = "".join(
        f'<link name="l{i}"><collision><geometry><mesh filename="link.{ext}"/></geometry>'
        f'</collision><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" '
        f'ixy="0" ixz="0" iyz="0"/></inertial></link>'
        for i, ext in enumerate(formats)
    )
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
        f'<origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>'
        f'<limit lower="-2" upper="2" effort="10" velocity="1"/></joint>'
        for i in range(6)
    )
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(f'<robot name="arm">{links}{joints}</robot>')
    robot = rotcal.Robot.from_urdf(urdf, skip_missing_meshes=False)
    world = rotcal.plan.World(robot, [{"shape": "box", "size": [0.2, 0.2, 0.2],
                                       "xyz": [0.0, 0.0, 1.7]}])
    # Straight up, the top link (its mesh a .dae box from 1.2 to 1.4 m) clears the obstacle
    # (1.6 to 1.8 m) by 0.2 m.
    q = np.zeros(6)
    assert world.distance(q) == pytest.approx(0.2, abs=1e-6)
    assert world.is_valid(q)
    # A missing mesh file is named.
    (tmp_path / "link.obj").unlink()
    with pytest.raises(RotcalError, match="link.obj"):
        rotcal.Robot.from_urdf(urdf, skip_missing_meshes=False)


def test_bad_mesh_files_are_named_errors(tmp_path: Path) -> None:
    cut = tmp_path / "cut.stl"
    box = trimesh.creation.box(extents=[0.1, 0.2, 0.3])
    text = trimesh.exchange.stl.export_stl_ascii(box)
    cut.write_text(text[: len(text) // 3])
    with pytest.raises(RotcalError, match="cut.stl.*truncated"):
        TriangleMesh.read(cut)
    with pytest.raises(RotcalError, match="unknown mesh format"):
        TriangleMesh.read(tmp_path / "part.step")
    folder = tmp_path / "folder.obj"
    folder.mkdir()
    with pytest.raises(RotcalError, match="not a regular file"):
        TriangleMesh.read(folder)
