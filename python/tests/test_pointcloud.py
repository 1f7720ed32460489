"""Point-cloud filters and pose estimation through the Python API, against analytic truth
and synthetic depth scenes whose object pose is known."""

from __future__ import annotations

import numpy as np
import pytest

from rotcal import RotcalError
from rotcal.calib import Camera
from rotcal.pointcloud import (
    Template,
    TriangleMesh,
    bilateral_filter,
    estimate_normals,
    estimate_pose,
    render_depth_scene,
    resting_pose,
    segment_plane,
    statistical_outlier_removal,
    tilted_camera_pose,
    voxel_downsample,
)


def _plane(n: int, seed: int, z: float = 0.1, noise: float = 0.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-0.05, 0.05, size=(n, 2))
    return np.column_stack([xy, z + noise * rng.standard_normal(n)])


def test_voxel_downsample_gives_voxel_centroids() -> None:
    # Two points in each of two voxels of edge 1 cm.
    pts = np.array([[0.001, 0.001, 0.001], [0.003, 0.005, 0.007], [0.011, 0.002, 0.004], [0.019, 0.004, 0.002]])
    out = voxel_downsample(pts, 0.01)
    np.testing.assert_allclose(out, [pts[:2].mean(axis=0), pts[2:].mean(axis=0)], atol=1e-15)
    with pytest.raises(RotcalError, match="voxel size"):
        voxel_downsample(pts, 0.0)
    # Any layout and numeric dtype is read; other input is rejected with the argument's name.
    np.testing.assert_array_equal(voxel_downsample(np.asfortranarray(pts), 0.01), out)
    np.testing.assert_array_equal(voxel_downsample(pts.astype(np.float32).astype(np.float64), 0.01), voxel_downsample(pts.astype(np.float32), 0.01))
    with pytest.raises(RotcalError, match="points"):
        voxel_downsample([["a", "b", "c"]], 0.01)
    with pytest.raises(RotcalError, match="non-finite|finite"):
        voxel_downsample([[np.nan, 0.0, 0.0]], 0.01)


def test_outlier_removal_normals_and_bilateral() -> None:
    pts = np.vstack([_plane(400, 0), [[0.0, 0.0, 0.3]]])
    kept, idx = statistical_outlier_removal(pts, k=8, std_ratio=2.0)
    assert 400 not in idx and len(kept) == len(idx) and len(idx) >= 380
    # A plane at z = 0.1 seen from the origin: normals point down, towards the viewpoint.
    n = estimate_normals(_plane(300, 1), k=10)
    np.testing.assert_allclose(n, np.tile([0.0, 0.0, -1.0], (300, 1)), atol=1e-9)
    up = estimate_normals(_plane(300, 1), k=10, viewpoint=[0.0, 0.0, 1.0])
    assert np.all(up[:, 2] > 0.999)
    noisy = _plane(2000, 2, noise=3e-4)
    smoothed = bilateral_filter(noisy, estimate_normals(noisy, k=12), k=12, sigma_spatial=5e-3, sigma_range=1e-3)
    assert np.std(smoothed[:, 2] - 0.1) < 0.7 * np.std(noisy[:, 2] - 0.1)


def test_segment_plane_finds_the_plane() -> None:
    rng = np.random.default_rng(3)
    pts = np.vstack([_plane(500, 4, z=0.2), rng.uniform(-0.05, 0.05, size=(100, 3)) + [0.0, 0.0, 0.3]])
    seg = segment_plane(pts, threshold=1e-3, seed=1)
    normal, offset = seg["normal"], seg["offset"]
    sign = np.sign(normal[2])
    np.testing.assert_allclose(sign * normal, [0.0, 0.0, 1.0], atol=1e-9)
    assert sign * offset == pytest.approx(0.2, abs=1e-9)
    assert set(seg["inliers"].tolist()) == set(range(500))


