"""Random hostile arguments through every public function, constructor and method of the
native module (issue 17): NaN, inf, huge, negative, wrong-type and wrong-shape values,
10,000+ seeded cases per run in worker subprocesses (fuzz_worker.py), each batch under a
timeout, so an abort or a hang fails this test instead of killing pytest.

Every case must return or raise a RotcalError subclass. Exceptions still allowed would be
listed in KNOWN, each by callable and message (it is empty: pyo3's own conversion errors are
all replaced), so that any unclean outcome (a PanicException above all) fails the test."""

from __future__ import annotations

import collections
import json
import re
import subprocess
import sys
from pathlib import Path

WORKER = Path(__file__).with_name("fuzz_worker.py")

BATCHES = 4
CASES_PER_BATCH = 3000
BATCH_TIMEOUT = 120

# Bare TypeErrors of pyo3's own argument conversion still left, by callable and message
# (none: every parameter goes through rotcal-py's args.rs extractors).
KNOWN: list[tuple[str, str, str]] = []


def known(line: str) -> bool:
    """Whether an unclean outcome `callable(args): Kind: message` is in KNOWN."""
    m = re.match(r"(?P<name>[\w.]+)\(.*?\): (?P<kind>\w+): (?P<msg>.*)", line, re.S)
    if m is None:
        return False
    return any(
        re.fullmatch(name, m["name"]) and kind == m["kind"] and re.search(msg, m["msg"])
        for name, kind, msg in KNOWN
    )


def run_batch(seed: int) -> tuple[dict | None, str]:
    """The worker's summary, or None and what went wrong (abort, hang) at which case."""
    try:
        done = subprocess.run(
            [sys.executable, str(WORKER), str(seed), str(CASES_PER_BATCH)],
            capture_output=True,
            text=True,
            timeout=BATCH_TIMEOUT,
        )
    except subprocess.TimeoutExpired as e:
        out = e.stdout.decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
        last = [l for l in out.splitlines() if l.startswith("case ")][-1:]
        return None, f"seed {seed}: hang (> {BATCH_TIMEOUT} s) at {last}"
    lines = done.stdout.splitlines()
    summary = [l for l in lines if l.startswith("summary ")]
    if done.returncode != 0 or not summary:
        last = [l for l in lines if l.startswith("case ")][-1:]
        return None, (
            f"seed {seed}: worker exit {done.returncode} at {last}\n{done.stderr[-2000:]}"
        )
    return json.loads(summary[0][len("summary "):]), ""


def test_hostile_arguments_give_rotcal_errors_only() -> None:
    failures: list[str] = []
    totals: collections.Counter = collections.Counter()
    unknown: list[str] = []
    unclean = 0
    callables = 0
    for seed in range(BATCHES):
        summary, problem = run_batch(seed)
        if summary is None:
            failures.append(problem)
            continue
        callables = max(callables, summary["callables"])
        for outcome in summary["outcomes"].values():
            totals.update(outcome)
        unclean += sum(summary["unclean"].values())
        unknown += [u for u in summary["unclean"] if not known(u)]
    cases = sum(totals.values())
    assert not failures, "\n".join(failures)
    assert cases >= 10_000, totals
    assert callables >= 90, callables
    # Hostile values must not all be refused at the door: a share of the cases succeed.
    assert totals["ok"] > 0.01 * cases, totals
    assert totals["PanicException"] == 0, totals
    assert not unknown, "\n".join(unknown[:40])
