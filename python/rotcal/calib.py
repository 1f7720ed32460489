"""Calibration: the camera model, nine-point (pixel to robot plane), pivot (TCP) and hand-eye.

Units: metres and radians; pixels in image coordinates. Poses are (4, 4) homogeneous
matrices, stacks of poses (N, 4, 4).
"""

from ._rotcal import Camera, NinePointFit, fit_nine_point, hand_eye_calibration, pivot_calibration

__all__ = ["Camera", "NinePointFit", "fit_nine_point", "hand_eye_calibration", "pivot_calibration"]
