"""A torque, mass-matrix and Jacobian dataset computed on a Dask cluster: the samples are cut
into blocks, each block goes to a worker process with the (pickled) robot, and each worker
runs rotcal's batch functions on its block. The result equals the single-process one bit
for bit, because every sample's value depends on that sample alone.

    python examples/dask_batch.py [--samples 200000] [--blocks 8] [--workers 2] [--quick]

Needs `dask[distributed]` (PyPI). On a real cluster, replace the LocalCluster by the address
of a scheduler: `Client("tcp://scheduler:8786")`.
"""

from __future__ import annotations

import argparse

import numpy as np

import rotcal
from rotcal import dynamics


def dataset(robot: rotcal.Robot, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> dict[str, np.ndarray]:
    """Inverse dynamics, mass matrices, accelerations (ABA) and TCP Jacobians of one block."""
    tau = dynamics.rnea_batch(robot, q, v, a)
    return {
        "tau": tau,
        "mass": dynamics.mass_matrix_batch(robot, q),
        "qdd": dynamics.forward_dynamics_batch(robot, q, v, tau, method="aba"),
        "jacobian": robot.jacobian_batch(q),
    }


def on_cluster(client: object, robot: rotcal.Robot, q: np.ndarray, v: np.ndarray, a: np.ndarray, blocks: int) -> dict[str, np.ndarray]:
    """`dataset` over `blocks` blocks of rows on the cluster of `client`, reassembled in order."""
    shared = client.scatter(robot, broadcast=True)  # type: ignore[attr-defined]
    parts = [np.array_split(x, blocks) for x in (q, v, a)]
    futures = [client.submit(dataset, shared, *block) for block in zip(*parts)]  # type: ignore[attr-defined]
    results = client.gather(futures)  # type: ignore[attr-defined]
    return {key: np.concatenate([r[key] for r in results]) for key in results[0]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=200_000)
    parser.add_argument("--blocks", type=int, default=8)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--quick", action="store_true", help="10,000 samples (for the tests)")
    args = parser.parse_args()
    samples = 10_000 if args.quick else args.samples

    from dask.distributed import Client, LocalCluster

    robot = rotcal.robots.rotcal6()
    rng = np.random.default_rng(0)
    q = rng.uniform(robot.lower_limits, robot.upper_limits, size=(samples, robot.dof))
    v, a = rng.normal(size=(2, samples, robot.dof))
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, Client(cluster) as client:
        distributed = on_cluster(client, robot, q, v, a, args.blocks)
    local = dataset(robot, q, v, a)
    for key, value in local.items():
        same = np.array_equal(value.view(np.uint64), distributed[key].view(np.uint64))
        print(f"{key:9s} {str(value.shape):16s} equal to the single-process result: {same}")
        if not same:
            raise SystemExit(f"{key}: the cluster's result differs")
    print(f"{samples} samples on {args.workers} worker processes in {args.blocks} blocks: all equal")


if __name__ == "__main__":
    main()
