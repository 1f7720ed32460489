"""rotcal's pose estimation beside Open3D's FPFH + RANSAC + point-to-plane ICP pipeline on
the same seeded scenes (pose_scenes.py), in one run.

Usage: python scripts/compare/pose_vs_open3d.py [--shared ../shared] [--count 24]
       [--seeds 5] [--json out.json]

A result is right within 2 deg / 2 mm (symmetry-aware for the disc). rotcal runs with its
defaults (Template.for_part, estimate_pose); Open3D with its tutorial's global registration
on voxel = the part-sized feature voxel of rotcal (the same scale rule for both), its support
plane removed first. Seed dependence: rotcal reruns every scene with seeds 0..seeds-1 and
counts the scenes where every seed gives the same verdict and pose (within 0.5 deg / 0.5 mm).
Times are wall-clock per scene; set OMP_NUM_THREADS=1 (and RAYON_NUM_THREADS=1) for single-core
figures. Each side's model preparation is done once per part and timed apart: rotcal's template
training, Open3D's model down-sampling, normals and FPFH.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from pose_scenes import make_scenes, pose_error  # noqa: E402

from rotcal.pointcloud import Template, estimate_pose  # noqa: E402

MAX_DEG, MAX_M = 2.0, 2e-3


def open3d_model(o3d, model_pts: np.ndarray, model_nrm: np.ndarray, voxel: float):
    """Open3D's model side, prepared once per part (as rotcal trains its template once): the
    sampled model with normals, its voxel-down-sampled cloud and that cloud's FPFH."""
    reg = o3d.pipelines.registration
    model = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(model_pts))
    model.normals = o3d.utility.Vector3dVector(model_nrm)
    md = model.voxel_down_sample(voxel)
    md.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2 * voxel, max_nn=30))
    mf = reg.compute_fpfh_feature(md, o3d.geometry.KDTreeSearchParamHybrid(radius=5 * voxel, max_nn=100))
    return model, md, mf


def open3d_pose(o3d, scene_pts: np.ndarray, prepared, voxel: float, seed: int) -> np.ndarray:
    """Open3D's global registration (tutorial settings at ``voxel``) then point-to-plane ICP,
    against a model from :func:`open3d_model`."""
    reg = o3d.pipelines.registration
    model, md, mf = prepared
    o3d.utility.random.seed(seed)
    scene = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(scene_pts))
    _, inl = scene.segment_plane(distance_threshold=max(1.5e-3, 0.3 * voxel), ransac_n=3, num_iterations=200)
    scene = scene.select_by_index(inl, invert=True)
    sd = scene.voxel_down_sample(voxel)
    sd.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2 * voxel, max_nn=30))
    sd.orient_normals_towards_camera_location(np.zeros(3))
    sf = reg.compute_fpfh_feature(sd, o3d.geometry.KDTreeSearchParamHybrid(radius=5 * voxel, max_nn=100))
    d = 1.5 * voxel
    coarse = reg.registration_ransac_based_on_feature_matching(
        md, sd, mf, sf, True, d,
        reg.TransformationEstimationPointToPoint(False), 3,
        [reg.CorrespondenceCheckerBasedOnEdgeLength(0.9), reg.CorrespondenceCheckerBasedOnDistance(d)],
        reg.RANSACConvergenceCriteria(100000, 0.999),
    )
    scene.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2 * voxel, max_nn=30))
    fine = reg.registration_icp(model, scene, 0.4 * voxel, coarse.transformation, reg.TransformationEstimationPointToPlane())
    return np.asarray(fine.transformation)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--shared", type=Path, default=Path(__file__).resolve().parents[3] / "shared")
    ap.add_argument("--count", type=int, default=24)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--no-open3d", action="store_true")
    ap.add_argument("--json", type=Path)
    a = ap.parse_args()
    try:
        scenes = make_scenes(a.shared, a.count)
    except FileNotFoundError as e:
        print(f"skipped: {e}")
        return 0
    o3d = None
    if not a.no_open3d:
        from open3d_import import import_open3d

        o3d = import_open3d()
    templates: dict[str, tuple[Template, float]] = {}
    open3d_models: dict[str, tuple[object, float]] = {}
    rows = []
    for s in scenes:
        if s.part not in templates:
            t0 = time.perf_counter()
            templates[s.part] = (Template.for_part(s.mesh), time.perf_counter() - t0)
        tpl, _ = templates[s.part]
        t0 = time.perf_counter()
        reg = estimate_pose(s.points, tpl, seed=0)
        t_rot = time.perf_counter() - t0
        dp, dr = pose_error(reg.pose, s.truth, s.symmetric_axis)
        ok = dp <= MAX_M and dr <= MAX_DEG
        same = True
        for seed in range(1, a.seeds):
            r = estimate_pose(s.points, tpl, seed=seed)
            q, w = pose_error(r.pose, reg.pose, s.symmetric_axis)
            same &= r.success == reg.success and q <= 0.5e-3 and w <= 0.5
        row = {
            "scene": s.name, "points": len(s.points), "occlusion": round(s.occlusion, 3), "distractors": s.distractors,
            "rotcal_ok": ok, "rotcal_success_flag": reg.success, "rotcal_mm": dp * 1e3, "rotcal_deg": dr,
            "rotcal_s": t_rot, "rotcal_seed_stable": same,
        }
        if o3d is not None:
            voxel = 0.048 * tpl.diameter / 1.04403
            if s.part not in open3d_models:
                pts, nrm = s.mesh.sample(20000, seed=0)
                t0 = time.perf_counter()
                open3d_models[s.part] = (open3d_model(o3d, pts, nrm, voxel), time.perf_counter() - t0)
            t0 = time.perf_counter()
            p = open3d_pose(o3d, s.points, open3d_models[s.part][0], voxel, 0)
            row["open3d_s"] = time.perf_counter() - t0
            q, w = pose_error(p, s.truth, s.symmetric_axis)
            row.update(open3d_ok=q <= MAX_M and w <= MAX_DEG, open3d_mm=q * 1e3, open3d_deg=w)
        rows.append(row)
        print(" ".join(f"{k}={v:.3f}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items()), flush=True)
    n = len(rows)
    rot_ok = sum(r["rotcal_ok"] for r in rows)
    flag_honest = sum(r["rotcal_ok"] or not r["rotcal_success_flag"] for r in rows)
    stable = sum(r["rotcal_seed_stable"] for r in rows)
    med_rot = float(np.median([r["rotcal_s"] for r in rows]))
    summary = {
        "scenes": n, "rotcal_right": rot_ok, "rotcal_flag_honest": flag_honest, "rotcal_seed_stable": stable,
        "rotcal_median_s": med_rot,
        "training_s_median": float(np.median([t for _, t in templates.values()])),
        "median_points": float(np.median([r["points"] for r in rows])),
    }
    if o3d is not None:
        med_o3d = float(np.median([r["open3d_s"] for r in rows]))
        summary.update(
            open3d_right=sum(r["open3d_ok"] for r in rows), open3d_median_s=med_o3d, time_ratio=med_o3d / med_rot,
            open3d_model_s_median=float(np.median([t for _, t in open3d_models.values()])),
        )
    print(json.dumps(summary, indent=1))
    if a.json:
        a.json.write_text(json.dumps({"summary": summary, "rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
