"""Hand-eye calibration: rotcal's ``calib.hand_eye_calibration`` against OpenCV's
``cv2.calibrateHandEye`` (TSAI, PARK, HORAUD, ANDREFF, DANIILIDIS), same data, same run.

A seeded noise sweep for both setups (eye-in-hand: camera on the gripper 0.4 m from a target
on the table; eye-to-hand: camera fixed 1.1 m from the gripper, target on the gripper), 10, 15
and 20 poses with 15-40 degree tilts, and per case a rotation noise of 0.1-0.5 degrees and a
translation noise of 0.5-1 mm per axis on *both* the robot poses and the camera's target poses.
Prints, per setup, the median rotation (degrees) and translation (mm) error of X over all
trials for rotcal (Tsai-Lenz start + refinement, the default), rotcal's closed forms and
OpenCV's methods; the ratios to OpenCV's best method per measure; how often the refinement's
rotation residual exceeded its closed-form start's; the median reported sigma against the
median error; then the time per call, interleaved (rotcal refined and closed form, OpenCV's
methods) on one 15-pose case.

    python scripts/compare/hand_eye_vs_opencv.py --trials 10
"""

from __future__ import annotations

import argparse
import statistics
import time

import cv2
import numpy as np

from rotcal import calib

OPENCV_METHODS = {
    "TSAI": cv2.CALIB_HAND_EYE_TSAI,
    "PARK": cv2.CALIB_HAND_EYE_PARK,
    "HORAUD": cv2.CALIB_HAND_EYE_HORAUD,
    "ANDREFF": cv2.CALIB_HAND_EYE_ANDREFF,
    "DANIILIDIS": cv2.CALIB_HAND_EYE_DANIILIDIS,
}
ROTCAL_CLOSED = ["tsai_lenz", "park_martin", "daniilidis", "horaud", "andreff"]
POSES = (10, 15, 20)
NOISE = [(0.1, 0.5), (0.2, 0.75), (0.3, 1.0), (0.5, 0.5), (0.5, 1.0), (0.1, 1.0)]  # deg, mm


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


def tilted(rng: np.random.Generator) -> np.ndarray:
    """A gripper orientation looking down, tilted by 15-40 degrees, any yaw."""
    axis = rng.normal(size=3)
    axis[2] = 0.0
    axis /= np.linalg.norm(axis)
    tilt = np.radians(rng.uniform(15.0, 40.0))
    yaw = rng.uniform(-np.pi, np.pi)
    look_down = np.diag([1.0, -1.0, -1.0])
    return rotvec_to_matrix(axis * tilt) @ rotvec_to_matrix(np.array([0.0, 0.0, yaw])) @ look_down


def scene(rng: np.random.Generator, setup: str, poses: int) -> tuple[np.ndarray, list[np.ndarray], list[np.ndarray]]:
    """True X, gripper poses (base <- gripper) and exact target poses (camera <- target).

    eye_in_hand: X = gripper <- camera, the target fixed on the table; eye_to_hand: X = base <-
    camera, the target fixed on the gripper."""
    grippers, seen = [], []
    if setup == "eye_in_hand":
        x = homogeneous(rotvec_to_matrix(rng.normal(0.0, 0.3, 3)), rng.uniform(-0.05, 0.05, 3) + [0, 0, 0.1])
        target = homogeneous(rotvec_to_matrix(np.array([0.0, 0.0, rng.uniform(-np.pi, np.pi)])), np.array([0.6, 0.1, 0.0]))
        for _ in range(poses):
            r = tilted(rng)
            p = target[:3, 3] - 0.4 * r[:, 2] + rng.uniform(-0.03, 0.03, 3)
            g = homogeneous(r, p)
            grippers.append(g)
            seen.append(np.linalg.inv(x) @ np.linalg.inv(g) @ target)
    else:
        # Camera 1.1 m above and beside the workspace, looking at it.
        eye = np.array([0.6, -0.6, 1.0])
        look = np.array([0.6, 0.1, 0.3]) - eye
        z = look / np.linalg.norm(look)
        xa = np.cross(z, [0.0, 0.0, 1.0])
        xa /= np.linalg.norm(xa)
        x = homogeneous(np.stack([xa, np.cross(z, xa), z], axis=1) @ rotvec_to_matrix(rng.normal(0.0, 0.05, 3)), eye + rng.uniform(-0.05, 0.05, 3))
        target = homogeneous(rotvec_to_matrix(rng.normal(0.0, 0.3, 3)), rng.uniform(-0.03, 0.03, 3) + [0, 0, 0.08])
        for _ in range(poses):
            g = homogeneous(tilted(rng), np.array([0.6, 0.1, 0.35]) + rng.uniform(-0.1, 0.1, 3))
            grippers.append(g)
            seen.append(np.linalg.inv(x) @ g @ target)
    return x, grippers, seen


