"""Calibration: the camera model, nine-point (pixel to robot plane), pivot (TCP), hand-eye and
kinematic parameter identification.

Units: metres and radians; pixels in image coordinates. Poses are (4, 4) homogeneous
matrices, stacks of poses (N, 4, 4). :func:`identify` needs a robot built from a modified D-H
table (:meth:`rotcal.Robot.from_mdh`, :meth:`rotcal.Robot.from_toml`, :func:`rotcal.robots.rotcal6`);
:func:`identify_robot` identifies the complete model (every joint placement in six degrees of
freedom, base, tool, optional gravity compliance) of any serial robot, URDF ones included, and
:func:`select_poses` picks observability-optimal measurement configurations.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ._rotcal import (
    Camera,
    IdentificationResult,
    NinePointFit,
    RobotIdentification,
    fit_nine_point,
    hand_eye_calibration,
    identifiability,
    identify,
    identify_robot,
    model_identifiability,
    pivot_calibration,
)
from ._rotcal import select_poses as _select_poses

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

    from ._rotcal import Robot, World

__all__ = [
    "Camera",
    "IdentificationResult",
    "NinePointFit",
    "RobotIdentification",
    "fit_nine_point",
    "hand_eye_calibration",
    "identifiability",
    "identify",
    "identify_robot",
    "model_identifiability",
    "pivot_calibration",
    "select_poses",
]


def select_poses(
    robot: Robot,
    candidates: ArrayLike,
    count: int,
    *,
    seed: int = 0,
    poses: bool = False,
    compliance: bool = False,
    world: World | None = None,
    rank_tolerance: float = 1e-6,
    max_passes: int = 20,
) -> tuple[NDArray[np.int64], float]:
    """Picks ``count`` of the ``candidates`` (K, n) that maximise the observability index O1
    (Borm & Menq) of ``robot``'s complete kinematic model, for position measurements or, with
    ``poses=True``, full poses: a seeded greedy start, then exchange passes. Candidates outside
    the joint limits are never picked, nor, when a ``world`` is given, those in collision.
    Returns ``(indices into candidates, o1)``."""

    def pick(cands: ArrayLike) -> tuple[NDArray[np.int64], float]:
        return _select_poses(
            robot,
            cands,
            count,
            seed=seed,
            poses=poses,
            compliance=compliance,
            rank_tolerance=rank_tolerance,
            max_passes=max_passes,
        )

    if world is None:
        return pick(candidates)
    # The world checks the candidates' shape and values (a RotcalError when they are bad).
    keep = np.flatnonzero(world.is_valid_batch(candidates))
    idx, o1 = pick(np.asarray(candidates, dtype=float)[keep])
    return keep[idx], o1
