"""Worker of test_fuzz_api.py: calls public functions, constructors and methods of
``rotcal._rotcal`` with random hostile arguments (NaN, inf, huge, negative, wrong type, wrong
shape) and classifies each outcome. Run as ``python fuzz_worker.py SEED COUNT``: it prints
``case <i> <callable>`` before each call (so the parent can name the call that aborted or hung)
and a JSON summary line ``summary {...}`` at the end.

A case is clean when the call returns or raises a ``RotcalError`` subclass; it is unclean
when it raises anything else (a ``PanicException``, a bare ``TypeError`` or
``OverflowError``, ...), and the parent treats an abort or a hang of the worker as unclean
too."""

from __future__ import annotations

import collections
import inspect
import json
import os
import random
import sys
import tempfile
import time
from typing import Any, Callable

import numpy as np

import rotcal
import rotcal._rotcal as native

NAN, INF = float("nan"), float("inf")

# Not called here: the pickling helpers (fuzzed by test_pickle.py and
# test_hostile_input.py) and the panic-injection hooks (test_panic_guard.py).
SKIP = {
    "_unpickle", "_template_from_bytes", "_camera_from_opencv", "_inject_panic",
    "_clear_injected_panic",
}


def hostile_values(rng: random.Random) -> list[Any]:
    """The hostile values: special floats, out-of-range integers, wrong types, bad arrays."""
    f_order = np.asfortranarray(np.arange(24.0).reshape(4, 6))
    strided = np.zeros((8, 12))[:, ::2]
    return [
        NAN, INF, -INF, 1e308, -1e308, 1e-300, 0.0, -0.0, -1.0, 0, -1, 1, 2**31, 2**63,
        2**64, -(2**63) - 1, 2**200, 10**12, True, "x", "", "nan", b"x", None, [], [[]], {},
        {"x": 1}, object(), 1j, (1, 2), np.array([]), np.full(6, NAN), np.full(6, INF),
        np.full(6, 1e300), np.full((4, 4), NAN), np.eye(4) * 1e300, np.zeros((2, 2, 2)),
        np.zeros((0, 3)), np.zeros((0, 6)), np.full((5, 3), NAN), np.zeros((3, 5)),
        np.zeros(6, dtype=np.float32), np.zeros(6, dtype=np.int64), np.zeros(6, dtype=object),
        np.array(["a"] * 6), f_order, strided, np.zeros((7, 6)), np.eye(3), np.eye(5),
        np.full((3, 4, 4), NAN), np.tile(np.eye(4), (3, 1, 1)) * -1, rng.random() * 1e6,
    ]


class Pool:
    """Plausible arguments by parameter name, so that a hostile value reaches deep code."""

    def __init__(self, tmp: str) -> None:
        self.robot = rotcal.robots.rotcal6()
        self.mesh = native.TriangleMesh.cuboid([0.05, 0.04, 0.03])
        self.camera = native.Camera(600.0, 600.0, 320.0, 240.0, 640, 480)
        self.pid = native.Pid(100.0, 0.0, 10.0, dof=6)
        self.ref = native.JointTrajectory([0.0, 0.2], [np.zeros(6), np.full(6, 0.05)])
        rng = np.random.default_rng(0)
        self.points = rng.uniform(-0.05, 0.05, (60, 3))
        self.tmp = tmp
        self.file = os.path.join(tmp, "cloud.xyz")
        np.savetxt(self.file, self.points)

    def value(self, name: str) -> Any:
        n = name.lower()
        if n in ("robot", "arm"):
            return self.robot
        if n in ("mesh", "part"):
            return self.mesh
        if n == "camera":
            return self.camera
        if n == "controller":
            return self.pid
        if n in ("reference", "trajectory"):
            return self.ref
        if "seed" in n:
            return 0
        if n in ("path", "file", "out", "directory", "folder"):
            return self.file
        if "poses" in n:
            return np.tile(np.eye(4), (6, 1, 1))
        if "pose" in n or n in ("target", "transform"):
            return np.eye(4)
        if n in ("points", "cloud", "pixels", "world", "normals", "model", "scene"):
            return self.points
        if n in ("waypoints", "path_points"):
            return np.array([np.zeros(6), np.full(6, 0.2)])
        if n in ("q", "q0", "qd", "qdd", "v", "a", "tau", "start", "goal", "velocity",
                 "acceleration", "torque", "kp", "ki", "kd", "config", "configuration"):
            return np.full(6, 0.1)
        if n in ("n", "k", "samples", "count", "segments", "max_iterations", "dof", "steps",
                 "width", "height", "iterations", "runs", "trials"):
            return 10
        if n in ("method", "setup", "kind", "format", "name", "planner", "solver"):
            return "x"
        return 0.5


def targets() -> list[tuple[str, Callable[..., Any], Callable[[], Any] | None]]:
    """(name, callable, instance factory or None) for every public function, constructor,
    static method and instance method of the native module."""
    out: list[tuple[str, Callable[..., Any], Callable[[], Any] | None]] = []
    for name in sorted(dir(native)):
        if name.startswith("__") or name in SKIP:
            continue
        obj = getattr(native, name)
        if isinstance(obj, type):
            if issubclass(obj, BaseException):
                continue
            out.append((name, obj, None))
            for attr, raw in sorted(vars(obj).items()):
                if attr.startswith("_"):
                    continue
                if isinstance(raw, (staticmethod, classmethod)) or type(raw).__name__ in (
                    "builtin_function_or_method",
                ):
                    out.append((f"{name}.{attr}", getattr(obj, attr), None))
                elif type(raw).__name__ == "method_descriptor":
                    out.append((f"{name}.{attr}", raw, lambda cls=obj: INSTANCES.get(cls)))
        elif callable(obj):
            out.append((name, obj, None))
    return out


