"""Closed-form IK side by side with EAIK (pip `eaik`, subproblem decomposition after IK-Geo).

For each robot (the UR5 and KR16 of ../shared, the Panda with joint 7 fixed, and three
synthetic standard D-H arms of the families EAIK solves through a quartic or with three
parallel base axes: a spherical wrist with skew axes 2 and 3, axes 2 ∥ 3 ∥ 4 with an offset
wrist, axes 1 ∥ 2 ∥ 3 with axes 5 and 6 meeting), both libraries solve the same random
configurations' poses, each in its own frame convention (each computes its targets with its
own forward kinematics from the same joint values), in one run:

- coverage: the share of poses whose generating configuration is among the solutions (EAIK's
  solutions count when flagged exact or when they meet the pose to 1e-6: its subproblem 5
  flags every solution least-squares);
- pose error: the worst position / rotation error of any returned solution (own FK);
- time per call from Python (a loop of single calls) and per pose in a batch (EAIK's
  IK_batched, rotcal's ik_batch on one thread: the compiled loop, without Python per pose).

Usage: python scripts/compare/ik_vs_eaik.py [--samples 2000] [--shared ../shared]
Run with RAYON_NUM_THREADS=1 so that batch figures are per core.
"""

from __future__ import annotations

import argparse
import os
import time
import warnings
from pathlib import Path

import numpy as np

import rotcal

try:
    from eaik.IK_DH import DhRobot
    from eaik.IK_URDF import UrdfRobot
except ImportError as e:  # pragma: no cover
    raise SystemExit(f"needs the eaik wheel: pip install eaik ({e})")

# Standard D-H rows (a m, alpha deg, d m) of the synthetic arms, as in
# crates/rotcal-core/tests/analytic_ik_families.rs and benches/kinematics.rs.
DH_ARMS = {
    "skew axes 2, 3 + spherical wrist (SP5)": [
        (0.1, 80.0, 0.3), (0.4, 60.0, 0.05), (0.08, 90.0, 0.02),
        (0.0, -90.0, 0.35), (0.0, 90.0, 0.0), (0.0, 0.0, 0.08),
    ],
    "axes 2 ∥ 3 ∥ 4, offset wrist (SP6)": [
        (0.0, 90.0, 0.16), (-0.425, 0.0, 0.0), (-0.39, 0.0, 0.0),
        (0.0, 90.0, 0.13), (0.05, -90.0, 0.1), (0.0, 0.0, 0.1),
    ],
    "axes 1 ∥ 2 ∥ 3, axes 5, 6 meet": [
        (0.3, 0.0, 0.4), (0.25, 0.0, 0.0), (0.1, 90.0, 0.05),
        (0.05, -90.0, 0.3), (0.0, 90.0, 0.1), (0.0, 0.0, 0.08),
    ],
}


