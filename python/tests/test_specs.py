"""One schema per concept: dicts, TOML files and the stubs' TypedDicts describe the same types.

The Rust spec types (``rotcal_core::spec``, ``rotcal_plan::planner::PlannerSpec``) parse every
front end; these tests build the same scene and planner from a TOML file and from Python dicts
and check that the objects are identical, and that the stubs' TypedDicts name exactly the keys
the Rust types accept.
"""

import ast
import pathlib

import numpy as np
import pytest

import rotcal
from rotcal import RotcalError
from rotcal.plan import Planner, World

ROOT = pathlib.Path(__file__).resolve().parents[2]
STUB = ROOT / "python" / "rotcal" / "_rotcal.pyi"


def typed_dict_keys(name: str) -> set[str]:
    """The keys of a TypedDict in the stub, with those of its bases."""
    classes = {c.name: c for c in ast.parse(STUB.read_text()).body if isinstance(c, ast.ClassDef)}
    keys: set[str] = set()
    todo = [name]
    while todo:
        cls = classes[todo.pop()]
        keys |= {s.target.id for s in cls.body if isinstance(s, ast.AnnAssign)}
        todo += [b.id for b in cls.bases if isinstance(b, ast.Name) and b.id in classes]
    return keys


def test_scene_from_toml_and_from_dicts_is_identical(tmp_path):
    robot = rotcal.robots.rotcal6()
    toml = tmp_path / "scene.toml"
    toml.write_text(
        'name = "cell"\n'
        "[[obstacles]]\nshape = \"box\"\nsize = [0.4, 0.6, 0.3]\nxyz = [0.75, 0.0, 0.15]\n"
        "rpy_deg = [0.0, 0.0, 30.0]\n"
        "[[obstacles]]\nshape = \"cylinder\"\nradius = 0.08\nlength = 0.6\n"
        "xyz = [0.4, -0.4, 0.3]\n"
    )
    yaw = np.radians(30.0)
    pose = np.eye(4)
    pose[:3, :3] = [[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]]
    pose[:3, 3] = [0.75, 0.0, 0.15]
    dicts = [
        {"shape": "box", "size": np.array([0.4, 0.6, 0.3]), "pose": pose},
        {"shape": "cylinder", "radius": 0.08, "length": 0.6, "xyz": [0.4, -0.4, 0.3]},
    ]
    from_file = World(robot, str(toml), capsule_radius=0.05)
    from_dicts = World(robot, dicts, capsule_radius=0.05)
    a, b = from_file.obstacles, from_dicts.obstacles
    assert [o["shape"] for o in a] == [o["shape"] for o in b] == ["box", "cylinder"]
    for x, y in zip(a, b):
        assert x.keys() == y.keys()
        for k in x.keys() - {"shape"}:
            np.testing.assert_allclose(np.asarray(x[k], float), np.asarray(y[k], float), atol=1e-12)
    # The spec written back is accepted as it is, and gives the same world.
    again = World(robot, a, capsule_radius=0.05)
    rng = np.random.default_rng(3)
    lo, hi = robot.lower_limits, robot.upper_limits
    qs = rng.uniform(lo, hi, size=(200, 6))
    np.testing.assert_array_equal(from_file.is_valid_batch(qs), from_dicts.is_valid_batch(qs))
    np.testing.assert_array_equal(again.is_valid_batch(qs), from_dicts.is_valid_batch(qs))
    np.testing.assert_allclose([from_file.distance(q) for q in qs[:20]],
                               [from_dicts.distance(q) for q in qs[:20]], rtol=0, atol=1e-12)


def test_planner_from_kwargs_from_spec_and_from_toml_is_identical():
    tomllib = pytest.importorskip("tomllib")
    spec = tomllib.loads('planner = "improved_rrt"\nstep = 30.0\npruning = "forward"\n')
    from_toml = Planner.from_spec(spec)
    from_kwargs = Planner("improved_rrt", 30.0, pruning="forward")
    assert from_toml.spec == from_kwargs.spec == spec
    space = rotcal.plan.Scenario.from_file(str(ROOT / "data" / "scenarios" / "paper_2d.toml")).map()
    sc = rotcal.plan.Scenario.from_file(str(ROOT / "data" / "scenarios" / "paper_2d.toml"))
    a = from_toml.solve(space, sc.start, sc.goal, seed=4, max_iterations=5000)
    b = from_kwargs.solve(space, sc.start, sc.goal, seed=4, max_iterations=5000)
    np.testing.assert_array_equal(a.path, b.path)


