"""A held-out MotionBenchMaker scenario type: a cage of thin bars around the goal (issue 14's
narrow passage). Writes ``mbm-json-v1`` problem files that ``rotcal bench mbm`` (and any
MotionBenchMaker runner) reads.

Usage: python scripts/compare/mbm_cage.py [--shared ../shared] [--robot ur5] [--problems 30]
       [--seed 0] --out DIR

For each problem: a random collision-free goal configuration; around the tip link's position
there, ``--bars`` vertical bars (cylinders of radius ``--bar-radius``, 0.4 m long) on a circle
of radius ``--cage-radius``, and a ring of horizontal bars above and below; every bar that
comes within ``--gap`` of the arm at the goal is left out, so the arm reaches the goal only
through the gap it sits in. A problem is kept only when it is solvable: a straight
collision-free motion leads from the goal out of the cage, to a configuration that rotcal's
MotionBenchMaker planner reaches from the start (5 s). The starts are those of the shipped
``table_pick`` problems, in turn. Start and goal are checked with rotcal's World (the runner's
sphere model and self-collision pairs). ``DIR/<robot>/cage.json`` is written with a link
``DIR/<robot>/robot`` to the shared sphere model, as the runner expects, so that

    rotcal bench mbm DIR/ur5/cage.json --robot ur5

runs it. Deterministic for a seed.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import mbm_worlds as mw  # noqa: E402

import rotcal  # noqa: E402
from rotcal.plan import Planner  # noqa: E402

TIP = {"ur5": "tool0", "panda": "panda_hand"}


def cylinder(name: str, radius: float, length: float, centre: Any, axis: Any) -> dict[str, Any]:
    """A cylinder obstacle along the unit vector ``axis`` (its local z)."""
    z = np.array([0.0, 0.0, 1.0])
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    v = np.cross(z, a)
    s, c = np.linalg.norm(v), float(z @ a)
    if s < 1e-12:
        quat = [0.0, 0.0, 0.0, 1.0] if c > 0 else [1.0, 0.0, 0.0, 0.0]
    else:
        half = 0.5 * math.atan2(s, c)
        quat = [*(v / s * math.sin(half)), math.cos(half)]
    return {
        "type": "cylinder",
        "name": name,
        "radius": radius,
        "length": length,
        "pose": {"position": [float(x) for x in centre], "orientation_xyzw": [float(x) for x in quat]},
        "frame": "world",
    }


def cage(centre: np.ndarray, a: argparse.Namespace) -> list[dict[str, Any]]:
    """Vertical bars on a circle around ``centre``, and two rings of horizontal bars."""
    bars = []
    r, n = a.cage_radius, a.bars
    for k in range(n):
        phi = 2 * math.pi * k / n
        p = centre + [r * math.cos(phi), r * math.sin(phi), 0.0]
        bars.append(cylinder(f"bar{k}", a.bar_radius, 0.4, p, [0, 0, 1]))
    chord = 2 * r * math.sin(math.pi / n)
    for ring, dz in (("top", 0.2), ("bottom", -0.2)):
        for k in range(n):
            phi = 2 * math.pi * (k + 0.5) / n
            p = centre + [r * math.cos(phi) * math.cos(math.pi / n), r * math.sin(phi) * math.cos(math.pi / n), dz]
            bars.append(cylinder(f"{ring}{k}", a.bar_radius, chord, p, [-math.sin(phi), math.cos(phi), 0.0]))
    return bars


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--shared", type=Path, default=Path(__file__).resolve().parents[2].parent / "shared")
    ap.add_argument("--robot", choices=sorted(TIP), default="ur5")
    ap.add_argument("--problems", type=int, default=30)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--bars", type=int, default=12)
    ap.add_argument("--bar-radius", type=float, default=0.008)
    ap.add_argument("--cage-radius", type=float, default=0.16)
    ap.add_argument("--gap", type=float, default=0.01, help="clearance of the kept bars from the arm at the goal (m)")
    ap.add_argument("--out", type=Path, required=True)
    a = ap.parse_args()
    mbm = a.shared / "motionbenchmaker"
    urdf = mbm / a.robot / "robot" / f"{a.robot}_spherized.urdf"
    if not urdf.is_file():
        raise SystemExit(f"{urdf} not found: pass --shared")
    if a.problems < 1 or a.bars < 3 or not (0 < a.bar_radius < a.cage_radius) or a.gap < 0:
        raise SystemExit("need --problems >= 1, --bars >= 3, 0 < --bar-radius < --cage-radius, --gap >= 0")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the sphere model's visual meshes are not shipped
        robot = rotcal.Robot.from_urdf(urdf)
    allowed = mw.allowed_pairs(mbm, a.robot, robot)
    rng = np.random.default_rng(a.seed)

    def world(obstacles: list[dict[str, Any]]) -> Any:
        return mw.rotcal_world(robot, {"obstacles": obstacles}, allowed)

    # Starts: those of the shipped problems of the scenario MotionBenchMaker calls table_pick.
    starts = [np.array(p["start"]) for p in mw.load_scenario(mbm, a.robot, "table_pick")["problems"]]
    planner = Planner("rrt_connect", 1.0, vamp_options=True, pruning="farthest", shortcuts=4, corner_cut=0.5)

    def random_q() -> np.ndarray:
        return robot.random_configuration(int(rng.integers(2**63)))

    problems: list[dict[str, Any]] = []
    tries = 0
    while len(problems) < a.problems:
        tries += 1
        if tries > 200 * a.problems:
            raise SystemExit(f"only {len(problems)} problems after {tries} tries")
        goal = random_q()
        tip = robot.link_poses(goal)[TIP[a.robot]][:3, 3]
        if tip[2] < 0.35:
            continue
        bars = cage(tip, a)
        grown = [dict(b, radius=b["radius"] + a.gap) for b in bars]
        kept = [b for b, g in zip(bars, grown) if world([g]).is_valid(goal)]
        obstacles = kept
        w = world(obstacles)
        if len(kept) < len(bars) // 2 or not w.is_valid(goal):
            continue
        # Solvable by construction: a straight, collision-free way out of the cage from the goal
        # to a configuration that a plan from the start reaches.
        def outside(q: np.ndarray) -> bool:
            return bool(np.linalg.norm(robot.link_poses(q)[TIP[a.robot]][:3, 3] - tip) > a.cage_radius + 0.1)

        start = starts[len(problems) % len(starts)]
        if not w.is_valid(start) or not outside(start):
            continue
        lo, hi = robot.lower_limits, robot.upper_limits
        exits = (np.clip(goal + rng.uniform(-1.0, 1.0, goal.shape), lo, hi) for _ in range(100))
        exit_q = next((q for q in exits if outside(q) and w.is_valid(q) and w.motion_valid(goal, q)), None)
        if exit_q is None or not planner.solve(w, start, exit_q, seed=0, max_iterations=200_000, max_time=5.0).solved:
            continue
        problems.append(
            {
                "id": len(problems) + 1,
                "start": [float(x) for x in start],
                "goal": [float(x) for x in goal],
                "obstacles": obstacles,
            }
        )
    out = a.out / a.robot
    out.mkdir(parents=True, exist_ok=True)
    link = out / "robot"
    if not link.exists():
        link.symlink_to((mbm / a.robot / "robot").resolve(), target_is_directory=True)
    doc = {
        "format": "mbm-json-v1",
        "robot": a.robot,
        "scenario": "cage",
        "frame": "world",
        "joint_names": robot.joint_names,
        "problems": problems,
    }
    (out / "cage.json").write_text(json.dumps(doc, indent=1))
    bars_kept = [len(p["obstacles"]) for p in problems]
    print(
        f"{out / 'cage.json'}: {len(problems)} problems ({tries} goals tried), "
        f"{min(bars_kept)}-{max(bars_kept)} of {3 * a.bars} bars kept"
    )


if __name__ == "__main__":
    main()
