"""Every script in examples/ runs (quick mode) and reports what it claims, so the examples
cannot rot."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def run(name: str) -> str:
    proc = subprocess.run(
        [sys.executable, str(EXAMPLES / name), "--quick"], capture_output=True, text=True, timeout=120, cwd=EXAMPLES.parent
    )
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_every_example_is_tested() -> None:
    tested = {"plan_and_simulate.py", "calibrate_from_images.py", "pose_from_point_cloud.py", "dask_batch.py"}
    assert {p.name for p in EXAMPLES.glob("*.py")} == tested


def test_plan_and_simulate() -> None:
    out = run("plan_and_simulate.py")
    assert "time-optimal duration" in out and "CTC max" in out
    # Table rows: joint, CTC max, PID max, reduction %, ... CTC beats PID on the maximum error of
    # the three main axes; on the wrist, with the payload mismatch, which wins depends on the path.
    rows = [line.split() for line in out.splitlines() if line.startswith("joint_")]
    assert len(rows) == 6 and all(float(r[3]) > 0 for r in rows[:3])


def test_calibrate_from_images() -> None:
    pytest.importorskip("cv2", reason="the example uses rotcal.vision, which needs OpenCV")
    out = run("calibrate_from_images.py")
    fx = float(re.search(r"fx:\s+([\d.]+)", out).group(1))  # type: ignore[union-attr]
    assert fx == pytest.approx(900.0, abs=1.0)
    error = float(re.search(r"within ([\d.]+) mm", out).group(1))  # type: ignore[union-attr]
    assert error < 0.05


def test_pose_from_point_cloud() -> None:
    out = run("pose_from_point_cloud.py")
    errors = [(float(a), float(b)) for a, b in re.findall(r"error ([\d.]+) mm, ([\d.]+) deg", out)]
    assert len(errors) == 2 and all(mm < 1.0 and deg < 1.0 for mm, deg in errors)


def test_dask_batch() -> None:
    # Two worker processes on a LocalCluster: the distributed dataset equals the local one.
    pytest.importorskip("dask.distributed")
    out = run("dask_batch.py")
    assert "on 2 worker processes in 8 blocks: all equal" in out
    assert out.count("equal to the single-process result: True") == 4
