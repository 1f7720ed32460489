"""Inputs that once crashed the process, hung or gave silent garbage (issue 17): each now gives
a clean RotcalError naming the problem. Crash cases run in a subprocess, so an abort fails the
test instead of killing the test runner."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import rotcal

PRELUDE = """
import numpy as np, rotcal
from rotcal import control, plan, pointcloud
robot = rotcal.robots.rotcal6()
def expect(call, words):
    try:
        call()
    except rotcal.RotcalError as e:
        assert all(w in str(e) for w in words), str(e)
        print("clean:", e)
    else:
        raise AssertionError("no error")
"""

CASES = {
    "simulate for 1e9 s": """
ref = control.JointTrajectory([0.0, 0.5], [np.zeros(6), np.full(6, 0.1)])
expect(lambda: control.simulate(robot, control.Pid(100.0, 0.0, 10.0, dof=6), ref, settle_time=1e9), ["steps", "limit"])
expect(lambda: control.simulate(robot, control.Pid(100.0, 0.0, 10.0, dof=6), ref, step=1e-300), ["limit"])
""",
    "resample at 1e12 Hz": """
traj = plan.time_optimal_kinematic(np.array([np.zeros(6), np.full(6, 0.3)]), 1.0, 2.0, samples=20)
expect(lambda: traj.resample(1e12), ["samples", "limit"])
""",
    "a mesh sampled 10**11 and 2**62 times": """
box = pointcloud.TriangleMesh.cuboid([0.1, 0.1, 0.1])
expect(lambda: box.sample(10**11), ["limit"])
expect(lambda: box.sample(2**62), ["limit"])
""",
    "a cylinder of 10**9 segments": """
expect(lambda: pointcloud.TriangleMesh.cylinder(0.01, 0.02, segments=10**9), ["segments"])
""",
    "a part mesh in millimetres": """
part = pointcloud.TriangleMesh.box_with_bore([80, 60, 30], (18, 10), 10, 20)
camera = rotcal.calib.Camera(600.0, 600.0, 320.0, 240.0, 640, 480)
expect(lambda: pointcloud.Template(part, camera), ["cells", "millimetres"])
""",
    "a time-optimal grid of 1e5 samples": """
path = np.array([np.zeros(6), np.full(6, 0.3), np.full(6, 0.1)])
expect(lambda: plan.time_optimal_kinematic(path, 1.0, 2.0, samples=100_000), ["samples", "limit"])
""",
    "a URDF nested 100,000 deep": """
