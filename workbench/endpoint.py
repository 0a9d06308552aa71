"""The sampling endpoint X_end (paper section 2.5, eqs. 6-14; algorithm.md section 4).

A camera pose near the fruit from which the fruit is fully in view, turned into a joint
configuration by closed-form IK: the goal the planner drives to before servoing takes over.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from workbench.robot.ur3 import CAMERA, UR3
from workbench.scene.model import Camera, Scene


class EndpointStatus(enum.Enum):
    SUCCESS = "success"
    GOAL_UNREACHABLE = "goal_unreachable"  # no camera pose in the shell has an IK solution
    GOAL_IN_COLLISION = "goal_in_collision"  # some have, but every solution collides


@dataclass(frozen=True, kw_only=True)
class EndpointOptions:
    """orientation: "look-at" (optical axis through the fruit centre, random roll; accepted at
    once) or "paper" (Shoemake-uniform quaternion, eq. 8, rejected until the fruit is in view).
    fov: "exact" (sphere silhouette inside the image, [decision] of section 4) or "paper"
    (eqs. 12-14 with the paper's 69 x 42 degree field of view, for comparison).
    shell_ratio: R_max / R_min (1.5 in the paper). max_attempts: shell positions tried.
    endpoint_tries: X_end candidates the pipeline tries in turn when the planner exhausts its
    share of the budget. try_growth: each try's share is this many times the one before
    (1 splits the budget evenly, as round 5 did); see `workbench.api.solve`.
    """

    orientation: str = "look-at"
    fov: str = "exact"
    shell_ratio: float = 1.5
    max_attempts: int = 300
    orientation_tries: int = 2000
    paper_fov_deg: tuple[float, float] = (69.0, 42.0)
    endpoint_tries: int = 16
    try_growth: float = 1.25

    def __post_init__(self) -> None:
        if self.orientation not in ("look-at", "paper"):
            raise ValueError(f"orientation: {self.orientation!r} is not one of 'look-at', 'paper'")
        if self.fov not in ("exact", "paper"):
            raise ValueError(f"fov: {self.fov!r} is not one of 'exact', 'paper'")
        if not self.shell_ratio >= 1.0:
            raise ValueError(f"shell_ratio: {self.shell_ratio!r} must be >= 1")
        if not (isinstance(self.max_attempts, int) and self.max_attempts >= 1):
            raise ValueError(f"max_attempts: {self.max_attempts!r} must be an integer >= 1")
        if not (isinstance(self.orientation_tries, int) and self.orientation_tries >= 1):
            raise ValueError(
                f"orientation_tries: {self.orientation_tries!r} must be an integer >= 1"
            )
        if not (isinstance(self.endpoint_tries, int) and self.endpoint_tries >= 1):
            raise ValueError(f"endpoint_tries: {self.endpoint_tries!r} must be an integer >= 1")
        growth = self.try_growth
        number = isinstance(growth, int | float) and not isinstance(growth, bool)
        if not (number and math.isfinite(growth) and growth >= 1.0):
            raise ValueError(f"try_growth: {growth!r} must be a finite number >= 1")


@dataclass(frozen=True, kw_only=True)
class Endpoint:
    """status; q (6,) the goal configuration (None unless SUCCESS); oMcam (4,4) the chosen
    camera pose; r_min, r_max the shell radii (eq. 9); attempts: shell positions tried;
    ik_solutions: how many IK solutions were examined."""

    status: EndpointStatus
    q: np.ndarray | None
    oMcam: np.ndarray | None
    center: np.ndarray
    r_min: float
    r_max: float
    attempts: int
    ik_solutions: int = 0
    rejected_in_collision: int = 0
    tried: list[np.ndarray] = field(default_factory=list, repr=False)

    @property
    def success(self) -> bool:
        return self.status is EndpointStatus.SUCCESS


def shell_radii(camera: Camera, fruit_radius: float, ratio: float = 1.5) -> tuple[float, float]:
    """R_min = d_min + r (eq. 9), R_max = ratio * R_min."""
    r_min = camera.d_min + fruit_radius
    return r_min, ratio * r_min


def sample_shell(
    rng: np.random.Generator, center: np.ndarray, r_min: float, r_max: float, n: int = 1
) -> np.ndarray:
    """(n, 3) points uniform in the volume of the shell r_min <= |x - center| <= r_max.
    [decision] eq. 7 compares a squared distance with radii; distances are meant."""
    direction = rng.normal(size=(n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    u = rng.random(n)
    radius = np.cbrt(r_min**3 + u * (r_max**3 - r_min**3))  # inverse CDF of r^2 dr
    return np.asarray(center) + radius[:, None] * direction


def shoemake_quaternions(rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, 4) uniform unit quaternions wxyz (Shoemake 1992); eq. 8 is a garbled form of it."""
    u1, u2, u3 = rng.random((3, n))
    a, b = np.sqrt(1.0 - u1), np.sqrt(u1)
    x, y = a * np.sin(2 * np.pi * u2), a * np.cos(2 * np.pi * u2)
    z, w = b * np.sin(2 * np.pi * u3), b * np.cos(2 * np.pi * u3)
    return np.column_stack([w, x, y, z])


def quaternion_to_matrix(wxyz: np.ndarray) -> np.ndarray:
    """(n, 3, 3) rotation matrices of (n, 4) unit quaternions wxyz."""
    w, x, y, z = np.asarray(wxyz, dtype=float).T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=-2,
    )


