"""Joint-torque control and closed-loop simulation (paper section 2.3 and 4.2).

Controllers: :class:`Pid` (anti-windup, torque limits) and :class:`ComputedTorque` (on a
possibly mismatched model). :func:`simulate` runs one on a :class:`rotcal.Robot` along a
:class:`JointTrajectory` or a :class:`rotcal.plan.Trajectory`, with seeded sensor noise, and
returns numpy time series; :func:`compare_tracking` gives the Table-7 comparison and
:func:`tracking_experiment` the paper's CTC-versus-PID setup. SI units, joint order.
"""

from ._rotcal import (
    ComputedTorque,
    JointTrajectory,
    Pid,
    SimulationResult,
    TrackingComparison,
    TrackingSummary,
    compare_tracking,
    simulate,
    tracking_experiment,
)

__all__ = [
    "ComputedTorque",
    "JointTrajectory",
    "Pid",
    "SimulationResult",
    "TrackingComparison",
    "TrackingSummary",
    "compare_tracking",
    "simulate",
    "tracking_experiment",
]
