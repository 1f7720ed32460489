"""Calibration: the camera model, nine-point (pixel to robot plane), pivot (TCP), hand-eye and
kinematic parameter identification.

Units: metres and radians; pixels in image coordinates. Poses are (4, 4) homogeneous
matrices, stacks of poses (N, 4, 4). :func:`identify` needs a robot built from a modified D-H
table (:meth:`rotcal.Robot.from_mdh`, :meth:`rotcal.Robot.from_toml`, :func:`rotcal.robots.rotcal6`).
"""

from ._rotcal import (
    Camera,
    IdentificationResult,
    NinePointFit,
    fit_nine_point,
    hand_eye_calibration,
    identifiability,
    identify,
    pivot_calibration,
)

__all__ = [
    "Camera",
    "IdentificationResult",
    "NinePointFit",
    "fit_nine_point",
    "hand_eye_calibration",
    "identifiability",
    "identify",
    "pivot_calibration",
]
