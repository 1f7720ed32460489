"""Nine-point RANSAC against OpenCV's ``estimateAffine2D`` (RANSAC): the same inliers on
seeded outlier cases with the same threshold, an adaptive sample count far below the cap on
clean data, and a default threshold that does not depend on the robot's length unit.
"""

from __future__ import annotations

import numpy as np
import pytest

from rotcal import calib

cv2 = pytest.importorskip("cv2")


def grid_case(seed: int, outliers: int) -> tuple[np.ndarray, np.ndarray, set[int]]:
    """A 5 x 5 pixel grid, its affine image in robot XY (mm) with 0.02 mm noise, and
    ``outliers`` points moved by 4-12 mm."""
    rng = np.random.default_rng(seed)
    u, v = np.meshgrid(np.linspace(200.0, 1800.0, 5), np.linspace(150.0, 1250.0, 5))
    pixels = np.stack([u.ravel(), v.ravel()], axis=1) + rng.uniform(-3.0, 3.0, (25, 2))
    angle = rng.uniform(-np.pi, np.pi)
    scale = rng.uniform(0.08, 0.15)  # mm per pixel
    a = scale * np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    a = a @ np.array([[-1.0, rng.uniform(-0.01, 0.01)], [0.0, 1.0]])  # mirrored, slight shear
    robot = pixels @ a.T + rng.uniform(-400.0, 400.0, 2) + rng.normal(0.0, 0.02, (25, 2))
    bad = set(int(i) for i in rng.choice(25, size=outliers, replace=False))
    for i in bad:
        direction = rng.normal(size=2)
        robot[i] += rng.uniform(4.0, 12.0) * direction / np.linalg.norm(direction)
    return pixels, robot, bad


@pytest.mark.parametrize("seed", range(6))
def test_ransac_keeps_the_same_inliers_as_opencv(seed: int) -> None:
    pixels, robot, bad = grid_case(seed, outliers=2 + seed % 4)
    threshold = 1.0  # mm
    _, mask = cv2.estimateAffine2D(
        pixels, robot, method=cv2.RANSAC, ransacReprojThreshold=threshold, maxIters=2000, confidence=0.999
    )
    fit = calib.fit_nine_point(pixels, robot, robust="ransac", threshold=threshold, seed=seed)
    assert mask is not None
    np.testing.assert_array_equal(fit.inliers, mask.ravel().astype(bool))
    assert set(np.flatnonzero(~fit.inliers)) == bad
    assert fit.iterations < 100
    # Same map as OpenCV's on the inliers, to the noise level.
    affine, _ = cv2.estimateAffine2D(pixels[fit.inliers], robot[fit.inliers], method=cv2.LMEDS)
    ours = fit.apply(pixels)
    theirs = pixels @ affine[:, :2].T + affine[:, 2]
    assert np.max(np.linalg.norm(ours - theirs, axis=1)) < 0.05


def test_ransac_stops_after_a_few_samples_on_clean_data() -> None:
    pixels, robot, _ = grid_case(10, outliers=0)
    fit = calib.fit_nine_point(pixels, robot, robust="ransac")
    assert fit.inliers.all()
    assert fit.iterations <= 3


def test_default_threshold_is_independent_of_the_length_unit() -> None:
    pixels, robot_mm, bad = grid_case(11, outliers=3)
    in_mm = calib.fit_nine_point(pixels, robot_mm, robust="ransac")
    in_m = calib.fit_nine_point(pixels, robot_mm / 1000.0, robust="ransac")
    np.testing.assert_array_equal(in_mm.inliers, in_m.inliers)
    assert set(np.flatnonzero(~in_mm.inliers)) == bad
    np.testing.assert_allclose(in_mm.apply(pixels), 1000.0 * in_m.apply(pixels), atol=1e-6)
