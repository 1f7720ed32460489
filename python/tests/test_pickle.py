"""Pickle round trips of rotcal's classes (for multiprocessing, Ray, Dask), and every class
importable from the module its ``__module__`` names."""

from __future__ import annotations

import importlib
import multiprocessing
import pickle
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import rotcal
import rotcal._rotcal as native
from rotcal import plan
from rotcal.alignment import AlignmentCell
from rotcal.calib import identify
from rotcal.control import ComputedTorque, JointTrajectory, compare_tracking, simulate

ROOT = Path(__file__).resolve().parents[2]
SCENE = ROOT / "data" / "scenes" / "three_workstations.toml"


def test_every_class_is_importable_from_its_module() -> None:
    classes = [c for c in vars(native).values() if isinstance(c, type)]
    assert len(classes) > 20
    for cls in classes:
        module = importlib.import_module(cls.__module__)
        assert getattr(module, cls.__name__, None) is cls, f"{cls.__module__}.{cls.__name__}"


def same(a: Any, b: Any, where: str = "") -> None:
    """Recursive equality of public attribute values; NaN equals NaN."""
    if isinstance(a, (np.ndarray, float)) or isinstance(b, np.ndarray):
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b), err_msg=where)
    elif isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), where
        for k in a:
            same(a[k], b[k], f"{where}[{k!r}]")
    elif isinstance(a, (list, tuple)):
        assert type(a) is type(b) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{where}[{i}]")
    elif type(a).__module__.startswith("rotcal"):
        assert type(a) is type(b), where
        for name in public_values(a):
            same(getattr(a, name), getattr(b, name), f"{where}.{name}")
    else:
        assert a == b, f"{where}: {a!r} != {b!r}"


def public_values(obj: Any) -> list[str]:
    """Names of the properties (not methods) of a rotcal object."""
    return [n for n in dir(type(obj)) if not n.startswith("_") and isinstance(getattr(type(obj), n), property) or (
        not n.startswith("_") and type(getattr(type(obj), n)).__name__ == "getset_descriptor")]


def round_trip(obj: Any) -> Any:
    copy = pickle.loads(pickle.dumps(obj))
    assert type(copy) is type(obj)
    assert public_values(obj), type(obj)
    same(obj, copy, type(obj).__name__)
    return copy


def test_results_round_trip(robot: rotcal.Robot) -> None:
    rng = np.random.default_rng(0)
    q = rng.uniform(0.5 * robot.lower_limits, 0.5 * robot.upper_limits)
    round_trip(robot.ik_numeric(robot.fk(q), seed=0))

    ref = JointTrajectory([0.0, 0.3, 0.6], [np.zeros(6), np.full(6, 0.2), np.zeros(6)])
    round_trip(ref)
    run = simulate(robot, ComputedTorque(robot, 400.0, 40.0), ref, step=2e-3, settle_time=0.05)
    round_trip(run)
    other = simulate(robot, ComputedTorque(robot, 100.0, 20.0), ref, step=2e-3, settle_time=0.05)
    cmp = round_trip(compare_tracking(run, other))
    round_trip(cmp.candidate)

    waypoints = np.array([np.zeros(6), np.full(6, 0.3), np.full(6, -0.2)])
    traj = round_trip(plan.time_optimal_kinematic(waypoints, 1.0, 2.0, samples=40))
    copy = pickle.loads(pickle.dumps(traj))
    for t in np.linspace(0.0, traj.duration, 7):
        same(traj.sample(t), copy.sample(t))

    sc = plan.Scenario.from_file(ROOT / "data" / "scenarios" / "paper_2d.toml")
    round_trip(sc)
    planner = round_trip(plan.Planner("improved_rrt", sc.settings["step"], smoothing=False))
    result = round_trip(planner.solve(sc.map(), sc.start, sc.goal, seed=1))
    again = pickle.loads(pickle.dumps(planner)).solve(sc.map(), sc.start, sc.goal, seed=1)
    np.testing.assert_array_equal(result.path, again.path)
    round_trip(plan.run_benchmark(sc, trials=1, ablations=False, max_time=5.0))

    robot_xy = np.array([[x, y] for x in (0.40, 0.45, 0.50) for y in (-0.05, 0.0, 0.05)])
    pixels = robot_xy @ [[30.0, -4000.0], [4000.0, 30.0]] + [640.0, 2200.0]
    fit = round_trip(rotcal.calib.fit_nine_point(pixels, robot_xy, robust="ransac"))
    np.testing.assert_array_equal(fit.matrix, pickle.loads(pickle.dumps(fit)).matrix)

    # A PID keeps its integrator state: the copy's next torque is the original's.
    pid = rotcal.control.Pid(100.0, 50.0, 5.0, dof=6)
    q0 = np.zeros(6)
    pid.torque(q0, q0, np.full(6, 0.1), dt=0.01)
    copy = pickle.loads(pickle.dumps(pid))
    np.testing.assert_array_equal(copy.torque(q0, q0, np.full(6, 0.1), dt=0.01), pid.torque(q0, q0, np.full(6, 0.1), dt=0.01))

    cell = AlignmentCell.paper(seed=0)
    round_trip(cell.align(0, seed=1))
    round_trip(cell.repeat(0, runs=2, seed=1))


