"""Rigid-body dynamics of a :class:`rotcal.Robot` (Pinocchio-style functions, robot first).

All quantities are in SI units and joint order. ``payload`` is a dict
``{"mass": kg, "com": (3,), "inertia": (3, 3)}`` in the TCP frame (centre of mass and inertia
about it); ``gravity`` is a world-frame vector (default ``[0, 0, -9.81]``); ``tcp_wrench`` is
the wrench ``(fx, fy, fz, mx, my, mz)`` the environment applies at the TCP, in world axes.
"""

from ._rotcal import coriolis_matrix, forward_dynamics, gravity_torque, mass_matrix, nonlinear_effects, rnea

__all__ = ["coriolis_matrix", "forward_dynamics", "gravity_torque", "mass_matrix", "nonlinear_effects", "rnea"]
