"""Controllers and closed-loop simulation through the Python API (rotcal.control).

Expected values come from the control laws written out here, from the dynamics bindings
(rnea, gravity) as an independent path, and from the reference trajectory itself.
"""

from __future__ import annotations

import numpy as np
import pytest

import rotcal
from rotcal import RotcalError
from rotcal.control import ComputedTorque, JointTrajectory, Pid, compare_tracking, simulate, tracking_experiment


def test_pid_step_is_the_control_law() -> None:
    kp, ki, kd = np.array([100.0, 50.0]), np.array([10.0, 0.0]), np.array([2.0, 1.0])
    pid = Pid(kp, ki, kd, torque_limit=[1e6, 1e6])
    q, v, q_ref, v_ref, dt = np.array([0.1, -0.2]), np.array([0.5, 0.0]), np.array([0.3, 0.1]), np.array([1.0, 0.0]), 0.01
    tau = pid.torque(q, v, q_ref, v_ref, dt=dt)
    e, de = q_ref - q, v_ref - v
    np.testing.assert_allclose(tau, kp * e + ki * (e * dt) + kd * de, rtol=1e-14)
    np.testing.assert_allclose(pid.integral, e * dt, rtol=1e-14)
    pid.reset()
    np.testing.assert_array_equal(pid.integral, [0.0, 0.0])


def test_pid_clamps_and_does_not_wind_up() -> None:
    pid = Pid(100.0, 50.0, 1.0, torque_limit=10.0, dof=1)
    for _ in range(500):
        tau = pid.torque([0.0], [0.0], [1.0])
    assert tau[0] == 10.0
    # Saturated in the direction of the error the whole time: nothing integrated.
    assert pid.integral[0] == 0.0
    bounded = Pid(0.0, 1.0, 0.0, integral_limit=0.002, dof=1)
    for _ in range(10):
        bounded.torque([0.0], [0.0], [1.0], dt=1e-3)
    assert bounded.integral[0] == pytest.approx(0.002)


def test_computed_torque_at_rest_is_gravity_and_follows_rnea(robot: rotcal.Robot) -> None:
    payload = {"mass": 2.0, "com": [0.0, 0.0, 0.05]}
    ctc = ComputedTorque(robot, 400.0, 40.0, payload=payload, torque_limit=1e9)
    q = np.array([0.2, -0.3, 0.4, 0.1, 0.5, -0.2])
    np.testing.assert_allclose(ctc.torque(q, np.zeros(6), q), rotcal.dynamics.gravity_torque(robot, q, payload=payload), atol=1e-9)
    v = np.full(6, 0.3)
    q_ref, v_ref, a_ref = q + 0.01, v - 0.02, np.full(6, 0.5)
    commanded = a_ref + 40.0 * (v_ref - v) + 400.0 * (q_ref - q)
    expected = rotcal.dynamics.rnea(robot, q, v, commanded, payload=payload)
    np.testing.assert_allclose(ctc.torque(q, v, q_ref, v_ref, a_ref), expected, rtol=1e-12, atol=1e-9)
    # The default torque limits are the model's effort limits.
    clamped = ComputedTorque(robot, 1e6, 0.0).torque(q, np.zeros(6), q + 1.0)
    np.testing.assert_allclose(np.abs(clamped), robot.effort_limits)


def test_joint_trajectory_passes_through_its_samples_at_rest_at_the_ends() -> None:
    times = np.array([0.0, 0.5, 1.2, 2.0])
    pos = np.array([[0.0, 1.0], [0.4, 0.8], [0.1, -0.3], [0.2, 0.0]])
    traj = JointTrajectory(times, pos)
    q, v, a = traj.sample(times)
    np.testing.assert_allclose(q, pos, atol=1e-12)
    assert np.abs(v[[0, -1]]).max() < 1e-12
    # Velocity is the derivative of position.
    t, h = np.array([0.3, 0.9, 1.6]), 1e-6
    qp, qm = traj.sample(t + h)[0], traj.sample(t - h)[0]
    np.testing.assert_allclose((qp - qm) / (2 * h), traj.sample(t)[1], atol=1e-6)
    with pytest.raises(RotcalError, match="increase strictly"):
        JointTrajectory([0.0, 0.0], [[0.0], [1.0]])
    with pytest.raises(RotcalError, match="rows"):
        JointTrajectory([0.0, 1.0, 2.0], [[0.0], [1.0]])


def _reference(robot: rotcal.Robot) -> JointTrajectory:
    q0 = np.zeros(robot.dof)
    return JointTrajectory([0.0, 0.6, 1.2], [q0, q0 + 0.3, q0])


