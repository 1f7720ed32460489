"""Kinematic identification through the Python API: random D-H errors are recovered from
simulated tracker measurements; the identifiability report names the merged parameters."""

from __future__ import annotations

import numpy as np
import pytest

import rotcal
from rotcal import RotcalError
from rotcal.calib import identifiability, identify


def _with_tool(robot: rotcal.Robot) -> rotcal.Robot:
    tool = np.eye(4)
    tool[2, 3] = 0.1
    return robot.with_tool(tool)


def test_random_dh_errors_are_recovered(robot: rotcal.Robot) -> None:
    nominal = _with_tool(robot)
    rng = np.random.default_rng(5)
    rows = nominal.dh_parameters
    assert rows is not None
    perturbed = rows + rng.uniform(-5e-4, 5e-4, size=rows.shape)
    truth = rotcal.Robot.from_mdh(perturbed, tool=nominal.tool, base=nominal.base)
    qs = rng.uniform(0.8 * robot.lower_limits, 0.8 * robot.upper_limits, size=(40, 6))
    measured = truth.fk_batch(qs)[:, :3, 3]
    res = identify(nominal, qs, measured)
    assert res.rms_before > 1e-4
    assert res.rms_after < 1e-10
    # The identified robot reproduces the measurements, and also fresh configurations.
    fresh = rng.uniform(0.8 * robot.lower_limits, 0.8 * robot.upper_limits, size=(20, 6))
    np.testing.assert_allclose(res.robot.fk_batch(fresh)[:, :3, 3], truth.fk_batch(fresh)[:, :3, 3], atol=1e-9)
    assert len(res.std) == len(res.estimated) == res.identifiability["rank"]
    assert res.dh_parameters.shape == (6, 4) and res.base.shape == (4, 4)


def test_identifiability_names_merged_parameters(robot: rotcal.Robot) -> None:
    rng = np.random.default_rng(1)
    qs = rng.uniform(robot.lower_limits, robot.upper_limits, size=(50, 6))
    rep = identifiability(_with_tool(robot), qs)
    # Geometry: d6 slides the TCP along z6 like the tool z offset; with axes 2 and 3 parallel
    # d3 moves along the same line as d2; 33 parameters with nine dependencies.
    assert rep["fixed"]["d6"] == ["tool z"]
    assert rep["fixed"]["d3"] == ["d2"]
    assert rep["rank"] == 24 and len(rep["estimated"]) + len(rep["fixed"]) == 33


def test_identification_errors(robot: rotcal.Robot) -> None:
    qs = np.zeros((20, 6))
    with pytest.raises(RotcalError, match="modified D-H"):
        identify(robot.with_tip("link_5"), qs, np.zeros((20, 3)))
    with pytest.raises(RotcalError, match="measured positions"):
        identify(robot, qs, np.zeros((19, 3)))
    with pytest.raises(RotcalError, match="measurements"):
        identify(robot, qs[:3], np.zeros((3, 3)))
