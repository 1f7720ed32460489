"""The native module of rotcal (Rust, pyo3 + numpy).

Conventions: SI units (m, rad); poses are ``(4, 4)`` float64 homogeneous matrices
(row-major); joint vectors are ``(n,)`` arrays in the order of ``Robot.joint_names``;
batches are ``(N, n)`` arrays. Array arguments accept anything numpy turns into an integer
or floating-point array (lists, int arrays, non-contiguous views); other input raises
:class:`RotcalError`.
"""

import os
from collections.abc import Mapping, Sequence
from typing import Literal, TypedDict, Union, final

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "Camera",
    "IkResult",
    "NinePointFit",
    "Robot",
    "RotcalError",
    "__version__",
    "coriolis_matrix",
    "fit_nine_point",
    "forward_dynamics",
    "gravity_torque",
    "hand_eye_calibration",
    "mass_matrix",
    "nonlinear_effects",
    "pivot_calibration",
    "rnea",
    "rotcal6",
]

__version__: str

_Path = Union[str, os.PathLike[str]]
_DhRow = Mapping[str, Union[float, str]]
_Payload = Mapping[str, Union[float, ArrayLike]]

class RotcalError(ValueError):
    """Raised for bad input or a failed rotcal computation; the message names the problem."""

@final
class Robot:
    """An immutable robot model (a kinematic tree with a base pose, a tip frame and a tool).

    Poses are (4, 4) float64 homogeneous matrices, joint vectors (n,) arrays in the order of
    ``joint_names``, batches (N, n) arrays; SI units (m, rad). Build one with
    :meth:`from_urdf`, :meth:`from_mdh`, :meth:`from_dh`, :meth:`from_toml` or
    :func:`rotcal.robots.rotcal6`.
    """

    @staticmethod
    def from_urdf(
        path: _Path,
        package_dirs: Sequence[_Path] | None = None,
        skip_missing_meshes: bool = False,
        tip: str | None = None,
    ) -> Robot:
        """Loads a URDF file.

        ``package_dirs`` are the search roots of ``package://`` paths; with
        ``skip_missing_meshes`` a mesh that cannot be found is dropped instead of failing;
        ``tip`` names the frame the tool is mounted on (default: the end of the longest
        chain).
        """

    @staticmethod
    def from_mdh(
        rows: Sequence[_DhRow] | ArrayLike,
        name: str = "robot",
        tool: ArrayLike | None = None,
        base: ArrayLike | None = None,
    ) -> Robot:
        """A robot from a modified (Craig) D-H table.

        Row i is ``RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i)``. ``rows`` is
        either a list of dicts with keys ``a``, ``alpha``, ``d`` (required), ``theta_offset``,
        ``name``, ``type`` (``"revolute"`` or ``"prismatic"``), ``lower``, ``upper``,
        ``velocity``, ``effort``; or an ``(n, 4)`` array of ``(a, alpha, d, theta_offset)``,
        or ``(n, 6)`` with the ``(lower, upper)`` position limits appended (revolute joints).
        Angles in radians. ``tool`` (tip <- TCP) and ``base`` (world <- link_0) are (4, 4).
        """

    @staticmethod
    def from_dh(
        rows: Sequence[_DhRow] | ArrayLike,
        name: str = "robot",
        tool: ArrayLike | None = None,
        base: ArrayLike | None = None,
    ) -> Robot:
        """A robot from a standard (distal) D-H table.

        Row i is ``RotZ(theta_i) TransZ(d_i) TransX(a_i) RotX(alpha_i)``; ``rows``, ``tool``
        and ``base`` as in :meth:`from_mdh`.
        """

    @staticmethod
    def from_toml(path: _Path) -> Robot:
        """Loads a D-H description from a TOML file (the format of ``data/rotcal6.toml``)."""

    @property
    def name(self) -> str:
        """The robot's name."""

    @property
    def dof(self) -> int:
        """Number of movable joints (length of a joint vector)."""

    @property
    def joint_names(self) -> list[str]:
        """Joint names in joint-vector order."""

    @property
    def frame_names(self) -> list[str]:
        """Names of every link frame."""

    @property
    def tip(self) -> str:
        """Name of the tip frame (the flange the tool is mounted on)."""

    @property
    def lower_limits(self) -> NDArray[np.float64]:
        """Lower position limits, shape (n,) (-inf where unbounded)."""

    @property
    def upper_limits(self) -> NDArray[np.float64]:
        """Upper position limits, shape (n,) (inf where unbounded)."""

    @property
    def tool(self) -> NDArray[np.float64]:
        """The tool transform (pose of the TCP in the tip frame), shape (4, 4)."""

    @property
    def base(self) -> NDArray[np.float64]:
        """The base pose (pose of the root link in the world), shape (4, 4)."""

    def with_tool(self, tool: ArrayLike) -> Robot:
        """A copy with another tool transform (tip <- TCP, (4, 4))."""

    def with_base(self, base: ArrayLike) -> Robot:
        """A copy with another base pose (world <- root link, (4, 4))."""

    def with_tip(self, name: str) -> Robot:
        """A copy whose tip (the frame the tool is mounted on) is the frame called ``name``."""

    def to_urdf(self) -> str:
        """The model as a URDF document."""

    def fk(self, q: ArrayLike) -> NDArray[np.float64]:
        """World pose of the TCP (tip frame times tool), shape (4, 4)."""

    def fk_batch(self, qs: ArrayLike) -> NDArray[np.float64]:
        """World poses of the TCP for a batch of configurations (N, n), shape (N, 4, 4).

        Runs without the GIL, so threads calling it scale.
        """

    def link_poses(self, q: ArrayLike) -> dict[str, NDArray[np.float64]]:
        """World poses of every link frame: a dict frame name -> (4, 4)."""

    def fk_frame(self, q: ArrayLike, name: str) -> NDArray[np.float64]:
        """World pose of the link frame called ``name``, shape (4, 4)."""

    def jacobian(
        self, q: ArrayLike, frame: Literal["world", "local"] = "world"
    ) -> NDArray[np.float64]:
        """Geometric Jacobian of the TCP, shape (6, n), about the TCP.

        Rows are (vx, vy, vz, wx, wy, wz); ``frame`` chooses world-aligned (``"world"``) or
        TCP (``"local"``) axes.
        """

    def frame_jacobian(
        self, q: ArrayLike, name: str, frame: Literal["world", "local"] = "world"
    ) -> NDArray[np.float64]:
        """Geometric Jacobian of the link frame called ``name``, shape (6, n).

        About that frame's origin, in world-aligned (``"world"``) or that frame's
        (``"local"``) axes.
        """

    def manipulability(self, q: ArrayLike) -> float:
        """Yoshikawa manipulability ``sqrt(det(J J^T))`` of the TCP."""

    def within_limits(self, q: ArrayLike) -> bool:
        """Whether every joint value of ``q`` lies within its position limits."""

    def random_configuration(self, seed: int) -> NDArray[np.float64]:
        """A uniformly random configuration within the joints' sampling ranges, shape (n,).

        The same seed gives the same configuration.
        """

    def neutral(self) -> NDArray[np.float64]:
        """The configuration in the middle of every joint's limits (0 where unbounded), (n,)."""

    def ik(
        self,
        target: ArrayLike,
        seed: ArrayLike | None = None,
        respect_limits: bool = True,
        all_turns: bool = False,
    ) -> NDArray[np.float64]:
        """All closed-form IK solutions for the TCP pose ``target`` (4, 4), shape (k, n).

        Sorted nearest to ``seed`` first when a seed is given; joints off the TCP chain keep
        the seed's (or the neutral) values. ``all_turns`` also returns every 2*pi-equivalent
        angle within the limits. Raises :class:`RotcalError` (with the reason) when the robot
        is not an ortho-parallel arm with a spherical wrist; an unreachable pose gives (0, n).
        """

    def ik_numeric(
        self,
        target: ArrayLike,
        q0: ArrayLike | None = None,
        seed: int = 0,
        max_iterations: int = 60,
        max_restarts: int = 100,
        position_tolerance: float = 1e-9,
        orientation_tolerance: float = 1e-9,
        respect_limits: bool = True,
    ) -> IkResult:
        """Numeric IK (Levenberg-Marquardt with limits and seeded restarts) from ``q0``.

        ``q0`` defaults to the neutral configuration; the result says whether it solved and,
        if not, why.
        """

    def cartesian_path(
        self,
        q_start: ArrayLike,
        goal: ArrayLike,
        max_translation: float = 0.005,
        max_rotation: float = 0.01,
        max_joint_step: float = 0.25,
    ) -> NDArray[np.float64]:
        """A straight-line (linear + SLERP) TCP path from ``q_start`` to ``goal``, (N, n).

        Mapped to joint space on the start's solution branch; raises :class:`RotcalError` at
        the first unreachable or branch-jumping sample.
        """

