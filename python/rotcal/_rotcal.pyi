"""The native module of rotcal (Rust, pyo3 + numpy).

Conventions: SI units (m, rad); poses are ``(4, 4)`` float64 homogeneous matrices
(row-major); joint vectors are ``(n,)`` arrays in the order of ``Robot.joint_names``;
batches are ``(N, n)`` arrays. Array arguments accept anything numpy turns into an integer
or floating-point array (lists, int arrays, non-contiguous views); other input raises
:class:`RotcalError`.
"""

import os
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Literal, TypedDict, Union, final

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "AlignmentCell",
    "AlignmentRun",
    "AlignmentStats",
    "ArmPlan",
    "BenchReport",
    "Camera",
    "ComputedTorque",
    "DEVIATION_COLUMNS",
    "IdentificationResult",
    "IkResult",
    "JointTrajectory",
    "NinePointFit",
    "Pid",
    "PlanResult",
    "Planner",
    "PointMap",
    "Registration",
    "Robot",
    "RobotIdentification",
    "RotcalError",
    "RotcalFileNotFoundError",
    "RotcalInternalError",
    "RotcalOverflowError",
    "RotcalTypeError",
    "RotcalValueError",
    "Scenario",
    "SimulationResult",
    "Template",
    "TrackingComparison",
    "TrackingSummary",
    "Trajectory",
    "TriangleMesh",
    "World",
    "__version__",
    "_camera_from_opencv",
    "_clear_injected_panic",
    "_inject_panic",
    "_template_from_bytes",
    "_unpickle",
    "bilateral_filter",
    "compare_tracking",
    "coriolis_matrix",
    "estimate_normals",
    "estimate_pose",
    "fit_nine_point",
    "forward_dynamics",
    "forward_dynamics_batch",
    "gravity_batch",
    "gravity_torque",
    "hand_eye_calibration",
    "identifiability",
    "identify",
    "identify_robot",
    "mass_matrix",
    "mass_matrix_batch",
    "mechanical_energy",
    "model_identifiability",
    "nonlinear_effects",
    "pivot_calibration",
    "read_point_cloud",
    "render_depth_scene",
    "resting_pose",
    "rnea",
    "rnea_batch",
    "rotcal6",
    "run_benchmark",
    "segment_plane",
    "select_poses",
    "simulate",
    "statistical_outlier_removal",
    "tilted_camera_pose",
    "time_optimal",
    "time_optimal_kinematic",
    "tracking_experiment",
    "voxel_downsample",
    "write_point_cloud",
]

__version__: str

_Path = Union[str, os.PathLike[str]]
_Payload = Mapping[str, Union[float, ArrayLike]]
_PlanObstacle = Mapping[str, object]
_PlannerName = Literal["rrt", "rrt_star", "rrt_connect", "improved_rrt"]
_Pruning = Literal["none", "forward", "two_way", "farthest"]

class _PlannerSpecRequired(TypedDict):
    planner: _PlannerName
    step: float

class _PlannerSpec(_PlannerSpecRequired, total=False):
    """A planner by name with its settings: the schema of ``rotcal_plan::planner::PlannerSpec``.

    The keys are the arguments of :class:`Planner` (``planner`` for the name). A test checks
    them against the Rust type.
    """

    goal_bias: float
    pruning: _Pruning
    smoothing: bool
    shortcuts: int
    corner_cut: float
    vamp_options: bool
    rewire_factor: float
    stop_at_first_solution: bool
    virtual_goal: bool
    adaptive_step: bool
    safety_radius: float
    growth: float
    near_selection: bool
    distance_gain: float
    environment_gain: float

class _InertialRequired(TypedDict):
    mass: float
    inertia: ArrayLike

class _Inertial(_InertialRequired, total=False):
    """A link's mass properties: ``mass`` (kg), ``com`` (m, link frame, default zero) and
    ``inertia`` ``[ixx, iyy, izz, ixy, ixz, iyz]`` (kg m^2) about the centre of mass."""

    com: ArrayLike

class _DhRowRequired(TypedDict):
    a: float
    d: float

class _DhRow(_DhRowRequired, total=False):
    """One D-H row: the schema of ``rotcal_core::spec::DhRowSpec`` (D-H TOML ``[[joints]]``).

    ``a``, ``d`` and ``alpha`` (radians) or ``alpha_deg`` are required; ``theta_offset`` and
    revolute limits likewise in radians or with ``_deg``; absent limits are unbounded. A test
    checks the keys against the Rust type.
    """

    name: str
    type: Literal["revolute", "prismatic"]
    alpha: float
    alpha_deg: float
    theta_offset: float
    theta_offset_deg: float
    lower: float
    upper: float
    lower_deg: float
    upper_deg: float
    velocity: float
    effort: float
    damping: float
    friction: float
    inertial: _Inertial
    collision: Sequence[_WorldObstacle]

class _WorldObstacleRequired(TypedDict):
    shape: Literal[
        "box", "sphere", "capsule", "cylinder", "hexagonal_prism", "convex_hull", "mesh", "stl"
    ]

class _WorldObstacle(_WorldObstacleRequired, total=False):
    """A posed obstacle: the schema of ``rotcal_core::spec::geometry`` (scene files too).

    ``shape`` with its parameters (``size``; ``radius``; ``radius`` and ``length``;
    ``circumradius`` and ``height``; ``points``; ``path`` and ``scale``), and the placement as
    ``pose`` (a (4, 4) matrix) or ``xyz`` with ``rpy``, ``rpy_deg`` or ``quat_xyzw`` (x, y, z,
    w). A test checks the keys against the Rust type.
    """

    name: str
    size: ArrayLike
    radius: float
    length: float
    circumradius: float
    height: float
    points: ArrayLike
    path: str
    scale: ArrayLike
    pose: ArrayLike
    xyz: ArrayLike
    rpy: ArrayLike
    rpy_deg: ArrayLike
    quat_xyzw: ArrayLike

class RotcalError(Exception):
    """Base class of every error rotcal raises; the message names the problem. Each error is
    one of the subclasses below, which also derive from the built-in exception of its kind."""

class RotcalValueError(ValueError, RotcalError):
    """A bad value (out of range, non-finite, wrong shape, inconsistent model or data) or a
    failed computation."""

class RotcalTypeError(TypeError, RotcalError):
    """An argument of the wrong type (a string where numbers are expected, ...)."""

class RotcalOverflowError(OverflowError, RotcalError):
    """An integer argument out of the range of its type (a negative count or seed, 2**64)."""

class RotcalInternalError(RuntimeError, RotcalError):
    """A bug in rotcal: a Rust panic caught at the Python boundary, with its message. Please
    report it."""

