"""MotionBenchMaker planning: rotcal beside OMPL's RRTConnect with pybullet collision checks
(pip ``ompl``, ``pybullet``), same run, same problems, same sphere model (issue 14).

Usage: RAYON_NUM_THREADS=1 python scripts/compare/plan_vs_ompl.py [--shared ../shared]
       [--robots ur5 panda] [--scenarios table_pick box ...] [--problems 20] [--repeats 3]
       [--seed 0] [--json out.json]

Problems: the first ``--problems`` problems per scenario of ``<shared>/motionbenchmaker`` whose
start and goal are collision-free for rotcal's world (as VAMP and rotcal's runner skip the
others). Both planners see the sphere model (``*_spherized.urdf``) with self-collision on the
same link pairs (SRDF ``disable_collisions``, adjacent links and pairs touching at the neutral
configuration allowed; see mbm_worlds.py).

- rotcal: the MotionBenchMaker runner's planner (``rotcal_plan::motionbench``: RRT-Connect with
  VAMP's options, i.e. a direct try, tree balancing and dynamic-domain sampling, then
  farthest-visible pruning, 4 shortcuts and a corner-cutting spline), ``Planner("rrt_connect",
  1.0, vamp_options=True, pruning="farthest", shortcuts=4, corner_cut=0.5)``, on ``World`` with motions
  sampled every 0.02 rad, twice: ``motion_check="discrete"`` ("sampled": samples only, as OMPL
  and VAMP) and the default ``"certified_path"`` ("certified": the returned path also proven
  collision-free); 2 s, 200000 iterations, seed ``--seed`` + k for problem k.
- OMPL: ``RealVectorStateSpace`` with the robot's joint limits, the pybullet check as state
  validity checker, checking resolution 0.02 rad (0.02 / the space's maximum extent),
  ``RRTConnect`` with range 1.0, ``solve(2.0)``, then ``simplifySolution()``; seeded per problem
  with ``RNG.setSeed(--seed + k + 1)`` (OMPL ignores seed 0).

Each problem runs rotcal (sampled, certified) and OMPL alternately ``--repeats`` times (wall
clock, perf_counter); a problem's time is its median. The time OMPL spends inside the pybullet
validity callback is measured too. Medians per scenario are over the problems that rotcal, OMPL
and VAMP all solved; ratio = rotcal / other (below 1: rotcal faster). VAMP is not re-measured:
its figures are the recorded ones of ``vamp_reference_timing.json`` (another day and machine).
Each returned path is re-checked in pybullet every 0.005 rad (contacts deeper than 0.1 mm
count). Per-state cost: pybullet's check (joint reset and every closest-point query) and
``World.is_valid``, one call each on 200 uniform random states per problem (median ns).
"""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

os.environ.setdefault("RAYON_NUM_THREADS", "1")

try:
    import pybullet  # noqa: F401  (mbm_worlds needs it)
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou
except ImportError as e:
    raise SystemExit(f"plan_vs_ompl.py needs '{e.name}' (pip install ompl pybullet)") from e

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
import mbm_worlds as mw  # noqa: E402

import rotcal  # noqa: E402
from rotcal.plan import Planner  # noqa: E402

STEP = 1.0  # rad: RRT-Connect range, rotcal's MotionBenchMaker setting
RESOLUTION = 0.02  # rad between checked states of a motion
MAX_TIME = 2.0  # s per query
MAX_ITERATIONS = 200_000
VERIFY_SPACING = 0.005  # rad between re-checked states of a returned path
VERIFY_TOLERANCE = 1e-4  # m of penetration pybullet may report at a touching contact
CHECK_STATES = 200


def run_rotcal(planner: Planner, world: Any, start: np.ndarray, goal: np.ndarray, seed: int) -> dict[str, Any]:
    t0 = time.perf_counter()
    r = planner.solve(world, start, goal, seed=seed, max_iterations=MAX_ITERATIONS, max_time=MAX_TIME)
    wall = time.perf_counter() - t0
    return {"solved": r.solved, "s": wall, "checks": r.collision_checks, "length": r.cost, "raw_length": r.raw_cost, "path": r.path}


