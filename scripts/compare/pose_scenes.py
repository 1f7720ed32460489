"""A seeded set of single-view depth scenes of real robot-link meshes for pose estimation.

Parts: the collision STLs of the KUKA KR16, UR5 and Panda in ``../shared/robots`` plus a
rotationally symmetric disc. Each scene rests one part on a random stable face of its convex
hull (the projected centre of mass inside the face) at a random yaw, adds 0-3 other links as
distractors, occludes 0-40 % of the part with a box or a post between the camera and the
part, and renders it with rotcal's z-buffer scene generator (0.3-0.5 mm depth noise, 0-5 %
dropout) from a 320 x 240 depth camera at a distance sized to the part.

``make_scenes(shared, count, seed)`` returns the scenes; with ``shared`` absent it raises
``FileNotFoundError`` naming the folder, so callers can skip with a message.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial import ConvexHull, Delaunay

from rotcal.calib import Camera
from rotcal.pointcloud import TriangleMesh, render_depth_scene, resting_pose

_KR16 = "kuka_kr16_support/meshes/kr16_2/collision"
_UR5 = "example-robot-data/robots/ur_description/meshes/ur5/collision"
_PANDA = "example-robot-data/robots/panda_description/meshes/collision"
PART_FILES = {
    "kr16_link_1": f"{_KR16}/link_1.stl",
    "kr16_link_2": f"{_KR16}/link_2.stl",
    "kr16_link_3": f"{_KR16}/link_3.stl",
    "kr16_link_5": f"{_KR16}/link_5.stl",
    "ur5_shoulder": f"{_UR5}/shoulder.stl",
    "ur5_forearm": f"{_UR5}/forearm.stl",
    "ur5_wrist1": f"{_UR5}/wrist1.stl",
    "panda_link2": f"{_PANDA}/link2.stl",
    "panda_link4": f"{_PANDA}/link4.stl",
    "panda_link6": f"{_PANDA}/link6.stl",
}
DISC = "disc"


@dataclass
class Scene:
    """One scene: the scan (camera frame, m), the part and its true pose (camera <- part)."""

    name: str
    part: str
    mesh: TriangleMesh
    points: np.ndarray
    truth: np.ndarray
    symmetric_axis: np.ndarray | None
    occlusion: float
    distractors: int


def load_parts(shared: Path) -> dict[str, tuple[TriangleMesh, np.ndarray | None]]:
    """The part meshes by name, with the symmetry axis of the symmetric ones."""
    root = shared / "robots"
    if not root.is_dir():
        raise FileNotFoundError(f"{root} is absent: the real link meshes are not available")
    parts: dict[str, tuple[TriangleMesh, np.ndarray | None]] = {
        name: (TriangleMesh.read(root / rel), None) for name, rel in PART_FILES.items()
    }
    parts[DISC] = (TriangleMesh.cylinder(0.05, 0.02, 64), np.array([0.0, 0.0, 1.0]))
    return parts


def stable_rotations(mesh: TriangleMesh) -> list[np.ndarray]:
    """Rotations that rest ``mesh`` on a stable face of its convex hull (face normal down)."""
    v = mesh.vertices
    hull = ConvexHull(v)
    com = v[hull.vertices].mean(axis=0)
    out: list[np.ndarray] = []
    seen: list[np.ndarray] = []
    for eq in hull.equations:
        n, off = eq[:3], eq[3]
        if any(np.dot(n, s) > 1 - 1e-6 for s in seen):
            continue
        seen.append(n)
        on = np.abs(v @ n + off) < 1e-6 * max(1.0, float(np.abs(v).max()))
        face = v[on]
        if len(face) < 3:
            continue
        u = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
        u /= np.linalg.norm(u)
        w = np.cross(n, u)
        pts2 = np.column_stack([face @ u, face @ w])
        try:
            inside = Delaunay(pts2).find_simplex([[com @ u, com @ w]])[0] >= 0
        except Exception:
            continue
        if inside:
            out.append(_rotation_taking(n, np.array([0.0, 0.0, -1.0])))
    return out


def _rotation_taking(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The rotation taking unit vector ``a`` to ``b``."""
    v = np.cross(a, b)
    c = float(np.dot(a, b))
    if np.linalg.norm(v) < 1e-12:
        if c > 0:
            return np.eye(3)
        p = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        k = np.cross(a, p)
        k /= np.linalg.norm(k)
        return 2 * np.outer(k, k) - np.eye(3)
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + vx + vx @ vx / (1 + c)


def _yaw(a: float) -> np.ndarray:
    return np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0.0, 0.0, 1.0]])


