"""Hand-eye accuracy under equal noise: rotcal against OpenCV's ``calibrateHandEye``.

OpenCV accepts its hand-eye solvers on 100-trial noise tests; the issue asks rotcal to be at
least as accurate. Synthetic eye-in-hand data with known truth: 15 gripper poses looking at a
target from about 0.4 m with 15-40 degree tilts; every trial draws a rotation noise level in
[0.1, 0.5] degrees and a translation noise level in [0.5, 1] mm and perturbs *both* the robot
poses (base <- gripper) and the camera's target poses (camera <- target) with them.
"""

from __future__ import annotations

import numpy as np
import pytest

from rotcal import calib

cv2 = pytest.importorskip("cv2")

TRIALS = 100
POSES = 15
OPENCV_METHODS = {
    "TSAI": cv2.CALIB_HAND_EYE_TSAI,
    "PARK": cv2.CALIB_HAND_EYE_PARK,
    "HORAUD": cv2.CALIB_HAND_EYE_HORAUD,
    "ANDREFF": cv2.CALIB_HAND_EYE_ANDREFF,
    "DANIILIDIS": cv2.CALIB_HAND_EYE_DANIILIDIS,
}


def rotvec_to_matrix(v: np.ndarray) -> np.ndarray:
    """Rodrigues' formula (independent of OpenCV's own)."""
    angle = float(np.linalg.norm(v))
    if angle < 1e-15:
        return np.eye(3)
    k = v / angle
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * kx + (1.0 - np.cos(angle)) * kx @ kx


def homogeneous(r: np.ndarray, t: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = t
    return m


def rotation_angle(r: np.ndarray) -> float:
    return float(np.arccos(np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0)))


def perturb(m: np.ndarray, rng: np.random.Generator, sigma_r: float, sigma_t: float) -> np.ndarray:
    """The pose with an isotropic rotation (sigma_r per axis) and translation noise."""
    out = m.copy()
    out[:3, :3] = m[:3, :3] @ rotvec_to_matrix(rng.normal(0.0, sigma_r, 3))
    out[:3, 3] = m[:3, 3] + rng.normal(0.0, sigma_t, 3)
    return out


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


def errors(estimate: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    """Rotation (rad) and translation (m) error of an estimated X."""
    return (
        rotation_angle(estimate[:3, :3].T @ truth[:3, :3]),
        float(np.linalg.norm(estimate[:3, 3] - truth[:3, 3])),
    )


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
            rc, tc = cv2.calibrateHandEye(
                [m[:3, :3] for m in robot],
                [m[:3, 3] for m in robot],
                [m[:3, :3] for m in seen],
                [m[:3, 3] for m in seen],
                method=method,
            )
            e = errors(homogeneous(rc, tc.ravel()), x)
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