class RotcalFileNotFoundError(FileNotFoundError, RotcalError):
    """An input file (robot description, mesh, scene, scan, camera file) that does not exist."""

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
        skip_missing_meshes: bool = True,
        tip: str | None = None,
        strict: bool = False,
        balance_inertia: bool = False,
        mimic: bool = True,
    ) -> Robot:
        """Loads a URDF file as shipped.

        ``package_dirs`` are the search roots of ``package://`` paths (then
        ``ROS_PACKAGE_PATH`` and ``AMENT_PREFIX_PATH``). Missing visual meshes, missing
        collision meshes (unless ``skip_missing_meshes=False``) and inconsistent inertias
        each give a ``UserWarning`` naming them; ``strict`` makes missing collision meshes
        and inconsistent inertias errors, ``balance_inertia`` repairs such inertias (MuJoCo's
        balanceinertia). ``tip`` names the frame the tool is mounted on (default: the end of
        the longest chain).

        Mimic joints follow their leader (``mimic=True``, the default, as Pinocchio's
        ``buildModelFromUrdf(path, mimic=True)``): ``dof`` counts the independent joints and
        every ``q``, ``v``, ``a`` and ``tau`` is in those coordinates (a mimic of a mimic
        follows the root leader; a mimic joint's own limits narrow its leader's). ``mimic=False``
        (Pinocchio's default) loads them as independent joints, with a ``UserWarning`` each.
        """

    @staticmethod
    def from_urdf_string(
        text: str,
        package_dirs: Sequence[_Path] | None = None,
        base_dir: _Path | None = None,
        skip_missing_meshes: bool = True,
        tip: str | None = None,
        strict: bool = False,
        balance_inertia: bool = False,
        mimic: bool = True,
    ) -> Robot:
        """Loads URDF text; options as :meth:`from_urdf`, relative mesh paths against
        ``base_dir``."""

    @staticmethod
    def from_mdh(
        rows: Sequence[_DhRow] | ArrayLike,
        name: str = "robot",
        tool: ArrayLike | None = None,
        base: ArrayLike | None = None,
    ) -> Robot:
        """A robot from a modified (Craig) D-H table.

        Row i is ``RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i)``. ``rows`` is
        either a list of dicts in the D-H TOML ``[[joints]]`` schema (:class:`_DhRow`: ``a``,
        ``alpha`` or ``alpha_deg`` and ``d`` required; limits, friction, ``inertial`` and
        ``collision`` optional); or an ``(n, 4)`` array of ``(a, alpha, d, theta_offset)``, or
        ``(n, 6)`` with the ``(lower, upper)`` position limits appended (revolute joints).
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
        """Number of coordinates (length of a joint vector): the movable joints less the
        mimic joints that follow a leader."""

    @property
    def joint_names(self) -> list[str]:
        """Joint names in joint-vector order (mimic joints that follow a leader left out)."""

    @property
    def tree_joint_names(self) -> list[str]:
        """Every movable joint of the tree, mimic joints included, in the order of
        ``parents``, ``joint_placements`` and ``link_masses``."""

    @property
    def coupling_matrix(self) -> NDArray[np.float64]:
        """The constant matrix G, shape (J, n), with joint velocities ``G @ v`` over
        ``tree_joint_names`` (the identity without mimic joints)."""

    def tree_positions(self, q: ArrayLike) -> NDArray[np.float64]:
        """The position of every joint of ``tree_joint_names`` (mimic joints included) at the
        joint vector ``q``, shape (J,): ``q`` itself without mimic joints."""

    @property
    def mimic_joints(self) -> list[tuple[str, str, float, float]]:
        """The mimic joints that follow a leader, as declared: ``(joint, leader, multiplier,
        offset)`` with ``q_joint = multiplier * q_leader + offset``; empty without them."""

    @property
    def frame_names(self) -> list[str]:
        """Names of every link frame."""

    @property
    def tip(self) -> str:
        """Name of the tip frame (the flange the tool is mounted on)."""

    @property
    def lower_limits(self) -> NDArray[np.float64]:
        """Lower position limits, shape (n,) (-inf where unbounded); with mimic joints, a
        coordinate's range is narrowed by its mimic joints' own (mapped back through their
        multiplier and offset)."""

    @property
    def upper_limits(self) -> NDArray[np.float64]:
        """Upper position limits, shape (n,) (inf where unbounded)."""

    @property
    def velocity_limits(self) -> NDArray[np.float64]:
        """Velocity limits, shape (n,) (rad/s or m/s; inf where unknown); with mimic joints,
        also bounded by theirs over their multiplier."""

    @property
    def effort_limits(self) -> NDArray[np.float64]:
        """Effort (torque or force) limits, shape (n,) (N m or N; inf where unknown)."""

    @property
    def damping(self) -> NDArray[np.float64]:
        """Viscous friction coefficients, shape (n,) (N m s/rad; 0 when absent)."""

    @property
    def coulomb_friction(self) -> NDArray[np.float64]:
        """Coulomb friction, shape (n,) (N m; 0 when absent)."""

    @property
    def joint_types(self) -> list[Literal["revolute", "prismatic"]]:
        """Joint types in joint-vector order."""

    @property
    def continuous(self) -> NDArray[np.bool_]:
        """Whether each joint is continuous (no position limits), shape (n,)."""

    @property
    def joint_placements(self) -> NDArray[np.float64]:
        """Joint placements at q = 0 in the parent joint's frame, shape (J, 4, 4), one per
        joint of ``tree_joint_names``.

        Pinocchio's ``model.jointPlacements``.
        """

    @property
    def parents(self) -> NDArray[np.int64]:
        """Parent index of each joint of ``tree_joint_names`` (-1 when it hangs from the root
        link), (J,)."""

    @property
    def link_masses(self) -> NDArray[np.float64]:
        """Mass each joint of ``tree_joint_names`` moves rigidly (its child link and links
        fixed to it), (J,) kg."""

    @property
    def mass(self) -> float:
        """Total mass of the moving links plus the root link, kg."""

    @property
    def nq(self) -> int:
        """Number of position coordinates (Pinocchio's ``nq``; equals ``dof``, mimic joints
        left out as in Pinocchio's ``mimic=True`` models)."""

    @property
    def nv(self) -> int:
        """Number of velocity coordinates (Pinocchio's ``nv``; equals ``dof``)."""

    @property
    def dh_parameters(self) -> NDArray[np.float64] | None:
        """D-H rows ``(a, alpha, d, theta_offset)``, shape (n, 4), or None for URDF models."""

    def with_position_limits(self, lower: ArrayLike, upper: ArrayLike) -> Robot:
        """A copy with other position limits ``lower``, ``upper`` (n,)."""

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

    def to_state(self) -> str:
        """The compiled model as text (TOML) that :meth:`from_state` reads back exactly.

        The same kinematics and dynamics bit for bit; pickling uses it. A D-H table the robot
        was made from is not kept (kinematic identification needs the original robot).
        """

    @staticmethod
    def from_state(text: str) -> Robot:
        """A robot from the text :meth:`to_state` wrote."""

    def __reduce__(self) -> tuple[object, tuple[str, object]]:
        """Pickle support: the robot's state (:meth:`to_state`) and its D-H table, if any."""

    def fk(self, q: ArrayLike) -> NDArray[np.float64]:
        """World pose of the TCP (tip frame times tool), shape (4, 4)."""

    def fk_batch(self, qs: ArrayLike, out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """World poses of the TCP for a batch of configurations (N, n), shape (N, 4, 4).

        Written straight into one new array, or into ``out`` (a writeable C-contiguous float64
        (N, 4, 4) array, returned). Runs without the GIL, so threads calling it scale; large
        batches use several cores (bounded by ``RAYON_NUM_THREADS``). Each pose equals
        :meth:`fk` of its row bit for bit.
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
        TCP (``"local"``) axes. The array is Fortran-ordered (as Pinocchio's Jacobians).
        """

    def frame_jacobian(
        self, q: ArrayLike, name: str, frame: Literal["world", "local"] = "world"
    ) -> NDArray[np.float64]:
        """Geometric Jacobian of the link frame called ``name``, shape (6, n).

        About that frame's origin, in world-aligned (``"world"``) or that frame's
        (``"local"``) axes. The array is Fortran-ordered (as Pinocchio's Jacobians).
        """

    def jacobian_batch(
        self,
        qs: ArrayLike,
        frame: Literal["world", "local"] = "world",
        out: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """TCP Jacobians for a batch of configurations (N, n), shape (N, 6, n).

        Each equals :meth:`jacobian` of its row bit for bit. Written into one new array or
        into ``out`` (writeable, C-ordered float64 (N, 6, n), returned); runs without the GIL,
        in parallel (bounded by ``RAYON_NUM_THREADS``).
        """

    def frame_jacobian_batch(
        self,
        qs: ArrayLike,
        name: str,
        frame: Literal["world", "local"] = "world",
        out: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """Jacobians of the link frame called ``name`` for a batch (N, n), shape (N, 6, n).

        Each equals :meth:`frame_jacobian` of its row bit for bit; ``out`` and threads as in
        :meth:`jacobian_batch`.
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
        angle within the limits. The solver is built once per robot and cached. Raises
        :class:`RotcalError` when the chain fits no closed-form family (see ``ik_family``),
        naming the condition each family fails; an unreachable pose gives (0, n).
        """

    @property
    def ik_family(self) -> str | None:
        """The closed-form IK family of the TCP chain (e.g. ``"axes 2 ∥ 3 ∥ 4 parallel; axes
        5 and 6 meet"``), or None when it has none."""

    def ik_batch(
        self,
        targets: ArrayLike,
        seed: ArrayLike | None = None,
        respect_limits: bool = True,
        out: NDArray[np.float64] | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.uint32]]:
        """Closed-form IK for a batch of TCP poses (N, 4, 4): ``(solutions, counts)``.

        ``solutions`` is (N, 8, n): the ``counts[i]`` solutions of target i first (nearest to
        the seed first when seeded), NaN rows after them. ``seed``: one joint vector (n,) or
        one per target (N, n). ``out``: an optional writeable C-contiguous float64 (N, 8, n)
        array. Runs in parallel without the GIL; results do not depend on the thread count.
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

    def ik_numeric_batch(
        self,
        targets: ArrayLike,
        q0: ArrayLike | None = None,
        seed: int = 0,
        max_iterations: int = 60,
        max_restarts: int = 100,
        position_tolerance: float = 1e-9,
        orientation_tolerance: float = 1e-9,
        respect_limits: bool = True,
        out: NDArray[np.float64] | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.uint8]]:
        """Numeric IK for a batch of TCP poses (N, 4, 4): ``(q, status)``.

        ``q`` (N, n); ``status`` (N,) codes 0 solved, 1 unreachable, 2 joint_limits,
        3 iteration_limit. ``q0``: one start (n,) or one per target (N, n). Target i restarts
        from the sampler seeded with ``seed + i``. ``out``: an optional writeable C-contiguous
        float64 (N, n) array. Runs in parallel without the GIL; results do not depend on the
        thread count.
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

def mechanical_energy(
    robot: Robot,
    q: ArrayLike,
    v: ArrayLike,
    *,
    gravity: ArrayLike | None = None,
    payload: _Payload | None = None,
) -> tuple[float, float]:
    """The mechanical energy at (q, v): ``(kinetic, potential)`` in J, the kinetic energy
    ``½ vᵀ M(q) v`` and the gravitational potential energy ``−Σ mᵢ g·cᵢ`` (zero at the world
    origin), payload included (Pinocchio's ``computeKineticEnergy`` and
    ``computePotentialEnergy``)."""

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
    """Joint accelerations (n,) under torques ``tau``: Cholesky of M (eq. 25) or ABA.

    With mimic joints (reduced coordinates) the Cholesky solve is of ``G^T M G``; ABA refuses
    such a robot with an error naming its mimic joints.
    """

def rnea_batch(
    robot: Robot,
    q: ArrayLike,
    v: ArrayLike,
    a: ArrayLike,
    *,
    gravity: ArrayLike | None = None,
    payload: _Payload | None = None,
    friction: bool = False,
    tcp_wrench: ArrayLike | None = None,
    out: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """Inverse dynamics for a batch: torques (N, n) for rows of ``q``, ``v``, ``a`` (N, n).

    Settings as in :func:`rnea`; each row equals :func:`rnea` of that row bit for bit.
    Written into one new array or into ``out`` (a writeable, C-ordered float64 (N, n) array,
    returned). Runs without the GIL, in parallel (bounded by ``RAYON_NUM_THREADS``).
    """

def gravity_batch(
    robot: Robot,
    q: ArrayLike,
    *,
    gravity: ArrayLike | None = None,
    payload: _Payload | None = None,
    out: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """Gravity torques (N, n) for rows of ``q`` (N, n); ``out`` as in :func:`rnea_batch`."""

def mass_matrix_batch(
    robot: Robot,
    q: ArrayLike,
    *,
    payload: _Payload | None = None,
    out: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """Mass matrices (N, n, n) for rows of ``q`` (N, n); ``out`` as in :func:`rnea_batch`."""

def forward_dynamics_batch(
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
    out: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """Joint accelerations (N, n) for rows of ``q``, ``v``, ``tau`` (N, n).

    Method and settings as in :func:`forward_dynamics`; ``out`` as in :func:`rnea_batch`.
    """

@final
class Camera:
    """A pinhole camera with OpenCV's distortion model (4, 5, 8, 12 or 14 coefficients in
    OpenCV's order: k1, k2, p1, p2[, k3[, k4, k5, k6[, s1, s2, s3, s4[, tauX, tauY]]]]), as
    ``cv2.projectPoints`` / ``cv2.undistortPoints`` apply it. Pickles exactly."""

    def __new__(
        cls,
        fx: float,
        fy: float,
        cx: float,
        cy: float,
        width: int,
        height: int,
        distortion: ArrayLike | None = None,
    ) -> Camera:
        """A camera from intrinsics in pixels, the image size and optional distortion (4, 5, 8,
        12 or 14 coefficients; ``(k1, k2, p1, p2, k3)`` for Brown-Conrady)."""
    @staticmethod
    def from_opencv(camera_matrix: ArrayLike, dist_coeffs: ArrayLike | None, size: tuple[int, int]) -> Camera:
        """A camera from OpenCV's results: the 3 x 3 matrix ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]``,
        4, 5, 8, 12 or 14 distortion coefficients (``None``: none) and ``(width, height)``.
        Anything else (skew, another last row, NaN, non-positive focal lengths, another
        length) raises :class:`RotcalError` naming the problem."""
    @staticmethod
    def read(path: _Path, format: Literal["opencv-yaml", "opencv-json", "ros"] | None = None) -> Camera:
        """Reads an OpenCV FileStorage YAML / JSON or ROS camera_info YAML calibration file;
        ``format`` defaults to the extension (.json, .yaml / .yml with the dialect told by the
        content). Malformed files raise :class:`RotcalError` naming the file, key and line."""
    def write(
        self,
        path: _Path,
        format: Literal["opencv-yaml", "opencv-json", "ros"] | None = None,
        camera_name: str = "camera",
    ) -> None:
        """Writes a calibration file; ``format`` defaults to the extension (.json: OpenCV JSON,
        .yaml / .yml: OpenCV YAML); ``camera_name`` goes into ROS files."""
    def __reduce__(self) -> tuple[Callable[..., Camera], tuple[list[list[float]], list[float], tuple[int, int]]]:
        """Pickling: rebuilt by :func:`_camera_from_opencv`."""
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
        """Distortion coefficients in OpenCV's order, as many as the camera was built with (5,
        ``(k1, k2, p1, p2, k3)``, for a camera made without a distortion vector)."""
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
    def iterations(self) -> int:
        """Minimal samples RANSAC drew (adaptive) or Huber rounds; 0 for a plain fit."""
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
    threshold: float | None = None,
    iterations: int = 500,
    seed: int = 0,
) -> NinePointFit:
    """Nine-point calibration generalised to N >= 3 points (optionally robust).

    RANSAC draws at most ``iterations`` minimal samples, stopping once the running inlier
    ratio makes an all-inlier sample 99.9 % likely. ``threshold`` (robot units; RANSAC
    inlier residual or Huber delta) defaults to 0.5 % of the robot points' RMS spread about
    their centroid, so robot XY in metres or millimetres behave alike.
    """

class _PivotResult(TypedDict):
    tool_offset: NDArray[np.float64]
    pivot_point: NDArray[np.float64]
    residuals: NDArray[np.float64]
    rms: float
    condition_number: float
    dof: int
    residual_sigma: float
    coverage_factor: float
    tool_offset_std: NDArray[np.float64]
    pivot_point_std: NDArray[np.float64]
    rotation_spread: float
    weak: bool
    warnings: list[str]

def pivot_calibration(flange_poses: ArrayLike, noise: float | None = None) -> _PivotResult:
    """Pivot (TCP) calibration from N >= 4 flange poses touching one fixed point.

    ``tool_offset_std`` / ``pivot_point_std`` are the residual sigma (``dof`` = 3N - 6) times
    a Student-t ``coverage_factor``, so +-3 sigma covers 99.73 % however few the poses.
    ``rotation_spread`` is the tilt of the tool axis (spin about it does not count). Weak poses
    (fewer than 6, under 30 degrees of tilt, ill-conditioned) and residuals far above the
    stated ``noise`` (residual sigma over 3 times it; per axis, m, default 0.5 mm: the poses
    did not all touch one point) set ``weak``, list ``warnings`` and raise a ``UserWarning``.
    """

class _HandEyeResult(TypedDict):
    x: NDArray[np.float64]
    target: NDArray[np.float64]
    rotation_rms: float
    translation_rms: float
    iterations: int
    rotation_std: NDArray[np.float64] | None
    translation_std: NDArray[np.float64] | None
    rotation_sigma: float | None
    rotation_sigma_deg: float | None
    translation_sigma: float | None
    covariance: NDArray[np.float64] | None
    noise_rotation: float | None
    noise_translation: float | None
    dof: int | None

def hand_eye_calibration(
    robot_poses: ArrayLike,
    target_poses: ArrayLike,
    setup: Literal["eye_in_hand", "eye_to_hand"] = "eye_in_hand",
    method: Literal["tsai_lenz", "park_martin", "daniilidis", "horaud", "andreff"] = "tsai_lenz",
    refine: bool = True,
    rotation_sigma: float | None = None,
    translation_sigma: float | None = None,
    estimate_noise: bool = True,
) -> _HandEyeResult:
    """Hand-eye calibration AX = XB (closed form, then optional refinement).

    ``horaud`` and ``andreff`` reproduce OpenCV's ``CALIB_HAND_EYE_HORAUD`` / ``ANDREFF``.
    Up to 64 poses every pair of poses is a motion; above, each pose pairs with 32 fixed
    offsets, so time and memory grow linearly with N.
    The refinement fits the rotations first (its rotation residual never exceeds the closed
    form's), then the translations with the rotations fixed, weighted by the noise estimated
    for this case; it adds the covariance of X (``rotation_std``, ``translation_std``,
    ``covariance`` of (rotation vector, translation), ``dof`` = 6N - 12). These are None
    without ``refine``. ``rotation_sigma`` (rad) and ``translation_sigma`` (m) are the per-pose
    noise prior (default 0.1 degrees and 0.5 mm); with ``estimate_noise=False`` the weights keep
    it and the covariance is scaled by the variance factor chi^2 / (6N - 12).
    """

# --- planning (rotcal.plan) -------------------------------------------------------------

class _ScenarioSettings(TypedDict):
    step: float
    max_iterations: int
    distance_gain: float
    environment_gain: float
    trials: int

@final
class Scenario:
    """A scenario file: bounds, obstacles, a start-goal query and the experiment settings.

    The TOML format of ``data/scenarios/*.toml`` (paper section 4.1).
    """

    @staticmethod
    def from_file(path: _Path) -> Scenario:
        """Reads a scenario TOML file."""
    @staticmethod
    def from_toml(text: str, source_name: str = "<string>") -> Scenario:
        """Parses scenario TOML text; ``source_name`` names it in errors."""
    @property
    def name(self) -> str:
        """Short name."""
    @property
    def description(self) -> str:
        """Free-text description."""
    @property
    def dimension(self) -> int:
        """The map's dimension (2 or 3 for the shipped files)."""
    @property
    def lower(self) -> NDArray[np.float64]:
        """Lower bounds, shape (d,)."""
    @property
    def upper(self) -> NDArray[np.float64]:
        """Upper bounds, shape (d,)."""
    @property
    def start(self) -> NDArray[np.float64]:
        """Start state, shape (d,)."""
    @property
    def goal(self) -> NDArray[np.float64]:
        """Goal state, shape (d,)."""
    @property
    def settings(self) -> _ScenarioSettings:
        """The experiment settings (step, max_iterations, distance_gain, environment_gain, trials)."""
    @property
    def obstacles(self) -> list[dict[str, object]]:
        """The obstacles as dicts in the file's format (``kind`` plus its parameters)."""
    def map(self) -> PointMap:
        """The scenario's point map."""

@final
class PointMap:
    """A 2-D or 3-D point map: a bounded box with exact obstacles.

    Circles and convex polygons (rectangles, hexagons) in 2-D, spheres and vertical prisms
    (boxes, hexagonal prisms) in 3-D; the configuration space of the paper's section 4.1.
    """

    def __new__(cls, lower: ArrayLike, upper: ArrayLike, obstacles: Sequence[_PlanObstacle] | None = None) -> PointMap:
        """A map from its bounds (d,) and obstacle dicts in the scenario-file format.

        For example ``{"kind": "circle", "center": [x, y], "radius": r}``, ``{"kind":
        "rectangle", "center": [x, y], "size": [w, h], "angle_deg": a}``, ``{"kind":
        "polygon", "vertices": [[x, y], ...]}``, ``{"kind": "hexagon", "center", "circumradius",
        "angle_deg"}``; 3-D: ``sphere {center, radius}``, ``box {center, size, yaw_deg}``,
        ``hexagonal_prism {center [x, y], circumradius, z [z_min, z_max], yaw_deg}``. The
        dimension d (2 or 3) is the length of ``lower``.
        """
    @property
    def dimension(self) -> int:
        """The dimension d (2 or 3)."""
    @property
    def lower(self) -> NDArray[np.float64]:
        """Lower bounds, shape (d,)."""
    @property
    def upper(self) -> NDArray[np.float64]:
        """Upper bounds, shape (d,)."""
    def __len__(self) -> int:
        """Number of obstacles."""
    def is_valid(self, p: ArrayLike) -> bool:
        """Whether the point ``p`` (d,) is outside every obstacle (bounds are not checked)."""
    def is_valid_batch(self, points: ArrayLike) -> NDArray[np.bool_]:
        """Validity of many points (N, d): a bool array (N,). Runs without the GIL."""
    def motion_valid(self, a: ArrayLike, b: ArrayLike) -> bool:
        """Whether the straight segment from ``a`` to ``b`` (both (d,)) misses every obstacle (exact)."""
    def segments_valid(self, path: ArrayLike) -> NDArray[np.bool_]:
        """Validity of every segment of a polyline (K, d): a bool array (K - 1,)."""
    def clearance(self, p: ArrayLike) -> float:
        """Exact signed distance from ``p`` (d,) to the nearest obstacle (negative inside)."""

@final
class Planner:
    """A planner with its settings, chosen by name.

    ``"rrt"``, ``"rrt_star"``, ``"rrt_connect"`` or ``"improved_rrt"`` (the paper's section
    2.2). Settings that the chosen planner does not have raise :class:`RotcalError`.
    """

    def __new__(
        cls,
        name: _PlannerName,
        step: float,
        *,
        goal_bias: float | None = None,
        pruning: _Pruning | None = None,
        smoothing: bool | None = None,
        shortcuts: int | None = None,
        corner_cut: float | None = None,
        vamp_options: bool | None = None,
        rewire_factor: float | None = None,
        stop_at_first_solution: bool | None = None,
        virtual_goal: bool | None = None,
        adaptive_step: bool | None = None,
        safety_radius: float | None = None,
        growth: float | None = None,
        near_selection: bool | None = None,
        distance_gain: float | None = None,
        environment_gain: float | None = None,
    ) -> Planner:
        """A planner by name with extension step ``step`` (state units).

        Unset settings keep the Rust defaults: RRT, RRT* and RRT-Connect return the raw tree
        path (goal bias 0.05; RRT* rewire factor 1.1, anytime); the improved RRT uses the
        paper's configuration (goal bias 0.2, virtual goal, adaptive step with safety radius =
        step and growth 1, near selection over 8 candidates with distance gain 1 and
        environment gain 3, two-way pruning and B-spline smoothing). ``pruning``,
        ``smoothing``, ``shortcuts`` (random shortcut attempts after pruning, at most 10,000)
        and ``corner_cut`` (a corner-cutting spline using up to this fraction, in (0, 0.5], of
        the shorter edge at each corner, instead of the interpolating one) override the
        post-processing of any planner; ``vamp_options`` gives RRT-Connect VAMP's options
        (a straight start-goal try, tree balancing, dynamic-domain sampling); ``virtual_goal``,
        ``adaptive_step`` and ``near_selection`` switch the improvements off for ablations.
        The MotionBenchMaker runner's planner is ``Planner("rrt_connect", 1.0,
        vamp_options=True, pruning="farthest", shortcuts=4, corner_cut=0.5)``.
        """
    @staticmethod
    def from_spec(spec: _PlannerSpec) -> Planner:
        """A planner from its spec dict (the schema of planner files)."""
    @property
    def spec(self) -> _PlannerSpec:
        """The planner's spec: the settings given (the others take their defaults)."""
    @property
    def name(self) -> str:
        """The planner's display name (e.g. ``"RRT*"``)."""
    def solve(
        self,
        space: PointMap | World,
        start: ArrayLike,
        goal: ArrayLike,
        *,
        seed: int = 0,
        max_iterations: int = 1000,
        max_time: float | None = None,
    ) -> PlanResult:
        """Plans from ``start`` to ``goal`` in ``space``.

        States are (d,) for a :class:`PointMap` and joint vectors (n,) for a :class:`World`.
        ``max_time`` is in seconds (None: no time limit). An unsolved query returns
        ``solved = False``; a start or goal that is out of bounds or in collision raises
        :class:`RotcalError`. The same seed gives the same path. Runs without the GIL.
        """

@final
class PlanResult:
    """The outcome of one planning query."""

    @property
    def solved(self) -> bool:
        """Whether a path was found."""
    @property
    def path(self) -> NDArray[np.float64]:
        """The post-processed path (K, d) from start to goal ((0, d) when not solved)."""
    @property
    def cost(self) -> float:
        """Euclidean length of ``path`` (inf when not solved)."""
    @property
    def raw_cost(self) -> float:
        """Length of the raw tree path before post-processing (inf when not solved)."""
    @property
    def raw_path_states(self) -> int:
        """Number of raw-path states before post-processing (0 when not solved)."""
    @property
    def tree_nodes(self) -> int:
        """Nodes in the tree(s), roots included."""
    @property
    def iterations(self) -> int:
        """Iterations performed."""
    @property
    def collision_checks(self) -> int:
        """Collision queries made (state, motion and clearance checks, post-processing included)."""
    @property
    def time(self) -> float:
        """Wall-clock time of the call (s), post-processing included."""

class _PaperRow(TypedDict):
    cost: float
    time_s: float
    nodes: float

class _BenchRow(TypedDict):
    planner: str
    trials: int
    solved: int
    mean_cost: float | None
    mean_raw_cost: float | None
    mean_time_s: float | None
    median_time_s: float | None
    mean_nodes: float | None
    mean_collision_checks: float | None
    paper: _PaperRow | None

class _BenchDict(TypedDict):
    scenario: str
    dimension: int
    straight_line: float
    max_iterations: int
    rows: list[_BenchRow]

@final
class BenchReport:
    """The Table 5 / Table 6 benchmark report of one scenario."""

    @property
    def scenario(self) -> str:
        """Scenario name."""
    @property
    def dimension(self) -> int:
        """Map dimension."""
    @property
    def straight_line(self) -> float:
        """Straight-line start-goal distance (a lower bound on every path cost)."""
    @property
    def max_iterations(self) -> int:
        """Iteration limit per trial."""
    @property
    def rows(self) -> list[_BenchRow]:
        """One dict per planner; means over no solved trial are None."""
    def to_dict(self) -> _BenchDict:
        """The whole report as a dict."""
    def to_csv(self) -> str:
        """CSV with a header line, one line per row."""
    def to_markdown(self) -> str:
        """A markdown table with the paper's numbers beside ours."""

def run_benchmark(
    scenario: Scenario | _Path,
    *,
    trials: int | None = None,
    seed: int = 0,
    max_time: float = 10.0,
    ablations: bool = True,
) -> BenchReport:
    """The paper's planning benchmark (section 4.1) on a scenario or scenario file.

    RRT, RRT*, RRT-Connect, the improved RRT and (with ``ablations``) one row per improvement
    switched off; ``trials`` runs each (default: the scenario's) with seeds ``seed, seed + 1,
    ...`` and ``max_time`` seconds per trial. Runs without the GIL.
    """

@final
class World:
    """The collision world of an arm: obstacles, the robot's collision model, its joint space.

    Queries take joint vectors (n,) or batches (N, n). The world is immutable and shared:
    every call works on its own scratch, so threads can plan and query one world at once.
    """

    def __new__(
        cls,
        robot: Robot,
        obstacles: Sequence[_WorldObstacle] | _Path | None = None,
        *,
        capsule_radius: float | None = None,
        padding: float = 0.0,
        link_padding: Mapping[str, float] | None = None,
        self_collision: bool = False,
        allowed_pairs: Sequence[tuple[str, str]] | None = None,
        ignore_pairs_colliding_at_neutral: bool = False,
        resolution: float = 0.02,
        motion_check: Literal["certified_path", "certified", "discrete"] | None = None,
    ) -> World:
        """A world for ``robot`` (1 to 9 joints, finite position limits) among ``obstacles``.

        ``obstacles`` is a list of dicts ``{"shape": "box", "size": (3,)}``, ``{"shape":
        "sphere", "radius": r}``, ``{"shape": "capsule" | "cylinder", "radius": r, "length":
        l}`` (along local z), ``{"shape": "hexagonal_prism", "circumradius": r, "height": h}``,
        ``{"shape": "convex_hull", "points": (N, 3)}`` or ``{"shape": "stl", "path": ...,
        "scale": (3,)}``, each with an optional ``"pose"`` (4, 4) in the world; or the path of
        a scene TOML file (``data/scenes/``). The robot model is its links' collision geometry
        or, with ``capsule_radius``, one capsule per chain link; ``padding`` (m) inflates every
        link, ``link_padding`` per link name; ``self_collision`` checks non-adjacent link pairs
        except ``allowed_pairs``. Motions are sampled every ``resolution`` rad;
        ``motion_check`` says what is proven: ``"certified_path"`` (default: every returned path
        is certified collision-free, re-planned or reported unsolved when it cannot be, and
        ``motion_valid`` is certified), ``"certified"`` (every motion a planner accepts) or
        ``"discrete"`` (samples only).
        """
    @property
    def dof(self) -> int:
        """Number of robot joints (length of a joint vector)."""
    @property
    def body_count(self) -> int:
        """Number of collision bodies of the robot model."""
    @property
    def self_pair_count(self) -> int:
        """Number of body pairs checked for self-collision."""
    @property
    def resolution(self) -> float:
        """Largest joint-space step (rad) between checked states of a motion."""
    @property
    def motion_check(self) -> Literal["certified_path", "certified", "discrete"]:
        """The motion check (see the constructor)."""
    def __len__(self) -> int:
        """Number of obstacles."""
    def __getnewargs_ex__(self) -> tuple[tuple[Robot, list[dict[str, Any]]], dict[str, Any]]:
        """Pickle support: the constructor's arguments (mesh obstacles keep their paths)."""
    @property
    def obstacles(self) -> list[_WorldObstacle]:
        """The obstacles as dicts of the scene-file schema, which ``World`` accepts back."""
    def is_valid(self, q: ArrayLike) -> bool:
        """Whether the robot at ``q`` (n,) is collision-free (joint limits are not checked)."""
    def is_valid_batch(self, qs: ArrayLike) -> NDArray[np.bool_]:
        """Validity of many configurations (N, n): a bool array (N,). Runs without the GIL."""
    def distance(self, q: ArrayLike) -> float:
        """Minimum robot-obstacle distance (m) at ``q`` (0 in contact, inf without obstacles)."""
    def motion_valid(self, qa: ArrayLike, qb: ArrayLike) -> bool:
        """Whether the straight joint-space motion ``qa`` -> ``qb`` is collision-free: proven,
        or sampled every ``resolution`` rad with ``motion_check="discrete"``."""
    def plan_many(
        self,
        planner: Planner,
        starts: ArrayLike,
        goals: ArrayLike,
        *,
        seed: int = 0,
        max_iterations: int = 1000,
        max_time: float | None = None,
    ) -> list[PlanResult]:
        """Plans from each row of ``starts`` to the same row of ``goals`` ((K, n) each), in
        parallel over the problems without the GIL (bounded by ``RAYON_NUM_THREADS``).

        Problem ``k`` uses seed ``seed + k``; its result equals ``planner.solve(self,
        starts[k], goals[k], seed=seed + k)`` for any thread count (unless ``max_time`` cuts a
        search short). A problem whose start or goal is invalid raises :class:`RotcalError`
        naming the problem."""
    def plan_between_poses(
        self,
        start: ArrayLike,
        goal: ArrayLike,
        *,
        planner: Planner | None = None,
        seed: int = 0,
        max_iterations: int = 20000,
        max_time: float | None = None,
    ) -> ArmPlan:
        """Plans between two TCP poses (4, 4).

        Every collision-free IK solution of both poses is paired, pairs are tried nearest
        first, and the first pair ``planner`` (default ``Planner("improved_rrt", 0.3)``)
        solves is returned. A pose without a collision-free IK solution raises
        :class:`RotcalError`; when no pair is solved the last unsolved plan is returned. Runs
        without the GIL.
        """

@final
class ArmPlan:
    """A planned arm motion between two poses."""

    @property
    def solved(self) -> bool:
        """Whether a path was found."""
    @property
    def path(self) -> NDArray[np.float64]:
        """The joint path (K, n) from ``start_q`` to ``goal_q`` ((0, n) when not solved)."""
    @property
    def result(self) -> PlanResult:
        """The planner's full result."""
    @property
    def start_q(self) -> NDArray[np.float64]:
        """The IK solution used for the start pose, shape (n,)."""
    @property
    def goal_q(self) -> NDArray[np.float64]:
        """The IK solution used for the goal pose, shape (n,)."""
    @property
    def pairs_tried(self) -> int:
        """Start/goal IK pairs tried (the last one solved when ``solved``)."""

@final
class Trajectory:
    """A time-parameterized joint path (the result of :func:`time_optimal`)."""

    @property
    def duration(self) -> float:
        """Total duration (s)."""
    @property
    def dof(self) -> int:
        """Number of joints."""
    @property
    def times(self) -> NDArray[np.float64]:
        """Sample times (K,) from 0 to the duration (the grid samples)."""
    @property
    def positions(self) -> NDArray[np.float64]:
        """Joint positions (K, n) at the samples."""
    @property
    def velocities(self) -> NDArray[np.float64]:
        """Joint velocities (K, n) at the samples."""
    @property
    def accelerations(self) -> NDArray[np.float64]:
        """Joint accelerations (K, n); sample k uses the interval after it.

        The limits hold on both sides of every sample.
        """
    @property
    def path_parameters(self) -> NDArray[np.float64]:
        """Path parameters s_k (K,) of the samples (cumulative joint-space chord length)."""
    @property
    def path_speeds(self) -> NDArray[np.float64]:
        """Path speeds ds/dt (K,) at the samples."""
    @property
    def velocity_limits(self) -> NDArray[np.float64]:
        """The velocity limits used (n,) (inf: none)."""
    @property
    def acceleration_limits(self) -> NDArray[np.float64]:
        """The acceleration limits used (n,) (inf: none)."""
    @property
    def torque_limits(self) -> NDArray[np.float64] | None:
        """The torque limits used (n,), or None for a kinematic parameterization."""
    def sample(self, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Positions, velocities and accelerations (each (n,)) of the exact motion at time ``t``."""
    def resample(self, rate: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Positions at a fixed ``rate`` (Hz) from 0 to the duration: ``(times (M,), positions (M, n))``."""

def time_optimal(
    robot: Robot,
    waypoints: ArrayLike,
    velocity: ArrayLike | None = None,
    *,
    acceleration: ArrayLike,
    torque: ArrayLike | None = None,
    samples: int = 100,
    start_speed: float = 0.0,
    end_speed: float = 0.0,
    gravity: ArrayLike | None = None,
    payload: _Payload | None = None,
    max_iterations: int = 200,
    method: Literal["reachability", "socp"] = "reachability",
    refine: bool = True,
) -> Trajectory:
    """Time-optimal parameterization (Verscheure et al. 2009) of a joint path for ``robot``.

    The path is the natural cubic spline through ``waypoints`` (K, n). Limits: joint
    ``velocity`` (default: the robot's velocity limits), ``acceleration`` (required) and
    ``torque`` through the rigid-body dynamics (default: the robot's effort limits; gravity
    and payload as in :func:`rotcal.dynamics.rnea`); each a scalar or an (n,) array, inf
    meaning none. Rest to rest unless ``start_speed`` / ``end_speed`` (path speed) are given.
    ``method``: ``"reachability"`` (TOPP-RA, default) or ``"socp"`` (clarabel, for
    comparison; ``max_iterations`` applies to it). ``samples``: 3 to 20,000 grid points.
    ``refine``: check the exact motion at 1 kHz and refine the grid locally until every limit
    holds to 0.1 % (default on; off gives the plain ``samples``-point grid). Runs without the
    GIL.
    """

def time_optimal_kinematic(
    waypoints: ArrayLike,
    velocity: ArrayLike,
    acceleration: ArrayLike,
    *,
    samples: int = 100,
    start_speed: float = 0.0,
    end_speed: float = 0.0,
    max_iterations: int = 200,
    method: Literal["reachability", "socp"] = "reachability",
    refine: bool = True,
) -> Trajectory:
    """Time-optimal parameterization under velocity and acceleration limits only (no robot).

    ``method`` and ``refine`` as in :func:`time_optimal`.
    """

# --- control and simulation (rotcal.control) --------------------------------------------

@final
class Pid:
    """Per-joint PID ``tau = Kp e + Ki integral(e) + Kd de/dt`` (``e = q_ref - q``).

    Clamped to ``+-torque_limit``, with conditional-integration anti-windup and an optional
    bound on the error integral.
    """

    def __new__(
        cls,
        kp: ArrayLike,
        ki: ArrayLike,
        kd: ArrayLike,
        *,
        torque_limit: ArrayLike | None = None,
        integral_limit: ArrayLike | None = None,
        dof: int | None = None,
    ) -> Pid:
        """Gains and limits are scalars or (n,) arrays; n is ``dof`` or the arrays' length."""
    @property
    def dof(self) -> int:
        """Number of joints."""
    @property
    def name(self) -> str:
        """``"PID"``."""
    @property
    def integral(self) -> NDArray[np.float64]:
        """The current error integrals (n,)."""
    def reset(self) -> None:
        """Clears the integrators."""
    def torque(
        self,
        q: ArrayLike,
        v: ArrayLike,
        q_ref: ArrayLike,
        v_ref: ArrayLike | None = None,
        a_ref: ArrayLike | None = None,
        dt: float = 1e-3,
    ) -> NDArray[np.float64]:
        """One control step: the torques (n,); advances the integrator."""

@final
class ComputedTorque:
    """Computed-torque control on the controller's own (possibly mismatched) model.

    ``tau = M(q) (a_ref + Kd de/dt + Kp e + Ki integral(e)) + C(q, dq) dq + G(q)``.
    """

    def __new__(
        cls,
        model: Robot,
        kp: ArrayLike,
        kd: ArrayLike,
        ki: ArrayLike | None = None,
        *,
        torque_limit: ArrayLike | None = None,
        payload: _Payload | None = None,
        gravity: ArrayLike | None = None,
        friction: bool = False,
    ) -> ComputedTorque:
        """A controller on ``model`` (torque limits default to its effort limits)."""
    @property
    def dof(self) -> int:
        """Number of joints."""
    @property
    def name(self) -> str:
        """``"CTC"``."""
    def reset(self) -> None:
        """Clears the integrator."""
    def torque(
        self,
        q: ArrayLike,
        v: ArrayLike,
        q_ref: ArrayLike,
        v_ref: ArrayLike | None = None,
        a_ref: ArrayLike | None = None,
        dt: float = 1e-3,
    ) -> NDArray[np.float64]:
        """One control step: the torques (n,)."""

@final
class JointTrajectory:
    """A joint reference through time-stamped samples (clamped cubic spline, rest at both ends)."""

    def __new__(cls, times: ArrayLike, positions: ArrayLike) -> JointTrajectory:
        """Through ``positions`` (K, n) at strictly increasing ``times`` (K,), K >= 2."""
    @staticmethod
    def from_trajectory(trajectory: Trajectory) -> JointTrajectory:
        """The spline through the grid samples of a time-parameterized trajectory."""
    @property
    def dof(self) -> int:
        """Number of joints."""
    @property
    def start_time(self) -> float:
        """Time of the first sample (s)."""
    @property
    def end_time(self) -> float:
        """Time of the last sample (s)."""
    def sample(
        self, t: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Positions, velocities, accelerations (each (N, n)) at the times ``t`` (N,)."""

@final
class TrackingSummary:
    """Maximum and final absolute tracking error per joint of one run (rad or m)."""

    @property
    def controller(self) -> str:
        """The controller's name."""
    @property
    def joint_names(self) -> list[str]:
        """Joint names."""
    @property
    def max_error(self) -> NDArray[np.float64]:
        """Largest ``|q_ref - q|`` over the run (n,)."""
    @property
    def final_error(self) -> NDArray[np.float64]:
        """``|q_ref - q|`` at the last sample (n,)."""

@final
class TrackingComparison:
    """A controller's errors against a baseline's (the paper's Table 7); ``str()`` is the table."""

    @property
    def candidate(self) -> TrackingSummary:
        """The controller under test."""
    @property
    def baseline(self) -> TrackingSummary:
        """The baseline."""
    @property
    def max_reduction_percent(self) -> NDArray[np.float64]:
        """``100 (1 - candidate / baseline)`` of the maximum error per joint (n,)."""
    @property
    def final_reduction_percent(self) -> NDArray[np.float64]:
        """Reduction of the final error per joint in % (n,)."""

@final
class SimulationResult:
    """Time series of one closed-loop run, one sample per control step."""

    @property
    def controller(self) -> str:
        """The controller's name."""
    @property
    def joint_names(self) -> list[str]:
        """Joint names of the simulated robot."""
    @property
    def time(self) -> NDArray[np.float64]:
        """Sample times (K,) in s."""
    @property
    def q(self) -> NDArray[np.float64]:
        """True joint positions (K, n)."""
    @property
    def v(self) -> NDArray[np.float64]:
        """True joint velocities (K, n)."""
    @property
    def tau(self) -> NDArray[np.float64]:
        """Commanded joint torques (K, n)."""
    @property
    def error(self) -> NDArray[np.float64]:
        """Tracking error ``q_ref - q`` of the true state (K, n)."""
    def summary(self) -> TrackingSummary:
        """Maximum and final absolute tracking error per joint."""
    def __len__(self) -> int:
        """Number of samples."""

def simulate(
    robot: Robot,
    controller: Pid | ComputedTorque,
    reference: JointTrajectory | Trajectory,
    *,
    step: float = 1e-3,
    integrator: Literal["rk4", "euler"] = "rk4",
    noise_q: float = 0.0,
    noise_v: float = 0.0,
    seed: int = 0,
    settle_time: float = 0.0,
    payload: _Payload | None = None,
    gravity: ArrayLike | None = None,
    friction: bool = False,
    tcp_wrench: ArrayLike | None = None,
) -> SimulationResult:
    """Closed-loop tracking of ``reference`` by ``controller`` on ``robot`` (forward dynamics).

    ``payload``, ``gravity``, ``friction`` and ``tcp_wrench`` are the robot's true ones (give
    the controller another model or payload for a mismatch); seeded Gaussian sensor noise
    ``noise_q`` (rad), ``noise_v`` (rad/s). Runs without the GIL.
    """

def compare_tracking(candidate: SimulationResult, baseline: SimulationResult) -> TrackingComparison:
    """The Table-7 comparison of two runs of the same robot."""

class _TrackingExperiment(TypedDict):
    ctc: SimulationResult
    pid: SimulationResult
    comparison: TrackingComparison
    reference: JointTrajectory

def tracking_experiment(
    *,
    times: ArrayLike | None = None,
    waypoints: ArrayLike | None = None,
    model_mass_error: float = 0.1,
    bandwidth: float = 20.0,
    noise_q: float = 1e-4,
    noise_v: float = 1e-3,
    settle_time: float = 0.5,
    seed: int = 42,
) -> _TrackingExperiment:
    """The paper's CTC-versus-PID experiment on rotcal6 (section 4.2, Table 7)."""

# --- kinematic identification (rotcal.calib) --------------------------------------------

class _Identifiability(TypedDict):
    rank: int
    condition_number: float
    estimated: list[str]
    fixed: dict[str, list[str]]

def identifiability(robot: Robot, q: ArrayLike, rank_tolerance: float = 1e-6) -> _Identifiability:
    """Which kinematic parameters the configurations ``q`` (M, n) can identify on ``robot``."""

@final
class IdentificationResult:
    """The outcome of :func:`identify`."""

    @property
    def robot(self) -> Robot:
        """The identified robot."""
    @property
    def dh_parameters(self) -> NDArray[np.float64]:
        """Identified modified-D-H rows ``(a, alpha, d, theta_offset)``, (n, 4)."""
    @property
    def base(self) -> NDArray[np.float64]:
        """Identified base pose (device <- link_0), (4, 4)."""
    @property
    def tool(self) -> NDArray[np.float64]:
        """Identified tool transform (flange <- TCP; translation identified), (4, 4)."""
    @property
    def estimated(self) -> list[str]:
        """Names of the estimated parameters."""
    @property
    def std(self) -> NDArray[np.float64]:
        """Standard deviations of the estimated parameters, in ``estimated`` order."""
    @property
    def identifiability(self) -> _Identifiability:
        """The identifiability report."""
    @property
    def rms_before(self) -> float:
        """RMS position residual per coordinate with the nominal arm, m."""
    @property
    def rms_after(self) -> float:
        """RMS position residual per coordinate with the identified arm, m."""
    @property
    def iterations(self) -> int:
        """Levenberg-Marquardt iterations spent."""
    @property
    def converged(self) -> bool:
        """Whether the fit reached its optimum (False with ``max_iterations=0``)."""
    @property
    def stop_reason(self) -> str:
        """Why the iteration stopped, in words."""
    @property
    def warnings(self) -> list[str]:
        """Data warnings, each starting with its name (``condition_number``)."""

def identify(
    robot: Robot,
    q: ArrayLike,
    positions: ArrayLike,
    *,
    max_iterations: int = 50,
    rank_tolerance: float = 1e-6,
    tolerance: float = 1e-14,
) -> IdentificationResult:
    """Identifies D-H rows, base and tool offset from measured TCP positions (M, 3) at ``q`` (M, n)."""

class _GroupStats(TypedDict):
    count: int
    rms: float
    max: float

class _ResidualStats(TypedDict, total=False):
    position: _GroupStats
    orientation: _GroupStats
    distance: _GroupStats

@final
class RobotIdentification:
    """The outcome of :func:`identify_robot`."""

    @property
    def robot(self) -> Robot:
        """The identified robot (placements, base and tool replaced); its FK reproduces the fit."""
    @property
    def converged(self) -> bool:
        """Whether the fit reached its optimum (False with ``max_iterations=0``)."""
    @property
    def stop_reason(self) -> str:
        """Why the iteration stopped, in words."""
    @property
    def iterations(self) -> int:
        """Levenberg-Marquardt iterations spent."""
    @property
    def estimated(self) -> list[str]:
        """Names of the estimated parameters."""
    @property
    def values(self) -> NDArray[np.float64]:
        """Values of the estimated parameters relative to the nominal model, in ``estimated`` order."""
    @property
    def std(self) -> NDArray[np.float64]:
        """Standard deviations of the estimated parameters, in ``estimated`` order."""
    @property
    def compliance(self) -> NDArray[np.float64]:
        """Identified gravity compliance of every joint (0 where not identified)."""
    @property
    def identifiability(self) -> _Identifiability:
        """The identifiability report of the complete model."""
    @property
    def before(self) -> _ResidualStats:
        """Residuals with the nominal model, by kind."""
    @property
    def after(self) -> _ResidualStats:
        """Residuals with the identified model, by kind."""
    @property
    def noise_ratio(self) -> float | None:
        """RMS of the noise-whitened residual per degree of freedom (None without a stated noise)."""
    @property
    def warnings(self) -> list[str]:
        """The data warnings, each starting with its name."""
    @property
    def screws(self) -> NDArray[np.float64]:
        """Each chain joint's screw axis ``(w, v)`` in the world frame at q = 0, (k, 6)."""
    def predict(self, q: ArrayLike) -> NDArray[np.float64]:
        """TCP poses (N, 4, 4) at the joint readings ``q`` (N, n), gravity deflection included."""

def identify_robot(
    robot: Robot,
    q: ArrayLike,
    positions: ArrayLike | None = None,
    *,
    poses: ArrayLike | None = None,
    distances: ArrayLike | None = None,
    q_other: ArrayLike | None = None,
    weights: ArrayLike | None = None,
    position_noise: float | None = None,
    orientation_noise: float | None = None,
    compliance: bool = False,
    gravity: ArrayLike | None = None,
    max_iterations: int = 100,
    tolerance: float = 1e-14,
    rank_tolerance: float = 1e-6,
    min_coverage: float = 0.1,
    max_condition_number: float = 1e4,
    strict: bool = False,
) -> RobotIdentification:
    """Identifies the complete kinematic model of any serial robot from positions, poses or distances."""

def model_identifiability(
    robot: Robot,
    q: ArrayLike,
    *,
    poses: bool = False,
    compliance: bool = False,
    rank_tolerance: float = 1e-6,
) -> _Identifiability:
    """Which parameters of ``robot``'s complete model measurements at ``q`` (M, n) can identify."""

def select_poses(
    robot: Robot,
    candidates: ArrayLike,
    count: int,
    *,
    seed: int = 0,
    poses: bool = False,
    compliance: bool = False,
    rank_tolerance: float = 1e-6,
    max_passes: int = 20,
) -> tuple[NDArray[np.int64], float]:
    """Picks ``count`` candidates (K, n) within the limits that maximise O1: ``(indices, o1)``."""

# --- point clouds (rotcal.pointcloud) ---------------------------------------------------

def voxel_downsample(points: ArrayLike, voxel_size: float) -> NDArray[np.float64]:
    """Centroid of the points (N, 3) of each cubic voxel of edge ``voxel_size``: (M, 3)."""

def statistical_outlier_removal(
    points: ArrayLike, k: int = 12, std_ratio: float = 2.5
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Drops points with an unusually large mean neighbour distance: ``(kept (M, 3), indices (M,))``."""

def estimate_normals(
    points: ArrayLike, k: int = 12, viewpoint: ArrayLike | None = None, reference: ArrayLike | None = None
) -> NDArray[np.float64]:
    """PCA unit normals (N, 3), oriented towards ``viewpoint`` (default origin) or along ``reference``."""

def bilateral_filter(
    points: ArrayLike,
    normals: ArrayLike,
    k: int = 12,
    sigma_spatial: float = 3e-3,
    sigma_range: float = 0.6e-3,
) -> NDArray[np.float64]:
    """Bilateral filtering of the points (N, 3) along their normals (N, 3): moved points (N, 3)."""

class _PlaneSegmentation(TypedDict):
    normal: NDArray[np.float64]
    offset: float
    inliers: NDArray[np.int64]
    outliers: NDArray[np.int64]

def segment_plane(
    points: ArrayLike, threshold: float = 2e-3, iterations: int = 200, seed: int = 0
) -> _PlaneSegmentation:
    """The dominant plane ``normal . x = offset`` by seeded RANSAC, refitted to its inliers."""

@final
class TriangleMesh:
    """An indexed triangle mesh (m)."""

    def __new__(cls, vertices: ArrayLike, triangles: ArrayLike) -> TriangleMesh:
        """A mesh from vertices (V, 3) and triangles (T, 3) of vertex indices."""
    @staticmethod
    def read(path: _Path) -> TriangleMesh:
        """Reads a mesh file: STL (ASCII or binary), OBJ, Collada ``.dae`` or PLY, by the
        extension; units as stored (Collada by its ``<unit>``)."""
    @staticmethod
    def read_stl(path: _Path) -> TriangleMesh:
        """:meth:`read` under its earlier name (any of the formats)."""
    @staticmethod
    def cuboid(size: ArrayLike) -> TriangleMesh:
        """An axis-aligned box of ``size`` (3,) centred on the origin."""
    @staticmethod
    def box_with_bore(
        size: ArrayLike, centre: tuple[float, float], radius: float, depth: float, segments: int = 32
    ) -> TriangleMesh:
        """A box with a blind bore from its top face at ``centre`` (x, y)."""
    @staticmethod
    def l_bracket(length: float, height: float, width: float, thickness: float) -> TriangleMesh:
        """An L-shaped bracket."""
    @staticmethod
    def cylinder(radius: float, length: float, segments: int = 32) -> TriangleMesh:
        """A closed cylinder along z centred on the origin."""
    @property
    def vertices(self) -> NDArray[np.float64]:
        """The vertices (V, 3)."""
    @property
    def triangles(self) -> NDArray[np.int64]:
        """The triangles (T, 3) as vertex indices."""
    @property
    def area(self) -> float:
        """Surface area, m^2."""
    @property
    def volume(self) -> float:
        """Enclosed volume, m^3 (meaningful for a closed mesh with outward faces)."""
    def transformed(self, pose_: ArrayLike) -> TriangleMesh:
        """The mesh moved by ``pose_`` (4, 4)."""
    def sample(self, n: int, seed: int = 0) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``n`` area-weighted surface points with their outward normals: ``(points, normals)``."""

@final
class Template:
    """A trained part template: ICP surface samples and FPFH features of synthetic views."""

    def __new__(
        cls,
        mesh: TriangleMesh,
        camera: Camera,
        distance: float = 0.5,
        tilt: float = 0.6108652381980153,
        samples: int = 20000,
        seed: int = 0,
    ) -> Template:
        """Trains on ``mesh`` for a scene camera at ``distance`` m tilted ``tilt`` rad."""
    @staticmethod
    def for_part(mesh: TriangleMesh, samples: int = 20000, seed: int = 0) -> Template:
        """Trains on ``mesh`` over the whole view sphere, every length sized by the part."""
    @staticmethod
    def from_cloud(points: ArrayLike, normals: ArrayLike | None = None) -> Template:
        """Trains on a model cloud: (N, 6) points with normals, or (N, 3) and ``normals``."""
    def save(self, path: _Path) -> None:
        """Saves the trained template to ``path``."""
    @staticmethod
    def load(path: _Path) -> Template:
        """Loads a template saved by :meth:`save`."""
    def to_bytes(self) -> bytes:
        """The template as bytes (the :meth:`save` format)."""
    @staticmethod
    def from_bytes(data: bytes) -> Template:
        """A template from :meth:`to_bytes` output."""
    def __reduce__(self) -> tuple[Callable[[bytes], Template], tuple[bytes]]:
        """Pickling: rebuilt from its bytes by :func:`_template_from_bytes`."""
    @property
    def symmetry(self) -> _Symmetry:
        """The part's rotational symmetries: ``elements`` (K, 4, 4) motions mapping it onto itself
        (identity excluded) and ``axis``, None or ``(point, direction)`` of a continuous axis."""
    @property
    def diameter(self) -> float:
        """The bounding-box diagonal of the part, m."""
    @property
    def feature_points(self) -> NDArray[np.float64]:
        """The feature points (M, 3) in the part frame."""

class _Ambiguity(TypedDict):
    pose: NDArray[np.float64]
    fitness: float
    inlier_rmse: float
    angle: float
    symmetric: bool

class _Symmetry(TypedDict):
    elements: NDArray[np.float64]
    axis: tuple[NDArray[np.float64], NDArray[np.float64]] | None

@final
class Registration:
    """The result of :func:`estimate_pose`."""

    @property
    def pose(self) -> NDArray[np.float64]:
        """Scene (camera) <- part, (4, 4)."""
    @property
    def fitness(self) -> float:
        """Fraction of the segmented scene points within the ICP distance of the part."""
    @property
    def inlier_rmse(self) -> float:
        """RMS point-to-plane residual of those points, m."""
    @property
    def iterations(self) -> int:
        """Iterations of the final ICP."""
    @property
    def ambiguity(self) -> _Ambiguity | None:
        """A clearly distinct pose that fits almost as well (symmetric parts), or None."""
    @property
    def equivalent_poses(self) -> NDArray[np.float64]:
        """The poses equal to ``pose`` up to the part's symmetries, (K, 4, 4), ``pose`` excluded."""
    @property
    def symmetry_axis(self) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
        """``(point, direction)`` in the scene frame of a continuous symmetry axis, or None."""
    @property
    def below_support(self) -> float:
        """Share of the part's surface samples beyond the removed support plane."""
    @property
    def success(self) -> bool:
        """The self-check (coverage, see-through violation, inlier RMSE); False: not found."""
    @property
    def score(self) -> float:
        """The visibility-aware score: coverage less twice the violation."""
    @property
    def visibility(self) -> _Visibility:
        """The visibility check of the pose."""
    @property
    def hypotheses(self) -> list[_Hypothesis]:
        """The refined hypotheses with their scores, best first."""
    @property
    def times(self) -> _StageTimes:
        """Seconds per stage."""
    @property
    def plane(self) -> tuple[NDArray[np.float64], float] | None:
        """The removed support plane ``(normal (3,), offset)``, or None."""

class _Visibility(TypedDict):
    score: float
    coverage: float
    violation: float
    occlusion: float
    explained: int

class _Hypothesis(_Visibility):
    pose: NDArray[np.float64]
    fitness: float
    inlier_rmse: float
    below_support: float
    rank: float

class _StageTimes(TypedDict):
    preprocess: float
    features: float
    coarse: float
    refine: float
    finish: float

def _inject_panic() -> bool:
    """Test hook: the next call of any rotcal function panics inside its panic guard (raising
    :class:`RotcalInternalError`); returns whether a panic was already pending."""

def _clear_injected_panic() -> bool:
    """Test hook: clears a pending injected panic; returns whether one was pending."""

def _unpickle(cls: str, state: object) -> object:
    """Rebuilds a pickled rotcal object from its class name and state (what ``__reduce__``
    returns)."""

def _template_from_bytes(data: bytes) -> Template:
    """Rebuilds a pickled template."""

def _camera_from_opencv(camera_matrix: ArrayLike, dist_coeffs: ArrayLike | None, size: tuple[int, int]) -> Camera:
    """Rebuilds a pickled camera (:meth:`Camera.from_opencv`)."""

def read_point_cloud(
    path: _Path, *, unit: str = "m"
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None, NDArray[np.uint8] | None]:
    """Reads a PLY or PCD file: ``(points (N, 3) m, normals or None, colors uint8 or None)``."""

def write_point_cloud(
    path: _Path,
    points: ArrayLike,
    normals: ArrayLike | None = None,
    colors: ArrayLike | None = None,
    *,
    encoding: str = "binary",
    unit: str = "m",
) -> None:
    """Writes a ``.ply`` or ``.pcd`` file (``ascii``, ``binary`` or PCD ``binary_compressed``)."""

def estimate_pose(
    points: ArrayLike,
    template: Template,
    *,
    viewpoint: ArrayLike | None = None,
    voxel: float | None = None,
    plane: bool = True,
    plane_threshold: float | None = None,
    bilateral: bool = True,
    max_correspondence_distance: float | None = None,
    seed: int = 0,
    coarse: Literal["cascade", "both", "sac_ia", "ppf"] = "cascade",
) -> Registration:
    """The pose of ``template``'s part in the scene ``points`` (N, 3): filters, point-pair-feature
    voting (then SAC-IA if the voted pose fails the self-check: ``coarse="cascade"``), ICP,
    visibility-aware ranking."""

def render_depth_scene(
    camera: Camera,
    camera_pose: ArrayLike,
    objects: Sequence[tuple[TriangleMesh, ArrayLike]],
    *,
    table: tuple[float, float] | None = None,
    depth_noise: float = 0.0,
    dropout: float = 0.0,
    seed: int = 0,
) -> tuple[NDArray[np.float64], NDArray[np.uint32]]:
    """A synthetic depth scene: ``(points (N, 3) camera frame, labels (N,))``, 0 the table."""

def tilted_camera_pose(distance: float, tilt: float) -> NDArray[np.float64]:
    """World <- camera at ``distance`` from the origin, looking at it, tilted ``tilt`` rad."""

def resting_pose(mesh: TriangleMesh, rotation: ArrayLike, x: float, y: float) -> NDArray[np.float64]:
    """World <- object resting ``mesh`` rotated by ``rotation`` (3, 3) on the table at (x, y)."""

# --- multi-station alignment (rotcal.alignment) -----------------------------------------

DEVIATION_COLUMNS: list[str]

class _Station(TypedDict):
    hole: NDArray[np.float64]
    diameter: float

class _Insertion(TypedDict):
    clearance_mm: float
    mouth_offset_mm: float
    depth_offset_mm: float
    tilt_deg: float
    inserted: bool

@final
class AlignmentRun:
    """One alignment: the deviation after every step."""

    @property
    def station(self) -> int:
        """Station index."""
    @property
    def steps(self) -> NDArray[np.float64]:
        """Deviation per step (S, 8), columns ``DEVIATION_COLUMNS``; row 0 the start, 1 coarse."""
    @property
    def last(self) -> dict[str, float]:
        """The final deviation, column -> value."""
    @property
    def converged(self) -> bool:
        """Whether the verified final error is within the tolerances."""
    @property
    def status(self) -> Literal["converged", "stopped", "failed"]:
        """How the run ended."""
    @property
    def estimated_error(self) -> dict[str, float] | None:
        """The touch-off's estimate of the remaining error (None for a failed run)."""
    @property
    def insertion(self) -> _Insertion | None:
        """The insertion check of the final pose (None for a failed run)."""
    @property
    def reacquisitions(self) -> int:
        """Times the hole was re-acquired by the search pattern."""
    @property
    def failure(self) -> str | None:
        """Why a failed run stopped."""

@final
class AlignmentStats:
    """Statistics of repeated alignments (Table 9) over the final deviations, per axis."""

    @property
    def runs(self) -> int:
        """Number of runs."""
    @property
    def mean(self) -> NDArray[np.float64]:
        """Mean of |deviation| per axis (6,): alpha, beta, gamma in degrees, x, y, z in mm."""
    @property
    def max(self) -> NDArray[np.float64]:
        """Maximum of |deviation| per axis (6,)."""
    @property
    def std(self) -> NDArray[np.float64]:
        """Standard deviation of |deviation| per axis (6,)."""
    @property
    def mean_angle_deg(self) -> float:
        """Mean total rotation error, degrees."""
    @property
    def mean_distance_mm(self) -> float:
        """Mean total position error, mm."""
    @property
    def converged(self) -> int:
        """Runs whose verified final error met the tolerances."""
    @property
    def stopped(self) -> int:
        """Runs stopped with a verified error above the tolerances."""
    @property
    def failed(self) -> int:
        """Runs that could not finish."""
    @property
    def within_tolerance(self) -> int:
        """Runs whose true final error is within the tolerances."""
    @property
    def insertion_rate(self) -> float:
        """Fraction of the runs whose shaft enters the hole."""
    def insertion_rate_vs_clearance(self, clearances_mm: ArrayLike) -> NDArray[np.float64]:
        """The insertion success rate at each radial clearance (mm)."""
    @property
    def finals(self) -> NDArray[np.float64]:
        """Final deviations of every run (runs, 8)."""

@final
class AlignmentCell:
    """The simulated multi-station shaft-to-hole cell of section 4.3."""

    def __new__(
        cls,
        stations: Sequence[Mapping[str, Any]],
        *,
        robot: Robot | None = None,
        global_camera_pose: ArrayLike | None = None,
        global_camera_pose_calibrated: ArrayLike | None = None,
        hand_eye: ArrayLike | None = None,
        hand_eye_calibrated: ArrayLike | None = None,
        global_camera: Camera | None = None,
        local_camera: Camera | None = None,
        length_error: float = 0.3e-3,
        angle_error: float = 0.0005235987755982988,
        pixel_noise: float = 0.2,
        hand_eye_translation_error: float = 0.02e-3,
        hand_eye_rotation_error: float = 0.00017453292519943296,
        global_translation_error: float = 1e-3,
        global_rotation_error: float = 0.0017453292519943296,
        shaft_diameter: float = 9.95e-3,
        shaft_length: float = 0.15,
        standoff: float = 0.02,
        insertion_depth: float = 0.015,
        seed: int = 0,
    ) -> AlignmentCell:
        """A custom cell: stations (dicts with ``hole`` (4, 4) and ``diameter``), robot, cameras
        and calibration results; unreachable or unseen stations are refused."""
    @staticmethod
    def from_toml(path: _Path) -> AlignmentCell:
        """A custom cell from a TOML file (robot, stations, camera poses, calibration results, options)."""
    @property
    def global_camera_pose_calibrated(self) -> NDArray[np.float64]:
        """World <- global camera as calibrated, (4, 4)."""
    @property
    def hand_eye_calibrated(self) -> NDArray[np.float64]:
        """Flange <- local camera as calibrated, (4, 4)."""

    @staticmethod
    def paper(
        *,
        length_error: float = 0.3e-3,
        angle_error: float = 0.0005235987755982988,
        pixel_noise: float = 0.2,
        hand_eye_translation_error: float = 0.02e-3,
        hand_eye_rotation_error: float = 0.00017453292519943296,
        global_translation_error: float = 1e-3,
        global_rotation_error: float = 0.0017453292519943296,
        shaft_diameter: float = 9.95e-3,
        shaft_length: float = 0.15,
        standoff: float = 0.02,
        insertion_depth: float = 0.015,
        seed: int = 0,
    ) -> AlignmentCell:
        """The paper's cell with seeded arm and calibration errors."""
    @property
    def stations(self) -> list[_Station]:
        """The stations (holes)."""
    @property
    def global_camera_pose(self) -> NDArray[np.float64]:
        """World <- global camera (true), (4, 4)."""
    @property
    def hand_eye(self) -> NDArray[np.float64]:
        """Flange <- local camera (true), (4, 4)."""
    def start_configuration(self, seed: int) -> NDArray[np.float64]:
        """A seeded random start configuration near the home pose (6,)."""
    def align(
        self,
        station: int,
        start: ArrayLike | None = None,
        seed: int = 0,
        *,
        gain: float = 0.8,
        translation_tolerance: float = 0.03e-3,
        rotation_tolerance: float = 0.0005235987755982988,
        max_fine_steps: int = 8,
        verify_translation_noise: float = 3e-6,
        verify_rotation_noise: float = 3.490658503988659e-5,
        max_verified_corrections: int = 0,
        search_steps: int = 24,
    ) -> AlignmentRun:
        """Coarse (global camera) then fine (local camera) alignment with hole ``station``."""
    def repeat(
        self,
        station: int,
        runs: int,
        seed: int = 0,
        *,
        gain: float = 0.8,
        translation_tolerance: float = 0.03e-3,
        rotation_tolerance: float = 0.0005235987755982988,
        max_fine_steps: int = 8,
        verify_translation_noise: float = 3e-6,
        verify_rotation_noise: float = 3.490658503988659e-5,
        max_verified_corrections: int = 0,
        search_steps: int = 24,
    ) -> AlignmentStats:
        """``runs`` alignments of ``station`` (run k seeded ``seed + k``): Table-9 statistics."""
