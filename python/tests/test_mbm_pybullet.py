"""Paths that rotcal returns on MotionBenchMaker problems are collision-free for an independent
checker (issue 14): pybullet (from PyPI) re-checks every returned UR5 and Panda path every
0.005 rad against the problem's boxes and cylinders, with the same sphere model (the spherized
URDF; the helpers are shared with scripts/compare/plan_vs_ompl.py in scripts/compare/mbm_worlds.py).
Skipped when ``../shared/motionbenchmaker`` is absent."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import rotcal
from rotcal.plan import Planner

pb = pytest.importorskip("pybullet")

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts" / "compare"))
from mbm_worlds import (  # noqa: E402
    SCENARIOS,
    allowed_pairs,
    collision_only_urdf,
    dense,
    load_scenario,
    pybullet_obstacle,
    rotcal_world,
)

MBM = Path(__file__).resolve().parents[2].parent / "shared" / "motionbenchmaker"
PROBLEMS_PER_SCENARIO = 4
SPACING = 0.005  # rad between re-checked configurations
TOLERANCE = 1e-4  # m of penetration pybullet may report at a touching contact


@pytest.mark.skipif(not MBM.is_dir(), reason="../shared/motionbenchmaker is absent")
@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_returned_paths_are_collision_free_for_pybullet(name: str, tmp_path: Path) -> None:
    urdf = collision_only_urdf(MBM, name, tmp_path)
    robot = rotcal.Robot.from_urdf(urdf)
    allowed = allowed_pairs(MBM, name, robot)
    client = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(str(urdf), useFixedBase=True, physicsClientId=client)
        index = {pb.getJointInfo(body, i, physicsClientId=client)[1].decode(): i for i in range(pb.getNumJoints(body, physicsClientId=client))}
        joints = [index[name] for name in robot.joint_names]
        planner = Planner("rrt_connect", 1.0)
        checked = paths = 0
        for scenario_name in SCENARIOS:
            scenario = load_scenario(MBM, name, scenario_name)
            order = [scenario["joint_names"].index(n) for n in robot.joint_names]
            for k, problem in enumerate(scenario["problems"][:PROBLEMS_PER_SCENARIO]):
                world = rotcal_world(robot, problem, allowed)
                start = np.array(problem["start"])[order]
                goal = np.array(problem["goal"])[order]
                if not (world.is_valid(start) and world.is_valid(goal)):
                    continue  # invalid under the sphere model, as VAMP skips them
                result = planner.solve(world, start, goal, seed=k, max_iterations=200_000, max_time=5.0)
                if not result.solved:
                    continue
                paths += 1
                obstacles = [pybullet_obstacle(client, o) for o in problem["obstacles"]]
                for q in dense(result.path, SPACING):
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