def test_mesh_area_and_samples() -> None:
    a, b, c = 0.08, 0.06, 0.03
    box = TriangleMesh.cuboid([a, b, c])
    assert box.area == pytest.approx(2 * (a * b + b * c + c * a), rel=1e-12)
    pts, nrm = box.sample(500, seed=1)
    # Every sample lies on a face: one coordinate at its half extent, along the normal.
    half = np.array([a, b, c]) / 2
    on_face = np.isclose(np.abs(pts), half, atol=1e-12)
    assert np.all(on_face.sum(axis=1) >= 1)
    np.testing.assert_allclose(np.linalg.norm(nrm, axis=1), 1.0, atol=1e-12)
    tri = TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    assert tri.area == pytest.approx(0.5)
    with pytest.raises(RotcalError, match="vertex"):
        TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 3]])
    with pytest.raises(RotcalError, match="not a vertex index"):
        TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 1.5]])


def test_pose_estimation_recovers_the_rendered_pose() -> None:
    camera = Camera(500.0, 500.0, 127.5, 99.5, 256, 200)
    part = TriangleMesh.box_with_bore([0.08, 0.06, 0.03], (0.018, 0.01), 0.01, 0.02)
    template = Template(part, camera, distance=0.5, tilt=np.radians(35))
    cam_pose = tilted_camera_pose(0.5, np.radians(35))
    yaw = 1.1
    rot = np.array([[np.cos(yaw), -np.sin(yaw), 0.0], [np.sin(yaw), np.cos(yaw), 0.0], [0.0, 0.0, 1.0]])
    world_part = resting_pose(part, rot, 0.01, -0.005)
    points, labels = render_depth_scene(camera, cam_pose, [(part, world_part)], table=(0.5, 0.5), depth_noise=2e-4, seed=2)
    assert set(np.unique(labels).tolist()) == {0, 1}
    truth = np.linalg.inv(cam_pose) @ world_part
    reg = estimate_pose(points, template, seed=1)
    assert np.linalg.norm(reg.pose[:3, 3] - truth[:3, 3]) < 1e-3
    angle = np.arccos(np.clip((np.trace(reg.pose[:3, :3].T @ truth[:3, :3]) - 1) / 2, -1, 1))
    assert np.degrees(angle) < 1.0
    assert reg.fitness > 0.9 and reg.inlier_rmse < 1e-3 and reg.ambiguity is None and reg.plane is not None
    with pytest.raises(RotcalError):
        estimate_pose(points[:5], template)
    with pytest.raises(RotcalError, match=r"\(N, 3\)"):
        voxel_downsample(points[:, :2], 0.01)


def _resting_scene(part: TriangleMesh, rot: np.ndarray, seed: int) -> tuple[np.ndarray, np.ndarray]:
    camera = Camera(500.0, 500.0, 127.5, 99.5, 256, 200)
    cam_pose = tilted_camera_pose(0.5, np.radians(35))
    world_part = resting_pose(part, rot, 0.0, 0.0)
    points, _ = render_depth_scene(camera, cam_pose, [(part, world_part)], table=(0.5, 0.5), depth_noise=3e-4, dropout=0.02, seed=seed)
    return points, np.linalg.inv(cam_pose) @ world_part


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip((np.trace(a[:3, :3].T @ b[:3, :3]) - 1) / 2, -1, 1))))


def test_part_sized_template_pickles_and_flags_success() -> None:
    import pickle

    part = TriangleMesh.box_with_bore([0.08, 0.06, 0.03], (0.018, 0.01), 0.01, 0.02)
    template = Template.for_part(part)
    assert template.diameter == pytest.approx(np.linalg.norm([0.08, 0.06, 0.03]), rel=1e-2)
    # On its side (bore facing sideways), seen by a camera the template never assumed.
    rot = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
    points, truth = _resting_scene(part, rot, 5)
    reg = estimate_pose(points, template, seed=0)
    assert reg.success and reg.score > 0.8
    assert np.linalg.norm(reg.pose[:3, 3] - truth[:3, 3]) < 0.5e-3 and _angle(reg.pose, truth) < 0.5
    assert reg.hypotheses[0]["rank"] >= max(h["rank"] for h in reg.hypotheses)
    assert set(reg.times) == {"preprocess", "features", "coarse", "refine", "finish"}
    # Pickled and restored, the template gives the same answer.
    again = estimate_pose(points, pickle.loads(pickle.dumps(template)), seed=0)
    np.testing.assert_allclose(again.pose, reg.pose, atol=1e-12)
    # A model cloud with normals trains a template too; (N, 6) scene arrays are accepted.
    pts, nrm = part.sample(20000, seed=3)
    from_cloud = Template.from_cloud(np.hstack([pts, nrm]))
    reg2 = estimate_pose(np.hstack([points, np.tile([0.0, 0.0, -1.0], (len(points), 1))]), from_cloud)
    assert reg2.success and np.linalg.norm(reg2.pose[:3, 3] - truth[:3, 3]) < 1e-3 and _angle(reg2.pose, truth) < 1.0


