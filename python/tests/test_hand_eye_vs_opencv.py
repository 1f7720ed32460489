"""Hand-eye calibration against OpenCV's ``calibrateHandEye``: Horaud and Andreff reproduce
OpenCV's to rounding on noisy data, the refined result reports its covariance, and the
accuracy under equal noise.

OpenCV accepts its hand-eye solvers on 100-trial noise tests; the issue asks rotcal to be at
least as accurate. Synthetic eye-in-hand data with known truth: 15 gripper poses looking at a
target from about 0.4 m with 15-40 degree tilts; every trial draws a rotation noise level in
[0.1, 0.5] degrees and a translation noise level in [0.5, 1] mm and perturbs *both* the robot
poses (base <- gripper) and the camera's target poses (camera <- target) with them.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import rotcal
from rotcal import calib

cv2 = pytest.importorskip("cv2")

# The pose helpers and OpenCV's methods come from the comparison script (one copy).
_SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "compare" / "hand_eye_vs_opencv.py"
_spec = importlib.util.spec_from_file_location("hand_eye_vs_opencv", _SCRIPT)
assert _spec is not None and _spec.loader is not None
compare = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(compare)
OPENCV_METHODS = compare.OPENCV_METHODS
rotvec_to_matrix = compare.rotvec_to_matrix
homogeneous = compare.homogeneous
rotation_angle = compare.rotation_angle
perturb = compare.perturb
errors = compare.errors

TRIALS = 100
POSES = 15


def scene(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """True X (gripper <- camera), T (base <- target) and gripper poses viewing the target."""
    x = homogeneous(rotvec_to_matrix(rng.normal(0.0, 0.3, 3)), rng.uniform(-0.05, 0.05, 3) + [0, 0, 0.1])
    target = homogeneous(rotvec_to_matrix(np.array([0.0, 0.0, rng.uniform(-np.pi, np.pi)])), np.array([0.6, 0.1, 0.0]))
    look_down = np.diag([1.0, -1.0, -1.0])  # gripper z towards the table
    grippers = []
    for _ in range(POSES):
        axis = rng.normal(size=3)
        axis[2] = 0.0
        axis /= np.linalg.norm(axis)
        tilt = np.radians(rng.uniform(15.0, 40.0))
        yaw = rng.uniform(-np.pi, np.pi)
        r = rotvec_to_matrix(axis * tilt) @ rotvec_to_matrix(np.array([0.0, 0.0, yaw])) @ look_down
        # Camera about 0.4 m from the target along the gripper's z axis.
        p = target[:3, 3] - 0.4 * r[:, 2] + rng.uniform(-0.03, 0.03, 3)
        grippers.append(homogeneous(r, p))
    return x, target, grippers


def opencv_x(robot: list[np.ndarray], seen: list[np.ndarray], method: int) -> np.ndarray:
    rc, tc = cv2.calibrateHandEye(
        [m[:3, :3] for m in robot], [m[:3, 3] for m in robot], [m[:3, :3] for m in seen], [m[:3, 3] for m in seen], method=method
    )
    return homogeneous(rc, tc.ravel())


@pytest.mark.parametrize("method", ["horaud", "andreff"])
def test_horaud_and_andreff_reproduce_opencv_on_noisy_data(method: str) -> None:
    # Same poses, noisy: the closed forms must agree with OpenCV's to rounding, not just to
    # the noise level.
    rng = np.random.default_rng(7)
    for _ in range(5):
        x, target, grippers = scene(rng)
        sigma_r, sigma_t = np.radians(0.3), 0.8e-3
        robot = [perturb(g, rng, sigma_r, sigma_t) for g in grippers]
        seen = [perturb(np.linalg.inv(x) @ np.linalg.inv(g) @ target, rng, sigma_r, sigma_t) for g in grippers]
        ours = calib.hand_eye_calibration(np.stack(robot), np.stack(seen), method=method, refine=False)["x"]
        theirs = opencv_x(robot, seen, OPENCV_METHODS[method.upper()])
        # (Matrix entries: arccos of the trace cannot resolve angles below ~1e-8 rad.)
        np.testing.assert_allclose(ours[:3, :3], theirs[:3, :3], atol=1e-9)
        np.testing.assert_allclose(ours[:3, 3], theirs[:3, 3], atol=1e-9)
        # ... and the noise moved them off the truth by far more than that.
        assert errors(ours, x)[0] > 1e-5


def test_refined_result_reports_its_uncertainty_and_keeps_the_rotation_residual() -> None:
    rng = np.random.default_rng(8)
    x, target, grippers = scene(rng)
    sigma_r, sigma_t = np.radians(0.2), 0.5e-3
    robot = np.stack([perturb(g, rng, sigma_r, sigma_t) for g in grippers])
    seen = np.stack([perturb(np.linalg.inv(x) @ np.linalg.inv(g) @ target, rng, sigma_r, sigma_t) for g in grippers])
    closed = calib.hand_eye_calibration(robot, seen, refine=False)
    refined = calib.hand_eye_calibration(robot, seen)
    assert closed["covariance"] is None and closed["rotation_std"] is None
    assert refined["rotation_rms"] <= closed["rotation_rms"]
    cov = refined["covariance"]
    assert cov.shape == (6, 6) and np.allclose(cov, cov.T, atol=1e-18)
    np.testing.assert_allclose(refined["rotation_std"], np.sqrt(np.diag(cov)[:3]), rtol=1e-12)
    np.testing.assert_allclose(refined["translation_sigma"], np.sqrt(np.trace(cov[3:, 3:])), rtol=1e-12)
    assert abs(np.degrees(refined["rotation_sigma"]) - refined["rotation_sigma_deg"]) < 1e-12
    assert refined["dof"] == 6 * POSES - 12
    # The estimated per-pose noise is near the one applied (15 poses: within 40 %).
    assert 0.6 < refined["noise_rotation"] / sigma_r < 1.4
    # A noise prior without estimation: the covariance is scaled by the variance factor, so a
    # prior ten times too large gives about the same sigma.
    fixed = calib.hand_eye_calibration(robot, seen, estimate_noise=False, rotation_sigma=10 * sigma_r, translation_sigma=10 * sigma_t)
    assert fixed["rotation_rms"] <= closed["rotation_rms"]
    assert 0.5 < fixed["rotation_sigma"] / refined["rotation_sigma"] < 2.0
    assert 0.5 < fixed["noise_rotation"] / sigma_r < 2.0
    with pytest.raises(rotcal.RotcalError, match="positive"):
        calib.hand_eye_calibration(robot, seen, rotation_sigma=0.0)
    bad = robot.copy()
    bad[2, 1, 3] = np.nan
    with pytest.raises(rotcal.RotcalError, match="finite"):
        calib.hand_eye_calibration(bad, seen)
    with pytest.raises(rotcal.RotcalError, match="method"):
        calib.hand_eye_calibration(robot, seen, method="shah")


def test_rotcal_hand_eye_at_least_as_accurate_as_opencv_under_equal_noise() -> None:
    rng = np.random.default_rng(20261213)
    names = ["rotcal", *OPENCV_METHODS]
    rot: dict[str, list[float]] = {n: [] for n in names}
    trans: dict[str, list[float]] = {n: [] for n in names}
    for _ in range(TRIALS):
        x, target, grippers = scene(rng)
        sigma_r = np.radians(rng.uniform(0.1, 0.5))
        sigma_t = rng.uniform(0.5e-3, 1e-3)
        robot = [perturb(g, rng, sigma_r, sigma_t) for g in grippers]
        seen = [perturb(np.linalg.inv(x) @ np.linalg.inv(g) @ target, rng, sigma_r, sigma_t) for g in grippers]
        r = calib.hand_eye_calibration(np.stack(robot), np.stack(seen), method="tsai_lenz", refine=True)
        e = errors(r["x"], x)
        rot["rotcal"].append(e[0])
        trans["rotcal"].append(e[1])
        for name, method in OPENCV_METHODS.items():
            e = errors(opencv_x(robot, seen, method), x)
            rot[name].append(e[0])
            trans[name].append(e[1])
    mean_rot = {n: float(np.degrees(np.mean(v))) for n, v in rot.items()}
    mean_trans = {n: float(1e3 * np.mean(v)) for n, v in trans.items()}
    report = ", ".join(f"{n}: {mean_rot[n]:.4f} deg / {mean_trans[n]:.3f} mm" for n in names)
    print(report)
    best_rot = min(mean_rot[n] for n in OPENCV_METHODS)
    best_trans = min(mean_trans[n] for n in OPENCV_METHODS)
    # The comparison means something: the solvers land near the truth (OpenCV's ANDREFF,
    # whose translation is poor on such data, only counts through the minimum).
    assert mean_rot["rotcal"] < 1.0 and mean_trans["rotcal"] < 5.0, report
    assert best_rot < 1.0 and best_trans < 5.0, report
    assert mean_rot["rotcal"] <= best_rot, report
    assert mean_trans["rotcal"] <= best_trans, report