INSTANCES: dict[type, Any] = {}


def make_instances(pool: Pool) -> None:
    """One plausible instance per class whose methods are fuzzed (classes without one here
    have their methods skipped and counted as such)."""
    robot = pool.robot
    makers: dict[str, Callable[[], Any]] = {
        "Robot": lambda: rotcal.robots.rotcal6(),
        "Camera": lambda: native.Camera(600.0, 600.0, 320.0, 240.0, 640, 480),
        "Pid": lambda: native.Pid(100.0, 0.0, 10.0, dof=6),
        "ComputedTorque": lambda: native.ComputedTorque(robot, 400.0, 40.0),
        "JointTrajectory": lambda: native.JointTrajectory([0.0, 0.2], [np.zeros(6), np.full(6, 0.05)]),
        "TriangleMesh": lambda: native.TriangleMesh.cuboid([0.05, 0.04, 0.03]),
        "Trajectory": lambda: native.time_optimal_kinematic(
            np.array([np.zeros(6), np.full(6, 0.2)]), 1.0, 2.0, samples=20
        ),
        "World": lambda: native.World(robot),
        "Template": lambda: native.Template.from_cloud(
            *native.TriangleMesh.cuboid([0.05, 0.04, 0.03]).sample(3000)
        ),
    }
    for cls_name, make in makers.items():
        cls = getattr(native, cls_name, None)
        if cls is None:
            continue
        try:
            inst = make()
        except Exception:  # noqa: BLE001 - a factory that does not fit this build is skipped
            inst = None
        if inst is not None:
            INSTANCES[cls] = inst


def parameters(fn: Callable[..., Any]) -> list[inspect.Parameter] | None:
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return None
    return [p for p in sig.parameters.values() if p.name not in ("self", "cls", "$self", "$cls")
            and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]


def build_call(
    name: str, params: list[inspect.Parameter], pool: Pool, hostile: list[Any], rng: random.Random
) -> tuple[list[Any], dict[str, Any], str]:
    """Arguments with at least one hostile value; returns (args, kwargs, the hostile one's
    description)."""
    if not params:
        return [], {}, "no arguments"
    must = rng.randrange(len(params))
    rate = 1.0 / len(params)
    args: list[Any] = []
    kwargs: dict[str, Any] = {}
    described = []
    for i, p in enumerate(params):
        optional = p.default is not inspect.Parameter.empty
        bad = i == must or rng.random() < rate
        if not bad and optional and rng.random() < 0.5:
            continue
        value = rng.choice(hostile) if bad else pool.value(p.name)
        if bad:
            described.append(f"{p.name}={type(value).__name__}")
        if p.kind == p.KEYWORD_ONLY or (optional and rng.random() < 0.5):
            kwargs[p.name] = value
        elif kwargs:
            kwargs[p.name] = value
        else:
            args.append(value)
    return args, kwargs, ",".join(described)


def main() -> None:
    seed, count = int(sys.argv[1]), int(sys.argv[2])
    rng = random.Random(seed)
    tmp = tempfile.mkdtemp(prefix="rotcal-fuzz-")
    os.chdir(tmp)
    pool = Pool(tmp)
    make_instances(pool)
    hostile = hostile_values(rng)
    table = []
    skipped = collections.Counter()
    for name, fn, instance in targets():
        params = parameters(fn)
        if params is None:
            skipped["no signature"] += 1
            continue
        if not params:
            skipped["no parameters"] += 1  # nothing hostile to send
            continue
        if instance is not None:
            inst = instance()
            if inst is None:
                skipped["no instance"] += 1
                continue
            fn = getattr(inst, name.split(".", 1)[1])
        table.append((name, fn, params))
    outcomes: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
    unclean: collections.Counter = collections.Counter()
    slow: list[str] = []
    skip_names = set(os.environ.get("FUZZ_SKIP", "").split(","))
    for i in range(count):
        name, fn, params = rng.choice(table)
        if name in skip_names:
            continue
        args, kwargs, what = build_call(name, params, pool, hostile, rng)
        print(f"case {i} {name} {what}", flush=True)
        t0 = time.perf_counter()
        e: BaseException | None = None
        try:
            fn(*args, **kwargs)
            kind = "ok"
        except rotcal.RotcalError:
            kind = "rotcal-error"
        except BaseException as err:  # noqa: BLE001 - every other outcome is the finding
            if isinstance(err, (KeyboardInterrupt, SystemExit)):
                raise
            e = err
            kind = type(e).__name__
            unclean[f"{name}({what}): {kind}: {str(e)[:160]}"] += 1
        elapsed = time.perf_counter() - t0
        print(f"done {elapsed:.4f} {kind}", flush=True)
        if kind not in ("ok", "rotcal-error") and os.environ.get("FUZZ_VERBOSE"):
            print(f"unclean {name}({what}): {kind}: {str(e)[:200]}", flush=True)
        if elapsed > 2.0 and len(slow) < 50:
            slow.append(f"{name}({what}): {elapsed:.1f} s")
        outcomes[name][kind] += 1
    summary = {
        "callables": len(table),
        "skipped": dict(skipped),
        "outcomes": {k: dict(v) for k, v in outcomes.items()},
        "unclean": dict(unclean),
        "slow": slow,
    }
    print("summary " + json.dumps(summary), flush=True)


if __name__ == "__main__":
    main()