def test_bad_scenes_fail_honestly() -> None:
    part = TriangleMesh.box_with_bore([0.08, 0.06, 0.03], (0.018, 0.01), 0.01, 0.02)
    template = Template.for_part(part)
    points, _ = _resting_scene(part, np.eye(3), 6)
    for bad in (np.zeros((0, 3)), np.zeros((1, 3))):
        with pytest.raises(RotcalError, match="points"):
            estimate_pose(bad, template)
    with pytest.raises(RotcalError, match="finite"):
        estimate_pose(np.vstack([points, [[np.nan, 0.0, 0.5]]]), template)
    with pytest.raises(RotcalError, match="unit"):
        estimate_pose(points * 1e3, template)
    # A part that is not in the scene: an answer, flagged as not found. (The bracket's outer
    # faces fit the box's corner; it would reach through the table there.)
    other = Template.for_part(TriangleMesh.l_bracket(0.07, 0.05, 0.04, 0.006))
    miss = estimate_pose(points, other)
    assert not miss.success
    # Voting failed its self-check, so the default cascade also ran SAC-IA.
    assert miss.times["features"] > 0.0
    assert miss.below_support > 0.02 or miss.visibility["coverage"] < 0.6
    with pytest.raises(RotcalError, match="coarse registration 'fpfh'"):
        estimate_pose(points, template, coarse="fpfh")
    for bad in (1, 1.5, b"ppf", ["ppf"]):
        with pytest.raises(RotcalError):
            estimate_pose(points, template, coarse=bad)  # type: ignore[arg-type]


def test_each_coarse_source_finds_the_part() -> None:
    part = TriangleMesh.box_with_bore([0.08, 0.06, 0.03], (0.018, 0.01), 0.01, 0.02)
    template = Template.for_part(part)
    # On its side, bore facing sideways (no symmetric view).
    rot = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
    points, truth = _resting_scene(part, rot, 5)
    for coarse in ("cascade", "both", "ppf", "sac_ia"):
        reg = estimate_pose(points, template, seed=0, coarse=coarse)
        assert reg.success, coarse
        assert np.linalg.norm(reg.pose[:3, 3] - truth[:3, 3]) < 0.5e-3 and _angle(reg.pose, truth) < 0.5, coarse
    # The default cascade: voting passed its self-check, so SAC-IA (and its features) did not run.
    default = estimate_pose(points, template, seed=0)
    voted = estimate_pose(points, template, seed=0, coarse="ppf")
    assert default.times["features"] == 0.0 and np.array_equal(default.pose, voted.pose)
    # A paper (ring-view) template has no point-pair table: "ppf" alone is refused.
    ring = Template(part, Camera(600.0, 600.0, 320.0, 240.0, 640, 480), distance=0.5, tilt=0.5)
    with pytest.raises(RotcalError, match="point-pair table"):
        estimate_pose(points, ring, coarse="ppf")


def _surface_gap(mesh: TriangleMesh, motion: np.ndarray) -> float:
    """The largest distance from ``motion`` applied to surface samples of ``mesh`` to the
    nearest of a denser sample of that surface (scipy's k-d tree, independent of rotcal's)."""
    from scipy.spatial import cKDTree

    dense, _ = mesh.sample(200000, seed=11)
    probe, _ = mesh.sample(2000, seed=12)
    moved = probe @ motion[:3, :3].T + motion[:3, 3]
    return float(cKDTree(dense).query(moved)[0].max())


