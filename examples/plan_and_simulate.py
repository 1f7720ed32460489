"""Plan between two workstations, time-parameterise the path, and track it with computed-torque
control and with PID on a mismatched model (the paper's sections 2.3, 4.1 and 4.2).

    python3 examples/plan_and_simulate.py [--quick]

Steps: the three-workstation scene around rotcal6 -> collision-free plan between TCP poses
above two tables (improved RRT) -> time-optimal parameterization under the robot's velocity
and torque limits -> closed-loop simulation of both controllers, each believing a payload of
2 kg while the arm carries 3 kg, with sensor noise -> a Table-7 style comparison.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

import rotcal
from rotcal.control import ComputedTorque, Pid, compare_tracking, simulate
from rotcal.plan import Planner, World, time_optimal

SCENE = Path(__file__).resolve().parents[1] / "data" / "scenes" / "three_workstations.toml"


def above_table(azimuth_deg: float, radius: float = 0.7, z: float = 0.45) -> np.ndarray:
    """A TCP pose above the table at ``azimuth_deg``, tool pointing down."""
    a = math.radians(azimuth_deg)
    pose = np.eye(4)
    pose[:3, :3] = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]]) @ np.diag([-1.0, 1.0, -1.0])
    pose[:3, 3] = [radius * math.cos(a), radius * math.sin(a), z]
    return pose


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="coarser time grid and control period")
    args = parser.parse_args(argv)

    robot = rotcal.robots.rotcal6()
    world = World(robot, SCENE, capsule_radius=0.06)
    plan = world.plan_between_poses(above_table(-75.0), above_table(75.0), planner=Planner("improved_rrt", 0.3), seed=1, max_time=10.0)
    if not plan.solved:
        print("no collision-free path found")
        return 1
    print(f"planned {len(plan.path)} waypoints, joint-space length {plan.result.cost:.3f} rad")

    payload_true = {"mass": 3.0, "com": [0.0, 0.0, 0.07]}
    payload_believed = {"mass": 2.0, "com": [0.0, 0.0, 0.05]}
    traj = time_optimal(robot, plan.path, acceleration=4.0, samples=40 if args.quick else 120, payload=payload_true)
    print(f"time-optimal duration {traj.duration:.3f} s ({len(traj.times)} grid samples)")

    step = 2e-3 if args.quick else 1e-3
    w = 20.0  # closed-loop bandwidth, rad/s
    ctc = ComputedTorque(robot, 3 * w * w, 3 * w, w**3, payload=payload_believed)
    # PID with the same nominal poles, scaled by the mass matrix diagonal at the start.
    m = np.diag(rotcal.dynamics.mass_matrix(robot, plan.path[0], payload=payload_believed))
    pid = Pid(3 * w * w * m, w**3 * m, 3 * w * m, torque_limit=robot.effort_limits)
    runs = [
        simulate(robot, c, traj, step=step, payload=payload_true, noise_q=1e-4, noise_v=1e-3, seed=7, settle_time=0.3)
        for c in (ctc, pid)
    ]
    for r in runs:
        peak = np.abs(r.tau).max(axis=0) / robot.effort_limits
        print(f"{r.controller}: {len(r)} samples, peak torque {100 * peak.max():.0f} % of the effort limit")
    print(compare_tracking(runs[0], runs[1]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
