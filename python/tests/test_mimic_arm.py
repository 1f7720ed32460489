"""Planning and simulation of an arm with mimic joints go through the robot's reduced
coordinates: the collision world of the generated palletizer (its parallelogram's mimic joints
move with their leaders) and a computed-torque simulation on it; bad mimic declarations from
Python are errors naming the joints."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import rotcal
from mimic_urdfs import mimic_of_mimic, palletizer
from rotcal.control import ComputedTorque, JointTrajectory, simulate
from rotcal.plan import World

CAPSULE = 0.04


def robot() -> rotcal.Robot:
    return rotcal.Robot.from_urdf_string(palletizer(), tip="tool0")


def ball(centre: np.ndarray, radius: float) -> Any:
    pose = np.eye(4)
    pose[:3, 3] = centre
    return {"shape": "sphere", "radius": radius, "pose": pose}


def test_the_collision_world_certifies_motions_of_the_coupled_chain() -> None:
    arm = robot()
    # The base and the shoulder j2 turn (and j5 = -q2 turns back): samples every 0.5 rad miss a
    # small ball at the TCP halfway, the certified bound does not.
    qa = np.array([-0.6, -0.3, 0.3, 0.4, 0.02])
    qb = qa + np.array([1.2, 0.3, 0.0, 0.0, 0.0])
    mid = 0.5 * (qa + qb)
    obstacles = [ball(arm.fk(mid)[:3, 3], 0.01)]
    sampled = World(arm, obstacles, capsule_radius=CAPSULE, resolution=0.5, motion_check="discrete")
    assert sampled.dof == arm.dof == 5
    assert not sampled.is_valid(mid)
    assert sampled.is_valid(qa) and sampled.is_valid(qb) and sampled.motion_valid(qa, qb)
    certified = World(arm, obstacles, capsule_radius=CAPSULE, resolution=0.5, motion_check="certified")
    assert not certified.motion_valid(qa, qb)
    # Every motion the certified check accepts is free at dense samples (the bound holds with
    # the mimic joints' multipliers).
    rng = np.random.default_rng(5)
    lo, hi = arm.lower_limits, arm.upper_limits
    scene = [ball(np.array([0.9, 0.2, 1.2]), 0.15), ball(np.array([-0.4, 0.8, 0.6]), 0.2)]
    world = World(arm, scene, capsule_radius=CAPSULE, motion_check="certified")
    accepted = 0
    for _ in range(40):
        a = rng.uniform(lo, hi)
        b = np.clip(a + rng.uniform(-0.5, 0.5, arm.dof), lo, hi)
        if world.is_valid(a) and world.is_valid(b) and world.motion_valid(a, b):
            accepted += 1
            dense = a + np.linspace(0.0, 1.0, 400)[:, None] * (b - a)
            assert world.is_valid_batch(dense).all()
    assert accepted >= 10


def test_computed_torque_tracks_on_reduced_coordinates() -> None:
    arm = robot()
    q0 = arm.neutral()
    ref = JointTrajectory([0.0, 0.5, 1.0], [q0, q0 + np.array([0.3, -0.2, 0.25, 0.4, 0.01]), q0])
    run = simulate(arm, ComputedTorque(arm, 400.0, 40.0), ref, step=2e-3, settle_time=0.1)
    assert run.q.shape[1] == 5 and run.joint_names == arm.joint_names
    # An exact model: computed torque tracks to well under a milliradian.
    assert run.summary().max_error.max() < 1e-3
    # The flange stays level along the whole motion.
    for q in run.q[::25]:
        np.testing.assert_allclose(arm.fk(q)[:3, 2], [0.0, 0.0, 1.0], atol=1e-12)


def test_bad_mimic_declarations_are_errors_naming_the_joints() -> None:
    text = mimic_of_mimic(False)
    looped = text.replace('<mimic joint="j2" multiplier="0.5"', '<mimic joint="j4" multiplier="0.5"')
    nan = text.replace('multiplier="0.5"', 'multiplier="nan"')
    missing = text.replace('<mimic joint="j2"', '<mimic joint="nowhere"')
    for bad, words in [(looped, ["loop", "j3", "j4"]), (nan, ["'j3'", "finite"]), (missing, ["'j3'", "'nowhere'"])]:
        assert bad != text
        with pytest.raises(rotcal.RotcalError) as err:
            rotcal.Robot.from_urdf_string(bad)
        assert all(w in str(err.value) for w in words), str(err.value)