def test_simulate_time_series_shapes_and_errors(robot: rotcal.Robot) -> None:
    ref = _reference(robot)
    run = simulate(robot, ComputedTorque(robot, 400.0, 40.0), ref, step=2e-3, settle_time=0.1)
    k = round((1.2 + 0.1) / 2e-3) + 1
    assert len(run) == k and run.q.shape == (k, 6) and run.tau.shape == (k, 6) and run.time.shape == (k,)
    np.testing.assert_allclose(run.time, np.arange(k) * 2e-3, atol=1e-12)
    # The error series is the reference minus the true state.
    np.testing.assert_allclose(run.error, ref.sample(run.time)[0] - run.q, atol=1e-12)
    # An exact model and no noise: computed torque tracks to well under a milliradian.
    assert run.summary().max_error.max() < 1e-3
    assert run.controller == "CTC" and run.joint_names == robot.joint_names


def test_model_mismatch_and_noise(robot: rotcal.Robot) -> None:
    ref = _reference(robot)
    true_payload = {"mass": 5.0, "com": [0.0, 0.0, 0.1]}
    exact = ComputedTorque(robot, 100.0, 20.0, payload=true_payload)
    wrong = ComputedTorque(robot, 100.0, 20.0)
    run_exact = simulate(robot, exact, ref, step=2e-3, payload=true_payload)
    run_wrong = simulate(robot, wrong, ref, step=2e-3, payload=true_payload)
    assert run_wrong.summary().max_error.max() > 5 * run_exact.summary().max_error.max()
    cmp = compare_tracking(run_exact, run_wrong)
    assert np.all(cmp.max_reduction_percent > 0) and "joint_1" in str(cmp)
    a = simulate(robot, exact, ref, step=2e-3, payload=true_payload, noise_q=1e-4, seed=3)
    b = simulate(robot, exact, ref, step=2e-3, payload=true_payload, noise_q=1e-4, seed=3)
    c = simulate(robot, exact, ref, step=2e-3, payload=true_payload, noise_q=1e-4, seed=4)
    np.testing.assert_array_equal(a.q, b.q)
    assert not np.array_equal(a.q, c.q)


def test_simulate_a_time_optimal_trajectory(robot: rotcal.Robot) -> None:
    waypoints = np.array([np.zeros(6), np.full(6, 0.4), np.full(6, 0.1)])
    traj = rotcal.plan.time_optimal(robot, waypoints, acceleration=5.0, samples=40)
    run = simulate(robot, ComputedTorque(robot, 400.0, 40.0), traj, step=2e-3)
    assert run.time[-1] == pytest.approx(traj.duration, abs=2e-3)
    assert np.abs(run.error).max() < 1e-3
    spline = JointTrajectory.from_trajectory(traj)
    np.testing.assert_allclose(spline.sample(traj.times)[0], traj.positions, atol=1e-12)


def test_paper_experiment_ctc_beats_pid() -> None:
    e = tracking_experiment(settle_time=0.2)
    cmp = e["comparison"]
    # The paper's Table 7 claim: computed torque reduces the maximum error on every joint.
    assert np.all(cmp.max_reduction_percent > 0)
    assert cmp.candidate.controller == "CTC" and cmp.baseline.controller == "PID"
    assert e["ctc"].q.shape == e["pid"].q.shape


def test_bad_simulation_input(robot: rotcal.Robot) -> None:
    ref = _reference(robot)
    ctc = ComputedTorque(robot, 1.0, 1.0)
    with pytest.raises(RotcalError, match="integrator"):
        simulate(robot, ctc, ref, integrator="rk45")  # type: ignore[arg-type]
    with pytest.raises(RotcalError, match="controller"):
        simulate(robot, "pid", ref)  # type: ignore[arg-type]
    with pytest.raises(RotcalError, match="joints"):
        simulate(robot, Pid(1.0, 0.0, 0.0, dof=2), ref)
    with pytest.raises(RotcalError, match="number of joints"):
        Pid(1.0, 0.0, 0.0)
    with pytest.raises(RotcalError, match="negative"):
        Pid([-1.0, 1.0], 0.0, 0.0)
    with pytest.raises(RotcalError, match="step"):
        simulate(robot, ctc, ref, step=0.0)
    with pytest.raises(RotcalError, match="expected 6 values"):
        ctc.torque(np.zeros(5), np.zeros(6), np.zeros(6))


def test_simulations_from_threads_share_a_controller(robot: rotcal.Robot) -> None:
    """Two threads simulating with one controller take turns (no deadlock) and, since each
    run starts by resetting the controller, get the same result as a run alone."""
    import threading

    ref = _reference(robot)
    ctc = ComputedTorque(robot, 400.0, 40.0, 100.0)
    alone = simulate(robot, ctc, ref, step=2e-3, noise_q=1e-4, seed=5).q
    results: list[np.ndarray] = []
    threads = [
        threading.Thread(target=lambda: results.append(simulate(robot, ctc, ref, step=2e-3, noise_q=1e-4, seed=5).q))
        for _ in range(3)
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=60)
    assert len(results) == 3
    for r in results:
        np.testing.assert_array_equal(r, alone)