def run_ompl(arm: mw.BulletArm, robot: rotcal.Robot, start: np.ndarray, goal: np.ndarray, seed: int) -> dict[str, Any]:
    n = len(start)
    space = ob.RealVectorStateSpace(n)
    bounds = ob.RealVectorBounds(n)
    for i, (lo, hi) in enumerate(zip(robot.lower_limits, robot.upper_limits)):
        bounds.setLow(i, float(lo))
        bounds.setHigh(i, float(hi))
    space.setBounds(bounds)
    ou.setLogLevel(ou.LOG_NONE)  # reseeding after the first RNG logs an error; fresh RNGs follow the seed
    ou.RNG.setSeed(seed)
    ou.setLogLevel(ou.LOG_WARN)
    ss = og.SimpleSetup(space)
    checks, inside = [0], [0.0]

    def valid(state: Any) -> bool:
        t = time.perf_counter()
        ok = arm.is_valid(state[0:n])
        inside[0] += time.perf_counter() - t
        checks[0] += 1
        return ok

    ss.setStateValidityChecker(valid)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(RESOLUTION / space.getMaximumExtent())
    a, b = space.allocState(), space.allocState()
    a[0:n], b[0:n] = [float(v) for v in start], [float(v) for v in goal]
    ss.setStartAndGoalStates(a, b)
    planner = og.RRTConnect(si)
    planner.setRange(STEP)
    ss.setPlanner(planner)
    ss.setup()
    t0 = time.perf_counter()
    ss.solve(MAX_TIME)
    t1 = time.perf_counter()
    out: dict[str, Any] = {"solved": ss.haveExactSolutionPath(), "plan_s": t1 - t0, "plan_checks": checks[0], "plan_check_s": inside[0]}
    out["status"] = ss.getLastPlannerStatus().asString()
    if out["solved"]:
        out["raw_length"] = ss.getSolutionPath().length()
        t1 = time.perf_counter()
        ss.simplifySolution()
        out["simplify_s"] = time.perf_counter() - t1
        out["simplify_checks"] = checks[0] - out["plan_checks"]
        out["simplify_check_s"] = inside[0] - out["plan_check_s"]
        path = ss.getSolutionPath()
        out["length"] = path.length()
        out["path"] = np.array([s[0:n] for s in path.getStates()])
    return out


def invalid_states(arm: mw.BulletArm, path: np.ndarray) -> int:
    """States of ``path``, sampled every VERIFY_SPACING rad, in collision for pybullet."""
    return sum(not arm.is_valid(q, VERIFY_TOLERANCE) for q in mw.dense(path, VERIFY_SPACING))


def check_ns(fn: Any, states: np.ndarray) -> float:
    """Median wall time of one ``fn(q)`` call (ns)."""
    times = []
    for q in states:
        t0 = time.perf_counter_ns()
        fn(q)
        times.append(time.perf_counter_ns() - t0)
    return float(statistics.median(times))


def med(values: list[float]) -> float:
    return float(statistics.median(values)) if values else float("nan")


def run_problem(arm, robot, worlds, planner, start, goal, seed, repeats) -> dict[str, Any]:
    """rotcal (each world of ``worlds``) and OMPL alternately ``repeats`` times on one problem;
    per-problem medians."""
    rot: dict[str, list[dict[str, Any]]] = {key: [] for key in worlds}
    omp = []
    for _ in range(repeats):
        for key, world in worlds.items():
            rot[key].append(run_rotcal(planner, world, start, goal, seed))
        omp.append(run_ompl(arm, robot, start, goal, seed + 1))
    row: dict[str, Any] = {}
    for key, runs in rot.items():
        last = runs[-1]
        row[key] = {
            "solved": all(r["solved"] for r in runs),
            "s": med([r["s"] for r in runs]),
            "runs_s": [r["s"] for r in runs],
            "queries": last["checks"],
            "raw_length": last["raw_length"],
            "length": last["length"],
        }
        if row[key]["solved"]:
            row[key]["path_invalid_states"] = invalid_states(arm, last["path"])
    o = row["ompl"] = {
        "solved": all(x["solved"] for x in omp),
        "status": omp[-1]["status"],
        "plan_s": med([x["plan_s"] for x in omp]),
        "runs_plan_s": [x["plan_s"] for x in omp],
        "plan_checks": omp[-1]["plan_checks"],
    }
    if o["solved"]:
        o["simplify_s"] = med([x["simplify_s"] for x in omp])
        o["total_s"] = med([x["plan_s"] + x["simplify_s"] for x in omp])
        o["check_share"] = med([(x["plan_check_s"] + x["simplify_check_s"]) / (x["plan_s"] + x["simplify_s"]) for x in omp])
        o["runs_simplify_s"] = [x["simplify_s"] for x in omp]
        last = omp[-1]
        o.update(simplify_checks=last["simplify_checks"], raw_length=last["raw_length"], length=last["length"])
        path = last["path"]
        o["path_states"] = len(path)
        o["path_endpoints_ok"] = bool(np.allclose(path[0], start) and np.allclose(path[-1], goal))
        o["path_invalid_states"] = invalid_states(arm, path)
    return row


