"""scripts/test.sh's environment logic (scripts/python_env.sh) against an interpreter that is
externally managed (PEP 668): it must create and reuse a project venv and never run pip in
the interpreter it starts from."""

from __future__ import annotations

import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
ENV_SCRIPT = REPO / "scripts" / "python_env.sh"

# An interpreter that behaves like a Debian system python3: `-m pip` refuses with PEP 668's
# error; everything else runs the real interpreter. Every call is logged.
FAKE_PYTHON = """#!/usr/bin/env bash
echo "$*" >> "{log}"
if [ "$1" = "-m" ] && [ "$2" = "pip" ]; then
    echo "error: externally-managed-environment" >&2
    exit 1
fi
exec "{real}" "$@"
"""


def rotcal_venv(fake: Path, target: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        ["bash", "-c", f'source "{ENV_SCRIPT}" && rotcal_venv "{target}"'],
        env={**os.environ, "PYTHON": str(fake)},
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.fixture
def externally_managed(tmp_path: Path) -> tuple[Path, Path]:
    if shutil.which("bash") is None:
        pytest.skip("bash is not installed")
    log = tmp_path / "calls.log"
    fake = tmp_path / "bin" / "python3"
    fake.parent.mkdir()
    fake.write_text(FAKE_PYTHON.format(log=log, real=sys.executable))
    fake.chmod(fake.stat().st_mode | stat.S_IXUSR)
    # The marker PEP 668 tells installers to honour, in the throwaway interpreter's folder.
    (fake.parent / "EXTERNALLY-MANAGED").write_text("[externally-managed]\nError=use a venv\n")
    check = subprocess.run([str(fake), "-m", "pip", "install", "numpy"], capture_output=True, text=True)
    assert check.returncode != 0 and "externally-managed" in check.stderr
    log.write_text("")
    return fake, log


def test_creates_a_venv_and_never_runs_pip_in_the_interpreter(externally_managed: tuple[Path, Path], tmp_path: Path) -> None:
    fake, log = externally_managed
    target = tmp_path / "project" / ".venv"
    done = rotcal_venv(fake, target)
    assert done.returncode == 0, done.stderr
    py = Path(done.stdout.strip())
    assert py == target / "bin" / "python"
    prefixes = subprocess.run(
        [str(py), "-c", "import sys; print(sys.prefix); print(sys.base_prefix)"], capture_output=True, text=True, check=True
    ).stdout.split()
    assert Path(prefixes[0]) == target and prefixes[0] != prefixes[1]
    subprocess.run([str(py), "-m", "pip", "--version"], check=True, capture_output=True)
    calls = log.read_text().splitlines()
    assert calls and all(not c.startswith("-m pip") for c in calls), calls

    # A second run reuses the environment: no new `-m venv`, nothing installed into the base.
    sentinel = target / "kept"
    sentinel.write_text("")
    log.write_text("")
    again = rotcal_venv(fake, target)
    assert again.returncode == 0, again.stderr
    assert Path(again.stdout.strip()) == py and sentinel.exists()
    assert log.read_text() == ""


def test_a_missing_venv_module_is_a_clear_error(tmp_path: Path) -> None:
    if shutil.which("bash") is None:
        pytest.skip("bash is not installed")
    broken = tmp_path / "python3"
    broken.write_text('#!/usr/bin/env bash\necho "No module named venv" >&2\nexit 1\n')
    broken.chmod(broken.stat().st_mode | stat.S_IXUSR)
    done = rotcal_venv(broken, tmp_path / ".venv")
    assert done.returncode != 0
    assert "python3-venv" in done.stderr
