"""The multi-station alignment simulation through the Python API (paper section 4.3)."""

from __future__ import annotations

import numpy as np
import pytest

from rotcal import RotcalError
from rotcal.alignment import DEVIATION_COLUMNS, AlignmentCell


def test_alignment_converges_towards_the_hole() -> None:
    cell = AlignmentCell.paper(seed=0)
    assert len(cell.stations) == 3
    # The paper's hole diameters (10.01, 10.18, 10.95 mm).
    np.testing.assert_allclose([s["diameter"] for s in cell.stations], [10.01e-3, 10.18e-3, 10.95e-3])
    distance = DEVIATION_COLUMNS.index("distance_mm")
    for station in range(3):
        run = cell.align(station, seed=1)
        steps = run.steps
        assert steps.shape[1] == 8 and steps.shape[0] >= 3
        # The fine steps end far closer than the coarse (global camera) step, well inside the
        # radial clearance of the shaft in the smallest hole (0.03 mm).
        assert steps[-1, distance] < 0.3 * steps[1, distance]
        assert run.last["distance_mm"] < 0.1
    stats = cell.repeat(0, 10, seed=0)
    assert stats.runs == 10 and stats.finals.shape == (10, 8)
    np.testing.assert_allclose(stats.mean, np.abs(stats.finals[:, :6]).mean(axis=0), rtol=1e-12)


def test_alignment_errors() -> None:
    cell = AlignmentCell.paper()
    with pytest.raises(RotcalError, match="station 5"):
        cell.align(5)
    with pytest.raises(RotcalError, match="6 values"):
        cell.align(0, start=np.zeros(5))
    with pytest.raises(RotcalError, match="gain"):
        cell.align(0, gain=1.5)
    with pytest.raises(RotcalError, match="runs"):
        cell.repeat(0, 0)