@final
class IkResult:
    """The outcome of :meth:`Robot.ik_numeric`."""

    @property
    def q(self) -> NDArray[np.float64]:
        """The best configuration found, shape (n,)."""
    @property
    def solved(self) -> bool:
        """Whether the pose was reached within the tolerances (and limits)."""
    @property
    def status(self) -> Literal["solved", "unreachable", "joint_limits", "iteration_limit"]:
        """Why it stopped."""
    @property
    def position_error(self) -> float:
        """Remaining position error (m)."""
    @property
    def orientation_error(self) -> float:
        """Remaining orientation error (rad)."""
    @property
    def iterations(self) -> int:
        """Iterations over all attempts."""
    @property
    def restarts(self) -> int:
        """Random restarts used."""

def rotcal6() -> Robot:
    """The default arm rotcal6 (paper Table 1, modified D-H): 6 revolute joints.

    d1 = 0.400, a1 = 0.150, a2 = 0.450, a3 = 0.035, d4 = 0.420, d6 = 0.080 m.
    """

def rnea(
    robot: Robot,
    q: ArrayLike,
    v: ArrayLike,
    a: ArrayLike,
    *,
    gravity: ArrayLike | None = None,
    payload: _Payload | None = None,
    friction: bool = False,
    tcp_wrench: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """Inverse dynamics by recursive Newton-Euler: joint torques (n,) giving accelerations ``a``.

    With gravity (world frame, default [0, 0, -9.81]), an optional payload at the TCP,
    optional viscous + Coulomb friction and an optional wrench applied at the TCP.
    """

def mass_matrix(robot: Robot, q: ArrayLike, *, payload: _Payload | None = None) -> NDArray[np.float64]:
    """Joint-space mass matrix M(q), shape (n, n), by the composite-rigid-body algorithm."""

def gravity_torque(
    robot: Robot, q: ArrayLike, *, gravity: ArrayLike | None = None, payload: _Payload | None = None
) -> NDArray[np.float64]:
    """Gravity torque G(q), shape (n,)."""

def nonlinear_effects(
    robot: Robot,
    q: ArrayLike,
    v: ArrayLike,
    *,
    gravity: ArrayLike | None = None,
    payload: _Payload | None = None,
) -> NDArray[np.float64]:
    """Nonlinear effects C(q, v) v + G(q), shape (n,)."""

def coriolis_matrix(
    robot: Robot, q: ArrayLike, v: ArrayLike, *, payload: _Payload | None = None
) -> NDArray[np.float64]:
    """The Coriolis matrix C(q, v), shape (n, n); ``dM/dt - 2C`` is skew-symmetric."""

def forward_dynamics(
    robot: Robot,
    q: ArrayLike,
    v: ArrayLike,
    tau: ArrayLike,
    *,
    method: Literal["cholesky", "aba"] = "cholesky",
    gravity: ArrayLike | None = None,
    payload: _Payload | None = None,
    friction: bool = False,
    tcp_wrench: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """Joint accelerations (n,) under torques ``tau``: Cholesky of M (eq. 25) or ABA."""

@final
class Camera:
    """A pinhole camera with Brown-Conrady distortion (OpenCV's k1, k2, p1, p2, k3)."""

    def __new__(
        cls,
        fx: float,
        fy: float,
        cx: float,
        cy: float,
        width: int,
        height: int,
        distortion: tuple[float, float, float, float, float] | None = None,
    ) -> Camera:
        """A camera from intrinsics in pixels, the image size and optional distortion."""
    @staticmethod
    def paper_global() -> Camera:
        """The paper's global camera: 2048 x 2048 px, 3.45 um pixels, 5 mm lens."""
    @staticmethod
    def paper_local() -> Camera:
        """The paper's local (eye-in-hand) camera: 2048 x 2048 px, 3.45 um pixels, 9 mm lens."""
    @property
    def camera_matrix(self) -> NDArray[np.float64]:
        """The 3 x 3 camera matrix."""
    @property
    def distortion(self) -> NDArray[np.float64]:
        """Distortion coefficients (k1, k2, p1, p2, k3)."""
    @property
    def size(self) -> tuple[int, int]:
        """Image size (width, height) in pixels."""
    def project(self, points: ArrayLike) -> NDArray[np.float64]:
        """Pixels (N, 2) of camera-frame points (N, 3) in front of the camera."""
    def unproject(self, pixels: ArrayLike, z: float) -> NDArray[np.float64]:
        """Camera-frame points (N, 3) at depth ``z`` behind pixels (N, 2)."""
    def depth_to_point_cloud(self, depth: ArrayLike) -> NDArray[np.float64]:
        """A depth image (height, width) in m to camera-frame points (M, 3)."""

@final
class NinePointFit:
    """A fitted pixel to robot-plane map (the nine-point calibration)."""

    @property
    def matrix(self) -> NDArray[np.float64]:
        """The map as a 3 x 3 homogeneous matrix acting on (u, v, 1)."""
    @property
    def residuals(self) -> NDArray[np.float64]:
        """Residual per point (robot units), outliers included."""
    @property
    def rms(self) -> float:
        """RMS residual over the inliers."""
    @property
    def max(self) -> float:
        """Largest inlier residual."""
    @property
    def inliers(self) -> NDArray[np.bool_]:
        """Which points the map explains."""
    @property
    def is_reflection(self) -> bool:
        """Whether the map mirrors."""
    def apply(self, pixels: ArrayLike) -> NDArray[np.float64]:
        """Robot-plane points (N, 2) of pixels (N, 2)."""
    def apply_inverse(self, points: ArrayLike) -> NDArray[np.float64]:
        """Pixels (N, 2) of robot-plane points (N, 2)."""

def fit_nine_point(
    pixels: ArrayLike,
    robot_points: ArrayLike,
    model: Literal["similarity", "affine", "homography"] = "affine",
    robust: Literal["ransac", "huber"] | None = None,
    threshold: float = 1e-3,
    iterations: int = 500,
    seed: int = 0,
) -> NinePointFit:
    """Nine-point calibration generalised to N >= 3 points (optionally robust)."""

class _PivotResult(TypedDict):
    tool_offset: NDArray[np.float64]
    pivot_point: NDArray[np.float64]
    residuals: NDArray[np.float64]
    rms: float
    condition_number: float
    tool_offset_std: NDArray[np.float64]
    pivot_point_std: NDArray[np.float64]
    rotation_spread: float
    warnings: list[str]

def pivot_calibration(flange_poses: ArrayLike) -> _PivotResult:
    """Pivot (TCP) calibration from N >= 4 flange poses touching one fixed point."""

class _HandEyeResult(TypedDict):
    x: NDArray[np.float64]
    target: NDArray[np.float64]
    rotation_rms: float
    translation_rms: float
    iterations: int

def hand_eye_calibration(
    robot_poses: ArrayLike,
    target_poses: ArrayLike,
    setup: Literal["eye_in_hand", "eye_to_hand"] = "eye_in_hand",
    method: Literal["tsai_lenz", "park_martin", "daniilidis"] = "tsai_lenz",
    refine: bool = True,
) -> _HandEyeResult:
    """Hand-eye calibration AX = XB (closed form, then optional refinement)."""
