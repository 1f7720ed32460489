"""Independent reference math (numpy only) and paths for the rotcal tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np

REPO_ROOT = Path(__file__).resolve().parents[2]
SHARED_ROBOTS = REPO_ROOT.parent / "shared" / "robots"


def erd_robots() -> Path:
    """example-robot-data's robots folder (the PyPI wheel installs it under cmeel.prefix);
    skips the calling test when the package is absent."""
    import pytest
    from importlib import metadata

    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed (pip install '.[test]')")
    return Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))


# rotcal6, paper Table 1 (modified D-H): a_{i-1}, alpha_{i-1}, d_i per row.
ROTCAL6_A = [0.0, 0.150, 0.450, 0.035, 0.0, 0.0]
ROTCAL6_ALPHA_DEG = [0.0, -90.0, 0.0, -90.0, 90.0, -90.0]
ROTCAL6_D = [0.400, 0.0, 0.0, 0.420, 0.0, 0.080]
# theta_i = q_i + offset_i: rotcal6 puts -90 degrees on joint 2 (upright zero pose).
ROTCAL6_OFFSET = np.radians([0.0, -90.0, 0.0, 0.0, 0.0, 0.0])
ROTCAL6_LIMITS_DEG = [90.0, 72.5, 55.0, 160.0, 100.0, 180.0]


def rot_x(angle: float) -> np.ndarray:
    """Homogeneous rotation about x."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]], dtype=float)


def rot_z(angle: float) -> np.ndarray:
    """Homogeneous rotation about z."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=float)


def trans(x: float, y: float, z: float) -> np.ndarray:
    """Homogeneous translation."""
    t = np.eye(4)
    t[:3, 3] = [x, y, z]
    return t


def mdh_fk(a, alpha, d, theta) -> np.ndarray:
    """Craig's modified D-H chain: prod RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i)."""
    t = np.eye(4)
    for ai, al, di, th in zip(a, alpha, d, theta):
        t = t @ rot_x(al) @ trans(ai, 0, 0) @ rot_z(th) @ trans(0, 0, di)
    return t


def sdh_fk(a, alpha, d, theta) -> np.ndarray:
    """Standard D-H chain: prod RotZ(theta_i) TransZ(d_i) TransX(a_i) RotX(alpha_i)."""
    t = np.eye(4)
    for ai, al, di, th in zip(a, alpha, d, theta):
        t = t @ rot_z(th) @ trans(0, 0, di) @ trans(ai, 0, 0) @ rot_x(al)
    return t


def random_pose(rng: np.random.Generator) -> np.ndarray:
    """A random rigid transform (rotation from a QR decomposition)."""
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q @ np.diag(np.sign(np.diag(r)))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1
    t = np.eye(4)
    t[:3, :3] = q
    t[:3, 3] = rng.normal(scale=0.3, size=3)
    return t