def test_template_symmetries_map_the_part_onto_itself() -> None:
    import pickle

    from reference_math import erd_robots

    disc = TriangleMesh.cylinder(0.05, 0.02, 64)
    s = Template.for_part(disc).symmetry
    assert s["elements"].shape == (1, 4, 4) and s["axis"] is not None
    point, direction = s["axis"]
    assert abs(direction[2]) > 1 - 1e-4 and np.linalg.norm(point[:2]) < 0.5e-3
    box = Template.for_part(TriangleMesh.cuboid([0.1, 0.06, 0.03]))
    assert box.symmetry["elements"].shape == (3, 4, 4) and box.symmetry["axis"] is None
    for g in box.symmetry["elements"]:
        assert _surface_gap(TriangleMesh.cuboid([0.1, 0.06, 0.03]), g) < 1e-3
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(box)).symmetry["elements"], box.symmetry["elements"])
    bored = TriangleMesh.box_with_bore([0.08, 0.06, 0.03], (0.018, 0.01), 0.01, 0.02)
    assert Template.for_part(bored).symmetry["elements"].shape == (0, 4, 4)
    # A vendor link (example-robot-data from PyPI): whatever it reports is a true symmetry.
    arm = erd_robots() / "ur_description/meshes/ur5/collision/upperarm.stl"
    link = TriangleMesh.read(str(arm))
    size = float(np.linalg.norm(np.ptp(link.vertices, axis=0)))
    for g in Template.for_part(link).symmetry["elements"]:
        assert _surface_gap(link, g) < 0.005 * size


def test_pose_of_a_symmetric_part_lists_its_equivalents() -> None:
    part = TriangleMesh.cuboid([0.08, 0.06, 0.03])
    template = Template.for_part(part)
    yaw = 0.4
    rot = np.array([[np.cos(yaw), -np.sin(yaw), 0.0], [np.sin(yaw), np.cos(yaw), 0.0], [0.0, 0.0, 1.0]])
    points, truth = _resting_scene(part, rot, 7)
    reg = estimate_pose(points, template, seed=0)
    assert reg.success and reg.symmetry_axis is None
    poses = np.concatenate([reg.pose[None], reg.equivalent_poses])
    assert poses.shape == (4, 4, 4)
    assert min(_angle(p, truth) for p in poses) < 1.0
    np.testing.assert_allclose(poses[:, :3, 3], np.tile(truth[:3, 3], (4, 1)), atol=1e-3)
    if reg.ambiguity is not None:
        assert reg.ambiguity["symmetric"]
    disc = TriangleMesh.cylinder(0.05, 0.02, 64)
    points, truth = _resting_scene(disc, np.eye(3), 8)
    reg = estimate_pose(points, Template.for_part(disc), seed=0)
    assert reg.success and reg.symmetry_axis is not None
    point, direction = reg.symmetry_axis
    assert abs(direction @ truth[:3, 2]) > np.cos(np.radians(1.0))
    assert np.linalg.norm(np.cross(point - truth[:3, 3], truth[:3, 2])) < 1e-3


def test_real_part_scenes_solve_with_a_short_final_icp() -> None:
    """The first eight scenes of the real-link scene set (``scripts/compare/pose_scenes.py``:
    KR16, UR5 and Panda collision meshes on random faces among distractors and occluders):
    every pose right within 2 deg / 2 mm, and the final ICP of the typical scene ends well
    before its two 30-iteration caps (a cycle of correspondence sets, or a tight stage
    restarted on the sample planes, used to run it there)."""
    import sys

    from reference_math import REPO_ROOT, SHARED_ROBOTS

    if not SHARED_ROBOTS.is_dir():
        pytest.skip("../shared/robots is absent")
    sys.path.insert(0, str(REPO_ROOT / "scripts" / "compare"))
    from pose_scenes import make_scenes, pose_error

    templates: dict[str, Template] = {}
    iterations = []
    for s in make_scenes(SHARED_ROBOTS.parent, 8):
        if s.part not in templates:
            templates[s.part] = Template.for_part(s.mesh)
        reg = estimate_pose(s.points, templates[s.part])
        dp, dr = pose_error(reg.pose, s.truth, s.symmetric_axis)
        assert dp <= 2e-3 and dr <= 2.0, (s.name, dp, dr)
        assert reg.success, s.name
        iterations.append(reg.iterations)
    assert np.median(iterations) <= 20, iterations
