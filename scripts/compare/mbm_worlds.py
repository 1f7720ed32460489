"""MotionBenchMaker problems (``mbm-json-v1`` files of ``../shared/motionbenchmaker``) as a
rotcal :class:`~rotcal.plan.World` and as a pybullet scene with the same sphere model.

Used by ``plan_vs_ompl.py`` and by ``python/tests/test_mbm_pybullet.py``. The rotcal side is
configured as ``rotcal_plan::motionbench`` does (sphere model, self-collision with the SRDF's
``disable_collisions`` pairs, adjacent links and pairs touching at the neutral configuration
allowed). :class:`BulletArm` checks the same link pairs in pybullet.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import math
import os
import re
import sys
from pathlib import Path
from collections.abc import Iterator
from typing import Any

import numpy as np
import pybullet as pb

import rotcal
from rotcal.plan import World

SCENARIOS = ["table_pick", "box", "bookshelf_small", "bookshelf_tall", "bookshelf_thin"]
MAX_COMPOUND = 16  # shapes per pybullet compound collision shape


def load_scenario(mbm: Path, name: str, scenario: str) -> dict[str, Any]:
    """One scenario file ``<mbm>/<name>/<scenario>.json``."""
    data = json.loads((mbm / name / f"{scenario}.json").read_text())
    assert data["format"] == "mbm-json-v1", data["format"]
    return data


def collision_only_urdf(mbm: Path, name: str, tmp: Path) -> Path:
    """The spherized URDF without its visuals (pybullet does not resolve ``package://``)."""
    text = (mbm / name / "robot" / f"{name}_spherized.urdf").read_text()
    text = re.sub(r"<visual>.*?</visual>", "", text, flags=re.DOTALL)
    out = tmp / f"{name}_spheres.urdf"
    out.write_text(text)
    return out


def allowed_pairs(mbm: Path, name: str, robot: rotcal.Robot) -> list[tuple[str, str]]:
    """The SRDF's ``disable_collisions`` pairs between frames of ``robot``."""
    srdf = (mbm / name / "robot" / f"{name}.srdf").read_text()
    pairs = re.findall(r'<disable_collisions\s+link1="([^"]+)"\s+link2="([^"]+)"', srdf)
    frames = set(robot.frame_names)
    return [(a, b) for a, b in pairs if a in frames and b in frames]


def obstacle_dict(o: dict[str, Any]) -> dict[str, Any]:
    """An mbm-json obstacle as a rotcal obstacle dict."""
    pose = {"xyz": o["pose"]["position"], "quat_xyzw": o["pose"]["orientation_xyzw"]}
    if o["type"] == "box":
        return {"shape": "box", "size": o["size"], **pose}
    if o["type"] == "cylinder":
        return {"shape": "cylinder", "radius": o["radius"], "length": o["length"], **pose}
    assert o["type"] == "sphere", o
    return {"shape": "sphere", "radius": o["radius"], **pose}


def rotcal_world(robot: rotcal.Robot, problem: dict[str, Any], allowed: list[tuple[str, str]], **kw: Any) -> World:
    """The problem's world as the MotionBenchMaker runner builds it."""
    obstacles: list[Any] = [obstacle_dict(o) for o in problem["obstacles"]]
    return World(
        robot,
        obstacles,
        self_collision=True,
        allowed_pairs=allowed,
        ignore_pairs_colliding_at_neutral=True,
        **kw,
    )


def pybullet_obstacle(client: int, o: dict[str, Any]) -> int:
    """One obstacle as a static pybullet body."""
    if o["type"] == "box":
        shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[0.5 * s for s in o["size"]], physicsClientId=client)
    elif o["type"] == "cylinder":
        shape = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=o["radius"], height=o["length"], physicsClientId=client)
    else:
        shape = pb.createCollisionShape(pb.GEOM_SPHERE, radius=o["radius"], physicsClientId=client)
    return pb.createMultiBody(
        baseMass=0.0,
        baseCollisionShapeIndex=shape,
        basePosition=o["pose"]["position"],
        baseOrientation=o["pose"]["orientation_xyzw"],
        physicsClientId=client,
    )


def dense(path: np.ndarray, spacing: float) -> np.ndarray:
    """``path`` with every segment cut into pieces of at most ``spacing`` (rad)."""
    out = [path[0]]
    for a, b in zip(path[:-1], path[1:]):
        steps = max(1, math.ceil(np.linalg.norm(b - a) / spacing))
        out.extend(a + (b - a) * (k / steps) for k in range(1, steps + 1))
    return np.array(out)