def look_at(position: np.ndarray, target: np.ndarray, roll: float) -> np.ndarray:
    """(4,4) camera pose at `position` whose optical axis (z) passes through `target`, turned
    by `roll` about that axis (roll 0: image x axis horizontal when the axis is not vertical)."""
    z = np.asarray(target, dtype=float) - position
    z /= np.linalg.norm(z)
    up = np.array([0.0, 0.0, 1.0]) if abs(z[2]) < 0.99 else np.array([1.0, 0.0, 0.0])
    x = np.cross(z, up)  # OpenCV axes: x right, y down
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    c, s = np.cos(roll), np.sin(roll)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([c * x + s * y, -s * x + c * y, z])
    T[:3, 3] = position
    return T


def sphere_in_view(camera: Camera, center_cam: np.ndarray, radius: float) -> np.ndarray:
    """Whether spheres (n, 3) given in the camera frame lie fully inside the view.

    [decision] section 4: the silhouette lies inside the image exactly when the sphere is on the
    inner side of each of the four frustum planes by at least its radius (the frustum is an
    intersection of half-spaces through the optical centre), and its depth range is within
    [d_min, d_max].
    """
    c = np.atleast_2d(center_cam)
    X, Y, Z = c[:, 0], c[:, 1], c[:, 2]
    fx, fy, cx, cy, W, H = camera.fx, camera.fy, camera.cx, camera.cy, camera.width, camera.height
    # Inward normals of the planes u = 0, u = W, v = 0, v = H (through the optical centre).
    left = (fx * X + cx * Z) / np.hypot(fx, cx)
    right = (-fx * X + (W - cx) * Z) / np.hypot(fx, W - cx)
    top = (fy * Y + cy * Z) / np.hypot(fy, cy)
    bottom = (-fy * Y + (H - cy) * Z) / np.hypot(fy, H - cy)
    inside = np.minimum(np.minimum(left, right), np.minimum(top, bottom)) >= radius
    return inside & (Z - radius >= camera.d_min) & (Z + radius <= camera.d_max)


def sphere_in_view_paper(
    camera: Camera, center_cam: np.ndarray, radius: float, fov_deg=(69.0, 42.0)
) -> np.ndarray:
    """The paper's eqs. 12-14 reading: the fruit's angular extent within half the stated FOV
    horizontally and vertically, and its depth within range. Inexact for a pinhole camera."""
    c = np.atleast_2d(center_cam)
    dist = np.linalg.norm(c, axis=1)
    angular_radius = np.arcsin(np.clip(radius / np.maximum(dist, 1e-12), 0.0, 1.0))
    half_h, half_v = np.radians(fov_deg[0]) / 2, np.radians(fov_deg[1]) / 2
    ok_h = np.abs(np.arctan2(c[:, 0], c[:, 2])) + angular_radius <= half_h
    ok_v = np.abs(np.arctan2(c[:, 1], c[:, 2])) + angular_radius <= half_v
    depth_ok = (c[:, 2] - radius >= camera.d_min) & (c[:, 2] + radius <= camera.d_max)
    return ok_h & ok_v & depth_ok & (c[:, 2] > 0)


