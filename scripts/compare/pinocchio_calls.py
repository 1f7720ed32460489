"""rotcal against Pinocchio from Python, same run, interleaved: per-call time of rnea,
mass_matrix, forward_dynamics (ABA), the TCP Jacobian and FK, and 100k-sample batches of RNEA,
CRBA and ABA against a Pinocchio Python loop, on 1 and 2 threads.

    python scripts/compare/pinocchio_calls.py [--robots ur5 panda] [--samples 100000]

Needs `pin` and `example-robot-data` from PyPI; the URDFs are example-robot-data's own. The
batch timings run in two worker processes, one started with RAYON_NUM_THREADS=1 and one with
2, asked in turn (which one first alternates), so that every ratio compares timings taken side
by side; each answers with the fastest of three back-to-back calls. numpy's OpenBLAS threads are held to one (they spin on the second core after
start-up, where the two-thread batches run). Prints Markdown tables: times are the median over
the repeats, ratios the median of per-repeat ratios.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402  (after the BLAS thread setting)

import rotcal  # noqa: E402
from rotcal import dynamics  # noqa: E402


ERD_URDFS = {"ur5": "ur_description/urdf/ur5_robot.urdf", "panda": "panda_description/urdf/panda.urdf"}


def load(name: str) -> tuple[rotcal.Robot, object, object, np.ndarray, str]:
    """The rotcal robot, Pinocchio model and data, rotcal's joint order and the tip frame."""
    from importlib import metadata

    import pinocchio as pin

    robots = metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots")
    urdf = Path(str(robots)) / ERD_URDFS[name]
    # Pinocchio's default model keeps mimic joints (the Panda's second finger) independent:
    # so does this robot, for the same joint vectors.
    robot = rotcal.Robot.from_urdf(urdf, package_dirs=[urdf.parents[2]], skip_missing_meshes=True, mimic=False)
    model = pin.buildModelFromUrdf(str(urdf))
    names = [model.names[i] for i in range(1, model.njoints)]
    order = np.array([names.index(n) for n in robot.joint_names])
    return robot, model, model.createData(), order, robot.tip


