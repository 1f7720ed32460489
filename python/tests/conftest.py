"""Shared fixtures of the rotcal tests."""

from __future__ import annotations

import numpy as np
import pytest

import rotcal


@pytest.fixture
def robot() -> rotcal.Robot:
    """The default arm."""
    return rotcal.robots.rotcal6()


@pytest.fixture
def configs(robot: rotcal.Robot) -> np.ndarray:
    """Twenty random configurations of the default arm, within its limits."""
    rng = np.random.default_rng(7)
    return rng.uniform(robot.lower_limits, robot.upper_limits, size=(20, robot.dof))
