"""Benchmark of the Python bindings (not a test): per-call time of ``Robot.fk``, ``jacobian`` and
``dynamics.rnea``, and ``Robot.fk_batch`` over 10,000 configurations (into a new array and into
a reused ``out=`` array; and 1,000 rows, below the core's threading threshold), on the default
arm rotcal6. With Pinocchio installed (``import pinocchio``) its Python loop over the same
configurations of the same URDF is timed too.

Run after ``pip install .``:  ``python3 scripts/bench_python.py``
Each figure is the median of several repeats; the machine and versions are printed with them.
"""

from __future__ import annotations

import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Callable

import numpy as np

# Run as a script, Python puts this folder first on sys.path, and its rotcal/ is the source
# package without the compiled module: import the installed package instead.
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]
import rotcal  # noqa: E402

N = 10_000
REPEATS = 7


def median_seconds(fn: Callable[[], object], number: int) -> float:
    """Median over REPEATS runs of the mean time of one call of ``fn`` (``number`` calls per run)."""
    fn()  # warm up
    runs = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        runs.append((time.perf_counter() - start) / number)
    return statistics.median(runs)


def main() -> None:
    robot = rotcal.robots.rotcal6()
    rng = np.random.default_rng(0)
    qs = rng.uniform(robot.lower_limits, robot.upper_limits, size=(N, robot.dof))
    q = qs[0].copy()
    q_list = q.tolist()

    fk = median_seconds(lambda: robot.fk(q), 20_000)
    fk_list = median_seconds(lambda: robot.fk(q_list), 20_000)
    batch = median_seconds(lambda: robot.fk_batch(qs), 20)
    out = np.empty((N, 4, 4))
    batch_out = median_seconds(lambda: robot.fk_batch(qs, out=out), 20)
    small = median_seconds(lambda: robot.fk_batch(qs[:1000]), 200)
    loop = median_seconds(lambda: [robot.fk(row) for row in qs], 3)
    jac = median_seconds(lambda: robot.jacobian(q), 20_000)
    v = np.full(robot.dof, 0.1)
    tau = median_seconds(lambda: rotcal.dynamics.rnea(robot, q, v, v), 20_000)

    print(f"rotcal {rotcal.__version__}, numpy {np.__version__}, Python {platform.python_version()}, "
          f"{platform.machine()} {platform.processor() or platform.system()}")
    print(f"fk(q), q float64 (6,) array       : {fk * 1e6:8.3f} us per call")
    print(f"fk(q), q Python list              : {fk_list * 1e6:8.3f} us per call")
    print(f"jacobian(q)                       : {jac * 1e6:8.3f} us per call")
    print(f"dynamics.rnea(robot, q, v, a)     : {tau * 1e6:8.3f} us per call")
    print(f"fk_batch(Q), Q ({N}, 6)        : {batch * 1e3:8.3f} ms per call ({batch / N * 1e9:.1f} ns per configuration)")
    print(f"fk_batch(Q, out=buf), Q ({N}, 6): {batch_out * 1e3:8.3f} ms per call")
    print(f"fk_batch(Q[:1000]) (one thread)   : {small * 1e3:8.3f} ms per call ({small / 1000 * 1e9:.1f} ns per configuration)")
    print(f"[fk(q) for q in Q], {N} rows   : {loop * 1e3:8.3f} ms ({loop / batch:.1f}x the batch call)")
    pinocchio_loop(qs)


def pinocchio_loop(qs: np.ndarray) -> None:
    """Pinocchio's Python loop over the same configurations, if Pinocchio is installed."""
    try:
        import pinocchio as pin  # type: ignore[import-not-found]
    except ImportError:
        print("Pinocchio not installed: its figures are not measured here")
        return
    urdf = _HERE.parent / "data" / "rotcal6.urdf"
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    tip = model.getFrameId("link_6")

    def loop() -> None:
        for q in qs:
            pin.framesForwardKinematics(model, data, q)
            data.oMf[tip].homogeneous

    t = median_seconds(loop, 3)
    print(f"Pinocchio framesForwardKinematics loop, {len(qs)} rows: {t * 1e3:8.3f} ms")


if __name__ == "__main__":
    main()