def _orientation(
    rng: np.random.Generator,
    position: np.ndarray,
    scene: Scene,
    options: EndpointOptions,
) -> np.ndarray | None:
    center = np.asarray(scene.target.center, dtype=float)
    if options.orientation == "look-at":
        return look_at(position, center, roll=rng.uniform(-np.pi, np.pi))
    # Paper mode: uniform orientations, rejected until the fruit is fully in view.
    R = quaternion_to_matrix(shoemake_quaternions(rng, options.orientation_tries))
    center_cam = np.einsum("nji,j->ni", R, center - position)  # R^T (O - p)
    test = sphere_in_view if options.fov == "exact" else sphere_in_view_paper
    ok = np.flatnonzero(test(scene.intrinsics, center_cam, scene.target.radius))
    if ok.size == 0:
        return None
    T = np.eye(4)
    T[:3, :3] = R[ok[0]]
    T[:3, 3] = position
    return T


def choose_endpoint(
    scene: Scene,
    robot: UR3,
    is_state_valid,
    q_start: np.ndarray,
    rng: np.random.Generator,
    options: EndpointOptions | None = None,
    *,
    accept=None,
) -> Endpoint:
    """Sample camera poses in the shell around the target until one has a collision-free IK
    solution within the joint limits; return the solution nearest `q_start`.

    is_state_valid: callable q (6,) -> bool, the world the planner will use.
    accept: optional callable q (6,) -> bool, a further test of a candidate (the picking run
    asks that the straight approach from X_end to the fruit be free); rejections count as
    `rejected_in_collision`.
    """
    options = options or EndpointOptions()
    center = np.asarray(scene.target.center, dtype=float)
    r_min, r_max = shell_radii(scene.intrinsics, scene.target.radius, options.shell_ratio)
    ik_solutions = 0
    in_collision = 0
    tried: list[np.ndarray] = []
    for attempt in range(1, options.max_attempts + 1):
        position = sample_shell(rng, center, r_min, r_max)[0]
        tried.append(position)
        oMcam = _orientation(rng, position, scene, options)
        if oMcam is None:
            continue
        solutions = robot.ik_within_limits(oMcam, q_ref=q_start, frame=CAMERA)
        ik_solutions += len(solutions)
        for q in solutions:  # nearest the start first
            if is_state_valid(q) and (accept is None or accept(q)):
                return Endpoint(
                    status=EndpointStatus.SUCCESS,
                    q=q,
                    oMcam=oMcam,
                    center=center,
                    r_min=r_min,
                    r_max=r_max,
                    attempts=attempt,
                    ik_solutions=ik_solutions,
                    rejected_in_collision=in_collision,
                    tried=tried,
                )
            in_collision += 1
    status = EndpointStatus.GOAL_IN_COLLISION if ik_solutions else EndpointStatus.GOAL_UNREACHABLE
    return Endpoint(
        status=status,
        q=None,
        oMcam=None,
        center=center,
        r_min=r_min,
        r_max=r_max,
        attempts=options.max_attempts,
        ik_solutions=ik_solutions,
        rejected_in_collision=in_collision,
        tried=tried,
    )


LINE_OF_SIGHT_RADII = 6  # distances along the line of sight, R_min to R_max
LINE_OF_SIGHT_ROLLS = 12  # rolls about the optical axis at each distance, the view's first


