"""The abi3 wheel that scripts/test.sh builds (``maturin build --release``), installed into a
clean virtual environment and used from outside the source tree: the package, its stubs and
its data files are all in the wheel."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

SMOKE = r'''
import pathlib, pickle, sys
import numpy as np
import rotcal

here = pathlib.Path(rotcal.__file__).resolve()
assert pathlib.Path(sys.prefix).resolve() in here.parents, here
robot = rotcal.Robot.from_toml(rotcal.data.robot("rotcal6"))
urdf = rotcal.Robot.from_urdf(rotcal.data.robot("rotcal6", format="urdf"))
q = np.array([0.1, 0.2, -0.3, 0.4, 0.5, 0.6])
assert np.allclose(robot.fk(q), urdf.fk(q), atol=1e-12)
assert any(np.allclose(s, q, atol=1e-9) for s in robot.ik(robot.fk(q)))
world = rotcal.plan.World(robot, rotcal.data.scene("three_workstations"), capsule_radius=0.06)
assert len(world) > 0
sc = rotcal.plan.Scenario.from_file(rotcal.data.scenario("paper_2d"))
r = rotcal.plan.Planner("improved_rrt", sc.settings["step"]).solve(sc.map(), sc.start, sc.goal, seed=1)
assert r.solved
assert pickle.loads(pickle.dumps(world)).is_valid(np.zeros(6)) == world.is_valid(np.zeros(6))
assert rotcal.data.example("nine_point.csv").is_file()
try:
    rotcal.data.scene("nope")
except FileNotFoundError as e:
    assert isinstance(e, rotcal.RotcalError) and "three_workstations" in str(e)
else:
    raise AssertionError("no error for a missing scene")
assert (here.parent / "py.typed").is_file() and (here.parent / "_rotcal.pyi").is_file()
print("wheel ok", rotcal.__version__)
'''


def test_wheel_installs_into_a_clean_venv_and_runs_outside_the_source_tree(tmp_path: Path) -> None:
    wheel = os.environ.get("ROTCAL_WHEEL")
    if not wheel:
        pytest.skip("ROTCAL_WHEEL is not set: scripts/test.sh builds the wheel and sets it")
    wheel_path = Path(wheel)
    assert "-abi3-" in wheel_path.name, wheel_path.name
    with zipfile.ZipFile(wheel_path) as z:
        names = z.namelist()
    assert "rotcal/_data/scenes/three_workstations.toml" in names
    assert "rotcal/_data/rotcal6.urdf" in names
    assert not any(n.startswith(("python/", "crates/", "tests/")) for n in names)
    # Every file of the repository's data/ is in the wheel (python/rotcal/_data links to them).
    data = Path(__file__).resolve().parents[2] / "data"
    if data.is_dir():
        ours = {str(p.relative_to(data)) for p in data.rglob("*") if p.is_file()}
        packaged = {n.removeprefix("rotcal/_data/") for n in names if n.startswith("rotcal/_data/")}
        assert ours == packaged, ours ^ packaged

    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    py = venv / "bin" / "python"
    install = subprocess.run([str(py), "-m", "pip", "install", "--quiet", str(wheel_path)], capture_output=True, text=True, timeout=900)
    assert install.returncode == 0, install.stderr
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    work = tmp_path / "elsewhere"
    work.mkdir()
    run = subprocess.run([str(py), "-c", SMOKE], cwd=work, env=env, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "wheel ok" in run.stdout