def test_stub_typed_dicts_name_the_rust_keys():
    planner_keys = typed_dict_keys("_PlannerSpec")
    # Every stub key is accepted by the Rust type (unknown keys are refused) ...
    values = {"goal_bias": 0.1, "pruning": "forward", "smoothing": True, "shortcuts": 2,
              "corner_cut": 0.4, "vamp_options": True, "rewire_factor": 1.5,
              "stop_at_first_solution": True, "virtual_goal": True, "adaptive_step": True,
              "safety_radius": 1.0, "growth": 1.0, "near_selection": True, "distance_gain": 1.0,
              "environment_gain": 2.0}
    accepted = set()
    for name in ["rrt", "rrt_star", "rrt_connect", "improved_rrt"]:
        for key, value in values.items():
            try:
                Planner.from_spec({"planner": name, "step": 1.0, key: value})
                accepted.add(key)
            except RotcalError as e:
                assert "is not a setting" in str(e), e
    assert planner_keys == accepted | {"planner", "step"}
    with pytest.raises(RotcalError, match="unknown key 'stpe'"):
        Planner.from_spec({"planner": "rrt", "step": 1.0, "stpe": 2.0})
    # ... and every key the Rust type writes back is in the stub.
    full = Planner.from_spec({"planner": "improved_rrt", "step": 1.0, **{k: values[k] for k in
                              ["goal_bias", "pruning", "shortcuts", "corner_cut", "virtual_goal",
                               "adaptive_step",
                               "safety_radius", "growth", "near_selection", "distance_gain",
                               "environment_gain"]}})
    assert set(full.spec) <= planner_keys
    assert set(Planner("rrt_connect", 1.0, vamp_options=True).spec) <= planner_keys

    obstacle_keys = typed_dict_keys("_WorldObstacle")
    robot = rotcal.robots.rotcal6()
    samples = {"size": [1.0, 1.0, 1.0], "length": 1.0, "circumradius": 1.0, "height": 1.0,
               "points": [[0.0, 0.0, 0.0]] * 4, "path": "part.stl", "scale": [1.0, 1.0, 1.0],
               "pose": np.eye(4), "xyz": [0.0, 0.0, 2.0], "rpy": [0.0, 0.0, 0.0],
               "rpy_deg": [0.0, 0.0, 0.0], "quat_xyzw": [0.0, 0.0, 0.0, 1.0]}
    assert set(samples) == obstacle_keys - {"shape", "name", "radius"}
    for key, value in samples.items():
        try:
            World(robot, [{"shape": "sphere", "radius": 0.1, key: value}], capsule_radius=0.05)
        except RotcalError as e:
            assert "unknown field" not in str(e) and f"unknown key '{key}'" in str(e), (key, e)
    with pytest.raises(RotcalError, match="obstacle 0: unknown key 'xzy' \\(expected one of"):
        World(robot, [{"shape": "sphere", "radius": 0.1, "xzy": [1, 0, 0]}], capsule_radius=0.05)
    written = World(robot, [{"shape": "sphere", "radius": 0.1, "name": "ball"}], capsule_radius=0.05)
    assert set(written.obstacles[0]) <= obstacle_keys


DH_TOML = """name = "arm"
convention = "modified"

[[joints]]
name = "shoulder"
a = 0.0
alpha_deg = 0.0
d = 0.4
lower_deg = -170.0
upper_deg = 170.0
velocity = 3.0
effort = 200.0
damping = 0.5
friction = 1.5
inertial = { mass = 12.0, com = [0.0, 0.02, -0.1], inertia = [0.12, 0.1, 0.08, 0.001, 0.0, 0.002] }
collision = [{ shape = "capsule", radius = 0.08, length = 0.3, xyz = [0.0, 0.0, -0.15] }]

[[joints]]
name = "elbow"
a = 0.15
alpha = -1.5707963267948966
d = 0.0
theta_offset_deg = -90.0
lower = -2.0
upper = 2.0
inertial = { mass = 8.0, com = [0.2, 0.0, 0.0], inertia = [0.02, 0.15, 0.15, 0.0, 0.0, 0.0] }

[[joints]]
name = "slide"
type = "prismatic"
a = 0.45
alpha_deg = 90.0
d = 0.0
lower = 0.0
upper = 0.3
inertial = { mass = 2.0, inertia = [0.01, 0.01, 0.01, 0.0, 0.0, 0.0] }
"""


