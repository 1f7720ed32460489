"""rotcal.plan: point maps and planners on the shipped scenarios, the benchmark runner, the arm
collision world with pose-to-pose planning, and time-optimal time parameterization.

Expected values come from independent geometry (numpy point-in-obstacle tests, distances to
the capsule chain), analytic solutions (bang-bang times) or dynamics re-checked with
rotcal.dynamics.rnea, never from the bindings' own output."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import rotcal
from rotcal import RotcalError
from rotcal.plan import Planner, PointMap, Scenario, World, run_benchmark, time_optimal, time_optimal_kinematic

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "data" / "scenarios"
SCENE = ROOT / "data" / "scenes" / "three_workstations.toml"
PLANNERS = ["rrt", "rrt_star", "rrt_connect", "improved_rrt"]


# --- independent geometry of the scenario obstacles ------------------------------------------


def _rotate(xy: np.ndarray, center: np.ndarray, angle_deg: float) -> np.ndarray:
    """Points (M, 2) in an obstacle frame centred on ``center`` and rotated by ``angle_deg``."""
    a = math.radians(angle_deg)
    c, s = math.cos(a), math.sin(a)
    d = xy - center
    return np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1)


def _inside_hexagon(local: np.ndarray, circumradius: float) -> np.ndarray:
    """Strictly inside a regular hexagon with a vertex on the local +x axis."""
    apothem = circumradius * math.cos(math.pi / 6)
    normals = np.array([[math.cos(t), math.sin(t)] for t in (np.pi / 6 + np.pi / 3 * np.arange(6))])
    return np.all(local @ normals.T < apothem, axis=1)


def inside(points: np.ndarray, obstacle: dict) -> np.ndarray:
    """Whether each point (M, d) lies strictly inside a scenario-file obstacle."""
    kind = obstacle["kind"]
    if kind in ("circle", "sphere"):
        return np.linalg.norm(points - np.asarray(obstacle["center"]), axis=1) < obstacle["radius"]
    if kind == "rectangle":
        local = _rotate(points, np.asarray(obstacle["center"]), obstacle.get("angle_deg", 0.0))
        return np.all(np.abs(local) < np.asarray(obstacle["size"]) / 2, axis=1)
    if kind == "hexagonal_prism":
        local = _rotate(points[:, :2], np.asarray(obstacle["center"]), obstacle.get("yaw_deg", 0.0))
        z0, z1 = obstacle["z"]
        return _inside_hexagon(local, obstacle["circumradius"]) & (points[:, 2] > z0) & (points[:, 2] < z1)
    if kind == "box":
        center = np.asarray(obstacle["center"])
        local = _rotate(points[:, :2], center[:2], obstacle.get("yaw_deg", 0.0))
        size = np.asarray(obstacle["size"])
        return np.all(np.abs(local) < size[:2] / 2, axis=1) & (np.abs(points[:, 2] - center[2]) < size[2] / 2)
    raise AssertionError(f"no reference geometry for {kind}")


def dense(path: np.ndarray, spacing: float) -> np.ndarray:
    """Points along every segment of a polyline, at most ``spacing`` apart."""
    out = [path[:1]]
    for a, b in zip(path[:-1], path[1:]):
        k = max(2, int(math.ceil(np.linalg.norm(b - a) / spacing)) + 1)
        out.append(a + np.linspace(0.0, 1.0, k)[1:, None] * (b - a))
    return np.concatenate(out)


def read_toml(path: Path) -> dict[str, Any]:
    """A TOML file read by the standard library (Python >= 3.11), independently of rotcal."""
    tomllib = pytest.importorskip("tomllib")
    return tomllib.loads(path.read_text())


def scenario(name: str) -> Scenario:
    return Scenario.from_file(SCENARIOS / name)


# --- scenarios, maps, planners ---------------------------------------------------------------


def test_scenario_files_load() -> None:
    sc2, sc3 = scenario("paper_2d.toml"), scenario("paper_3d.toml")
    assert (sc2.dimension, sc3.dimension) == (2, 3)
    text = read_toml(SCENARIOS / "paper_2d.toml")
    np.testing.assert_array_equal(sc2.start, text["start"])
    np.testing.assert_array_equal(sc2.goal, text["goal"])
    assert sc2.settings["step"] == text["settings"]["step"]
    assert len(sc2.obstacles) == len(text["obstacles"])
    for ours, theirs in zip(sc2.obstacles, text["obstacles"]):
        # Omitted rotations default to zero.
        assert ours == {**{k: 0.0 for k in ours if k.endswith("_deg")}, **theirs}
    assert len(sc2.map()) == len(text["obstacles"])
    text3 = read_toml(SCENARIOS / "paper_3d.toml")
    m3 = sc3.map()
    np.testing.assert_array_equal(m3.lower, text3["lower"])
    np.testing.assert_array_equal(m3.upper, text3["upper"])
    assert m3.dimension == 3 and len(m3) == len(text3["obstacles"])


@pytest.mark.parametrize("file", ["paper_2d.toml", "paper_3d.toml"])
def test_reference_geometry_sees_the_blocked_straight_line(file: str) -> None:
    # Both shipped maps block the straight start-goal segment; the map and the independent
    # geometry used below must both say so (otherwise the path checks could not fail).
    sc = scenario(file)
    segment = np.array([sc.start, sc.goal])
    assert not sc.map().motion_valid(sc.start, sc.goal)
    points = dense(segment, spacing=0.5)
    assert any(inside(points, o).any() for o in sc.obstacles)
    assert not sc.map().is_valid_batch(points).all()


@pytest.mark.parametrize("file", ["paper_2d.toml", "paper_3d.toml"])
@pytest.mark.parametrize("name", PLANNERS)
def test_planners_solve_the_shipped_scenarios(file: str, name: str) -> None:
    sc = scenario(file)
    m = sc.map()
    planner = Planner(name, sc.settings["step"])
    r = planner.solve(m, sc.start, sc.goal, seed=1, max_iterations=20000)
    assert r.solved, (file, name)
    path = r.path
    assert path.shape[1] == sc.dimension and len(path) >= 2
    np.testing.assert_allclose(path[0], sc.start, atol=1e-9)
    np.testing.assert_allclose(path[-1], sc.goal, atol=1e-9)
    assert np.all(path >= sc.lower) and np.all(path <= sc.upper)
    # Every segment is free: by the map's exact test and by independent dense sampling.
    assert m.segments_valid(path).all()
    points = dense(path, spacing=0.5)
    for obstacle in sc.obstacles:
        assert not inside(points, obstacle).any(), (name, obstacle)
    # The cost is the polyline length, at least the straight line.
    length = np.linalg.norm(np.diff(path, axis=0), axis=1).sum()
    assert r.cost == pytest.approx(length, rel=1e-9)
    assert r.cost >= np.linalg.norm(sc.goal - sc.start) - 1e-9
    assert r.tree_nodes >= 2 and r.iterations >= 1 and r.collision_checks > 0 and r.time > 0


@pytest.mark.parametrize("name", PLANNERS)
def test_same_seed_same_path(name: str) -> None:
    sc = scenario("paper_2d.toml")
    m = sc.map()
    planner = Planner(name, sc.settings["step"])
    a = planner.solve(m, sc.start, sc.goal, seed=7, max_iterations=20000)
    b = planner.solve(m, sc.start, sc.goal, seed=7, max_iterations=20000)
    c = planner.solve(m, sc.start, sc.goal, seed=8, max_iterations=20000)
    np.testing.assert_array_equal(a.path, b.path)
    assert (a.tree_nodes, a.iterations, a.collision_checks) == (b.tree_nodes, b.iterations, b.collision_checks)
    assert a.path.shape != c.path.shape or not np.array_equal(a.path, c.path)


def test_improved_rrt_switches_change_the_result() -> None:
    sc = scenario("paper_2d.toml")
    m = sc.map()
    step = sc.settings["step"]
    full = Planner("improved_rrt", step).solve(m, sc.start, sc.goal, seed=2)
    raw = Planner("improved_rrt", step, pruning="none", smoothing=False).solve(m, sc.start, sc.goal, seed=2)
    # Without post-processing the path is the raw tree path.
    assert raw.cost == pytest.approx(raw.raw_cost, rel=1e-12)
    assert len(raw.path) == raw.raw_path_states
    # Pruning and smoothing only shorten the same raw path.
    assert full.raw_cost == pytest.approx(raw.raw_cost, rel=1e-12)
    assert full.cost < raw.cost
    ablated = Planner("improved_rrt", step, virtual_goal=False, adaptive_step=False, near_selection=False)
    r = ablated.solve(m, sc.start, sc.goal, seed=2, max_iterations=20000)
    assert r.solved and m.segments_valid(r.path).all()
    assert Planner("rrt_star", step).name != Planner("rrt", step).name


def test_point_map_from_obstacle_lists() -> None:
    m = PointMap([0, 0], [10, 10], [{"kind": "circle", "center": np.array([5.0, 5.0]), "radius": 1.0}])
    assert m.dimension == 2 and len(m) == 1
    assert not m.is_valid([5.0, 5.2]) and m.is_valid([0.5, 0.5])
    assert m.clearance([5.0, 5.0]) == pytest.approx(-1.0)
    assert m.clearance([8.0, 9.0]) == pytest.approx(5.0 - 1.0)
    assert not m.motion_valid([0.0, 5.0], [10.0, 5.0])
    assert m.motion_valid([0.0, 3.9], [10.0, 3.9])
    pts = np.random.default_rng(0).uniform(0, 10, size=(200, 2))
    batch = m.is_valid_batch(pts)
    np.testing.assert_array_equal(batch, [m.is_valid(p) for p in pts])
    np.testing.assert_array_equal(batch, np.linalg.norm(pts - 5.0, axis=1) > 1.0)
    r = Planner("rrt_connect", 0.5).solve(m, [1.0, 5.0], [9.0, 5.0], seed=0)
    assert r.solved and m.segments_valid(r.path).all()
    assert not inside(dense(r.path, 0.01), {"kind": "circle", "center": [5, 5], "radius": 1.0}).any()

    m3 = PointMap([0, 0, 0], [4, 4, 4], [
        {"kind": "sphere", "center": [2, 2, 2], "radius": 1},
        {"kind": "box", "center": [1, 3, 1], "size": [0.5, 0.5, 0.5], "yaw_deg": 45},
    ])
    assert m3.dimension == 3 and len(m3) == 2
    assert not m3.is_valid([2, 2, 2.9]) and m3.is_valid([2, 2, 3.1])
    assert not m3.is_valid([1.0, 3.0, 1.0])
    assert m3.clearance([2, 2, 3.5]) == pytest.approx(0.5)
    r3 = Planner("improved_rrt", 0.3).solve(m3, [0.2, 0.2, 0.2], [3.8, 3.8, 3.8], seed=0)
    assert r3.solved and m3.segments_valid(r3.path).all()


def test_benchmark_report() -> None:
    sc = scenario("paper_2d.toml")
    report = run_benchmark(sc, trials=2, ablations=False, max_time=5.0)
    assert report.scenario == sc.name and report.dimension == 2
    assert report.straight_line == pytest.approx(np.linalg.norm(sc.goal - sc.start))
    rows = report.rows
    assert [r["planner"] for r in rows][:3] == ["RRT", "RRT*", "RRT-Connect"] and len(rows) == 4
    for r in rows:
        assert r["trials"] == 2 and 0 <= r["solved"] <= 2
        if r["solved"]:
            assert r["mean_cost"] >= report.straight_line - 1e-9
        assert r["paper"] is not None and r["paper"]["cost"] > 0
    assert report.to_dict()["rows"] == rows
    csv = report.to_csv().strip().splitlines()
    assert len(csv) == 1 + len(rows) and csv[0].startswith("scenario,planner")
    assert "| RRT-Connect |" in report.to_markdown()
    with_ablations = run_benchmark(SCENARIOS / "paper_2d.toml", trials=1)
    assert len(with_ablations.rows) > 4


# --- arm collision world ---------------------------------------------------------------------

CAPSULE = 0.06


def chain_points(robot: rotcal.Robot, q: np.ndarray) -> np.ndarray:
    """Joint origins of the chain and the TCP: the axes of the capsule model."""
    poses = robot.link_poses(q)
    origins = [poses[f"link_{j}"][:3, 3] for j in range(1, robot.dof + 1)]
    return np.array(origins + [robot.fk(q)[:3, 3]])


def segment_distance(p: np.ndarray, pts: np.ndarray) -> float:
    best = math.inf
    for a, b in zip(pts[:-1], pts[1:]):
        d = b - a
        t = 0.0 if d @ d == 0 else float(np.clip((p - a) @ d / (d @ d), 0.0, 1.0))
        best = min(best, float(np.linalg.norm(p - (a + t * d))))
    return best


def sphere(center: np.ndarray, radius: float) -> dict:
    pose = np.eye(4)
    pose[:3, 3] = center
    return {"shape": "sphere", "radius": radius, "pose": pose}


def test_configuration_inside_an_obstacle_is_invalid(robot: rotcal.Robot) -> None:
    q = np.array([0.3, -0.4, 0.5, 0.2, 0.7, -0.3])
    pts = chain_points(robot, q)
    mid = 0.5 * (pts[1] + pts[2])
    blocked = World(robot, [sphere(mid, 0.02)], capsule_radius=CAPSULE)
    assert not blocked.is_valid(q)
    assert blocked.distance(q) == 0.0
    free = World(robot, capsule_radius=CAPSULE)
    assert free.is_valid(q) and free.distance(q) == math.inf and len(free) == 0
    # Distance to a ball off the arm, from the segment chain directly.
    p = mid + np.array([0.0, 0.0, 0.5])
    world = World(robot, [sphere(p, 0.05)], capsule_radius=CAPSULE)
    expected = segment_distance(p, pts) - CAPSULE - 0.05
    assert expected > 0.1
    assert world.distance(q) == pytest.approx(expected, abs=1e-6)
    assert world.is_valid(q)
    # Padding beyond the clearance makes the same configuration invalid.
    assert not World(robot, [sphere(p, 0.05)], capsule_radius=CAPSULE, padding=expected + 0.01).is_valid(q)
    # The links' own collision geometry also sees a box around the TCP.
    box = np.eye(4)
    box[:3, 3] = robot.fk(q)[:3, 3]
    assert not World(robot, [{"shape": "box", "size": [0.2, 0.2, 0.2], "pose": box}]).is_valid(q)


def test_motion_between_coarse_samples_is_certified(robot: rotcal.Robot) -> None:
    # Joint 1 from -0.6 to 0.6 rad, sampled every 0.5 rad: states at -0.6, -0.2, 0.2 and 0.6.
    # A small ball where the flange passes at 0 rad is missed by the samples.
    qa, qb = np.array([-0.6, -0.4, 0.5, 0.2, 0.7, -0.3]), np.array([0.6, -0.4, 0.5, 0.2, 0.7, -0.3])
    mid = 0.5 * (qa + qb)
    ball = [sphere(robot.fk(mid)[:3, 3], 0.01)]
    sampled = World(robot, ball, capsule_radius=CAPSULE, resolution=0.5, motion_check="discrete")
    assert not sampled.is_valid(mid)
    assert all(sampled.is_valid(q) for q in (qa, qb, qa + (qb - qa) / 3, qa + 2 * (qb - qa) / 3))
    assert sampled.motion_valid(qa, qb)
    for check in ("certified_path", "certified"):
        world = World(robot, ball, capsule_radius=CAPSULE, resolution=0.5, motion_check=check)
        assert world.motion_check == check
        assert not world.motion_valid(qa, qb)
    default = World(robot, ball, capsule_radius=CAPSULE)
    assert default.motion_check == "certified_path"
    # Far from the ball, the same motion is proven free.
    assert default.motion_valid(qa, qa + np.array([0.3, 0, 0, 0, 0, 0]))
    with pytest.raises(rotcal.RotcalError, match="motion_check"):
        World(robot, ball, motion_check="sometimes")  # type: ignore[arg-type]


def test_batch_equals_looped(robot: rotcal.Robot) -> None:
    world = World(robot, SCENE, capsule_radius=CAPSULE)
    assert len(world) > 0 and world.dof == 6
    qs = np.random.default_rng(3).uniform(robot.lower_limits, robot.upper_limits, size=(300, 6))
    batch = world.is_valid_batch(qs)
    assert batch.dtype == np.bool_ and batch.shape == (300,)
    np.testing.assert_array_equal(batch, [world.is_valid(q) for q in qs])
    assert batch.any() and not batch.all()
    np.testing.assert_array_equal(world.is_valid_batch(np.asfortranarray(qs)), batch)
    assert world.is_valid_batch(np.zeros((0, 6))).shape == (0,)


def down_pose(azimuth_deg: float, radius: float, z: float) -> np.ndarray:
    a = math.radians(azimuth_deg)
    rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    ry = np.diag([-1.0, 1.0, -1.0])
    pose = np.eye(4)
    pose[:3, :3] = rz @ ry
    pose[:3, 3] = [radius * math.cos(a), radius * math.sin(a), z]
    return pose


def test_plan_between_poses(robot: rotcal.Robot) -> None:
    world = World(robot, SCENE, capsule_radius=CAPSULE)
    start, goal = down_pose(-75.0, 0.7, 0.45), down_pose(75.0, 0.7, 0.45)
    plan = world.plan_between_poses(start, goal, seed=1, max_time=10.0)
    assert plan.solved and plan.pairs_tried >= 1
    path = plan.path
    assert path.shape[1] == 6
    np.testing.assert_allclose(path[0], plan.start_q, atol=1e-9)
    np.testing.assert_allclose(path[-1], plan.goal_q, atol=1e-9)
    np.testing.assert_allclose(robot.fk(path[0]), start, atol=1e-6)
    np.testing.assert_allclose(robot.fk(path[-1]), goal, atol=1e-6)
    assert all(world.motion_valid(a, b) for a, b in zip(path[:-1], path[1:]))
    assert world.is_valid_batch(dense(path, 0.005)).all()
    again = world.plan_between_poses(start, goal, seed=1, max_time=10.0)
    np.testing.assert_array_equal(again.path, path)
    # Joint-space planning in the same world through Planner.solve.
    r = Planner("rrt_connect", 0.2, pruning="two_way").solve(world, plan.start_q, plan.goal_q, seed=0, max_iterations=20000)
    assert r.solved and world.is_valid_batch(dense(r.path, 0.005)).all()
    with pytest.raises(RotcalError, match="no collision-free IK solution for the goal pose"):
        far = np.eye(4)
        far[:3, 3] = [5.0, 0.0, 0.5]
        world.plan_between_poses(start, far)


# --- time parameterization -------------------------------------------------------------------


def robot_limits() -> tuple[np.ndarray, np.ndarray]:
    joints = read_toml(ROOT / "data" / "rotcal6.toml")["joints"]
    return np.array([j["velocity"] for j in joints]), np.array([j["effort"] for j in joints])


WAYPOINTS = np.array([
    [0.0, -0.3, 0.4, 0.0, 0.5, 0.0],
    [0.5, -0.1, 0.2, 0.4, 0.3, -0.5],
    [1.0, 0.2, 0.1, 0.8, 0.6, -1.0],
    [1.2, 0.4, -0.2, 0.5, 0.9, -0.4],
])


def test_time_optimal_refuses_an_unknown_method(robot: rotcal.Robot) -> None:
    velocity, _ = robot_limits()
    for call in (
        lambda: time_optimal(robot, WAYPOINTS, acceleration=8.0, method="toppra"),  # type: ignore[arg-type]
        lambda: time_optimal_kinematic(WAYPOINTS, velocity, 8.0, method=""),  # type: ignore[arg-type]
    ):
        with pytest.raises(RotcalError, match="method must be 'reachability' or 'socp', got"):
            call()


def test_time_optimal_respects_velocity_acceleration_and_torque(robot: rotcal.Robot) -> None:
    velocity, effort = robot_limits()
    acc = 8.0
    traj = time_optimal(robot, WAYPOINTS, acceleration=acc, samples=80)
    np.testing.assert_array_equal(traj.velocity_limits, velocity)
    np.testing.assert_array_equal(traj.torque_limits, effort)
    K = len(traj.times)
    assert K == 80 and traj.positions.shape == (K, 6) and traj.duration == pytest.approx(traj.times[-1])
    assert np.all(np.diff(traj.times) > 0)
    np.testing.assert_allclose(traj.positions[[0, -1]], WAYPOINTS[[0, -1]], atol=1e-9)
    np.testing.assert_allclose(traj.velocities[[0, -1]], 0.0, atol=1e-9)
    tol = 1 + 1e-5
    assert np.all(np.abs(traj.velocities) <= velocity * tol)
    assert np.all(np.abs(traj.accelerations) <= acc * tol)

    # Tight torque limits from the path's own gravity load: re-check every sample with RNEA.
    g = np.array([rotcal.dynamics.gravity_torque(robot, q) for q in traj.positions])
    torque = np.maximum(1.3 * np.abs(g).max(axis=0), 5.0)
    tight = time_optimal(robot, WAYPOINTS, velocity, acceleration=acc, torque=torque, samples=80)
    tau = np.array([
        rotcal.dynamics.rnea(robot, q, v, a)
        for q, v, a in zip(tight.positions, tight.velocities, tight.accelerations)
    ])
    assert np.all(np.abs(tau) <= torque * tol + 1e-6)
    assert np.abs(tau / torque).max() > 0.9  # the torque limit is active somewhere
    assert tight.duration > traj.duration
    assert np.all(np.abs(tight.velocities) <= velocity * tol)
    assert np.all(np.abs(tight.accelerations) <= acc * tol)

    # Infinite torque limits are the kinematic problem.
    kin = time_optimal_kinematic(WAYPOINTS, velocity, acc, samples=80)
    free = time_optimal(robot, WAYPOINTS, acceleration=acc, torque=np.inf, samples=80)
    assert kin.torque_limits is None
    assert free.duration == pytest.approx(kin.duration, rel=1e-4)
    assert traj.duration >= kin.duration * (1 - 1e-6)


def test_kinematic_bang_bang_and_resample() -> None:
    # Rest to rest over 1 rad at 1 rad/s^2 without a velocity limit: 2 s.
    traj = time_optimal_kinematic([[0.0], [1.0]], np.inf, 1.0, samples=200)
    assert traj.duration == pytest.approx(2.0, rel=1e-3)
    # With a 0.5 rad/s cap: trapezoid, 1 / 0.5 + 0.5 / 1 = 2.5 s.
    capped = time_optimal_kinematic([[0.0], [1.0]], 0.5, 1.0, samples=200)
    assert capped.duration == pytest.approx(2.5, rel=1e-3)
    times, positions = capped.resample(100.0)
    assert times[0] == 0.0 and times[-1] == pytest.approx(capped.duration)
    np.testing.assert_allclose(np.diff(times)[:-1], 0.01, atol=1e-12)
    assert positions.shape == (len(times), 1)
    assert positions[0, 0] == pytest.approx(0.0) and positions[-1, 0] == pytest.approx(1.0)
    q, v, a = capped.sample(capped.duration / 2)
    assert q[0] == pytest.approx(0.5, abs=1e-3) and v[0] == pytest.approx(0.5, rel=1e-3)


# --- bad input -------------------------------------------------------------------------------


def test_planner_errors() -> None:
    sc = scenario("paper_2d.toml")
    m = sc.map()
    with pytest.raises(RotcalError, match="unknown planner 'astar'"):
        Planner("astar", 1.0)
    with pytest.raises(RotcalError, match="'virtual_goal' is not a setting of the rrt planner"):
        Planner("rrt", 1.0, virtual_goal=False)
    with pytest.raises(RotcalError, match="'goal_bias' is not a setting of the rrt_connect"):
        Planner("rrt_connect", 1.0, goal_bias=0.1)
    with pytest.raises(RotcalError, match="pruning must be"):
        Planner("rrt", 1.0, pruning="both")
    p = Planner("rrt", 50.0)
    with pytest.raises(RotcalError, match="start: expected 2 values, got 3"):
        p.solve(m, [1.0, 2.0, 3.0], sc.goal)
    with pytest.raises(RotcalError, match=r"goal: expected a 1-D array, got shape \(1, 2\)"):
        p.solve(m, sc.start, [sc.goal])
    with pytest.raises(RotcalError, match="start: non-finite value at index 1"):
        p.solve(m, [1.0, np.nan], sc.goal)
    with pytest.raises(RotcalError, match="start state is in collision"):
        p.solve(m, [300.0, 300.0], sc.goal)
    with pytest.raises(RotcalError, match="goal is outside the configuration-space bounds"):
        p.solve(m, sc.start, [2000.0, 10.0])
    with pytest.raises(RotcalError, match="invalid setting step"):
        Planner("rrt", -1.0).solve(m, sc.start, sc.goal)
    with pytest.raises(RotcalError, match="max_time"):
        p.solve(m, sc.start, sc.goal, max_time=-1.0)
    with pytest.raises(RotcalError, match="space must be a PointMap or a World"):
        p.solve("map", sc.start, sc.goal)
    with pytest.raises(RotcalError, match="dtype <U"):
        p.solve(m, ["a", "b"], sc.goal)


def test_map_and_scenario_errors(tmp_path: Path) -> None:
    with pytest.raises(RotcalError, match="unknown variant `blob`"):
        PointMap([0, 0], [1, 1], [{"kind": "blob"}])
    with pytest.raises(RotcalError, match="missing field `radius`"):
        PointMap([0, 0], [1, 1], [{"kind": "circle", "center": [0.5, 0.5]}])
    with pytest.raises(RotcalError, match="invalid geometry"):
        PointMap([0, 0], [1, 1], [{"kind": "circle", "center": [0.5, 0.5], "radius": -1.0}])
    with pytest.raises(RotcalError, match="3-D obstacle in a 2-D map"):
        PointMap([0, 0], [1, 1], [{"kind": "sphere", "center": [0.5, 0.5, 0.5], "radius": 0.1}])
    with pytest.raises(RotcalError, match="obstacles"):
        PointMap([0, 0], [1, 1], [{"kind": "circle", "center": [np.nan, 0.5], "radius": 0.1}])
    with pytest.raises(RotcalError, match="2-D or 3-D, got dimension 4"):
        PointMap(np.zeros(4), np.ones(4))
    with pytest.raises(RotcalError, match="empty bounds"):
        PointMap([0, 0], [1, 0])
    m = PointMap([0, 0], [1, 1])
    with pytest.raises(RotcalError, match=r"points: expected shape \(N, 2\)"):
        m.is_valid_batch(np.zeros((3, 3)))
    with pytest.raises(RotcalError, match="non-finite"):
        m.segments_valid([[0.0, 0.0], [np.inf, 0.0]])
    with pytest.raises(RotcalError, match="absent.toml"):
        Scenario.from_file(tmp_path / "absent.toml")
    with pytest.raises(RotcalError, match="bad.toml"):
        Scenario.from_toml("name = 1", "bad.toml")
    with pytest.raises(RotcalError, match="trials"):
        run_benchmark(scenario("paper_2d.toml"), trials=0)


def test_world_errors(robot: rotcal.Robot) -> None:
    world = World(robot, capsule_radius=CAPSULE)
    with pytest.raises(RotcalError, match="joint vector: expected 6 values, got 5"):
        world.is_valid(np.zeros(5))
    with pytest.raises(RotcalError, match="non-finite value at index 2"):
        world.distance([0, 0, np.nan, 0, 0, 0])
    bad = np.zeros((4, 6))
    bad[2, 1] = np.nan
    with pytest.raises(RotcalError, match="joint batch row 2: non-finite"):
        world.is_valid_batch(bad)
    with pytest.raises(RotcalError, match=r"joint batch: expected shape \(N, 6\), got \(4, 5\)"):
        world.is_valid_batch(np.zeros((4, 5)))
    with pytest.raises(RotcalError, match="unknown shape 'cone'"):
        World(robot, [{"shape": "cone", "radius": 1.0}])
    with pytest.raises(RotcalError, match="obstacle 0: missing key 'size'"):
        World(robot, [{"shape": "box"}])
    with pytest.raises(RotcalError, match="unknown key 'length' for a sphere"):
        World(robot, [{"shape": "sphere", "radius": 0.1, "length": 1.0}])
    with pytest.raises(RotcalError, match="sphere radius must be > 0"):
        World(robot, [{"shape": "sphere", "radius": np.nan}])
    with pytest.raises(RotcalError, match=r"obstacle 0 pose: expected a \(4, 4\)"):
        World(robot, [{"shape": "sphere", "radius": 0.1, "pose": np.eye(3)}])
    with pytest.raises(RotcalError, match="expected a dict"):
        World(robot, [1.0])
    with pytest.raises(RotcalError, match="capsule radius"):
        World(robot, capsule_radius=-0.1)
    with pytest.raises(RotcalError, match="unknown link 'nope'"):
        World(robot, link_padding={"nope": 0.1})
    with pytest.raises(RotcalError, match="resolution"):
        World(robot, capsule_radius=CAPSULE, resolution=0.0)
    with pytest.raises(RotcalError, match="missing.toml"):
        World(robot, Path("missing.toml"))
    with pytest.raises(RotcalError, match="start pose"):
        world.plan_between_poses(np.eye(3), np.eye(4))


def test_timing_errors(robot: rotcal.Robot) -> None:
    with pytest.raises(RotcalError, match=r"waypoints: expected shape \(N, 6\), got \(4, 5\)"):
        time_optimal(robot, WAYPOINTS[:, :5], acceleration=1.0)
    nan = WAYPOINTS.copy()
    nan[1, 3] = np.nan
    with pytest.raises(RotcalError, match="non-finite"):
        time_optimal(robot, nan, acceleration=1.0)
    with pytest.raises(RotcalError, match="acceleration limit of joint 2 must be positive"):
        time_optimal(robot, WAYPOINTS, acceleration=[1, 1, -1, 1, 1, 1])
    with pytest.raises(RotcalError, match=r"acceleration limits: expected a scalar or shape \(6,\)"):
        time_optimal(robot, WAYPOINTS, acceleration=[1.0, 2.0])
    with pytest.raises(RotcalError, match="3 to 20000 samples"):
        time_optimal(robot, WAYPOINTS, acceleration=1.0, samples=2)
    with pytest.raises(RotcalError, match="torque limits"):
        time_optimal(robot, WAYPOINTS, acceleration=1.0, torque=np.zeros(3))
    with pytest.raises(RotcalError, match="the limits cannot be met"):
        time_optimal(robot, WAYPOINTS, acceleration=1.0, torque=1e-3)
    with pytest.raises(RotcalError, match="sampling rate"):
        time_optimal_kinematic([[0.0], [1.0]], 1.0, 1.0).resample(0.0)
    with pytest.raises(RotcalError, match=r"expected shape \(K, n\)"):
        time_optimal_kinematic([0.0, 1.0], 1.0, 1.0)


def test_certified_motion_check_refuses_bad_states(robot: rotcal.Robot) -> None:
    world = World(robot, SCENE, capsule_radius=CAPSULE)
    q = robot.neutral()
    for bad in (np.full(6, np.nan), np.full(6, np.inf)):
        with pytest.raises(rotcal.RotcalValueError, match="non-finite"):
            world.motion_valid(q, bad)
    with pytest.raises(rotcal.RotcalValueError, match="expected 6 values"):
        world.motion_valid(q, np.zeros(5))
    with pytest.raises(rotcal.RotcalTypeError):
        world.motion_valid(q, "x")  # type: ignore[arg-type]
    # Huge but finite: a motion far outside the joint box is not proven free (and returns fast).
    assert not world.motion_valid(q, np.full(6, 1e300))
    with pytest.raises(rotcal.RotcalTypeError):
        World(robot, SCENE, motion_check=3)  # type: ignore[arg-type]


def test_plan_many_equals_solving_one_by_one(robot: rotcal.Robot) -> None:
    world = World(robot, SCENE, capsule_radius=CAPSULE)
    rng = np.random.default_rng(11)
    free = [q for q in rng.uniform(robot.lower_limits, robot.upper_limits, size=(200, 6)) if world.is_valid(q)]
    starts, goals = np.array(free[0:12:2]), np.array(free[1:12:2])
    planner = Planner("rrt_connect", 0.5)
    many = world.plan_many(planner, starts, goals, seed=5, max_iterations=5000)
    assert len(many) == len(starts)
    for k, r in enumerate(many):
        one = planner.solve(world, starts[k], goals[k], seed=5 + k, max_iterations=5000)
        assert r.solved == one.solved and r.iterations == one.iterations
        np.testing.assert_array_equal(r.path, one.path)
    assert sum(r.solved for r in many) >= 5
    assert world.plan_many(planner, np.zeros((0, 6)), np.zeros((0, 6))) == []
    # A bad problem is named; mismatched or wrong-width arrays are refused.
    colliding = next(q for q in rng.uniform(robot.lower_limits, robot.upper_limits, size=(200, 6)) if not world.is_valid(q))
    with pytest.raises(RotcalError, match="problem 1"):
        world.plan_many(planner, np.array([starts[0], colliding]), goals[:2])
    with pytest.raises(RotcalError, match="starts and goals"):
        world.plan_many(planner, starts, goals[:2])
    with pytest.raises(RotcalError, match="goals"):
        world.plan_many(planner, starts, goals[:, :5])


def test_a_world_for_a_four_joint_arm_plans() -> None:
    # A SCARA-like 4-joint arm from modified D-H rows: the planners are not limited to 6 or 7
    # joints.
    # Columns (a, alpha, d, theta_offset, lower, upper), angles in rad.
    rows = [[0.0, 0.0, 0.3, 0.0, -2.5, 2.5], [0.35, 0.0, 0.0, 0.0, -2.5, 2.5],
            [0.3, 0.0, 0.0, 0.0, -2.5, 2.5], [0.0, 0.0, -0.1, 0.0, -3.0, 3.0]]
    arm = rotcal.Robot.from_mdh(rows)
    world = World(arm, [{"shape": "sphere", "radius": 0.06, "xyz": [0.55, 0.0, 0.3]}], capsule_radius=0.03)
    assert world.dof == 4
    start, goal = np.array([-1.2, 0.3, 0.2, 0.0]), np.array([1.2, -0.3, -0.2, 0.5])
    assert world.is_valid(start) and world.is_valid(goal) and not world.motion_valid(start, goal)
    result = Planner("rrt_connect", 0.3).solve(world, start, goal, seed=1, max_iterations=20000)
    assert result.solved and result.path.shape[1] == 4
    assert all(world.motion_valid(a, b) for a, b in zip(result.path[:-1], result.path[1:]))
    with pytest.raises(RotcalError, match="1 to 9 joints"):
        World(rotcal.Robot.from_mdh([[0.1, 0.0, 0.0, 0.0, -1.0, 1.0]] * 10))


def test_plan_many_refuses_hostile_arrays(robot: rotcal.Robot) -> None:
    world = World(robot, SCENE, capsule_radius=CAPSULE)
    planner = Planner("rrt_connect", 0.5)
    good = np.zeros((2, 6))
    for bad, message in [
        (np.array([[0.0, np.nan, 0, 0, 0, 0]] * 2), "non-finite"),
        (np.array([[np.inf, 0, 0, 0, 0, 0]] * 2), "non-finite"),
        (np.full((2, 6), 1e300), "out of bounds|outside|limits|bounds"),
        (np.zeros((2, 6, 1)), "shape"),
        (np.array([["a"] * 6] * 2), "starts"),
    ]:
        with pytest.raises(RotcalError, match=message):
            world.plan_many(planner, bad, good)
    with pytest.raises(RotcalError):
        world.plan_many(planner, good, good, seed=-1)
    with pytest.raises(RotcalError):
        world.plan_many(planner, good, good, max_iterations=-5)
    with pytest.raises(RotcalError):
        world.plan_many(planner, good, good, max_time=float("nan"))
    with pytest.raises(RotcalError):
        world.plan_many("rrt_connect", good, good)  # type: ignore[arg-type]
