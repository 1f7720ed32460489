"""Paths that rotcal returns on MotionBenchMaker problems are collision-free for an independent
checker (issue 14): pybullet (from PyPI) re-checks every returned UR5 and Panda path every
0.005 rad against the problem's boxes and cylinders, with the same sphere model (the spherized
URDF). Skipped when ``../shared/motionbenchmaker`` is absent."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import rotcal
from rotcal.plan import Planner, World

pb = pytest.importorskip("pybullet")

MBM = Path(__file__).resolve().parents[2].parent / "shared" / "motionbenchmaker"
SCENARIOS = ["table_pick", "box", "bookshelf_small", "bookshelf_tall", "bookshelf_thin"]
PROBLEMS_PER_SCENARIO = 4
SPACING = 0.005  # rad between re-checked configurations
TOLERANCE = 1e-4  # m of penetration pybullet may report at a touching contact


def obstacle_dict(o: dict[str, Any]) -> dict[str, Any]:
    pose = {"xyz": o["pose"]["position"], "quat_xyzw": o["pose"]["orientation_xyzw"]}
    if o["type"] == "box":
        return {"shape": "box", "size": o["size"], **pose}
    if o["type"] == "cylinder":
        return {"shape": "cylinder", "radius": o["radius"], "length": o["length"], **pose}
    assert o["type"] == "sphere", o
    return {"shape": "sphere", "radius": o["radius"], **pose}


def pybullet_obstacle(client: int, o: dict[str, Any]) -> int:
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


def collision_only_urdf(name: str, tmp: Path) -> Path:
    """The spherized URDF without its visuals (pybullet does not resolve ``package://``)."""
    text = (MBM / name / "robot" / f"{name}_spherized.urdf").read_text()
    text = re.sub(r"<visual>.*?</visual>", "", text, flags=re.S)
    out = tmp / f"{name}_spheres.urdf"
    out.write_text(text)
    return out


def dense(path: np.ndarray) -> np.ndarray:
    out = [path[0]]
    for a, b in zip(path[:-1], path[1:]):
        steps = max(1, math.ceil(np.linalg.norm(b - a) / SPACING))
        out.extend(a + (b - a) * (k / steps) for k in range(1, steps + 1))
    return np.array(out)


@pytest.mark.skipif(not MBM.is_dir(), reason="../shared/motionbenchmaker is absent")
@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_returned_paths_are_collision_free_for_pybullet(name: str, tmp_path: Path) -> None:
    urdf = collision_only_urdf(name, tmp_path)
    robot = rotcal.Robot.from_urdf(urdf)
    srdf = (MBM / name / "robot" / f"{name}.srdf").read_text()
    allowed = re.findall(r'<disable_collisions\s+link1="([^"]+)"\s+link2="([^"]+)"', srdf)
    frames = set(robot.frame_names)
    allowed = [(a, b) for a, b in allowed if a in frames and b in frames]
    client = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(str(urdf), useFixedBase=True, physicsClientId=client)
        index = {pb.getJointInfo(body, i, physicsClientId=client)[1].decode(): i for i in range(pb.getNumJoints(body, physicsClientId=client))}
        joints = [index[name] for name in robot.joint_names]
        planner = Planner("rrt_connect", 1.0)
        checked = paths = 0
        for scenario_name in SCENARIOS:
            scenario = json.loads((MBM / name / f"{scenario_name}.json").read_text())
            order = [scenario["joint_names"].index(n) for n in robot.joint_names]
            for k, problem in enumerate(scenario["problems"][:PROBLEMS_PER_SCENARIO]):
                world = World(
                    robot,
                    [obstacle_dict(o) for o in problem["obstacles"]],
                    self_collision=True,
                    allowed_pairs=allowed,
                    ignore_pairs_colliding_at_neutral=True,
                )
                start = np.array(problem["start"])[order]
                goal = np.array(problem["goal"])[order]
                if not (world.is_valid(start) and world.is_valid(goal)):
                    continue  # invalid under the sphere model, as VAMP skips them
                result = planner.solve(world, start, goal, seed=k, max_iterations=200_000, max_time=5.0)
                if not result.solved:
                    continue
                paths += 1
                obstacles = [pybullet_obstacle(client, o) for o in problem["obstacles"]]
                for q in dense(result.path):
                    for j, value in zip(joints, q):
                        pb.resetJointState(body, j, value, physicsClientId=client)
                    pb.performCollisionDetection(physicsClientId=client)
                    for obstacle in obstacles:
                        for contact in pb.getClosestPoints(body, obstacle, 0.0, physicsClientId=client):
                            assert contact[8] >= -TOLERANCE, (
                                f"{name} {scenario_name} problem {problem['id']}: pybullet finds link {contact[3]} "
                                f"{-contact[8] * 1e3:.3f} mm inside an obstacle at q = {q.tolist()}"
                            )
                    checked += 1
                for obstacle in obstacles:
                    pb.removeBody(obstacle, physicsClientId=client)
        # Most of the 20 problems are valid and solved; each path was re-checked densely.
        assert paths >= 15, paths
        assert checked > 100 * paths
    finally:
        pb.disconnect(client)
