"""Alignment whose "converged" means aligned (issue 20): over 100 seeded cells x 3 stations no
run raises, every converged run is truly within the tolerances, the insertion rate falls with
the clearance, and bad settings are errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import rotcal
from rotcal import RotcalValueError
from rotcal.alignment import AlignmentCell


def test_converged_runs_are_within_tolerance_over_a_hundred_cells() -> None:
    tol_mm, tol_deg = 0.03, 0.03
    statuses = {"converged": 0, "stopped": 0, "failed": 0}
    required = []
    for cell_seed in range(100):
        cell = AlignmentCell.paper(seed=cell_seed, pixel_noise=0.5)
        for station in range(3):
            run = cell.align(station, seed=1000 * cell_seed + station)
            statuses[run.status] += 1
            if run.converged:
                assert run.status == "converged"
                assert run.last["distance_mm"] <= tol_mm and run.last["angle_deg"] <= tol_deg
            if run.status == "failed":
                assert run.failure and run.insertion is None
            else:
                est = run.estimated_error
                assert est is not None and run.insertion is not None
                # The touch-off estimate tracks the true remaining error to a few micrometres.
                assert abs(est["distance_mm"] - run.last["distance_mm"]) < 0.02
                required.append(max(run.insertion["mouth_offset_mm"], run.insertion["depth_offset_mm"]))
    assert statuses["failed"] <= 3, statuses
    required_arr = np.array(required)
    rates = [float(np.mean(required_arr <= c)) for c in (0.01, 0.03, 0.1, 1.0)]
    assert rates == sorted(rates) and rates[0] < 0.5 < rates[-1], rates


def test_insertion_rate_against_clearance_and_touch_off_corrections() -> None:
    cell = AlignmentCell.paper(seed=3)
    plain = cell.repeat(0, 20, seed=1)
    corrected = cell.repeat(0, 20, seed=1, max_verified_corrections=3)
    assert plain.converged + plain.stopped + plain.failed == 20
    assert corrected.converged > plain.converged
    assert corrected.within_tolerance >= corrected.converged
    rates = plain.insertion_rate_vs_clearance([0.001, 0.03, 0.1, 1.0])
    assert np.all(np.diff(rates) >= 0) and rates[0] == 0.0 and rates[-1] == 1.0
    # Hole 1 (10.01 mm) leaves 0.03 mm for the 9.95 mm shaft: its rate is the 0.03 mm one.
    assert plain.insertion_rate == pytest.approx(rates[1])
    # A thinner shaft (more clearance) inserts at least as often.
    thin = AlignmentCell.paper(seed=3, shaft_diameter=9.8e-3).repeat(0, 20, seed=1)
    assert thin.insertion_rate >= plain.insertion_rate


def test_alignment_settings_are_validated() -> None:
    cell = AlignmentCell.paper()
    with pytest.raises(RotcalValueError, match="translation_tolerance"):
        cell.align(0, translation_tolerance=float("nan"))
    with pytest.raises(RotcalValueError, match="limits"):
        cell.align(0, start=np.array([0.0, 3.0, 0.0, 0.0, 0.0, 0.0]))
    for bad in ({"pixel_noise": -1.0}, {"standoff": -0.01}, {"shaft_diameter": 10.5e-3}, {"insertion_depth": 0.0}):
        with pytest.raises(RotcalValueError):
            AlignmentCell.paper(**bad)


def test_custom_cells_from_python_and_toml(tmp_path: Path) -> None:
    paper = AlignmentCell.paper(seed=2)
    hole = np.eye(4)
    hole[:3, 3] = [0.55, 0.0, 0.2]
    stations = [{"hole": hole, "diameter": 10.05e-3}]
    exact = AlignmentCell(stations, hand_eye_calibrated=paper.hand_eye, seed=2)
    default = AlignmentCell(stations, seed=2)
    np.testing.assert_allclose(exact.hand_eye_calibrated, paper.hand_eye)
    ok_exact = sum(exact.align(0, seed=k).converged for k in range(10))
    ok_default = sum(default.align(0, seed=k).converged for k in range(10))
    assert ok_exact > ok_default
    with pytest.raises(RotcalValueError, match="station 0"):
        far = np.eye(4)
        far[:3, 3] = [2.5, 0.0, 0.2]
        AlignmentCell([{"hole": far, "diameter": 10.05e-3}])
    with pytest.raises(RotcalValueError, match="D-H"):
        AlignmentCell(stations, robot=rotcal.robots.rotcal6().with_tip("link_5"))
    cell_file = tmp_path / "cell.toml"
    cell_file.write_text(
        'robot = "rotcal6"\n[options]\nseed = 2\n'
        "[[stations]]\nhole = { xyz = [0.55, 0.0, 0.2] }\ndiameter = 10.05e-3\n"
    )
    from_file = AlignmentCell.from_toml(cell_file)
    np.testing.assert_allclose(from_file.hand_eye_calibrated, default.hand_eye_calibrated)
    assert from_file.align(0, seed=1).steps.tolist() == default.align(0, seed=1).steps.tolist()
    cell_file.write_text("stations = []\nnonsense = 3\n")
    with pytest.raises(RotcalValueError, match="nonsense"):
        AlignmentCell.from_toml(cell_file)


def test_a_cell_runs_on_a_hand_eye_calibration_result() -> None:
    """The calibrated hand-eye transform of a custom cell comes from rotcal.calib's
    hand-eye calibration of simulated views of a board (eye-in-hand)."""
    from rotcal import calib

    paper = AlignmentCell.paper(seed=6)
    x = paper.hand_eye  # flange <- local camera, true
    robot = rotcal.robots.rotcal6()
    board = np.eye(4)
    board[:3, 3] = [0.6, 0.0, 0.0]  # world <- board
    rng = np.random.default_rng(7)
    qs = rng.uniform(0.5 * robot.lower_limits, 0.5 * robot.upper_limits, (12, 6))
    flanges = robot.fk_batch(qs)
    views = np.linalg.inv(x) @ np.linalg.inv(flanges) @ board  # camera <- board
    views[:, :3, 3] += rng.normal(0.0, 2e-6, (12, 3))
    estimate = calib.hand_eye_calibration(flanges, views)["x"]
    stations = [{"hole": s["hole"], "diameter": s["diameter"]} for s in paper.stations]
    cell = AlignmentCell(stations, hand_eye_calibrated=estimate, seed=6)
    np.testing.assert_allclose(cell.hand_eye_calibrated, estimate)
    calibrated = sum(cell.align(st, seed=k).converged for st in range(3) for k in range(5))
    default = sum(paper.align(st, seed=k).converged for st in range(3) for k in range(5))
    assert calibrated > default, (calibrated, default)
