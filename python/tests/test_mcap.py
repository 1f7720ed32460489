"""The MCAP logs of `rotcal reproduce`, `simulate --mcap` and `plan --mcap` against Foxglove's
published message definitions (`foxglove-schemas-protobuf` from PyPI): each embedded JSON
schema is the one made from those definitions, follows the rules of Foxglove's schema parser
(every array has `items`, every object `properties`), and every message validates against it
with no key the definition does not have. Log times are wall-clock times."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

REPO = Path(__file__).resolve().parents[2]
CLI = REPO / "target" / "release" / "rotcal"

mcap_reader = pytest.importorskip("mcap.reader")
jsonschema = pytest.importorskip("jsonschema")
pytest.importorskip("foxglove_schemas_protobuf")


def generator() -> Any:
    spec = importlib.util.spec_from_file_location("foxglove_schemas", REPO / "scripts" / "foxglove_schemas.py")
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_committed_schemas_are_made_from_the_published_definitions() -> None:
    done = subprocess.run([sys.executable, str(REPO / "scripts" / "foxglove_schemas.py"), "--check"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def parser_rules(schema: Any, where: str = "$") -> None:
    """Foxglove's JSON-schema parser needs `items` on every array and `properties` on every
    object."""
    if isinstance(schema, dict):
        if schema.get("type") == "array":
            assert "items" in schema, f"{where}: array without items"
        if schema.get("type") == "object":
            assert "properties" in schema, f"{where}: object without properties"
        for k, v in schema.items():
            parser_rules(v, f"{where}.{k}")
    elif isinstance(schema, list):
        for i, v in enumerate(schema):
            parser_rules(v, f"{where}[{i}]")


def no_unknown_keys(message: Any, schema: dict[str, Any], where: str = "$") -> None:
    if isinstance(message, dict):
        props = schema.get("properties", {})
        unknown = set(message) - set(props)
        assert not unknown, f"{where}: keys {sorted(unknown)} not in {schema.get('title')}"
        for k, v in message.items():
            no_unknown_keys(v, props[k], f"{where}.{k}")
    elif isinstance(message, list):
        for i, v in enumerate(message):
            no_unknown_keys(v, schema["items"], f"{where}[{i}]")


def check_log(path: Path, expected_schemas: set[str]) -> dict[str, int]:
    published = {name.removesuffix(".json"): json.loads(text) for name, text in generator().schemas().items()}
    counts: dict[str, int] = {}
    checked_schemas: set[str] = set()
    now = time.time_ns()
    with path.open("rb") as f:
        for schema, channel, message in mcap_reader.make_reader(f).iter_messages():
            assert schema is not None and schema.encoding == "jsonschema" and channel.message_encoding == "json"
            embedded = json.loads(schema.data)
            if schema.name not in checked_schemas:
                assert embedded == published[schema.name], f"{schema.name} differs from the published definition"
                parser_rules(embedded)
                checked_schemas.add(schema.name)
            body = json.loads(message.data)
            jsonschema.validate(body, embedded)
            no_unknown_keys(body, embedded)
            # Wall-clock log times (the log started within the last hour; the experiment time
            # runs on from there); the message's own stamp agrees.
            assert abs(message.log_time - now) < 3600 * 10**9
            stamp = body.get("timestamp") or (body.get("transforms") or [{}])[0].get("timestamp")
            if stamp is not None:
                assert stamp["sec"] * 10**9 + stamp["nsec"] == message.log_time
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
    assert checked_schemas == expected_schemas
    return counts


def cli(*args: str) -> None:
    if not CLI.is_file():
        pytest.skip(f"{CLI} is not built (scripts/test.sh runs cargo test --release first)")
    done = subprocess.run([str(CLI), *args], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr


def test_reproduce_log(tmp_path: Path) -> None:
    cli("reproduce", "--quick", "--out", str(tmp_path / "out"))
    counts = check_log(tmp_path / "out" / "rotcal.mcap", {"foxglove.FrameTransforms", "foxglove.SceneUpdate", "foxglove.PointCloud", "foxglove.JointStates"})
    assert counts["/scene"] == 1 and counts["/joint_states/ctc"] > 100


def test_simulate_and_plan_logs(tmp_path: Path) -> None:
    cli("simulate", "--out", str(tmp_path / "sim"), "--duration", "2", "--mcap", str(tmp_path / "sim.mcap"))
    counts = check_log(tmp_path / "sim.mcap", {"foxglove.FrameTransforms", "foxglove.SceneUpdate", "foxglove.JointStates"})
    assert counts["/joint_states/ctc"] == counts["/joint_states/pid"] == counts["/joint_states/desired"] > 100
    for scenario in ("paper_2d", "paper_3d"):
        log = tmp_path / f"{scenario}.mcap"
        cli("plan", str(REPO / "data" / "scenarios" / f"{scenario}.toml"), "--mcap", str(log))
        assert check_log(log, {"foxglove.SceneUpdate"}) == {"/plan/scene": 1}


def test_mesh_links_are_logged_as_triangle_lists(tmp_path: Path) -> None:
    from reference_math import erd_robots

    # PID only: computed-torque control with the simulate command's default mismatched model
    # diverges on this UR5 description (its wrist joint; reported, not this test's subject).
    robots = erd_robots()
    log = tmp_path / "ur5.mcap"
    cli("simulate", "--robot", str(robots / "ur_description" / "urdf" / "ur5_robot.urdf"), "--package-dir", str(robots),
        "--out", str(tmp_path / "sim"), "--duration", "0.5", "--controller", "pid", "--mcap", str(log))
    check_log(log, {"foxglove.FrameTransforms", "foxglove.SceneUpdate", "foxglove.JointStates"})
    with log.open("rb") as f:
        scene = [json.loads(m.data) for _, _, m in mcap_reader.make_reader(f).iter_messages(topics=["/scene"])]
    triangles = {e["frame_id"]: sum(len(t["indices"]) for t in e["triangles"]) for e in scene[0]["entities"]}
    # The UR5's links are meshes: each moving link has thousands of triangle corners.
    for link in ["shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link"]:
        assert triangles[link] > 3000 and triangles[link] % 3 == 0, triangles
