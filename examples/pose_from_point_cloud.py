"""Estimate a part's pose from a depth camera's point cloud (the paper's section 3.2).

    python3 examples/pose_from_point_cloud.py [--quick]

A box with a bore lies on a table at a random yaw, seen by a tilted depth camera with noise;
the template is trained once from the part's mesh, then each scene is filtered, the table
plane removed and the part registered (FPFH + SAC-IA coarse, point-to-plane ICP fine). The
estimate is compared with the rendered truth, and the filters are shown on their own.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from rotcal.calib import Camera
from rotcal import pointcloud as pc


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="two scenes instead of five")
    args = parser.parse_args(argv)

    camera = Camera(500.0, 500.0, 127.5, 99.5, 256, 200)
    tilt = np.radians(35.0)
    part = pc.TriangleMesh.box_with_bore([0.08, 0.06, 0.03], (0.018, 0.01), 0.01, 0.02)
    template = pc.Template(part, camera, distance=0.5, tilt=tilt)
    print(f"template: {len(template.feature_points)} feature points from {part}")
    world_camera = pc.tilted_camera_pose(0.5, tilt)

    rng = np.random.default_rng(3)
    for k in range(2 if args.quick else 5):
        yaw = rng.uniform(-np.pi, np.pi)
        rz = np.array([[np.cos(yaw), -np.sin(yaw), 0.0], [np.sin(yaw), np.cos(yaw), 0.0], [0.0, 0.0, 1.0]])
        world_part = pc.resting_pose(part, rz, rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02))
        points, _ = pc.render_depth_scene(camera, world_camera, [(part, world_part)], table=(0.5, 0.5), depth_noise=3e-4, seed=k)
        reg = pc.estimate_pose(points, template, seed=k)
        truth = np.linalg.inv(world_camera) @ world_part
        dp = 1e3 * np.linalg.norm(reg.pose[:3, 3] - truth[:3, 3])
        dr = np.degrees(np.arccos(np.clip((np.trace(reg.pose[:3, :3].T @ truth[:3, :3]) - 1) / 2, -1, 1)))
        warn = "  (ambiguous!)" if reg.ambiguity is not None else ""
        print(f"scene {k}: {len(points)} points, yaw {np.degrees(yaw):7.1f} deg -> error {dp:.3f} mm, {dr:.3f} deg, "
              f"fitness {reg.fitness:.3f}, RMSE {1e3 * reg.inlier_rmse:.3f} mm{warn}")

    # The building blocks on their own.
    down = pc.voxel_downsample(points, 0.004)
    plane = pc.segment_plane(down, threshold=1.5e-3)
    objects = down[plane["outliers"]]
    kept, _ = pc.statistical_outlier_removal(objects, k=8)
    normals = pc.estimate_normals(kept, k=10)
    print(f"filters: {len(points)} -> voxel {len(down)} -> off the table {len(objects)} -> "
          f"outliers removed {len(kept)}; table normal {np.round(plane['normal'], 3)}, "
          f"mean normal z {normals[:, 2].mean():.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
