"""The data files that ship with rotcal, by name: robots (the default arm ``rotcal6`` as a
D-H TOML table and as a URDF), planning scenarios (``paper_2d``, ``paper_3d``), cell scenes
(``three_workstations``) and the example CSV files of the calibration commands.

Each function returns the path of the installed file, so it works the same from a wheel and
from a clone::

    robot = rotcal.Robot.from_toml(rotcal.data.robot("rotcal6"))
    world = rotcal.plan.World(robot, rotcal.data.scene("three_workstations"))
"""

from __future__ import annotations

from pathlib import Path

from ._rotcal import RotcalFileNotFoundError, RotcalValueError

__all__ = ["example", "files", "robot", "scenario", "scene"]

_ROOT = Path(__file__).resolve().parent / "_data"


def _pick(folder: Path, name: str, suffix: str, what: str) -> Path:
    # A plain file name only: no folders, so "../x" cannot reach another kind of file.
    plain = isinstance(name, str) and name not in ("", ".", "..") and not any(c in name for c in "/\\\0")
    path = folder / (name if plain and name.endswith(suffix) else f"{name}{suffix}")
    if not (plain and path.is_file()):
        known = sorted(p.name.removesuffix(suffix) for p in folder.glob(f"*{suffix}"))
        raise RotcalFileNotFoundError(f"no packaged {what} '{name}' (packaged: {', '.join(known)})")
    return path


def robot(name: str = "rotcal6", format: str = "toml") -> Path:
    """The path of a packaged robot description: ``format`` is ``"toml"`` (D-H table, for
    :meth:`rotcal.Robot.from_toml`) or ``"urdf"`` (for :meth:`rotcal.Robot.from_urdf`)."""
    if format not in ("toml", "urdf"):
        raise RotcalValueError(f"robot format must be 'toml' or 'urdf', got {format!r}")
    return _pick(_ROOT, name, "." + format, "robot")


def scenario(name: str) -> Path:
    """The path of a packaged planning scenario (:meth:`rotcal.plan.Scenario.from_file`)."""
    return _pick(_ROOT / "scenarios", name, ".toml", "scenario")


def scene(name: str) -> Path:
    """The path of a packaged cell scene (the obstacles of :class:`rotcal.plan.World`)."""
    return _pick(_ROOT / "scenes", name, ".toml", "scene")


def example(name: str) -> Path:
    """The path of a packaged example input file, e.g. ``"nine_point.csv"``."""
    return _pick(_ROOT / "examples", name, "", "example file")


def files() -> list[str]:
    """Every packaged data file, relative to the data folder."""
    return sorted(str(p.relative_to(_ROOT)) for p in _ROOT.rglob("*") if p.is_file())
