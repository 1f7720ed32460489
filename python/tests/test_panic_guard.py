"""A Rust panic never reaches Python as pyo3's ``PanicException`` (a ``BaseException`` that
escapes ``except Exception``): every entry point runs its body through ``guard::guarded``,
which raises a :class:`rotcal.RotcalInternalError` instead (issue 17).

Two checks:
- an audit of the binding sources: every ``#[pyfunction]`` and every method of a
  ``#[pymethods]`` block starts its body with the guard;
- a run through every public callable of ``rotcal._rotcal`` (the fuzz suite's list, plus the
  special methods of each class) with a panic injected inside the guard
  (``_rotcal._inject_panic``): each call that reaches its body raises RotcalInternalError,
  and the object still works afterwards.
"""

from __future__ import annotations

import inspect
import pathlib
import re
import sys
import tempfile
from typing import Any, Callable

import numpy as np
import pytest

import rotcal
import rotcal._rotcal as native

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import fuzz_worker  # noqa: E402 - the fuzz suite's target list and plausible arguments

BINDINGS = pathlib.Path(__file__).resolve().parents[2] / "crates" / "rotcal-py" / "src"
# The test hooks themselves run unguarded (guarding them would consume the injected panic).
UNGUARDED = {"_inject_panic", "_clear_injected_panic"}


def matching_brace(text: str, start: int) -> int:
    """Index of the brace closing the one at ``start`` (strings, chars and comments skipped)."""
    depth, i = 0, start
    token = re.compile(r'//[^\n]*|/\*.*?\*/|r#*"|"(?:\\.|[^"\\])*"|\'(?:\\.|[^\'\\])\'|[{}]', re.S)
    while True:
        m = token.search(text, i)
        if m is None:
            raise ValueError("unbalanced braces")
        tok = m.group(0)
        if tok.startswith("r") and tok.endswith('"'):
            hashes = tok[1:-1]
            i = text.index('"' + hashes, m.end()) + 1 + len(hashes)
            continue
        if tok == "{":
            depth += 1
        elif tok == "}":
            depth -= 1
            if depth == 0:
                return m.start()
        i = m.end()


def binding_functions(text: str) -> list[tuple[str, str]]:
    """(name, body) of every exposed function: after ``#[pyfunction]`` or in ``#[pymethods]``."""
    found = []
    fn_re = re.compile(r"\bfn\s+(\w+)")

    def body_of(pos: int) -> tuple[str, str, int]:
        m = fn_re.match(text, pos)
        assert m is not None
        depth, i = 0, text.index("(", m.end())
        while True:
            depth += {"(": 1, ")": -1}.get(text[i], 0)
            if depth == 0:
                break
            i += 1
        open_ = text.index("{", i)
        close = matching_brace(text, open_)
        return m.group(1), text[open_ + 1 : close], close

    for m in re.finditer(r"^\s*#\[pyfunction\]", text, re.M):
        fn = fn_re.search(text, m.end())
        assert fn is not None
        name, body, _ = body_of(fn.start())
        found.append((name, body))
    for m in re.finditer(r"^\s*#\[pymethods\]", text, re.M):
        open_ = text.index("{", text.index("impl", m.end()))
        close, i = matching_brace(text, open_), open_ + 1
        while (fn := fn_re.search(text, i, close)) is not None:
            name, body, end = body_of(fn.start())
            found.append((name, body))
            i = end + 1
    return found


@pytest.mark.skipif(not BINDINGS.is_dir(), reason="the binding sources are not beside the tests")
def test_every_binding_body_runs_in_the_guard() -> None:
    unguarded, count = [], 0
    for path in sorted(BINDINGS.rglob("*.rs")):
        for name, body in binding_functions(path.read_text()):
            if name in UNGUARDED:
                continue
            count += 1
            if not body.lstrip().startswith("crate::guard::guarded("):
                unguarded.append(f"{path.relative_to(BINDINGS)}: fn {name}")
    assert count > 300, f"found only {count} binding functions: the audit lost its way"
    assert not unguarded, "bindings without the panic guard:\n" + "\n".join(unguarded)


def plausible_call(fn: Callable[..., Any], pool: fuzz_worker.Pool) -> tuple[list, dict] | None:
    params = fuzz_worker.parameters(fn)
    if params is None:
        return None
    args: list[Any] = []
    kwargs: dict[str, Any] = {}
    for p in params:
        if p.default is not inspect.Parameter.empty:
            continue
        if p.kind == p.KEYWORD_ONLY:
            kwargs[p.name] = pool.value(p.name)
        else:
            args.append(pool.value(p.name))
    return args, kwargs


def special_methods(instances: dict[type, Any]) -> list[tuple[str, Callable[[], Any]]]:
    out = []
    for cls, inst in instances.items():
        out.append((f"{cls.__name__}.__repr__", lambda i=inst: repr(i)))
        if "__reduce__" in vars(cls):
            out.append((f"{cls.__name__}.__reduce__", lambda i=inst: i.__reduce__()))
        if "__len__" in vars(cls):
            out.append((f"{cls.__name__}.__len__", lambda i=inst: len(i)))
    return out


def test_an_injected_panic_is_a_rotcal_internal_error_at_every_entry_point() -> None:
    tmp = tempfile.mkdtemp(prefix="rotcal-panic-")
    pool = fuzz_worker.Pool(tmp)
    fuzz_worker.make_instances(pool)
    calls: list[tuple[str, Callable[[], Any]]] = []
    for name, fn, instance in fuzz_worker.targets():
        if instance is not None:
            inst = instance()
            if inst is None:
                continue
            fn = getattr(inst, name.split(".", 1)[1])
        call = plausible_call(fn, pool)
        if call is not None:
            calls.append((name, lambda f=fn, c=call: f(*c[0], **c[1])))
    calls += special_methods(fuzz_worker.INSTANCES)
    reached, not_reached, wrong = [], [], []
    for name, call in calls:
        native._clear_injected_panic()
        native._inject_panic()
        try:
            call()
            outcome: BaseException | None = None
        except BaseException as e:  # noqa: BLE001 - a PanicException is the failure looked for
            outcome = e
        if native._clear_injected_panic():
            not_reached.append(name)  # failed in argument conversion, before its body
            continue
        reached.append(name)
        if not (isinstance(outcome, rotcal.RotcalInternalError) and "injected" in str(outcome)):
            wrong.append(f"{name}: {type(outcome).__name__}: {outcome}")
    assert not wrong, "entry points that did not turn the panic into RotcalInternalError:\n" + (
        "\n".join(wrong)
    )
    # Most callables reach their body with the plausible arguments; the source audit above
    # covers the rest.
    assert len(reached) >= 0.8 * len(calls), (len(reached), len(calls), not_reached)


def test_the_internal_error_is_an_exception_and_the_objects_still_work() -> None:
    robot = rotcal.robots.rotcal6()
    q = np.full(robot.dof, 0.1)
    native._inject_panic()
    with pytest.raises(Exception) as caught:  # an `except Exception` catches it
        robot.fk(q)
    assert isinstance(caught.value, rotcal.RotcalInternalError)
    assert isinstance(caught.value, RuntimeError)
    assert "bug in rotcal" in str(caught.value)
    assert np.allclose(robot.fk(q), rotcal.robots.rotcal6().fk(q))
    pid = native.Pid(100.0, 0.0, 10.0, dof=6)
    native._inject_panic()
    with pytest.raises(rotcal.RotcalInternalError):
        pid.torque(q, q, q)
    assert np.all(np.isfinite(pid.torque(q, q, q)))  # its lock is not poisoned
