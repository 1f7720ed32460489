"""Point clouds (paper section 3.2) on ``(N, 3)`` float arrays in metres.

Filters (:func:`voxel_downsample`, :func:`statistical_outlier_removal`,
:func:`bilateral_filter`), :func:`estimate_normals`, :func:`segment_plane` (RANSAC), triangle
meshes (:class:`TriangleMesh`: STL, procedural parts, sampling), template training
(:class:`Template`) and the pose-estimation pipeline (:func:`estimate_pose`: point-pair-feature
voting and SAC-IA coarse, point-to-plane ICP fine registration, a visibility-aware ranking, the
``success`` self-check and an ambiguity warning), plus synthetic
depth scenes with known ground truth (:func:`render_depth_scene`). Heavy calls run without
the GIL. Scan files: :func:`read_point_cloud` / :func:`write_point_cloud` (PLY ascii and
binary, PCD ascii, binary and binary_compressed; normals, colours, a ``unit`` for mm files).
Templates train on a mesh for a known camera (the paper's ``Template(mesh, camera)``), on the
whole view sphere sized by the part (:meth:`Template.for_part`) or on a model cloud
(:meth:`Template.from_cloud`); they save, load and pickle. Training finds the part's rotational
symmetries (:attr:`Template.symmetry`: a finite group, or a continuous axis and its flip), and a
:class:`Registration` lists the poses equivalent to the one it reports
(:attr:`Registration.equivalent_poses`, :attr:`Registration.symmetry_axis`).
"""

from ._rotcal import (
    Registration,
    Template,
    TriangleMesh,
    bilateral_filter,
    estimate_normals,
    estimate_pose,
    read_point_cloud,
    render_depth_scene,
    resting_pose,
    segment_plane,
    statistical_outlier_removal,
    tilted_camera_pose,
    voxel_downsample,
    write_point_cloud,
)

__all__ = [
    "Registration",
    "Template",
    "TriangleMesh",
    "bilateral_filter",
    "estimate_normals",
    "estimate_pose",
    "read_point_cloud",
    "render_depth_scene",
    "resting_pose",
    "segment_plane",
    "statistical_outlier_removal",
    "tilted_camera_pose",
    "voxel_downsample",
    "write_point_cloud",
]
