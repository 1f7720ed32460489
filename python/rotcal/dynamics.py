"""Rigid-body dynamics of a :class:`rotcal.Robot` (Pinocchio-style functions, robot first).

All quantities are in SI units and joint order. ``payload`` is a dict
``{"mass": kg, "com": (3,), "inertia": (3, 3)}`` in the TCP frame (centre of mass and inertia
about it); ``gravity`` is a world-frame vector (default ``[0, 0, -9.81]``); ``tcp_wrench`` is
the wrench ``(fx, fy, fz, mx, my, mz)`` the environment applies at the TCP, in world axes.

The ``*_batch`` functions take ``(N, n)`` arrays (one sample per row) and return ``(N, n)``
torques or accelerations, or ``(N, n, n)`` mass matrices, equal bit for bit to the
single-sample functions row by row; they write into ``out=`` when given, release the GIL and
run in parallel (bounded by ``RAYON_NUM_THREADS``). Jacobian batches are
:meth:`rotcal.Robot.jacobian_batch` and :meth:`rotcal.Robot.frame_jacobian_batch`.
"""

from ._rotcal import (
    coriolis_matrix,
    forward_dynamics,
    forward_dynamics_batch,
    gravity_batch,
    gravity_torque,
    mass_matrix,
    mass_matrix_batch,
    mechanical_energy,
    nonlinear_effects,
    rnea,
    rnea_batch,
)

__all__ = [
    "coriolis_matrix",
    "forward_dynamics",
    "forward_dynamics_batch",
    "gravity_batch",
    "gravity_torque",
    "mass_matrix",
    "mass_matrix_batch",
    "mechanical_energy",
    "nonlinear_effects",
    "rnea",
    "rnea_batch",
]