@contextlib.contextmanager
def quiet_stdout() -> Iterator[None]:
    """Silences C-level stdout (pybullet's URDF importer warnings)."""
    sys.stdout.flush()
    saved, null = os.dup(1), os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 1)
    try:
        yield
    finally:
        os.dup2(saved, 1)
        os.close(null)
        os.close(saved)


class BulletArm:
    """The sphere-model robot in a pybullet DIRECT client, checking the link pairs rotcal checks.

    Self-collision pairs: links with collision spheres that are not adjacent (the same rigid
    group, or one group's joint hanging off the other group, fixed joints merged as rotcal
    does), not allowed by the SRDF and not touching at ``robot.neutral()``. Obstacles are
    static compound bodies (up to 16 shapes each). A state is valid when no pybullet
    closest-point distance is below ``-tolerance``.
    """

    def __init__(self, urdf: Path, robot: rotcal.Robot, allowed: list[tuple[str, str]]) -> None:
        self.client = c = pb.connect(pb.DIRECT)
        with quiet_stdout():
            self.body = pb.loadURDF(str(urdf), useFixedBase=True, physicsClientId=c)
        info = [pb.getJointInfo(self.body, i, physicsClientId=c) for i in range(pb.getNumJoints(self.body, physicsClientId=c))]
        index = {i[1].decode(): i[0] for i in info}
        self.joints = [index[n] for n in robot.joint_names]
        names = {i[0]: i[12].decode() for i in info}
        names[-1] = pb.getBodyInfo(self.body, physicsClientId=c)[0].decode()
        parent = {i[0]: i[16] for i in info}
        fixed = {i[0]: i[2] == pb.JOINT_FIXED for i in info}

        def group(link: int) -> int:
            while link != -1 and fixed[link]:
                link = parent[link]
            return link

        def adjacent(a: int, b: int) -> bool:
            ga, gb = group(a), group(b)
            return ga == gb or (gb != -1 and group(parent[gb]) == ga) or (ga != -1 and group(parent[ga]) == gb)

        spheres = {k: len(pb.getCollisionShapeData(self.body, k, physicsClientId=c)) for k in names}
        skip = {frozenset(p) for p in allowed}
        pairs = [
            (a, b)
            for a, b in itertools.combinations(sorted(k for k in names if spheres[k]), 2)
            if not adjacent(a, b) and frozenset((names[a], names[b])) not in skip
        ]
        self.set_q(robot.neutral())
        self.pairs = [(a, b) for a, b in pairs if self._self_free([(a, b)], 0.0)]
        self.sphere_pairs = sum(spheres[a] * spheres[b] for a, b in self.pairs)
        self.obstacles: list[int] = []

    def close(self) -> None:
        pb.disconnect(self.client)

    def set_obstacles(self, obstacles: list[dict[str, Any]]) -> None:
        """Replaces the scene by ``obstacles`` (mbm-json dicts)."""
        c = self.client
        for body in self.obstacles:
            pb.removeBody(body, physicsClientId=c)
        self.obstacles = []
        for k in range(0, len(obstacles), MAX_COMPOUND):
            chunk = obstacles[k : k + MAX_COMPOUND]
            types = {"box": pb.GEOM_BOX, "cylinder": pb.GEOM_CYLINDER, "sphere": pb.GEOM_SPHERE}
            shape = pb.createCollisionShapeArray(
                [types[o["type"]] for o in chunk],
                radii=[o.get("radius", 0.0) for o in chunk],
                halfExtents=[[0.5 * s for s in o.get("size", (0.0, 0.0, 0.0))] for o in chunk],
                lengths=[o.get("length", 0.0) for o in chunk],
                collisionFramePositions=[o["pose"]["position"] for o in chunk],
                collisionFrameOrientations=[o["pose"]["orientation_xyzw"] for o in chunk],
                physicsClientId=c,
            )
            self.obstacles.append(pb.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=shape, physicsClientId=c))

    def set_q(self, q: Any) -> None:
        pb.resetJointStatesMultiDof(self.body, self.joints, [[v] for v in q], physicsClientId=self.client)

    def _self_free(self, pairs: list[tuple[int, int]], tolerance: float) -> bool:
        b, c = self.body, self.client
        for a, k in pairs:
            for p in pb.getClosestPoints(b, b, 0.0, linkIndexA=a, linkIndexB=k, physicsClientId=c):
                if p[8] < -tolerance:
                    return False
        return True

    def is_valid(self, q: Any, tolerance: float = 0.0) -> bool:
        """Whether ``q`` (rotcal joint order) is free of obstacles and of self-collision."""
        self.set_q(q)
        b, c = self.body, self.client
        for o in self.obstacles:
            for p in pb.getClosestPoints(b, o, 0.0, physicsClientId=c):
                if p[8] < -tolerance:
                    return False
        return self._self_free(self.pairs, tolerance)