def _look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """World <- camera at ``eye`` looking at ``target`` (image y roughly down the world)."""
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross([0.0, 0.0, -1.0], z)
    if np.linalg.norm(x) < 1e-9:
        x = np.array([1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    t = np.eye(4)
    t[:3, :3] = np.column_stack([x, y, z])
    t[:3, 3] = eye
    return t


CAMERA = Camera(290.0, 290.0, 159.5, 119.5, 320, 240)


def make_scenes(shared: Path, count: int = 24, seed: int = 0) -> list[Scene]:
    """``count`` seeded scenes cycling through the parts (see the module docs)."""
    parts = load_parts(shared)
    names = list(parts)
    rng = np.random.default_rng(seed)
    scenes = []
    for k in range(count):
        name = names[k % len(names)]
        mesh, axis = parts[name]
        diag = float(np.linalg.norm(np.ptp(mesh.vertices, axis=0)))
        rots = stable_rotations(mesh)
        rot = _yaw(rng.uniform(0, 2 * np.pi)) @ rots[rng.integers(len(rots))]
        world_part = resting_pose(mesh, rot, 0.0, 0.0)
        # Camera: 30-50 degrees from the vertical, the part about half the image wide.
        dist = max(0.35, 2.2 * diag)
        tilt, az = np.radians(rng.uniform(30, 50)), rng.uniform(0, 2 * np.pi)
        centre = world_part[:3, 3] + np.array([0.0, 0.0, 0.0])
        eye = centre + dist * np.array([np.sin(tilt) * np.cos(az), np.sin(tilt) * np.sin(az), np.cos(tilt)])
        cam = _look_at(eye, centre)
        objects: list[tuple[TriangleMesh, np.ndarray]] = [(mesh, world_part)]
        n_distractors = int(rng.integers(0, 4))
        placed = [np.zeros(2)]
        for _ in range(n_distractors):
            other, _ = parts[names[int(rng.integers(len(names)))]]
            od = float(np.linalg.norm(np.ptp(other.vertices, axis=0)))
            orots = stable_rotations(other)
            for _try in range(20):
                xy = rng.uniform(-1.2, 1.2, size=2) * (diag + od)
                if all(np.linalg.norm(xy - p) > 0.55 * (diag + od) for p in placed):
                    break
            placed.append(xy)
            orot = _yaw(rng.uniform(0, 2 * np.pi)) @ orots[rng.integers(len(orots))]
            objects.append((other, resting_pose(other, orot, float(xy[0]), float(xy[1]))))
        noise = rng.uniform(0.3e-3, 0.5e-3)
        dropout = rng.uniform(0.0, 0.05)
        table = (2.5 * diag + 0.2, 2.5 * diag + 0.2)
        base, labels = render_depth_scene(CAMERA, cam, objects, table=table, depth_noise=noise, dropout=dropout, seed=k)
        visible = int(np.sum(labels == 1))
        occlusion = 0.0
        if rng.uniform() < 0.75:
            # A box or post on the line of sight, part way to the camera, sized to hide
            # up to 40 % of the part.
            for _try in range(8):
                frac = rng.uniform(0.25, 0.5)
                at = centre + frac * (eye - centre)
                side = rng.uniform(-0.4, 0.4) * diag
                lateral = np.cross(eye - centre, [0.0, 0.0, 1.0])
                lateral /= max(np.linalg.norm(lateral), 1e-12)
                at = at + side * lateral
                w = rng.uniform(0.1, 0.3) * diag
                h = at[2] + 0.05 * diag
                occ = TriangleMesh.cuboid([w, w, h])
                pose = np.eye(4)
                pose[:3, 3] = [at[0], at[1], h / 2]
                pts, lab = render_depth_scene(CAMERA, cam, [*objects, (occ, pose)], table=table, depth_noise=noise, dropout=dropout, seed=k)
                seen = int(np.sum(lab == 1))
                o = 1.0 - seen / max(visible, 1)
                if 0.0 < o <= 0.4:
                    base, labels, occlusion = pts, lab, o
                    break
        truth = np.linalg.inv(cam) @ world_part
        # Cameras look along +z with the scan in their frame: the table is at depth > 0.
        scenes.append(Scene(f"{k:02d}_{name}", name, mesh, base, truth, axis, occlusion, n_distractors))
    return scenes


def pose_error(pose: np.ndarray, truth: np.ndarray, axis: np.ndarray | None) -> tuple[float, float]:
    """(translation m, rotation deg); for a part symmetric about ``axis`` (and its flip) the
    rotation error is the angle between the axes."""
    dp = float(np.linalg.norm(pose[:3, 3] - truth[:3, 3]))
    if axis is None:
        c = (np.trace(pose[:3, :3].T @ truth[:3, :3]) - 1) / 2
        return dp, float(np.degrees(np.arccos(np.clip(c, -1, 1))))
    a, b = pose[:3, :3] @ axis, truth[:3, :3] @ axis
    return dp, float(np.degrees(np.arccos(np.clip(abs(a @ b), -1, 1))))
