"""Dynamics through the Python API: Pinocchio references and physical properties."""

from __future__ import annotations

import numpy as np
import pytest
from test_reference import URDFS, load

import rotcal
from rotcal import dynamics


@pytest.mark.parametrize("name", sorted(URDFS))
def test_dynamics_match_pinocchio(name: str) -> None:
    robot, reference = load(name)
    names = reference["joint_names"]
    order = [names.index(n) for n in robot.joint_names]
    for sample in reference["samples"][:20]:
        q, v, a = (np.asarray(sample[k])[order] for k in ("q", "v", "a"))
        tol = lambda ref: 1e-9 * np.maximum(1.0, np.abs(ref))  # noqa: E731
        tau = np.asarray(sample["tau"])[order]
        assert np.all(np.abs(dynamics.rnea(robot, q, v, a) - tau) <= tol(tau))
        m_ref = np.asarray(sample["M"])[np.ix_(order, order)]
        assert np.all(np.abs(dynamics.mass_matrix(robot, q) - m_ref) <= tol(m_ref))
        g = np.asarray(sample["g"])[order]
        assert np.all(np.abs(dynamics.gravity_torque(robot, q) - g) <= tol(g))
        tau_fd = np.asarray(sample["tau_fd"])[order]
        qdd = np.asarray(sample["qdd"])[order]
        for method in ("cholesky", "aba"):
            got = dynamics.forward_dynamics(robot, q, v, tau_fd, method=method)
            assert np.all(np.abs(got - qdd) <= tol(qdd)), method


def test_properties_on_rotcal6(robot: rotcal.Robot, configs: np.ndarray) -> None:
    rng = np.random.default_rng(2)
    payload = {"mass": 3.0, "com": [0.0, 0.0, 0.07], "inertia": np.diag([0.004, 0.004, 0.003])}
    for q in configs[:10]:
        v, a = rng.normal(size=6), rng.normal(size=6)
        m = dynamics.mass_matrix(robot, q, payload=payload)
        np.testing.assert_allclose(m, m.T, atol=1e-12)
        assert np.all(np.linalg.eigvalsh(m) > 0)
        tau = dynamics.rnea(robot, q, v, a, payload=payload)
        h = dynamics.nonlinear_effects(robot, q, v, payload=payload)
        np.testing.assert_allclose(tau, m @ a + h, atol=1e-9)
        c = dynamics.coriolis_matrix(robot, q, v, payload=payload)
        g = dynamics.gravity_torque(robot, q, payload=payload)
        np.testing.assert_allclose(c @ v + g, h, atol=1e-9)
        qdd = dynamics.forward_dynamics(robot, q, v, tau, payload=payload)
        np.testing.assert_allclose(qdd, a, atol=1e-8)
    # Zero gravity: no gravity torque; a payload adds torque.
    q = configs[0]
    np.testing.assert_allclose(dynamics.gravity_torque(robot, q, gravity=[0, 0, 0]), 0.0, atol=1e-15)
    heavier = dynamics.gravity_torque(robot, q, payload=payload)
    assert np.abs(heavier - dynamics.gravity_torque(robot, q)).max() > 1.0


def test_dynamics_errors(robot: rotcal.Robot) -> None:
    z = np.zeros(6)
    with pytest.raises(rotcal.RotcalError, match="joint"):
        dynamics.rnea(robot, z[:5], z, z)
    with pytest.raises(rotcal.RotcalError):
        dynamics.rnea(robot, np.full(6, np.nan), z, z)
    with pytest.raises(rotcal.RotcalError, match="negative mass"):
        dynamics.mass_matrix(robot, z, payload={"mass": -1.0})
    with pytest.raises(rotcal.RotcalError, match="unknown key"):
        dynamics.mass_matrix(robot, z, payload={"mass": 1.0, "centre": [0, 0, 0]})
    with pytest.raises(rotcal.RotcalError, match="method"):
        dynamics.forward_dynamics(robot, z, z, z, method="euler")
    with pytest.raises(rotcal.RotcalError, match="6 values"):
        dynamics.rnea(robot, z, z, z, tcp_wrench=[1.0, 2.0])


def test_settings_do_not_leak_between_calls(robot: rotcal.Robot, configs: np.ndarray) -> None:
    q, v, a = configs[0], np.full(6, 0.3), np.full(6, -0.2)
    plain = dynamics.rnea(robot, q, v, a)
    dynamics.rnea(robot, q, v, a, payload={"mass": 5.0}, gravity=[0, 0, -20.0], friction=True, tcp_wrench=[1, 2, 3, 0, 0, 0])
    np.testing.assert_array_equal(dynamics.rnea(robot, q, v, a), plain)
    other = rotcal.robots.rotcal6()
    np.testing.assert_array_equal(dynamics.rnea(other, q, v, a), plain)