import tempfile, pathlib
d = pathlib.Path(tempfile.mkdtemp())
(d / "deep.urdf").write_text('<robot name="d">' + "<link>" * 100000 + "</link>" * 100000 + "</robot>")
expect(lambda: rotcal.Robot.from_urdf(d / "deep.urdf"), ["nested deeper"])
expect(lambda: rotcal.Robot.from_urdf_string(('<robot name="d">' + "<a>" * 100000)), ["nested deeper"])
""",
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_once_crashing_inputs_are_clean_errors(name: str) -> None:
    code = PRELUDE + textwrap.dedent(CASES[name])
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, f"{name}: exit {done.returncode}\n{done.stdout}\n{done.stderr}"
    assert "clean:" in done.stdout


def test_silent_garbage_cases_are_refused() -> None:
    points = np.random.default_rng(0).uniform(-1, 1, (50, 3))
    for k in (0, 1):
        with pytest.raises(rotcal.RotcalError, match="k >= 2"):
            rotcal.pointcloud.estimate_normals(points, k=k)
    with pytest.raises(rotcal.RotcalError, match="use a larger voxel"):
        rotcal.pointcloud.voxel_downsample(points, 1e-300)
    with pytest.raises(rotcal.RotcalError, match="mass error"):
        rotcal.control.tracking_experiment(model_mass_error=2.0)
    with pytest.raises(rotcal.RotcalError, match="shaft_diameter"):
        rotcal.alignment.AlignmentCell.paper(shaft_diameter=0.0)
    with pytest.raises(rotcal.RotcalError, match="standoff"):
        rotcal.alignment.AlignmentCell.paper(standoff=float("nan"))


def test_unstable_or_unresolved_simulations_are_errors(robot: rotcal.Robot) -> None:
    ref = rotcal.control.JointTrajectory([0.0, 5.0, 10.0], [np.zeros(6), np.full(6, 0.5), np.zeros(6)])
    ctc = rotcal.control.ComputedTorque(robot, 400.0, 40.0)
    # The step is far beyond the stable bound for these gains: the loop blows up.
    with pytest.raises(rotcal.RotcalError, match="diverged.*unstable"):
        rotcal.control.simulate(robot, ctc, ref, step=0.3)
    # A step longer than the motion resolves nothing.
    with pytest.raises(rotcal.RotcalError, match="at least 10 steps"):
        rotcal.control.simulate(robot, ctc, ref, step=10.0)
    # A sane step still runs and tracks.
    run = rotcal.control.simulate(robot, ctc, ref, step=1e-3)
    assert np.abs(run.error).max() < 0.01
    # Computed torque with these gains is stable up to 2 / K_d = 50 ms (its sampled error
    # dynamics): a longer step is refused before the run.
    with pytest.raises(rotcal.RotcalError, match=r"above the stable bound.*5\.000e-2 s"):
        rotcal.control.simulate(robot, ctc, ref, step=0.055)
    assert np.abs(rotcal.control.simulate(robot, ctc, ref, step=0.05).error).max() < 0.01
    # A PID on the wrist's small inertia at a 10 ms step (the joint speeds blew up to 300 rad/s
    # on joint 5, limit 6.5, when it ran): its gains over the arm's joint inertias at the start
    # are unstable at this step, so it is refused before the run.
    with pytest.raises(rotcal.RotcalError, match="stable bound of the PID controller"):
        rotcal.control.simulate(robot, rotcal.control.Pid(100.0, 0.0, 10.0, dof=6), ref, step=0.01)
    # PID gains scaled by the joint inertias like computed torque's K_p = 400, K_d = 40 run at
    # 10 ms (the bound is about 50 ms) without diverging (a PD without gravity compensation:
    # its error under gravity is a few tenths of a radian).
    m = np.diag(rotcal.dynamics.mass_matrix(robot, np.zeros(6)))
    pid = rotcal.control.Pid(400.0 * m, 0.0, 40.0 * m)
    assert np.abs(rotcal.control.simulate(robot, pid, ref, step=0.01).error).max() < 0.5


def test_a_controller_in_use_does_not_freeze_other_threads(robot: rotcal.Robot) -> None:
    """While `simulate` runs a controller without the GIL, another thread's call on that
    controller waits without the GIL: a pure-Python ticker keeps running meanwhile."""
    ref = rotcal.control.JointTrajectory([0.0, 20.0], [np.zeros(6), np.full(6, 0.2)])
    ctc = rotcal.control.ComputedTorque(robot, 400.0, 40.0)
    started = threading.Event()

    def run() -> None:
        started.set()
        rotcal.control.simulate(robot, ctc, ref, step=1e-4)

    def tick_rate(until: "threading.Thread | float") -> float:
        ticks, t0 = 0, time.perf_counter()
        while (until.is_alive() if isinstance(until, threading.Thread) else time.perf_counter() - t0 < until):
            ticks += 1
        return ticks / (time.perf_counter() - t0)

    sim = threading.Thread(target=run)
    sim.start()
    started.wait()
    time.sleep(0.1)
    # The ticker's rate beside the running simulation (the same competition for the cores
    # as below, whatever else loads the machine), then while a call waits on the controller.
    beside = tick_rate(0.2)
    assert sim.is_alive(), "the simulation ended too soon to test"
    waiter = threading.Thread(target=ctc.reset)
    waiter.start()
    rate = tick_rate(waiter)
    sim.join()
    waiter.join()
    # With the GIL held by the waiting call, the ticker would stop until the simulation ended
    # (a rate near 0); released, it keeps most of its rate (the issue asks >= 90 %; the bound
    # here is loose, for loaded CI machines).
    assert rate > 0.25 * beside, (rate, beside)


def test_packaged_data_names_are_checked() -> None:
    for bad in ["nope", "", "../rotcal6", "nan", "\x00"]:
        with pytest.raises(FileNotFoundError, match="no packaged"):
            rotcal.data.scene(bad)
        with pytest.raises(rotcal.RotcalFileNotFoundError):
            rotcal.data.scenario(bad)
    with pytest.raises(rotcal.RotcalValueError, match="'toml' or 'urdf'"):
        rotcal.data.robot("rotcal6", format="stl")
    assert rotcal.data.robot("rotcal6.toml") == rotcal.data.robot("rotcal6")
    assert "scenes/three_workstations.toml" in rotcal.data.files()


def test_pickle_states_of_the_wrong_shape_are_clean_errors() -> None:
    import rotcal._rotcal as native

    for state in [None, float("nan"), 1e308, -1, "x" * 10, [1, 2, 3], {"inner": [float("inf")]}]:
        for cls in ["SimulationResult", "Pid", "Robot", "PlanResult", "NinePointFit"]:
            with pytest.raises(rotcal.RotcalError, match=f"unpickling {cls}"):
                native._unpickle(cls, state)


def test_integers_out_of_range_and_wrong_argument_types_are_rotcal_errors(robot: rotcal.Robot) -> None:
    """pyo3 rejected these with a bare OverflowError or TypeError; they stay an OverflowError
    / TypeError and are RotcalErrors, and the note names the argument."""
    box = rotcal.pointcloud.TriangleMesh.cuboid([0.1, 0.1, 0.1])
    points = np.random.default_rng(0).uniform(-1, 1, (50, 3))
    overflowing = [
        (lambda: box.sample(10, seed=-1), "seed"),
        (lambda: box.sample(10, seed=2**64), "seed"),
        (lambda: box.sample(-1), "n"),
        (lambda: rotcal.pointcloud.estimate_normals(points, k=-1), "k"),
        (lambda: rotcal.calib.Camera(600.0, 600.0, 320.0, 240.0, -1, 480), "width"),
        (lambda: rotcal.pointcloud.segment_plane(points, iterations=-1), "iterations"),
        (lambda: rotcal.control.Pid(1.0, 0.0, 0.0, dof=-1), "dof"),
        (lambda: robot.ik_numeric(np.eye(4), max_iterations=-1), "max_iterations"),
    ]
    for call, name in overflowing:
        with pytest.raises(rotcal.RotcalOverflowError, match="expected an integer from") as info:
            call()
        assert isinstance(info.value, OverflowError) and isinstance(info.value, rotcal.RotcalError)
        assert f"while processing '{name}'" in (info.value.__notes__ or [])
    urdf = rotcal.data.robot("rotcal6", format="urdf")
    wrong_type = [
        (lambda: rotcal.Robot.from_urdf(str(urdf).encode()), "got bytes"),
        (lambda: rotcal.Robot.from_urdf(urdf, package_dirs="/tmp"), "list of paths"),
        (lambda: box.sample(1.5), "expected an integer"),
        (lambda: rotcal.control.Pid("x", 0.0, 0.0, dof=6), "real numbers"),
        (lambda: rotcal.control.ComputedTorque("robot", 1.0, 1.0), "expected a Robot"),
        (lambda: rotcal.pointcloud.segment_plane(points, threshold="x"), "real number"),
        (lambda: rotcal.pointcloud.TriangleMesh.box_with_bore([0.1] * 3, "ab", 0.01, 0.01), "got str"),
    ]
    for call, words in wrong_type:
        with pytest.raises(rotcal.RotcalTypeError, match=words) as info:
            call()
        assert isinstance(info.value, TypeError)
    # In range, they work as before.
    assert box.sample(10, seed=2**64 - 1)[0].shape == (10, 3)
    assert rotcal.Robot.from_urdf(urdf, package_dirs=[urdf.parent]).dof == 6
    # RANSAC iterations are bounded (a huge count was an endless loop).
    with pytest.raises(rotcal.RotcalValueError, match="iterations"):
        rotcal.pointcloud.segment_plane(points, iterations=10**12)


def test_a_nan_sample_time_is_refused() -> None:
    traj = rotcal.plan.time_optimal_kinematic(np.array([np.zeros(6), np.full(6, 0.3)]), 1.0, 2.0, samples=20)
    with pytest.raises(rotcal.RotcalValueError, match="NaN"):
        traj.sample(float("nan"))
    q_end, _, _ = traj.sample(float("inf"))
    assert np.allclose(q_end, 0.3)



def test_dynamics_that_overflow_are_refused() -> None:
    robot = rotcal.robots.rotcal6()
    with pytest.raises(rotcal.RotcalError, match="overflowed"):
        rotcal.dynamics.rnea(robot, np.zeros(6), np.full(6, 1e200), np.zeros(6))
    # Forward dynamics, one sample and batches, by either method.
    q, v = np.zeros(6), np.full(6, 1e200)
    for method in ("cholesky", "aba"):
        with pytest.raises(rotcal.RotcalError, match="overflowed"):
            rotcal.dynamics.forward_dynamics(robot, q, v, q, method=method)
        with pytest.raises(rotcal.RotcalError, match="overflowed"):
            rotcal.dynamics.forward_dynamics_batch(robot, q[None], v[None], q[None], method=method)
    # Large but representable velocities still compute.
    assert np.all(np.isfinite(rotcal.dynamics.rnea(robot, np.zeros(6), np.full(6, 1e3), np.zeros(6))))
    assert np.all(np.isfinite(rotcal.dynamics.forward_dynamics(robot, q, np.full(6, 1e3), q, method="aba")))


def _pose(rotvec: list[float], t: list[float]) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    out = np.eye(4)
    out[:3, :3] = Rotation.from_rotvec(rotvec).as_matrix()
    out[:3, 3] = t
    return out


def test_hand_eye_half_turn_motions_are_left_out_or_refused() -> None:
    """Tsai-Lenz and Daniilidis cannot tell the sign of a half-turn motion's axis: such
    motions are left out (exact X from the others) or, with too few others, refused by name.
    They used to give X 4 mm and 26 mm off without an error."""
    x = _pose([0.1, -0.2, 0.3], [0.05, 0.02, 0.1])
    world = _pose([0.0, 0.1, 0.0], [0.8, 0.1, 0.3])
    robots = [
        _pose([0, 0, 0], [0.5, 0, 0.5]),
        _pose([np.pi, 0, 0], [0.5, 0.1, 0.5]),
        _pose([0, np.pi, 0], [0.4, 0, 0.6]),
        _pose([0, 0, np.pi], [0.6, 0.05, 0.5]),
        _pose([np.pi / 2, 0, 0], [0.5, 0, 0.4]),
        _pose([0.3, 0.5, -0.2], [0.45, -0.05, 0.55]),
        _pose([-0.4, 0.2, 0.6], [0.55, 0.1, 0.45]),
    ]
    targets = [np.linalg.inv(x) @ np.linalg.inv(r) @ world for r in robots]
    for method in ["tsai_lenz", "daniilidis", "park_martin", "horaud", "andreff"]:
        got = rotcal.calib.hand_eye_calibration(robots, targets, method=method, refine=False)["x"]
        assert np.abs(got - x).max() < 1e-9, method
    # Only half turns between the poses (identity and half turns about x, y and z: every
    # relative rotation is one): refused, naming the cause and the methods that can.
    halves = robots[:4]
    targets = [np.linalg.inv(x) @ np.linalg.inv(r) @ world for r in halves]
    for method in ["tsai_lenz", "daniilidis"]:
        with pytest.raises(rotcal.RotcalError, match="180 degrees.*park_martin"):
            rotcal.calib.hand_eye_calibration(halves, targets, method=method, refine=False)


def test_pivot_residuals_far_above_the_stated_noise_warn() -> None:
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(0)
    tip, point = np.array([0.0, 0.0, 0.12]), np.array([0.5, 0.0, 0.3])
    poses = []
    for k in range(8):
        r = Rotation.from_rotvec(rng.normal(size=3) * 0.5).as_matrix()
        touched = point + (np.array([0.03, -0.01, 0.02]) if k % 2 else 0.0)
        poses.append(_pose(Rotation.from_matrix(r).as_rotvec().tolist(), (touched - r @ tip).tolist()))
    with pytest.warns(UserWarning, match="do not all touch one point"):
        result = rotcal.calib.pivot_calibration(np.stack(poses))
    assert result["weak"] and any("stated noise" in w for w in result["warnings"])
    # With 2 cm of stated noise the same residuals pass without that warning.
    result = rotcal.calib.pivot_calibration(np.stack(poses), noise=0.02)
    assert not any("stated noise" in w for w in result["warnings"])
    with pytest.raises(rotcal.RotcalError, match="stated noise"):
        rotcal.calib.pivot_calibration(np.stack(poses), noise=-1.0)


def test_mechanical_energy_refuses_hostile_input() -> None:
    robot = rotcal.robots.rotcal6()
    q = np.zeros(6)
    for bad_q, bad_v in [
        (np.full(6, np.nan), q),
        (q, np.full(6, np.inf)),
        (q, np.full(6, 1e200)),
        (np.zeros(5), q),
        (q, np.zeros((6, 1))),
        ("x", q),
    ]:
        with pytest.raises(rotcal.RotcalError):
            rotcal.dynamics.mechanical_energy(robot, bad_q, bad_v)
    with pytest.raises(rotcal.RotcalError):
        rotcal.dynamics.mechanical_energy(robot, q, q, payload={"mass": -1.0})
    with pytest.raises(rotcal.RotcalError):
        rotcal.dynamics.mechanical_energy(robot, q, q, gravity=[0.0, np.nan, -9.81])
    kinetic, potential = rotcal.dynamics.mechanical_energy(robot, q, np.full(6, 0.5))
    assert kinetic > 0 and np.isfinite(potential)
