"""Link poses and Jacobians of real URDFs through the Python API against values from
Pinocchio (``../shared/robots/reference/*.json``); skipped when ``../shared`` is absent."""

from __future__ import annotations

import json

import numpy as np
import pytest
from reference_math import SHARED_ROBOTS

import rotcal

URDFS = {
    "kr16_2": "kuka_kr16_support/urdf/kr16_2.urdf",
    "ur5": "example-robot-data/robots/ur_description/urdf/ur5_robot.urdf",
    "panda": "example-robot-data/robots/panda_description/urdf/panda.urdf",
}


def load(name: str) -> tuple[rotcal.Robot, dict]:
    if not (SHARED_ROBOTS / "reference").is_dir():
        pytest.skip(f"{SHARED_ROBOTS} is absent (reference data lives beside the repository)")
    reference = json.loads((SHARED_ROBOTS / "reference" / f"{name}.json").read_text())
    robot = rotcal.Robot.from_urdf(
        SHARED_ROBOTS / URDFS[name],
        package_dirs=[SHARED_ROBOTS, SHARED_ROBOTS / "example-robot-data" / "robots"],
        skip_missing_meshes=True,
        tip=reference["jacobian_frame"],
        # The reference values are Pinocchio's default model: mimic joints independent.
        mimic=False,
    )
    return robot, reference


@pytest.mark.parametrize("name", sorted(URDFS))
def test_matches_pinocchio(name: str) -> None:
    robot, reference = load(name)
    names = reference["joint_names"]
    assert sorted(robot.joint_names) == sorted(names)
    order = [names.index(n) for n in robot.joint_names]  # reference index of each robot joint
    samples = reference["samples"]
    assert len(samples) > 0
    for sample in samples:
        q = np.asarray(sample["q"])[order]
        poses = robot.link_poses(q)
        for link, expected in sample["link_poses"].items():
            np.testing.assert_allclose(poses[link], np.reshape(expected, (4, 4)), atol=1e-9, err_msg=f"{name} {link}")
        jac = np.asarray(sample["jacobian"])[:, order]
        np.testing.assert_allclose(robot.jacobian(q), jac, atol=1e-9, err_msg=f"{name} Jacobian")
        tip = reference["jacobian_frame"]
        np.testing.assert_allclose(robot.fk(q), np.reshape(sample["link_poses"][tip], (4, 4)), atol=1e-9)
    qs = np.asarray([s["q"] for s in samples])[:, order]
    np.testing.assert_allclose(robot.fk_batch(qs), np.stack([robot.fk(q) for q in qs]), rtol=0, atol=1e-14)
