"""rotcal: vision-guided six-axis robot cells (kinematics, calibration, planning, dynamics).

The heavy lifting is done in Rust (the native module ``rotcal._rotcal``); this package
re-exports it. Conventions: SI units (m, rad, s); poses are ``(4, 4)`` float64 homogeneous
matrices (row-major); joint vectors are ``(n,)`` arrays and batches ``(N, n)`` arrays.
Every bad input or failed computation raises a :class:`RotcalError`: a
:class:`RotcalFileNotFoundError` (also a ``FileNotFoundError``) for a missing input file, a
:class:`RotcalTypeError` (also a ``TypeError``) for an argument of the wrong type, a
:class:`RotcalOverflowError` (also an ``OverflowError``) for an integer argument out of the
range of its type, a :class:`RotcalInternalError` (also a ``RuntimeError``) for a bug
caught at the boundary (a Rust panic), and a :class:`RotcalValueError` (also a ``ValueError``)
for everything else.

Modules: :mod:`rotcal.robots` (built-in arms), :mod:`rotcal.data` (the packaged robot, scenario,
scene and example files by name), :mod:`rotcal.dynamics` (RNEA, mass matrix,
forward dynamics), :mod:`rotcal.control` (PID, computed torque, closed-loop ``simulate``),
:mod:`rotcal.plan` (planners, collision world, time parameterization), :mod:`rotcal.calib`
(camera, nine-point, pivot, hand-eye, kinematic identification), :mod:`rotcal.pointcloud`
(filters, templates, pose estimation), :mod:`rotcal.alignment` (the multi-station alignment
simulation).

Camera helpers (mark rendering and detection, board pose, depth to point cloud) are in
:mod:`rotcal.vision`, which needs OpenCV (the ``vision`` extra); it is not imported here.
"""

from . import alignment, calib, control, data, dynamics, plan, pointcloud, robots
from ._rotcal import (
    IkResult,
    Robot,
    RotcalError,
    RotcalFileNotFoundError,
    RotcalInternalError,
    RotcalOverflowError,
    RotcalTypeError,
    RotcalValueError,
    __version__,
)

__all__ = [
    "IkResult",
    "Robot",
    "RotcalError",
    "RotcalFileNotFoundError",
    "RotcalInternalError",
    "RotcalOverflowError",
    "RotcalTypeError",
    "RotcalValueError",
    "__version__",
    "alignment",
    "calib",
    "control",
    "data",
    "dynamics",
    "plan",
    "pointcloud",
    "robots",
]