def test_pose_estimation_results_and_meshes_round_trip() -> None:
    from rotcal.pointcloud import Template, TriangleMesh, estimate_pose, render_depth_scene, resting_pose, tilted_camera_pose

    camera = rotcal.calib.Camera(500.0, 500.0, 127.5, 99.5, 256, 200)
    part = round_trip(TriangleMesh.box_with_bore([0.08, 0.06, 0.03], (0.018, 0.01), 0.01, 0.02))
    template = Template(part, camera, distance=0.5, tilt=np.radians(35))
    cam_pose = tilted_camera_pose(0.5, np.radians(35))
    world_part = resting_pose(part, np.eye(3), 0.01, -0.005)
    points, _ = render_depth_scene(camera, cam_pose, [(part, world_part)], table=(0.5, 0.5), depth_noise=2e-4, seed=2)
    round_trip(estimate_pose(points, template, seed=1))


def test_identification_result_keeps_its_robot(robot: rotcal.Robot) -> None:
    rng = np.random.default_rng(5)
    tool = np.eye(4)
    tool[2, 3] = 0.1
    nominal = robot.with_tool(tool)
    rows = nominal.dh_parameters
    truth = rotcal.Robot.from_mdh(rows + rng.uniform(-5e-4, 5e-4, size=rows.shape), tool=tool)
    qs = rng.uniform(0.8 * robot.lower_limits, 0.8 * robot.upper_limits, size=(40, 6))
    res = identify(nominal, qs, truth.fk_batch(qs)[:, :3, 3])
    copy = round_trip(res)
    # The identified robot keeps its D-H table: it can be identified again.
    again = identify(copy.robot, qs, truth.fk_batch(qs)[:, :3, 3])
    assert again.rms_after < 1e-9


def test_robot_keeps_its_dh_table(robot: rotcal.Robot) -> None:
    copy = round_trip(robot)
    np.testing.assert_array_equal(copy.dh_parameters, robot.dh_parameters)


def test_world_round_trips_with_its_options(robot: rotcal.Robot) -> None:
    world = plan.World(robot, SCENE, capsule_radius=0.06, padding=0.01, self_collision=True, resolution=0.01)
    copy = pickle.loads(pickle.dumps(world))
    assert (copy.dof, len(copy), copy.body_count, copy.self_pair_count, copy.resolution) == (
        world.dof, len(world), world.body_count, world.self_pair_count, world.resolution)
    same(world.obstacles, copy.obstacles)
    qs = np.random.default_rng(1).uniform(robot.lower_limits, robot.upper_limits, size=(200, 6))
    np.testing.assert_array_equal(world.is_valid_batch(qs), copy.is_valid_batch(qs))
    assert [world.distance(q) for q in qs[:20]] == [copy.distance(q) for q in qs[:20]]


def test_a_corrupt_pickle_state_is_a_clear_error() -> None:
    with pytest.raises(rotcal.RotcalError, match="unknown rotcal class"):
        native._unpickle("Nope", {})
    with pytest.raises(rotcal.RotcalError, match="unpickling SimulationResult"):
        native._unpickle("SimulationResult", {"controller": 3})


def tip_positions(args: tuple[rotcal.Robot, np.ndarray]) -> np.ndarray:
    robot, qs = args
    return robot.fk_batch(qs)[:, :3, 3]


def test_multiprocessing_over_a_pickled_robot(robot: rotcal.Robot) -> None:
    qs = np.random.default_rng(2).uniform(robot.lower_limits, robot.upper_limits, size=(40, 6))
    chunks = [(robot, c) for c in np.array_split(qs, 4)]
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        parts = pool.map(tip_positions, chunks)
    np.testing.assert_array_equal(np.concatenate(parts), robot.fk_batch(qs)[:, :3, 3])