def aim(R: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """The rotation nearest R whose z axis is the unit vector `axis` (R turned by the
    smallest angle)."""
    z = R[:, 2]
    v = np.cross(z, axis)
    s, c = np.linalg.norm(v), float(z @ axis)
    if s < 1e-12:
        return R.copy()
    k = v / s
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return (np.eye(3) + s * K + (1 - c) * K @ K) @ R


def line_of_sight_endpoint(
    scene: Scene,
    robot: UR3,
    is_state_valid,
    q_start: np.ndarray,
    view: np.ndarray,
    options: EndpointOptions | None = None,
    *,
    accept=None,
    pick_distance: float = 0.0,
    pick_valid=None,
) -> Endpoint:
    """X_end on the line of sight of `view` (4,4), the camera pose the whole fruit was seen
    from: the camera R_min .. R_max from the fruit centre on the line to the view's position,
    turned by the least rotation to look at the centre, first with the view's own roll, then
    others in a fixed order. At each roll the arm's postures are those of the picking pose
    (the camera `pick_distance` from the centre on the same line): each IK solution there that
    `pick_valid` accepts, nearest `q_start` first, and at X_end the IK solution nearest it, so
    that the slide from X_end to the fruit keeps the posture that is free at the fruit.

    [decision] issue-13: in a dense cluster a random shell position rarely has a free line of
    approach, and the X_end posture nearest the start is often one whose picking pose collides.
    The line the fruit was seen along is clear of what would block the view, and the scene
    generator keeps a free picking pose on it. The pick tries it when the shell gives no
    accepted X_end. Deterministic (no random draw)."""
    options = options or EndpointOptions()
    center = np.asarray(scene.target.center, dtype=float)
    r_min, r_max = shell_radii(scene.intrinsics, scene.target.radius, options.shell_ratio)
    view = np.asarray(view, dtype=float)
    direction = view[:3, 3] - center
    direction /= np.linalg.norm(direction)
    seen = aim(view[:3, :3], -direction)
    step = 2 * np.pi / LINE_OF_SIGHT_ROLLS
    rolls = [0.0]
    rolls += [sign * k * step for k in range(1, LINE_OF_SIGHT_ROLLS // 2) for sign in (1, -1)]
    rolls.append(np.pi)
    ik_solutions = in_collision = attempts = 0
    tried: list[np.ndarray] = []

    def camera_at(rotation: np.ndarray, distance: float) -> np.ndarray:
        oMcam = np.eye(4)
        oMcam[:3, :3] = rotation
        oMcam[:3, 3] = center + distance * direction
        return oMcam

    for roll in rolls:
        c, s = np.cos(roll), np.sin(roll)
        rotation = seen @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        postures = robot.ik_within_limits(camera_at(rotation, pick_distance), q_start, CAMERA)
        for posture in postures:
            if pick_valid is not None and not pick_valid(posture):
                continue
            for radius in np.linspace(r_min, r_max, LINE_OF_SIGHT_RADII):
                attempts += 1
                oMcam = camera_at(rotation, radius)
                tried.append(oMcam[:3, 3])
                solutions = robot.ik_within_limits(oMcam, q_ref=posture, frame=CAMERA)
                ik_solutions += len(solutions)
                if len(solutions) == 0:
                    continue
                q = solutions[0]
                if is_state_valid(q) and (accept is None or accept(q)):
                    return Endpoint(
                        status=EndpointStatus.SUCCESS, q=q, oMcam=oMcam, center=center,
                        r_min=r_min, r_max=r_max, attempts=attempts, ik_solutions=ik_solutions,
                        rejected_in_collision=in_collision, tried=tried,
                    )  # fmt: skip
                in_collision += 1
    status = EndpointStatus.GOAL_IN_COLLISION if ik_solutions else EndpointStatus.GOAL_UNREACHABLE
    return Endpoint(
        status=status, q=None, oMcam=None, center=center, r_min=r_min, r_max=r_max,
        attempts=attempts, ik_solutions=ik_solutions, rejected_in_collision=in_collision,
        tried=tried,
    )  # fmt: skip


class EndpointSequence:
    """The X_end candidates of one problem, in a fixed order.

    The first is chosen when the problem is built; candidate k >= 1 is drawn on first use from
    the sequence's own generator, so every planner that solves the problem meets the same
    candidates in the same order, whatever it drew from its own generator meanwhile.
    """

    def __init__(
        self,
        first: Endpoint,
        draw: Callable[[np.random.Generator], Endpoint],
        rng: np.random.Generator,
    ) -> None:
        self._candidates = [first]
        self._draw = draw
        self._rng = rng

    def __getitem__(self, k: int) -> Endpoint:
        if k < 0:
            raise IndexError(f"candidate {k}: indices start at 0")
        while len(self._candidates) <= k:
            self._candidates.append(self._draw(self._rng))
        return self._candidates[k]

    def with_first(self, first: Endpoint) -> EndpointSequence:
        """The same later candidates (drawn from the same generator) after another first one."""
        return EndpointSequence(first, self._draw, self._rng)

    @property
    def drawn(self) -> int:
        """Candidates drawn so far."""
        return len(self._candidates)


def endpoint_sequence(
    scene: Scene,
    robot: UR3,
    is_state_valid,
    q_start: np.ndarray,
    rng: np.random.Generator,
    options: EndpointOptions | None = None,
    *,
    accept=None,
) -> EndpointSequence:
    """`choose_endpoint` now from `rng`, and later candidates from a generator spawned from it
    (spawning leaves `rng`'s own stream as it was)."""
    later = rng.spawn(1)[0]
    first = choose_endpoint(scene, robot, is_state_valid, q_start, rng, options, accept=accept)

    def draw(g: np.random.Generator) -> Endpoint:
        return choose_endpoint(scene, robot, is_state_valid, q_start, g, options, accept=accept)

    return EndpointSequence(first, draw, later)
