"""Benchmark of numeric IK from Python (not a test): ``Robot.ik_numeric`` from the neutral pose
on the poses of random configurations, per call: median, p90, p99 and worst time, iterations
and the share solved, on the UR5 and the Panda of example-robot-data (PyPI) and, when
``../shared`` is present, the KUKA KR16-2.

Run after ``pip install .``:  ``python3 scripts/bench_numeric_ik.py [--samples 2000]``
Each call is timed on its own (``time.perf_counter_ns``); the machine's load is printed with the
figures, which mean little on a loaded machine.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
import warnings
from importlib import metadata
from pathlib import Path

import numpy as np

# Run as a script, Python puts this folder first on sys.path: import the installed package.
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]
import rotcal  # noqa: E402


def erd_robots() -> Path:
    """example-robot-data's robots folder (the PyPI wheel installs it under cmeel.prefix)."""
    dist = metadata.distribution("example-robot-data")
    return Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))


def robots(shared: Path) -> list[tuple[str, rotcal.Robot]]:
    erd = erd_robots()
    found = [
        ("UR5", rotcal.Robot.from_urdf(erd / "ur_description/urdf/ur5_robot.urdf", tip="tool0")),
        ("Panda (7 joints)", rotcal.Robot.from_urdf(erd / "panda_description/urdf/panda.urdf", tip="panda_link8")),
    ]
    kr16 = shared / "robots/kuka_kr16_support/urdf/kr16_2.urdf"
    if kr16.is_file():
        found.append(("KR16-2", rotcal.Robot.from_urdf(kr16, tip="tool0")))
    return found


def measure(robot: rotcal.Robot, samples: int) -> dict[str, float]:
    start = robot.neutral()
    targets = [robot.fk(robot.random_configuration(seed=s)) for s in range(samples)]
    robot.ik_numeric(targets[0], start)  # warm up
    times, iterations, solved = [], [], 0
    for target in targets:
        t = time.perf_counter_ns()
        result = robot.ik_numeric(target, start)
        times.append((time.perf_counter_ns() - t) / 1e3)
        iterations.append(result.iterations)
        solved += result.status == "solved"
    q = np.percentile(times, [50, 90, 99, 100])
    return {
        "median": q[0],
        "p90": q[1],
        "p99": q[2],
        "worst": q[3],
        "iterations": statistics.median(iterations),
        "solved": solved / samples,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=2000)
    parser.add_argument("--shared", type=Path, default=Path(__file__).resolve().parents[1] / "../shared")
    args = parser.parse_args()
    warnings.simplefilter("ignore")  # meshes left out of the description folders
    print(f"rotcal {rotcal.__version__}, load average {os.getloadavg()[0]:.2f}, {args.samples} targets each\n")
    print("| robot | median µs | p90 µs | p99 µs | worst µs | median iterations | solved |")
    print("|---|---|---|---|---|---|---|")
    for name, robot in robots(args.shared):
        m = measure(robot, args.samples)
        print(
            f"| {name} | {m['median']:.1f} | {m['p90']:.1f} | {m['p99']:.1f} | {m['worst']:.0f} | "
            f"{m['iterations']:.0f} | {m['solved']:.4f} |"
        )


if __name__ == "__main__":
    main()