def summarize(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Per-scenario figures; time medians over the problems every planner solved."""
    keys = ("sampled", "certified", "ompl")
    both = [r for r in rows if all(r[k]["solved"] for k in keys) and r["vamp"].get("solved")]
    out: dict[str, Any] = {"problems": len(rows), "common": len(both)}
    for k in keys:
        out[f"solved_{k}"] = sum(r[k]["solved"] for r in rows)
        out[f"invalid_paths_{k}"] = sum(r[k].get("path_invalid_states", 0) > 0 for r in rows)
        out[f"length_{k}"] = med([r[k]["length"] for r in both])
    out["solved_vamp"] = sum(bool(r["vamp"].get("solved")) for r in rows)
    ompl = med([r["ompl"]["total_s"] for r in both])
    vamp = med([(r["vamp"]["plan_us"] + r["vamp"]["simp_us"]) * 1e-6 for r in both])
    for k in ("sampled", "certified"):
        out[f"{k}_s"] = t = med([r[k]["s"] for r in both])
        out[f"{k}_over_ompl"] = t / ompl
        out[f"{k}_over_vamp"] = t / vamp
    out.update(
        ompl_plan_s=med([r["ompl"]["plan_s"] for r in both]),
        ompl_simplify_s=med([r["ompl"]["simplify_s"] for r in both]),
        ompl_total_s=ompl,
        ompl_check_share=med([r["ompl"]["check_share"] for r in both]),
        ompl_checks=med([r["ompl"]["plan_checks"] + r["ompl"]["simplify_checks"] for r in both]),
        vamp_plan_s=med([r["vamp"]["plan_us"] * 1e-6 for r in both]),
        vamp_plan_simplify_s=vamp,
        length_vamp=med([r["vamp"]["cost1"] for r in both]),
        ompl_bad_endpoints=sum(not r["ompl"].get("path_endpoints_ok", True) for r in rows),
        pybullet_start_goal_invalid=sum(not r["pybullet_start_goal_valid"] for r in rows),
        pybullet_check_ns=med([r["pybullet_check_ns"] for r in rows]),
        rotcal_check_ns=med([r["rotcal_check_ns"] for r in rows]),
    )
    return out


def markdown(summaries: list[dict[str, Any]]) -> str:
    ms = "{:.3f}".format
    lines = [
        (
            "| robot | scenario | solved rotcal sampled, certified / OMPL / VAMP‡ (of) | n | rotcal sampled / certified (ms) "
            "| OMPL plan (ms) | OMPL simplify (ms) | OMPL total (ms) | rotcal / OMPL, sampled / certified "
            "| VAMP‡ plan + simplify (ms) | rotcal / VAMP‡, sampled / certified |"
        ),
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for s in summaries:
        lines.append(
            f"| {s['robot']} | {s['scenario']} | {s['solved_sampled']}, {s['solved_certified']} / {s['solved_ompl']} / "
            f"{s['solved_vamp']} ({s['problems']}) | {s['common']} | {ms(s['sampled_s'] * 1e3)} / {ms(s['certified_s'] * 1e3)} "
            f"| {ms(s['ompl_plan_s'] * 1e3)} | {ms(s['ompl_simplify_s'] * 1e3)} | {ms(s['ompl_total_s'] * 1e3)} "
            f"| {s['sampled_over_ompl']:.4f} / {s['certified_over_ompl']:.4f} | {ms(s['vamp_plan_simplify_s'] * 1e3)} "
            f"| {s['sampled_over_vamp']:.1f} / {s['certified_over_vamp']:.1f} |"
        )
    lines += [
        "",
        (
            "| robot | scenario | OMPL state checks | OMPL time in pybullet checks | pybullet check (ns) | rotcal is_valid (ns) "
            "| length rotcal sampled / certified / OMPL / VAMP‡ (rad) | invalid paths rotcal sampled / certified / OMPL "
            "| start/goal invalid for pybullet |"
        ),
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for s in summaries:
        lines.append(
            f"| {s['robot']} | {s['scenario']} | {s['ompl_checks']:.0f} | {s['ompl_check_share'] * 100:.0f}% "
            f"| {s['pybullet_check_ns']:.0f} | {s['rotcal_check_ns']:.0f} | {s['length_sampled']:.3f} / "
            f"{s['length_certified']:.3f} / {s['length_ompl']:.3f} / {s['length_vamp']:.3f} "
            f"| {s['invalid_paths_sampled']} / {s['invalid_paths_certified']} / {s['invalid_paths_ompl']} "
            f"| {s['pybullet_start_goal_invalid']} |"
        )
    lines += [
        "",
        (
            "Times: medians over the n problems every planner solved, wall clock, per problem the median of the "
            "repeats; ratio below 1: rotcal faster. ‡ VAMP: recorded figures (vamp_reference_timing.json), measured "
            "on another day/machine, not in this run."
        ),
    ]
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--shared", type=Path, default=Path(__file__).resolve().parents[3] / "shared")
    ap.add_argument("--robots", nargs="+", default=["ur5", "panda"], choices=["ur5", "panda"])
    ap.add_argument("--scenarios", nargs="+", default=mw.SCENARIOS, choices=mw.SCENARIOS)
    ap.add_argument("--problems", type=int, default=20, help="first K valid problems per scenario")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path)
    a = ap.parse_args()
    mbm = a.shared / "motionbenchmaker"
    if not (mbm / "vamp_reference_timing.json").is_file():
        raise SystemExit(f"{mbm} not found (or has no vamp_reference_timing.json): pass --shared")
    vamp_file = json.loads((mbm / "vamp_reference_timing.json").read_text())
    planner = Planner("rrt_connect", STEP, vamp_options=True, pruning="farthest", shortcuts=4, corner_cut=0.5)
    rows: list[dict[str, Any]] = []
    summaries = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in a.robots:
            urdf = mw.collision_only_urdf(mbm, name, Path(tmp))
            robot = rotcal.Robot.from_urdf(urdf)
            allowed = mw.allowed_pairs(mbm, name, robot)
            arm = mw.BulletArm(urdf, robot, allowed)
            try:
                for scenario in a.scenarios:
                    data = mw.load_scenario(mbm, name, scenario)
                    order = [data["joint_names"].index(j) for j in robot.joint_names]
                    vamp = {p["id"]: p for p in vamp_file["robots"][name][scenario]}
                    scenario_rows: list[dict[str, Any]] = []
                    for k, problem in enumerate(data["problems"]):
                        if len(scenario_rows) == a.problems:
                            break
                        worlds = {
                            key: mw.rotcal_world(robot, problem, allowed, resolution=RESOLUTION, motion_check=check)
                            for key, check in (("sampled", "discrete"), ("certified", "certified_path"))
                        }
                        world = worlds["certified"]
                        start, goal = np.array(problem["start"])[order], np.array(problem["goal"])[order]
                        if not (world.is_valid(start) and world.is_valid(goal)):
                            continue
                        if world.self_pair_count != arm.sphere_pairs:
                            raise SystemExit(f"{name}: rotcal checks {world.self_pair_count} self pairs, pybullet {arm.sphere_pairs}")
                        arm.set_obstacles(problem["obstacles"])
                        row = {"robot": name, "scenario": scenario, "id": problem["id"], "seed": a.seed + k}
                        row["pybullet_start_goal_valid"] = arm.is_valid(start) and arm.is_valid(goal)
                        row.update(run_problem(arm, robot, worlds, planner, start, goal, a.seed + k, a.repeats))
                        row["vamp"] = vamp.get(problem["id"], {})
                        rng = np.random.default_rng(a.seed + k)
                        lo, hi = robot.lower_limits, robot.upper_limits
                        states = lo + (hi - lo) * rng.random((CHECK_STATES, len(lo)))
                        row["pybullet_check_ns"] = check_ns(arm.is_valid, states)
                        row["rotcal_check_ns"] = check_ns(world.is_valid, states)
                        scenario_rows.append(row)
                        r, c, o = row["sampled"], row["certified"], row["ompl"]
                        print(
                            f"{name} {scenario} #{problem['id']}: rotcal {r['solved']} {r['s'] * 1e3:.2f} ms, "
                            f"certified {c['solved']} {c['s'] * 1e3:.2f} ms, "
                            f"OMPL {o['status']} plan {o['plan_s'] * 1e3:.1f} ms simplify {o.get('simplify_s', float('nan')) * 1e3:.1f} ms",
                            flush=True,
                        )
                    rows += scenario_rows
                    summaries.append({"robot": name, "scenario": scenario, **summarize(scenario_rows)})
            finally:
                arm.close()
    table = markdown(summaries)
    print()
    print(table)
    if a.json:
        settings = {
            "problems": a.problems, "repeats": a.repeats, "seed": a.seed, "step": STEP, "resolution": RESOLUTION,
            "max_time_s": MAX_TIME, "max_iterations": MAX_ITERATIONS, "rotcal_planner": planner.spec,
            "rotcal_motion_checks": {"sampled": "discrete", "certified": "certified_path"},
            "ompl": "RRTConnect + SimpleSetup.simplifySolution()",
            "RAYON_NUM_THREADS": os.environ.get("RAYON_NUM_THREADS"), "loadavg": os.getloadavg(),
            "versions": {m: importlib.metadata.version(m) for m in ("rotcal", "ompl", "pybullet", "numpy")},
            "vamp_note": "recorded figures from vamp_reference_timing.json (another day/machine), not re-measured: "
            + vamp_file["description"],
        }
        a.json.write_text(json.dumps({"settings": settings, "summary": summaries, "problems": rows}, indent=1, default=float))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
