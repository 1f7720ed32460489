"""Nine-point RANSAC: rotcal's ``calib.fit_nine_point(robust="ransac")`` against OpenCV's
``cv2.estimateAffine2D(method=cv2.RANSAC)``, same inputs, same run.

Cases: seeded pixel grids (3 x 3, 5 x 5, 7 x 7) mapped to robot XY in mm by a mirrored affine
map with a slight shear, 0.02 mm noise, and a share of the points moved by 4-12 mm
(outliers). Both get the same threshold (1 mm), the same confidence (99.9 %) and OpenCV its
default 2000-sample cap and 10 Levenberg-Marquardt refinement steps; rotcal refits the
consensus by least squares. Each case checks that the inlier masks are identical, then times
both interleaved (blocks of ``--calls`` calls, alternating which goes first, ``--repeats``
times) and prints the median time per call and the ratio (rotcal / OpenCV, below 1 means
rotcal is faster) together with rotcal's sample count.

    python scripts/compare/nine_point_vs_opencv.py --calls 2000 --repeats 7
"""

from __future__ import annotations

import argparse
import statistics
import time

import cv2
import numpy as np

from rotcal import calib

THRESHOLD = 1.0  # mm
CONFIDENCE = 0.999  # rotcal's RANSAC_CONFIDENCE


def grid_case(side: int, outlier_share: float, seed: int) -> tuple[np.ndarray, np.ndarray, set[int]]:
    """A side x side pixel grid, its affine image in robot XY (mm) with 0.02 mm noise, and
    ``round(outlier_share * side²)`` points moved by 4-12 mm."""
    rng = np.random.default_rng(seed)
    n = side * side
    u, v = np.meshgrid(np.linspace(200.0, 1800.0, side), np.linspace(150.0, 1250.0, side))
    pixels = np.stack([u.ravel(), v.ravel()], axis=1) + rng.uniform(-3.0, 3.0, (n, 2))
    angle = rng.uniform(-np.pi, np.pi)
    scale = rng.uniform(0.08, 0.15)  # mm per pixel
    a = scale * np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    a = a @ np.array([[-1.0, rng.uniform(-0.01, 0.01)], [0.0, 1.0]])
    robot = pixels @ a.T + rng.uniform(-400.0, 400.0, 2) + rng.normal(0.0, 0.02, (n, 2))
    bad = {int(i) for i in rng.choice(n, size=round(outlier_share * n), replace=False)}
    for i in bad:
        direction = rng.normal(size=2)
        robot[i] += rng.uniform(4.0, 12.0) * direction / np.linalg.norm(direction)
    return np.ascontiguousarray(pixels), np.ascontiguousarray(robot), bad


def run_rotcal(pixels: np.ndarray, robot: np.ndarray, seed: int) -> calib.NinePointFit:
    return calib.fit_nine_point(pixels, robot, robust="ransac", threshold=THRESHOLD, seed=seed)


def run_opencv(pixels: np.ndarray, robot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return cv2.estimateAffine2D(
        pixels, robot, method=cv2.RANSAC, ransacReprojThreshold=THRESHOLD, confidence=CONFIDENCE
    )


def per_call(fn, calls: int) -> float:
    start = time.perf_counter()
    for _ in range(calls):
        fn()
    return (time.perf_counter() - start) / calls


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=1000, help="calls per timed block")
    parser.add_argument("--repeats", type=int, default=5, help="interleaved blocks per case")
    parser.add_argument("--seed", type=int, default=15)
    args = parser.parse_args()
    cv2.setNumThreads(1)
    print(f"OpenCV {cv2.__version__}, threshold {THRESHOLD} mm, confidence {CONFIDENCE}")
    print("| points | outliers | same inliers | rotcal samples | rotcal µs/call | OpenCV µs/call | ratio |")
    print("|---|---|---|---|---|---|---|")
    ratios = []
    for side in (3, 5, 7):
        for share in (0.0, 0.1, 0.25, 0.4):
            if side == 3 and share > 0.25:
                continue
            pixels, robot, bad = grid_case(side, share, args.seed + 10 * side + int(100 * share))
            fit = run_rotcal(pixels, robot, args.seed)
            _, mask = run_opencv(pixels, robot)
            same = mask is not None and np.array_equal(fit.inliers, mask.ravel().astype(bool))
            truth = set(np.flatnonzero(~fit.inliers)) == bad
            ours, theirs = [], []
            for rep in range(args.repeats):
                pair = [
                    (ours, lambda: run_rotcal(pixels, robot, args.seed)),
                    (theirs, lambda: run_opencv(pixels, robot)),
                ]
                for sink, fn in pair if rep % 2 == 0 else pair[::-1]:
                    sink.append(per_call(fn, args.calls))
            a, b = statistics.median(ours), statistics.median(theirs)
            ratios.append(a / b)
            flag = "yes" if same else "NO"
            if not truth:
                flag += " (outliers differ from the planted ones)"
            print(
                f"| {side * side} | {len(bad)} | {flag} | {fit.iterations} | {1e6 * a:.1f} | "
                f"{1e6 * b:.1f} | {a / b:.2f} |"
            )
    print(f"median ratio {statistics.median(ratios):.2f}, worst {max(ratios):.2f}")


if __name__ == "__main__":
    main()
