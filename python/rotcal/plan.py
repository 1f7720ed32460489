"""Motion planning: point maps and scenario files, the RRT family and the paper's improved RRT,
the Table 5 / 6 benchmark, the arm collision world, and time-optimal time parameterization.

Point maps (:class:`PointMap`, from :meth:`Scenario.map` or from obstacle dicts) hold states
``(d,)`` with d = 2 or 3 in the scenario's units; a :class:`World` holds joint vectors ``(n,)``
of a :class:`rotcal.Robot` (1 to 9 joints) in rad, obstacle sizes in m. A :class:`Planner` is
chosen by name and solves in either; every random algorithm takes an explicit ``seed``.
"""

from ._rotcal import (
    ArmPlan,
    BenchReport,
    Planner,
    PlanResult,
    PointMap,
    Scenario,
    Trajectory,
    World,
    run_benchmark,
    time_optimal,
    time_optimal_kinematic,
)

__all__ = [
    "ArmPlan",
    "BenchReport",
    "PlanResult",
    "Planner",
    "PointMap",
    "Scenario",
    "Trajectory",
    "World",
    "run_benchmark",
    "time_optimal",
    "time_optimal_kinematic",
]