def states(robot: rotcal.Robot, rows: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    lo, hi = np.maximum(robot.lower_limits, -np.pi), np.minimum(robot.upper_limits, np.pi)
    return rng.uniform(lo, hi, size=(rows, robot.dof)), rng.normal(size=(rows, robot.dof)), rng.normal(size=(rows, robot.dof))


def per_call(robot: rotcal.Robot, model: object, data: object, order: np.ndarray, tip: str, repeats: int, calls: int) -> list[tuple[str, float, float, float]]:
    import pinocchio as pin

    q, v, a = (x[0] for x in states(robot, 1, 0))
    inv = np.argsort(order)
    qp, vp, ap = (np.ascontiguousarray(x[inv]) for x in (q, v, a))
    fid = model.getFrameId(tip)
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    tau, taup = dynamics.rnea(robot, q, v, a), pin.rnea(model, data, qp, vp, ap).copy()

    def pin_fk() -> object:
        pin.forwardKinematics(model, data, qp)
        return pin.updateFramePlacement(model, data, fid).homogeneous

    pairs = {
        "rnea": (lambda: dynamics.rnea(robot, q, v, a), lambda: pin.rnea(model, data, qp, vp, ap)),
        "mass_matrix": (lambda: dynamics.mass_matrix(robot, q), lambda: pin.crba(model, data, qp)),
        "forward_dynamics (ABA)": (
            lambda: dynamics.forward_dynamics(robot, q, v, tau, method="aba"),
            lambda: pin.aba(model, data, qp, vp, taup),
        ),
        "jacobian (TCP, world-aligned)": (
            lambda: robot.jacobian(q),
            lambda: pin.computeFrameJacobian(model, data, qp, fid, lwa),
        ),
        "fk (TCP pose as 4x4)": (lambda: robot.fk(q), pin_fk),
    }
    rows = []
    for label, (ours, theirs) in pairs.items():
        t_ours, t_pin, ratios = [], [], []
        for _ in range(repeats):
            a_t = loop_time(ours, calls)
            b_t = loop_time(theirs, calls)
            t_ours.append(a_t)
            t_pin.append(b_t)
            ratios.append(a_t / b_t)
        rows.append((label, statistics.median(t_ours), statistics.median(t_pin), statistics.median(ratios)))
    return rows


def loop_time(f: object, calls: int) -> float:
    """Seconds per call of `f` over `calls` calls."""
    start = time.perf_counter()
    for _ in range(calls):
        f()  # type: ignore[operator]
    return (time.perf_counter() - start) / calls


# Back-to-back calls per request, of which a worker reports the fastest: the first call after
# the main process's Pinocchio loop runs on cold caches and a core that has just woken up (one
# such call was sometimes 1.5-2x the in-process time), while the loop it is compared with makes
# 100,000 calls and warms itself.
WORKER_CALLS = 3


def worker(name: str, samples: int) -> None:
    """Batch timings on request (one line per request: the fastest of `WORKER_CALLS` calls), in
    this process's thread count."""
    robot = load(name)[0]
    q, v, a = states(robot, samples, 1)
    tau = dynamics.rnea_batch(robot, q, v, a)
    out, m = np.empty_like(q), np.empty((samples, robot.dof, robot.dof))
    calls = {
        "rnea": lambda: dynamics.rnea_batch(robot, q, v, a, out=out),
        "crba": lambda: dynamics.mass_matrix_batch(robot, q, out=m),
        "aba": lambda: dynamics.forward_dynamics_batch(robot, q, v, tau, method="aba", out=out),
    }
    for line in sys.stdin:
        f = calls[line.strip()]
        best = float("inf")
        for _ in range(WORKER_CALLS):
            start = time.perf_counter()
            f()
            best = min(best, time.perf_counter() - start)
        print(best, flush=True)


def batches(name: str, robot: rotcal.Robot, model: object, data: object, order: np.ndarray, samples: int, repeats: int) -> list[tuple[str, float, float, float, float, float]]:
    import pinocchio as pin

    inv = np.argsort(order)
    q, v, a = states(robot, samples, 1)
    qp, vp, ap = (np.ascontiguousarray(x[:, inv]) for x in (q, v, a))
    taup = np.ascontiguousarray(dynamics.rnea_batch(robot, q, v, a)[:, inv])
    loops = {
        "rnea": lambda: [pin.rnea(model, data, qp[k], vp[k], ap[k]) for k in range(samples)],
        "crba": lambda: [pin.crba(model, data, qp[k]) for k in range(samples)],
        "aba": lambda: [pin.aba(model, data, qp[k], vp[k], taup[k]) for k in range(samples)],
    }
    workers = {}
    for threads in ("1", "2"):
        env = dict(os.environ, RAYON_NUM_THREADS=threads)
        cmd = [sys.executable, __file__, "--worker", name, "--samples", str(samples)]
        workers[threads] = subprocess.Popen(cmd, env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)

    def ask(threads: str, what: str) -> float:
        w = workers[threads]
        assert w.stdin is not None and w.stdout is not None
        w.stdin.write(what + "\n")
        w.stdin.flush()
        return float(w.stdout.readline())

    rows = []
    for what, loop in loops.items():
        ask("1", what), ask("2", what)  # warm-up
        one, two, pin_t, speedup1, scaling = [], [], [], [], []
        for r in range(repeats):
            # The worker asked first after the Pinocchio loop wakes on a cold machine: alternate.
            if r % 2 == 0:
                t1, t2 = ask("1", what), ask("2", what)
            else:
                t2, t1 = ask("2", what), ask("1", what)
            start = time.perf_counter()
            loop()
            tp = time.perf_counter() - start
            one.append(t1)
            two.append(t2)
            pin_t.append(tp)
            speedup1.append(tp / t1)
            scaling.append(t1 / t2)
        med = statistics.median
        rows.append((what, med(one), med(two), med(pin_t), med(speedup1), med(scaling)))
    for w in workers.values():
        assert w.stdin is not None
        w.stdin.close()
        w.wait()
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=["ur5", "panda"])
    parser.add_argument("--samples", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--calls", type=int, default=20_000)
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(args.worker, args.samples)
        return
    import pinocchio as pin

    print(f"rotcal {rotcal.__version__}, pinocchio {pin.__version__}, numpy {np.__version__}, Python {sys.version.split()[0]}")
    for name in args.robots:
        robot, model, data, order, tip = load(name)
        print(f"\n### {name} ({robot.dof} joints, TCP frame {tip})\n")
        print("| call | rotcal | Pinocchio | rotcal / Pinocchio |\n|---|---|---|---|")
        for label, ours, theirs, ratio in per_call(robot, model, data, order, tip, args.repeats, args.calls):
            print(f"| `{label}` | {ours * 1e6:.2f} µs | {theirs * 1e6:.2f} µs | {ratio:.2f}x |")
        print(f"\n| {args.samples} samples | rotcal, 1 thread | rotcal, 2 threads | Pinocchio Python loop | loop / rotcal (1 thread) | 1 / 2 threads |")
        print("|---|---|---|---|---|---|")
        for what, one, two, loop, speedup, scaling in batches(name, robot, model, data, order, args.samples, args.repeats):
            print(f"| {what} | {one * 1e3:.1f} ms | {two * 1e3:.1f} ms | {loop * 1e3:.0f} ms | {speedup:.1f}x | {scaling:.2f}x |")


if __name__ == "__main__":
    main()