def test_robot_from_toml_and_from_dicts_is_identical(tmp_path):
    tomllib = pytest.importorskip("tomllib")
    path = tmp_path / "arm.toml"
    path.write_text(DH_TOML)
    from_file = rotcal.Robot.from_toml(str(path))
    # The TOML rows, read by Python's own parser, are valid dicts for from_mdh ...
    rows = tomllib.loads(DH_TOML)["joints"]
    from_dicts = rotcal.Robot.from_mdh(rows, name="arm")
    assert from_dicts.to_state() == from_file.to_state()
    # ... and so are rows written the other way round (radians for degrees, numpy values).
    rows[0] = {**rows[0], "alpha": 0.0, "lower": np.radians(-170.0), "upper": np.radians(170.0)}
    for k in ["alpha_deg", "lower_deg", "upper_deg"]:
        del rows[0][k]
    rows[1]["inertial"] = {**rows[1]["inertial"], "com": np.array([0.2, 0.0, 0.0])}
    again = rotcal.Robot.from_mdh(rows, name="arm")
    q = np.array([0.3, -0.4, 0.1])
    np.testing.assert_allclose(again.fk(q), from_file.fk(q), atol=1e-15)
    np.testing.assert_allclose(again.lower_limits, from_file.lower_limits, atol=1e-15)
    np.testing.assert_array_equal(again.link_masses, from_file.link_masses)


def test_dh_row_stub_names_the_rust_keys():
    keys = typed_dict_keys("_DhRow")
    base = {"a": 0.1, "d": 0.2, "alpha": 0.0}
    samples = {"name": "j", "type": "revolute", "alpha_deg": 0.0, "theta_offset": 0.1,
               "theta_offset_deg": 5.0, "lower": -1.0, "upper": 1.0, "lower_deg": -30.0,
               "upper_deg": 30.0, "velocity": 2.0, "effort": 10.0, "damping": 0.1, "friction": 0.2,
               "inertial": {"mass": 1.0, "inertia": [0.01, 0.01, 0.01, 0.0, 0.0, 0.0]},
               "collision": [{"shape": "sphere", "radius": 0.05}]}
    assert set(samples) | set(base) == keys
    for key, value in samples.items():
        try:
            rotcal.Robot.from_mdh([{**base, key: value}])
        except RotcalError as e:
            # Only the rule "one of radians or degrees" may refuse a known key here.
            assert "not both" in str(e), (key, e)
    assert typed_dict_keys("_Inertial") == {"mass", "com", "inertia"}
    with pytest.raises(RotcalError, match="D-H row 1: unknown key 'alfa'"):
        rotcal.Robot.from_mdh([{**base, "alfa": 0.0}])
    with pytest.raises(RotcalError, match="D-H row 1: missing key 'alpha' \\(or 'alpha_deg'\\)"):
        rotcal.Robot.from_mdh([{"a": 0.1, "d": 0.2}])
    with pytest.raises(RotcalError, match="D-H row 2: 'inertial.mass' must be a number"):
        rotcal.Robot.from_mdh([base, {**base, "inertial": {"mass": "heavy", "inertia": [0.0] * 6}}])


def test_post_processing_and_vamp_settings_are_checked():
    runner = Planner("rrt_connect", 1.0, vamp_options=True, pruning="farthest", shortcuts=4, corner_cut=0.5)
    assert runner.spec == {"planner": "rrt_connect", "step": 1.0, "pruning": "farthest", "shortcuts": 4,
                           "corner_cut": 0.5, "vamp_options": True}
    assert Planner.from_spec(runner.spec).spec == runner.spec
    for bad, name in [
        ({"shortcuts": -1}, "integer"),
        ({"shortcuts": 2**70}, "integer"),
        ({"shortcuts": 10_001}, "shortcuts"),
        ({"shortcuts": "4"}, "integer"),
        ({"corner_cut": float("nan")}, "corner_cut"),
        ({"corner_cut": float("inf")}, "corner_cut"),
        ({"corner_cut": 0.0}, "corner_cut"),
        ({"corner_cut": 0.9}, "corner_cut"),
        ({"corner_cut": -0.1}, "corner_cut"),
        ({"corner_cut": 0.3, "smoothing": False}, "corner_cut"),
        ({"vamp_options": "yes"}, "True or False"),
    ]:
        with pytest.raises(RotcalError, match=name):
            Planner("rrt_connect", 1.0, **bad)
    with pytest.raises(RotcalError, match="vamp_options"):
        Planner("rrt_star", 1.0, vamp_options=True)
    with pytest.raises(RotcalError, match="corner_cut"):
        Planner.from_spec({"planner": "rrt", "step": 1.0, "corner_cut": 2.0})