def pose_error(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    r = a[:3, :3].T @ b[:3, :3]
    s = np.linalg.norm([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / 2
    return float(np.linalg.norm(a[:3, 3] - b[:3, 3])), float(np.arctan2(s, (np.trace(r) - 1) / 2))


def contains(solutions: np.ndarray, q: np.ndarray, tol: float = 1e-6) -> bool:
    if len(solutions) == 0:
        return False
    d = np.angle(np.exp(1j * (np.asarray(solutions) - q)))
    return bool(np.any(np.all(np.abs(d) < tol, axis=1)))


def best_time(fn, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def from_urdf(urdf: Path, tip: str, fixed: list[tuple[int, float]]):
    """Both libraries' robots from one URDF, joints of `fixed` locked (Panda joint numbers)."""
    text = urdf.read_text()
    for index, _ in fixed:
        joint = f"panda_joint{index + 1}"
        text = text.replace(f'<joint name="{joint}" type="revolute">', f'<joint name="{joint}" type="fixed">')
    robot = rotcal.Robot.from_urdf_string(text, base_dir=urdf.parent, tip=tip)
    eaik = UrdfRobot(str(urdf), fixed_axes=fixed) if fixed else UrdfRobot(str(urdf))
    return robot, eaik


def from_dh(rows: list[tuple[float, float, float]]):
    """Both libraries' robots from one standard D-H table, joint limits ±170°."""
    a = np.array([r[0] for r in rows])
    alpha = np.radians([r[1] for r in rows])
    d = np.array([r[2] for r in rows])
    limit = np.radians(170.0)
    table = np.column_stack([a, alpha, d, np.zeros(6), np.full(6, -limit), np.full(6, limit)])
    return rotcal.Robot.from_dh(table), DhRobot(alpha, a, d)


def run(name: str, robot, eaik, samples: int) -> dict:
    rng = np.random.default_rng(1)
    lo, hi = robot.lower_limits, robot.upper_limits
    lo, hi = np.maximum(lo, -np.pi), np.minimum(hi, np.pi)
    qs = lo + (hi - lo) * rng.random((samples, robot.dof))
    ours_targets = np.stack([robot.fk(q) for q in qs])
    theirs_targets = np.stack([eaik.fwdKin(q) for q in qs])

    # Coverage and pose error.
    ours_cov = theirs_cov = 0
    ours_err = [0.0, 0.0]
    theirs_err = [0.0, 0.0]
    for q, t_ours, t_theirs in zip(qs, ours_targets, theirs_targets):
        sols = robot.ik(t_ours, respect_limits=False)
        ours_cov += contains(sols, q)
        for s in sols:
            dp, dr = pose_error(robot.fk(s), t_ours)
            ours_err = [max(ours_err[0], dp), max(ours_err[1], dr)]
        res = eaik.IK(t_theirs)
        exact = [
            s for s, ls in zip(res.Q, res.is_LS) if not ls or max(pose_error(eaik.fwdKin(s), t_theirs)) < 1e-6
        ]
        theirs_cov += contains(np.array(exact), q)
        for s in exact:
            dp, dr = pose_error(eaik.fwdKin(s), t_theirs)
            theirs_err = [max(theirs_err[0], dp), max(theirs_err[1], dr)]

    # Timing: single calls from Python, then batches.
    n_time = min(samples, 2000)
    ours_call = best_time(lambda: [robot.ik(t, respect_limits=False) for t in ours_targets[:n_time]]) / n_time
    theirs_call = best_time(lambda: [eaik.IK(t) for t in theirs_targets[:n_time]]) / n_time
    ours_batch = best_time(lambda: robot.ik_batch(ours_targets, respect_limits=False)) / samples
    theirs_batch = best_time(lambda: eaik.IK_batched(list(theirs_targets))) / samples
    return {
        "robot": name,
        "family (rotcal)": robot.ik_family,
        "family (EAIK)": eaik.getKinematicFamily(),
        "coverage": (ours_cov / samples, theirs_cov / samples),
        "pose error": (ours_err, theirs_err),
        "python call us": (ours_call * 1e6, theirs_call * 1e6),
        "batch per pose us": (ours_batch * 1e6, theirs_batch * 1e6),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=2000)
    parser.add_argument("--shared", type=Path, default=Path(__file__).resolve().parents[2] / "../shared")
    args = parser.parse_args()
    robots = args.shared / "robots"
    if not robots.is_dir():
        raise SystemExit(f"{robots} is absent")
    urdfs = [
        ("UR5", robots / "example-robot-data/robots/ur_description/urdf/ur5_robot.urdf", "tool0", []),
        ("KR16-2", robots / "kuka_kr16_support/urdf/kr16_2.urdf", "tool0", []),
        ("Panda, joint 7 fixed", robots / "example-robot-data/robots/panda_description/urdf/panda.urdf", "panda_link8", [(6, 0.0)]),
    ]
    cases = [(name, lambda u=urdf, t=tip, f=fixed: from_urdf(u, t, f)) for name, urdf, tip, fixed in urdfs]
    cases += [(name, lambda rows=rows: from_dh(rows)) for name, rows in DH_ARMS.items()]
    print(f"RAYON_NUM_THREADS={os.environ.get('RAYON_NUM_THREADS', 'unset')}, {args.samples} poses per robot\n")
    print("| robot | family (rotcal / EAIK) | coverage rotcal / EAIK | worst pose error rotcal / EAIK (m, rad) | Python call µs rotcal / EAIK (ratio) | batch µs per pose rotcal / EAIK (ratio) |")
    print("|---|---|---|---|---|---|")
    warnings.simplefilter("ignore")  # the visual meshes are not shipped in ../shared
    for name, build in cases:
        try:
            r = run(name, *build(), args.samples)
        except RuntimeError as e:  # EAIK refuses the chain
            print(f"| {name} | EAIK cannot load it: {e} | | | | |")
            continue
        (oc, tc), (oe, te) = r["coverage"], r["pose error"]
        (op, tp), (ob, tb) = r["python call us"], r["batch per pose us"]
        print(
            f"| {name} | {r['family (rotcal)']} / {r['family (EAIK)']} | {oc:.4f} / {tc:.4f} | "
            f"{oe[0]:.1e}, {oe[1]:.1e} / {te[0]:.1e}, {te[1]:.1e} | {op:.2f} / {tp:.2f} ({tp / op:.1f}x) | "
            f"{ob:.3f} / {tb:.3f} ({tb / ob:.1f}x) |"
        )


if __name__ == "__main__":
    main()
