"""Time-optimal parameterization: rotcal against toppra (pip ``toppra``), same run, CPU time.

Both parameterize the same natural cubic spline over cumulative chord length, on the same
uniform grid of N points, rest to rest, under the same joint velocity and acceleration limits
(``--torque``: and the torque limits, toppra through rotcal's RNEA as its inverse dynamics).
rotcal runs with ``refine=False`` (the plain grid, as toppra) by default; ``--refine`` adds its
dense 1 kHz check. Each call is timed by ``time.process_time`` (CPU), interleaved pair by pair,
and the medians over the repeats are compared. Prints a table of CPU times, their ratio
(rotcal / toppra, below 1 means rotcal is faster) and the relative duration difference.

Robots: rotcal6 and, when ``../shared/robots`` (from the project root) is present, the UR5 and
the KUKA KR 16-2. Paths: seeded random waypoints inside the joint limits.

    python scripts/compare/topp_vs_toppra.py --samples 50 100 200 400 800 --paths 4
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
import rotcal
import toppra as ta
import toppra.algorithm as algo
import toppra.constraint as constraint

ta.setup_logging("WARNING")

SHARED = Path(__file__).resolve().parents[2].parent / "shared" / "robots"
ACCELERATION = 8.0  # rad/s², every joint


def robots() -> list[tuple[str, rotcal.Robot]]:
    """The robots of the comparison (shared URDFs only when present)."""
    found = [("rotcal6", rotcal.robots.rotcal6())]
    urdfs = {
        "ur5": SHARED / "example-robot-data/robots/ur_description/urdf/ur5_robot.urdf",
        "kr16": SHARED / "kuka_kr16_support/urdf/kr16_2.urdf",
    }
    for name, path in urdfs.items():
        if path.exists():
            found.append((name, rotcal.Robot.from_urdf(path, [SHARED], skip_missing_meshes=True)))
        else:
            print(f"(skipping {name}: {path} not found)")
    return found


def waypoints(robot: rotcal.Robot, seed: int, count: int = 5) -> np.ndarray:
    """Seeded random waypoints within the joint limits (at most ±2 rad)."""
    rng = np.random.default_rng(seed)
    lo = np.maximum(robot.lower_limits, -2.0)
    hi = np.minimum(robot.upper_limits, 2.0)
    return rng.uniform(lo, hi, size=(count, robot.dof))


def chord_knots(w: np.ndarray) -> np.ndarray:
    """Cumulative chord lengths of the waypoints (rotcal's path parameter)."""
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(w, axis=0), axis=1))])


def finite(values: np.ndarray, fallback: float) -> np.ndarray:
    """Limits with infinities replaced (toppra needs finite ones)."""
    return np.where(np.isfinite(values), values, fallback)


def run_toppra(robot, w, vel, acc, tau, samples):
    """toppra on the natural spline over chord length: (duration, CPU s)."""
    start = time.process_time()
    path = ta.SplineInterpolator(chord_knots(w), w, bc_type="natural")
    cons = [
        constraint.JointVelocityConstraint(np.stack([-vel, vel], axis=1)),
        constraint.JointAccelerationConstraint(np.stack([-acc, acc], axis=1)),
    ]
    if tau is not None:

        def inverse_dynamics(q, v, a):
            return rotcal.dynamics.rnea(robot, q, v, a)

        cons.append(constraint.JointTorqueConstraint(inverse_dynamics, np.stack([-tau, tau], axis=1), np.zeros(robot.dof)))
    grid = np.linspace(0.0, path.duration, samples)
    instance = algo.TOPPRA(cons, path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
    traj = instance.compute_trajectory(0.0, 0.0)
    elapsed = time.process_time() - start
    return (float(traj.duration) if traj is not None else float("nan")), elapsed


def run_rotcal(robot, w, vel, acc, tau, samples, refine):
    """rotcal's time_optimal on the same spline and grid: (duration, CPU s)."""
    start = time.process_time()
    if tau is None:
        traj = rotcal.plan.time_optimal_kinematic(w, vel, acc, samples=samples, refine=refine)
    else:
        traj = rotcal.plan.time_optimal(robot, w, vel, acceleration=acc, torque=tau, samples=samples, refine=refine)
    return traj.duration, time.process_time() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, nargs="+", default=[50, 100, 200, 400, 800])
    parser.add_argument("--paths", type=int, default=4, help="seeded paths per robot")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--torque", action="store_true", help="add torque limits (rnea)")
    parser.add_argument("--refine", action="store_true", help="rotcal with its dense check")
    args = parser.parse_args()

    cases = []
    for name, robot in robots():
        vel = finite(robot.velocity_limits, 3.0)
        acc = np.full(robot.dof, ACCELERATION)
        tau = finite(robot.effort_limits, 200.0) if args.torque else None
        for seed in range(args.paths):
            cases.append((name, robot, waypoints(robot, seed), vel, acc, tau))

    mode = "torque" if args.torque else "kinematic"
    print(f"mode {mode}, rotcal refine={args.refine}, {len(cases)} paths, {args.repeats} repeats (medians)")
    print(f"{'N':>5} {'rotcal ms':>10} {'toppra ms':>10} {'ratio':>7} {'dT median':>10} {'dT max':>10}")
    for samples in args.samples:
        ours, theirs, gaps = [], [], []
        for name, robot, w, vel, acc, tau in cases:
            a, b = [], []
            for _ in range(args.repeats):
                t_ours, c_ours = run_rotcal(robot, w, vel, acc, tau, samples, args.refine)
                t_theirs, c_theirs = run_toppra(robot, w, vel, acc, tau, samples)
                a.append(c_ours)
                b.append(c_theirs)
            ours.append(statistics.median(a))
            theirs.append(statistics.median(b))
            gaps.append((t_ours - t_theirs) / t_theirs)
        mo, mt = statistics.median(ours), statistics.median(theirs)
        print(
            f"{samples:>5} {1e3 * mo:>10.2f} {1e3 * mt:>10.2f} {mo / mt:>7.3f} "
            f"{100 * statistics.median(gaps):>9.3f}% {100 * max(gaps, key=abs):>9.3f}%"
        )


if __name__ == "__main__":
    main()