def errors(estimate: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    """Rotation (rad) and translation (m) error of an estimated X."""
    return (
        rotation_angle(estimate[:3, :3].T @ truth[:3, :3]),
        float(np.linalg.norm(estimate[:3, 3] - truth[:3, 3])),
    )


def run_opencv(robot: list[np.ndarray], seen: list[np.ndarray], setup: str, method: int) -> np.ndarray:
    """OpenCV's X; eye-to-hand by its documented recipe (gripper poses inverted)."""
    hs = robot if setup == "eye_in_hand" else [np.linalg.inv(g) for g in robot]
    rc, tc = cv2.calibrateHandEye(
        [h[:3, :3] for h in hs], [h[:3, 3] for h in hs], [c[:3, :3] for c in seen], [c[:3, 3] for c in seen], method=method
    )
    return homogeneous(rc, tc.ravel())


def sweep(setup: str, trials: int, seed: int) -> dict[str, object]:
    """Errors of every solver over the noise sweep of one setup."""
    rng = np.random.default_rng(seed)
    names = ["rotcal", *ROTCAL_CLOSED, *OPENCV_METHODS]
    rot: dict[str, list[float]] = {n: [] for n in names}
    trans: dict[str, list[float]] = {n: [] for n in names}
    grew, sigma_rot, sigma_trans = 0, [], []
    for poses in POSES:
        for sr_deg, st_mm in NOISE:
            for _ in range(trials):
                x, grippers, exact = scene(rng, setup, poses)
                sr, st = np.radians(sr_deg), st_mm * 1e-3
                robot = [perturb(g, rng, sr, st) for g in grippers]
                seen = [perturb(c, rng, sr, st) for c in exact]
                r = calib.hand_eye_calibration(np.stack(robot), np.stack(seen), setup=setup)
                e = errors(r["x"], x)
                rot["rotcal"].append(e[0])
                trans["rotcal"].append(e[1])
                sigma_rot.append(r["rotation_sigma"])
                sigma_trans.append(r["translation_sigma"])
                for m in ROTCAL_CLOSED:
                    c = calib.hand_eye_calibration(np.stack(robot), np.stack(seen), setup=setup, method=m, refine=False)
                    e = errors(c["x"], x)
                    rot[m].append(e[0])
                    trans[m].append(e[1])
                    if m == "tsai_lenz" and r["rotation_rms"] > c["rotation_rms"]:
                        grew += 1
                for name, method in OPENCV_METHODS.items():
                    e = errors(run_opencv(robot, seen, setup, method), x)
                    rot[name].append(e[0])
                    trans[name].append(e[1])
    return {"rot": rot, "trans": trans, "grew": grew, "sigma_rot": sigma_rot, "sigma_trans": sigma_trans}


def report(setup: str, res: dict[str, object]) -> None:
    rot, trans = res["rot"], res["trans"]
    cases = len(rot["rotcal"])
    med_r = {n: float(np.degrees(np.median(v))) for n, v in rot.items()}
    med_t = {n: float(1e3 * np.median(v)) for n, v in trans.items()}
    best_r = min(OPENCV_METHODS, key=lambda n: med_r[n])
    best_t = min(OPENCV_METHODS, key=lambda n: med_t[n])
    print(f"\n### {setup}: {cases} trials ({len(POSES)} pose counts x {len(NOISE)} noise levels)\n")
    print("| solver | median rotation error (°) | median translation error (mm) |")
    print("|---|---|---|")
    for n in rot:
        print(f"| {n} | {med_r[n]:.4f} | {med_t[n]:.3f} |")
    print(
        f"\nrotcal / OpenCV best: rotation {med_r['rotcal'] / med_r[best_r]:.2f} ({best_r}), "
        f"translation {med_t['rotcal'] / med_t[best_t]:.2f} ({best_t}); "
        f"refined rotation residual above the Tsai-Lenz start's: {res['grew']} of {cases}; "
        f"median reported sigma {np.degrees(np.median(res['sigma_rot'])):.4f}° / "
        f"{1e3 * np.median(res['sigma_trans']):.3f} mm, RMS error "
        f"{np.degrees(np.sqrt(np.mean(np.square(rot['rotcal'])))):.4f}° / "
        f"{1e3 * np.sqrt(np.mean(np.square(trans['rotcal']))):.3f} mm"
    )


def timing(calls: int, repeats: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    x, grippers, exact = scene(rng, "eye_in_hand", 15)
    sr, st = np.radians(0.2), 0.75e-3
    robot = np.stack([perturb(g, rng, sr, st) for g in grippers])
    seen = np.stack([perturb(c, rng, sr, st) for c in exact])
    rl, sl = list(robot), list(seen)
    runs = {
        "rotcal tsai_lenz + refinement": lambda: calib.hand_eye_calibration(robot, seen),
        "rotcal tsai_lenz": lambda: calib.hand_eye_calibration(robot, seen, refine=False),
        "rotcal daniilidis": lambda: calib.hand_eye_calibration(robot, seen, method="daniilidis", refine=False),
    }
    for name, method in OPENCV_METHODS.items():
        runs[f"OpenCV {name}"] = lambda method=method: run_opencv(rl, sl, "eye_in_hand", method)
    times: dict[str, list[float]] = {n: [] for n in runs}
    for rep in range(repeats):
        order = list(runs) if rep % 2 == 0 else list(runs)[::-1]
        for n in order:
            start = time.perf_counter()
            for _ in range(calls):
                runs[n]()
            times[n].append((time.perf_counter() - start) / calls)
    med = {n: statistics.median(v) for n, v in times.items()}
    fastest_cv = min(med[f"OpenCV {n}"] for n in OPENCV_METHODS)
    print(f"\n### time per call, 15 poses, interleaved ({repeats} x {calls} calls, median)\n")
    print("| solver | µs/call | / fastest OpenCV |")
    print("|---|---|---|")
    for n, v in med.items():
        print(f"| {n} | {1e6 * v:.1f} | {v / fastest_cv:.2f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10, help="trials per pose count and noise level")
    parser.add_argument("--calls", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seed", type=int, default=15)
    args = parser.parse_args()
    cv2.setNumThreads(1)
    print(f"OpenCV {cv2.__version__}")
    for k, setup in enumerate(("eye_in_hand", "eye_to_hand")):
        report(setup, sweep(setup, args.trials, args.seed + k))
    timing(args.calls, args.repeats, args.seed)


if __name__ == "__main__":
    main()
