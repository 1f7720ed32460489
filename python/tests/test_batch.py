"""Batch dynamics and kinematics: bit for bit the single-sample functions (in this process and
with RAYON_NUM_THREADS=1 and 2 in fresh ones), Pinocchio to 1e-9 on example-robot-data's UR5
and Panda, and clear errors for bad input and bad ``out=`` arrays."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import rotcal
from reference_math import erd_robots
from rotcal import RotcalError, dynamics

PAYLOAD = {"mass": 1.5, "com": [0.01, 0.0, 0.05], "inertia": np.diag([0.004, 0.005, 0.003])}
SETTINGS = {"payload": PAYLOAD, "gravity": [0.3, -0.2, -9.7], "friction": True, "tcp_wrench": [2, -1, 3, 0.1, 0.2, -0.3]}


def states(robot: rotcal.Robot, rows: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    lo, hi = np.maximum(robot.lower_limits, -np.pi), np.minimum(robot.upper_limits, np.pi)
    q = rng.uniform(lo, hi, size=(rows, robot.dof))
    return q, rng.normal(size=(rows, robot.dof)), rng.normal(scale=5.0, size=(rows, robot.dof))


def batches(robot: rotcal.Robot, q: np.ndarray, v: np.ndarray, a: np.ndarray, frame: str) -> dict[str, np.ndarray]:
    out = {}
    for label, kw in (("plain", {}), ("loaded", SETTINGS)):
        out[f"rnea {label}"] = dynamics.rnea_batch(robot, q, v, a, **kw)
        for method in ("cholesky", "aba"):
            out[f"fd {method} {label}"] = dynamics.forward_dynamics_batch(robot, q, v, a, method=method, **kw)
        out[f"gravity {label}"] = dynamics.gravity_batch(robot, q, gravity=kw.get("gravity"), payload=kw.get("payload"))
        out[f"mass {label}"] = dynamics.mass_matrix_batch(robot, q, payload=kw.get("payload"))
    for axes in ("world", "local"):
        out[f"jacobian {axes}"] = robot.jacobian_batch(q, frame=axes)
        out[f"frame jacobian {axes}"] = robot.frame_jacobian_batch(q, frame, frame=axes)
    out["fk"] = robot.fk_batch(q)
    return out


def singles(robot: rotcal.Robot, q: np.ndarray, v: np.ndarray, a: np.ndarray, frame: str) -> dict[str, np.ndarray]:
    out = {}
    rows = list(zip(q, v, a))
    for label, kw in (("plain", {}), ("loaded", SETTINGS)):
        out[f"rnea {label}"] = np.stack([dynamics.rnea(robot, *r, **kw) for r in rows])
        for method in ("cholesky", "aba"):
            out[f"fd {method} {label}"] = np.stack([dynamics.forward_dynamics(robot, *r, method=method, **kw) for r in rows])
        g = [dynamics.gravity_torque(robot, x, gravity=kw.get("gravity"), payload=kw.get("payload")) for x in q]
        out[f"gravity {label}"] = np.stack(g)
        out[f"mass {label}"] = np.stack([dynamics.mass_matrix(robot, x, payload=kw.get("payload")) for x in q])
    for axes in ("world", "local"):
        out[f"jacobian {axes}"] = np.stack([robot.jacobian(x, frame=axes) for x in q])
        out[f"frame jacobian {axes}"] = np.stack([robot.frame_jacobian(x, frame, frame=axes) for x in q])
    out["fk"] = np.stack([robot.fk(x) for x in q])
    return out


def test_batches_equal_single_samples_bit_for_bit(robot: rotcal.Robot) -> None:
    # 300 rows: several of the core's parallel chunks and a partial last one.
    q, v, a = states(robot, 300, 1)
    frame = robot.frame_names[3]
    got, want = batches(robot, q, v, a, frame), singles(robot, q, v, a, frame)
    assert got.keys() == want.keys()
    for key in want:
        assert got[key].shape == want[key].shape, key
        assert np.array_equal(got[key].view(np.uint64), want[key].view(np.uint64)), key


def test_thread_count_does_not_change_results(tmp_path: Path) -> None:
    script = textwrap.dedent(
        """
        import sys
        import numpy as np
        import rotcal
        from rotcal import dynamics
        robot = rotcal.robots.rotcal6()
        rng = np.random.default_rng(7)
        q, v, a = (rng.uniform(-2, 2, size=(5000, 6)) for _ in range(3))
        np.savez(sys.argv[1],
                 tau=dynamics.rnea_batch(robot, q, v, a, friction=True),
                 m=dynamics.mass_matrix_batch(robot, q),
                 qdd=dynamics.forward_dynamics_batch(robot, q, v, a, method="aba"),
                 j=robot.jacobian_batch(q))
        """
    )
    results = []
    for threads in ("1", "2"):
        path = tmp_path / f"t{threads}.npz"
        env = dict(os.environ, RAYON_NUM_THREADS=threads)
        subprocess.run([sys.executable, "-c", script, str(path)], env=env, check=True, timeout=60)
        results.append(np.load(path))
    one, two = results
    for key in one.files:
        assert np.array_equal(one[key].view(np.uint64), two[key].view(np.uint64)), key


def test_out_is_written_and_returned(robot: rotcal.Robot) -> None:
    q, v, a = states(robot, 70, 2)
    out = np.full((70, 6), np.nan)
    assert dynamics.rnea_batch(robot, q, v, a, out=out) is out
    np.testing.assert_array_equal(out, dynamics.rnea_batch(robot, q, v, a))
    m = np.full((70, 6, 6), np.nan)
    assert dynamics.mass_matrix_batch(robot, q, out=m) is m
    j = np.full((70, 6, 6), np.nan)
    assert robot.jacobian_batch(q, out=j) is j
    np.testing.assert_array_equal(j, robot.jacobian_batch(q))
    # Non-contiguous and Fortran-ordered inputs are read in the right order.
    qf, vf, af = (np.asfortranarray(x) for x in (q, v, a))
    np.testing.assert_array_equal(dynamics.rnea_batch(robot, qf, vf, af), out)
    np.testing.assert_array_equal(dynamics.rnea_batch(robot, q[::-1], v[::-1], a[::-1]), out[::-1])
    assert dynamics.gravity_batch(robot, np.zeros((0, 6))).shape == (0, 6)


def test_bad_batch_input_is_a_clear_error(robot: rotcal.Robot) -> None:
    q, v, a = states(robot, 20, 3)
    with pytest.raises(RotcalError, match=r"q: expected shape \(N, 6\), got \(20, 5\)"):
        dynamics.rnea_batch(robot, q[:, :5], v, a)
    with pytest.raises(RotcalError, match=r"v: expected shape \(20, 6\) like q, got \(19, 6\)"):
        dynamics.rnea_batch(robot, q, v[:19], a)
    with pytest.raises(RotcalError, match=r"expected shape \(N, 6\), got \(6,\)"):
        dynamics.gravity_batch(robot, q[0])
    bad = v.copy()
    bad[4, 2] = np.nan
    with pytest.raises(RotcalError, match="sample 4, column 2"):
        dynamics.forward_dynamics_batch(robot, q, bad, a)
    with pytest.raises(RotcalError, match="sample 4, column 2"):
        robot.jacobian_batch(np.where(np.isnan(bad), np.nan, q))
    with pytest.raises(RotcalError, match="method"):
        dynamics.forward_dynamics_batch(robot, q, v, a, method="euler")
    with pytest.raises(RotcalError, match="unknown key"):
        dynamics.mass_matrix_batch(robot, q, payload={"mass": 1.0, "centre": [0, 0, 0]})
    with pytest.raises(RotcalError, match="unknown frame"):
        robot.frame_jacobian_batch(q, "no_such_link")


def test_bad_out_is_a_clear_error(robot: rotcal.Robot) -> None:
    q, v, a = states(robot, 20, 4)
    with pytest.raises(RotcalError, match="dtype float32"):
        dynamics.rnea_batch(robot, q, v, a, out=np.empty((20, 6), np.float32))
    with pytest.raises(RotcalError, match=r"shape \(20, 6\), got \(20, 5\)"):
        dynamics.rnea_batch(robot, q, v, a, out=np.empty((20, 5)))
    with pytest.raises(RotcalError, match=r"shape \(20, 6, 6\), got \(20, 36\)"):
        dynamics.mass_matrix_batch(robot, q, out=np.empty((20, 36)))
    # Fortran order (strides of a transposed layout) and strided views are refused.
    with pytest.raises(RotcalError, match="C-contiguous"):
        dynamics.rnea_batch(robot, q, v, a, out=np.asfortranarray(np.empty((20, 6))))
    with pytest.raises(RotcalError, match="C-contiguous"):
        dynamics.gravity_batch(robot, q, out=np.empty((40, 6))[::2])
    with pytest.raises(RotcalError, match="C-contiguous"):
        robot.jacobian_batch(q, out=np.empty((20, 6, 6), order="F"))
    frozen = np.empty((20, 6))
    frozen.flags.writeable = False
    with pytest.raises(RotcalError, match="writeable"):
        dynamics.gravity_batch(robot, q, out=frozen)
    with pytest.raises(RotcalError, match="float64 array"):
        dynamics.rnea_batch(robot, q, v, a, out=[[0.0] * 6] * 20)  # type: ignore[arg-type]
    # The output may not be one of the inputs.
    with pytest.raises(RotcalError, match="out"):
        dynamics.rnea_batch(robot, q, v, a, out=q)


# --- Pinocchio, from PyPI, on example-robot-data's own URDFs ----------------------------------


ERD_URDFS = {"ur5": "ur_description/urdf/ur5_robot.urdf", "panda": "panda_description/urdf/panda.urdf"}


def pinocchio_pair(name: str) -> tuple[rotcal.Robot, object, object, list[int]]:
    pin = pytest.importorskip("pinocchio")
    urdf = erd_robots() / ERD_URDFS[name]
    model = pin.buildModelFromUrdf(str(urdf))
    robot = rotcal.Robot.from_urdf(urdf, package_dirs=[urdf.parents[2]], skip_missing_meshes=True)
    names = [model.names[i] for i in range(1, model.njoints)]
    if sorted(names) != sorted(robot.joint_names):
        pytest.skip(f"{name}: Pinocchio joints {names} differ from rotcal's {robot.joint_names}")
    order = [names.index(n) for n in robot.joint_names]
    return robot, pin, model, order


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_batches_agree_with_pinocchio(name: str) -> None:
    robot, pin, model, order = pinocchio_pair(name)
    data = model.createData()
    q, v, a = states(robot, 40, 5)
    tau = dynamics.rnea_batch(robot, q, v, a)
    m = dynamics.mass_matrix_batch(robot, q)
    g = dynamics.gravity_batch(robot, q)
    qdd = {k: dynamics.forward_dynamics_batch(robot, q, v, tau, method=k) for k in ("cholesky", "aba")}
    frame = robot.tip
    jac = robot.frame_jacobian_batch(q, frame)
    fid = model.getFrameId(frame)
    inv = np.argsort(order)  # pinocchio index -> rotcal index

    def tol(ref: np.ndarray) -> np.ndarray:
        return 1e-9 * np.maximum(1.0, np.abs(ref))

    for k in range(len(q)):
        qp, vp, ap = (x[k][inv] for x in (q, v, a))
        t_ref = pin.rnea(model, data, qp, vp, ap)[order]
        assert np.all(np.abs(tau[k] - t_ref) <= tol(t_ref))
        m_ref = pin.crba(model, data, qp)
        m_ref = np.triu(m_ref) + np.triu(m_ref, 1).T
        m_ref = m_ref[np.ix_(order, order)]
        assert np.all(np.abs(m[k] - m_ref) <= tol(m_ref))
        g_ref = pin.computeGeneralizedGravity(model, data, qp)[order]
        assert np.all(np.abs(g[k] - g_ref) <= tol(g_ref))
        a_ref = pin.aba(model, data, qp, vp, tau[k][inv])[order]
        for method, got in qdd.items():
            assert np.all(np.abs(got[k] - a_ref) <= tol(a_ref)), method
        j_ref = pin.computeFrameJacobian(model, data, qp, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:, order]
        assert np.all(np.abs(jac[k] - j_ref) <= tol(j_ref))


def test_pickle_round_trip_keeps_every_result(robot: rotcal.Robot) -> None:
    import pickle

    tooled = robot.with_tool(np.array([[1, 0, 0, 0.01], [0, 1, 0, 0], [0, 0, 1, 0.12], [0, 0, 0, 1.0]]))
    back = pickle.loads(pickle.dumps(tooled))
    assert isinstance(back, rotcal.Robot) and back.joint_names == tooled.joint_names
    q, v, a = states(robot, 50, 6)
    frame = robot.frame_names[3]
    got, want = batches(back, q, v, a, frame), batches(tooled, q, v, a, frame)
    for key in want:
        assert np.array_equal(got[key].view(np.uint64), want[key].view(np.uint64)), key
    with pytest.raises(RotcalError, match="robot state"):
        rotcal.Robot.from_state("name = 1")
