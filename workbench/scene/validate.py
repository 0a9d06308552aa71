"""Semantic validation of scenes (scene-format spec, "Validation"), and the geometry it needs.

`workbench.scene.io` checks a document's structure (keys, types, lengths, finite numbers) while
it parses; this module checks what the parsed dataclasses mean: positive radii and sizes, the
start within the joint limits, the target within the arm's reach and clear of every obstacle,
sane camera intrinsics; and for point scenes bounds, dimensions, start and goal. Both raise
`SceneError` naming the field by its JSON path (``branches[2].radius``) and the reason.

The UR3 numbers are kept here as a small table so that validating a file does not import
pinocchio; `tests/test_scene_validate.py` checks them against `workbench.robot.UR3`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

from workbench.scene.geometry import rpy_matrix
from workbench.scene.model import (
    Box,
    Camera,
    Capsule,
    Leaf,
    PointScene,
    Scene,
    Sphere,
)

SCENE_FORMAT = "vsirrt-scene/1"
POINTS_FORMAT = "vsirrt-points/1"

# UR3 joint limits (rad), as in assets/ur3/ur3.urdf: +-2 pi, the elbow +-pi.
UR3_LOWER = (-2 * math.pi, -2 * math.pi, -math.pi, -2 * math.pi, -2 * math.pi, -2 * math.pi)
UR3_UPPER = (2 * math.pi, 2 * math.pi, math.pi, 2 * math.pi, 2 * math.pi, 2 * math.pi)
# The shoulder point: where the shoulder-lift axis meets the base z axis (DH d1 = 0.1519 m).
UR3_SHOULDER_IN_BASE = (0.0, 0.0, 0.1519)
# [decision] Reach rule: the target centre at most UR3_REACH_M from the shoulder point. 0.5 m
# is the UR3's rated reach; it is a2 + a3 = 0.457 m of arm plus part of the wrist, and leaves
# the tcp (172 mm beyond the last wrist joint) room to approach the fruit from the camera side.
UR3_REACH_M = 0.5
# [decision] The base column: the target sphere may not intersect the vertical cylinder that
# holds the base and the shoulder housing (base_link r = 64 mm, shoulder_link r = 45 mm about
# the base axis, offsets included), from the base plane to the top of the shoulder housing.
UR3_BASE_COLUMN_RADIUS = 0.1
UR3_BASE_COLUMN_TOP = 0.1519 + 0.055
# [decision, issue 12] Scale limits, so that no number overflows on its way through the
# geometry (a 1e308 radius squared is inf) and every message names the value the user wrote.
# Arm scenes: every coordinate, radius and box size at most MAX_ARM_SCENE_M metres (the UR3
# reaches 0.5 m; a 1 km orchard is far beyond any use). Point scenes (any units): every number
# at most MAX_POINT_COORDINATE in magnitude, and every side, radius and box width at least
# MIN_RELATIVE_SIZE times the scene's scale (its largest |bound|): below that float64 (16
# digits) no longer tells the obstacle's edge from its centre, and no check can be exact.
MAX_ARM_SCENE_M = 1000.0
MAX_POINT_COORDINATE = 1e12
MIN_RELATIVE_SIZE = 1e-9
# Camera images at most MAX_IMAGE_SIDE_PX on a side (4096 x 4096 RGB-D is ~200 MB of buffers;
# the D435i gives 1280 x 720).
MAX_IMAGE_SIDE_PX = 4096


class SceneError(ValueError):
    """An invalid scene: `field` is the JSON path of the offending value (``""`` for the whole
    document, e.g. a syntax error), `reason` says what is wrong, `source` names the file.

    ``str(err)`` is one line: ``[source: ]field: reason``.
    """

    def __init__(self, field: str, reason: str, *, source: str | None = None) -> None:
        self.field = field
        self.reason = " ".join(str(reason).split())  # always one line
        self.source = source
        super().__init__(self._message())

    def _message(self) -> str:
        parts = [p for p in (self.source, self.field) if p]
        return ": ".join([*parts, self.reason])

    def with_source(self, source: str) -> SceneError:
        return SceneError(self.field, self.reason, source=source)


# -- small rotations and distances (numpy; exact for the primitives we have) -----------------


def point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Distance from point p (3,) to the segment a-b (3,)."""
    p, a, b = (np.asarray(v, dtype=float) for v in (p, a, b))
    ab = b - a
    denom = float(ab @ ab)
    t = 0.0 if denom == 0.0 else min(1.0, max(0.0, float((p - a) @ ab) / denom))
    return float(np.linalg.norm(p - (a + t * ab)))


def point_box_distance(p: np.ndarray, box: Box) -> float:
    """Distance from p (3,) to the oriented box (0 inside)."""
    R = rpy_matrix(box.rpy)
    local = R.T @ (np.asarray(p, dtype=float) - np.asarray(box.center, dtype=float))
    half = 0.5 * np.asarray(box.size, dtype=float)
    return float(np.linalg.norm(local - np.clip(local, -half, half)))


def point_leaf_distance(p: np.ndarray, leaf: Leaf) -> float:
    """Distance from p (3,) to the flat disc of the leaf."""
    p = np.asarray(p, dtype=float)
    c = np.asarray(leaf.center, dtype=float)
    n = np.asarray(leaf.normal, dtype=float)
    n = n / np.linalg.norm(n)
    d = p - c
    radial = d - (d @ n) * n
    rho = float(np.linalg.norm(radial))
    if rho > leaf.radius:
        radial = radial * (leaf.radius / rho)
    return float(np.linalg.norm(d - radial))


def sphere_gap(sphere: Sphere, obstacle: Sphere | Capsule | Box) -> float:
    """Surface-to-surface distance between a sphere and an obstacle; negative when they overlap
    (for boxes: 0 - radius when the centre is inside, a lower bound of the penetration)."""
    c = np.asarray(sphere.center, dtype=float)
    if isinstance(obstacle, Sphere):
        return (
            float(np.linalg.norm(c - np.asarray(obstacle.center))) - sphere.radius - obstacle.radius
        )
    if isinstance(obstacle, Capsule):
        d = point_segment_distance(c, np.asarray(obstacle.p0), np.asarray(obstacle.p1))
        return d - sphere.radius - obstacle.radius
    if isinstance(obstacle, Box):
        return point_box_distance(c, obstacle) - sphere.radius
    raise TypeError(f"obstacle: unsupported type {type(obstacle).__name__}")


def scene_obstacles(scene: Scene) -> list[tuple[str, Sphere | Capsule | Box]]:
    """The obstacles that block the arm, named by JSON path (leaves do not block)."""
    named: list[tuple[str, Sphere | Capsule | Box]] = []
    named += [(f"fruits[{i}]", f) for i, f in enumerate(scene.fruits)]
    named += [(f"branches[{i}]", b) for i, b in enumerate(scene.branches)]
    named += [(f"boxes[{i}]", b) for i, b in enumerate(scene.boxes)]
    return named


def shoulder_point(scene: Scene) -> np.ndarray:
    """(3,) the UR3 shoulder point in the world, from the scene's base placement."""
    R = rpy_matrix(scene.robot.base_rpy)
    return np.asarray(scene.robot.base_position, dtype=float) + R @ np.asarray(UR3_SHOULDER_IN_BASE)


# -- arm scenes --------------------------------------------------------------------------


def _finite(value: float, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise SceneError(field, f"must be a number, got {type(value).__name__}")
    if not math.isfinite(value):
        raise SceneError(field, f"must be a finite number, got {value!r}")
    return float(value)


def _vector(values: Iterable[float], field: str, n: int) -> np.ndarray:
    values = tuple(values)
    if len(values) != n:
        raise SceneError(field, f"must have {n} numbers, got {len(values)}")
    return np.array([_finite(v, f"{field}[{i}]") for i, v in enumerate(values)])


def _positive(value: float, field: str) -> float:
    value = _finite(value, field)
    if not value > 0.0:
        raise SceneError(field, f"must be > 0, got {value!r}")
    return value


def _at_most(values: Iterable[float], field: str, limit: float, unit: str = "") -> None:
    """Every |value| <= limit (the scale limits at the top of this module)."""
    values = tuple(values)
    for i, v in enumerate(values):
        if abs(float(v)) > limit:
            name = f"{field}[{i}]" if len(values) > 1 else field
            raise SceneError(name, f"must be <= {limit:g}{unit} in magnitude, got {float(v)!r}")


def _arm_scale(scene: Scene) -> None:
    """Every coordinate and size of an arm scene within MAX_ARM_SCENE_M (m)."""
    lim = MAX_ARM_SCENE_M
    _at_most(scene.robot.base_position, "robot.base.position", lim, " m")
    named: list[tuple[str, Sphere | Capsule | Box | Leaf]] = [("target", scene.target)]
    named += [(f"fruits[{i}]", f) for i, f in enumerate(scene.fruits)]
    named += [(f"branches[{i}]", b) for i, b in enumerate(scene.branches)]
    named += [(f"boxes[{i}]", b) for i, b in enumerate(scene.boxes)]
    named += [(f"leaves[{i}]", leaf) for i, leaf in enumerate(scene.leaves)]
    for name, shape in named:
        for key in ("center", "p0", "p1", "size"):
            if hasattr(shape, key):
                _at_most(getattr(shape, key), f"{name}.{key}", lim, " m")
        if hasattr(shape, "radius"):
            _at_most([shape.radius], f"{name}.radius", lim, " m")


def _check_sphere(s: Sphere, field: str) -> None:
    _vector(s.center, f"{field}.center", 3)
    _positive(s.radius, f"{field}.radius")


def _check_capsule(c: Capsule, field: str) -> None:
    _vector(c.p0, f"{field}.p0", 3)
    _vector(c.p1, f"{field}.p1", 3)
    _positive(c.radius, f"{field}.radius")


def _check_box(b: Box, field: str) -> None:
    _vector(b.center, f"{field}.center", 3)
    size = _vector(b.size, f"{field}.size", 3)
    for i, s in enumerate(size):
        if not s > 0.0:
            raise SceneError(f"{field}.size[{i}]", f"must be > 0, got {float(s)!r}")
    _vector(b.rpy, f"{field}.rpy", 3)


def _check_leaf(leaf: Leaf, field: str) -> None:
    _vector(leaf.center, f"{field}.center", 3)
    normal = _vector(leaf.normal, f"{field}.normal", 3)
    if not np.linalg.norm(normal) > 1e-9:
        raise SceneError(f"{field}.normal", "must be a non-zero vector")
    _positive(leaf.radius, f"{field}.radius")


def validate_camera(camera: Camera, field: str = "camera") -> None:
    """Positive integer image size, positive focal lengths, finite principal point,
    0 < d_min < d_max."""
    for key in ("width", "height"):
        value = getattr(camera, key)
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise SceneError(f"{field}.{key}", f"must be an integer, got {value!r}")
        if value <= 0:
            raise SceneError(f"{field}.{key}", f"must be > 0, got {value!r}")
        if value > MAX_IMAGE_SIDE_PX:
            raise SceneError(f"{field}.{key}", f"must be <= {MAX_IMAGE_SIDE_PX} px, got {value!r}")
    _positive(camera.fx, f"{field}.fx")
    _positive(camera.fy, f"{field}.fy")
    _finite(camera.cx, f"{field}.cx")
    _finite(camera.cy, f"{field}.cy")
    d_min = _positive(camera.d_min, f"{field}.d_min")
    d_max = _finite(camera.d_max, f"{field}.d_max")
    if not d_max > d_min:
        raise SceneError(f"{field}.d_max", f"must be > d_min = {d_min!r}, got {d_max!r}")


def validate_start(start: Sequence[float], field: str = "robot.start") -> None:
    """6 finite joint values within the UR3 limits (UR3_LOWER, UR3_UPPER)."""
    q = _vector(start, field, len(UR3_LOWER))
    for i, (v, lo, hi) in enumerate(zip(q, UR3_LOWER, UR3_UPPER, strict=True)):
        if not lo <= v <= hi:
            raise SceneError(
                f"{field}[{i}]",
                f"{float(v)!r} rad is outside the joint limits [{lo:.4f}, {hi:.4f}]",
            )


def validate_reach(scene: Scene) -> None:
    """The target centre within UR3_REACH_M of the shoulder point and the target sphere clear
    of the base column (see the [decision] notes at the top of this module)."""
    c = np.asarray(scene.target.center, dtype=float)
    r = float(scene.target.radius)
    distance = float(np.linalg.norm(c - shoulder_point(scene)))
    if distance > UR3_REACH_M:
        raise SceneError(
            "target.center",
            f"outside the arm's reach: {distance:.3f} m from the shoulder point, "
            f"more than {UR3_REACH_M} m",
        )
    R = rpy_matrix(scene.robot.base_rpy)
    local = R.T @ (c - np.asarray(scene.robot.base_position, dtype=float))
    # Distance from the sphere centre to the solid column cylinder, in the base frame.
    radial = max(0.0, math.hypot(local[0], local[1]) - UR3_BASE_COLUMN_RADIUS)
    axial = max(0.0, -local[2], local[2] - UR3_BASE_COLUMN_TOP)
    if math.hypot(radial, axial) < r:
        raise SceneError(
            "target.center",
            f"inside the robot's base column (radius {UR3_BASE_COLUMN_RADIUS} m about the base "
            f"axis, up to {UR3_BASE_COLUMN_TOP:.4f} m)",
        )


def validate_target_clear(scene: Scene) -> None:
    """The target overlaps no fruit, branch or box (leaves do not block)."""
    for name, obstacle in scene_obstacles(scene):
        gap = sphere_gap(scene.target, obstacle)
        if gap < 0.0:
            raise SceneError("target", f"overlaps {name} (by {-gap * 1000:.1f} mm)")


def validate_scene(scene: Scene) -> Scene:
    """Check every semantic rule of `vsirrt-scene/1`; return the scene, raise SceneError."""
    if not isinstance(scene.name, str) or not scene.name.strip():
        raise SceneError("name", "must be a non-empty string")
    if "\n" in scene.name or "\r" in scene.name:
        raise SceneError("name", "must be a single line")
    if scene.robot.model != "ur3":
        raise SceneError("robot.model", f"unknown robot {scene.robot.model!r} (supported: 'ur3')")
    _vector(scene.robot.base_position, "robot.base.position", 3)
    _vector(scene.robot.base_rpy, "robot.base.rpy", 3)
    validate_start(scene.robot.start)
    _check_sphere(scene.target, "target")
    for i, f in enumerate(scene.fruits):
        _check_sphere(f, f"fruits[{i}]")
    for i, b in enumerate(scene.branches):
        _check_capsule(b, f"branches[{i}]")
    for i, b in enumerate(scene.boxes):
        _check_box(b, f"boxes[{i}]")
    for i, leaf in enumerate(scene.leaves):
        _check_leaf(leaf, f"leaves[{i}]")
    _arm_scale(scene)
    if scene.camera is not None:
        validate_camera(scene.camera)
    validate_reach(scene)
    validate_target_clear(scene)
    return scene


# -- point scenes ------------------------------------------------------------------------


def _inside_obstacle(ps: PointScene, x: np.ndarray) -> str | None:
    """Name of the first obstacle whose closed set contains x, else None."""
    for i, disc in enumerate(ps.obstacles):
        if np.linalg.norm(x - np.asarray(disc.center, dtype=float)) <= disc.radius:
            return f"obstacles[{i}]"
    for i, box in enumerate(ps.boxes):
        if np.all(x >= np.asarray(box.min)) and np.all(x <= np.asarray(box.max)):
            return f"boxes[{i}]"
    return None


def validate_point_scene(ps: PointScene) -> PointScene:
    """Check every rule of `vsirrt-points/1`; return the scene, raise SceneError."""
    if not isinstance(ps.name, str) or not ps.name.strip():
        raise SceneError("name", "must be a non-empty string")
    if "\n" in ps.name or "\r" in ps.name:
        raise SceneError("name", "must be a single line")
    if not isinstance(ps.units, str) or not ps.units.strip():
        raise SceneError("units", "must be a non-empty string")
    dim = len(ps.start)
    if dim not in (2, 3):
        raise SceneError("start", f"must have 2 or 3 coordinates (the dimension), got {dim}")
    start = _vector(ps.start, "start", dim)
    goal = _vector(ps.goal, "goal", dim)
    if len(ps.bounds) != dim:
        raise SceneError(
            "bounds", f"must have {dim} [lo, hi] pairs (the dimension), got {len(ps.bounds)}"
        )
    lim = MAX_POINT_COORDINATE
    lo = np.empty(dim)
    hi = np.empty(dim)
    for i, pair in enumerate(ps.bounds):
        lo[i], hi[i] = _vector(pair, f"bounds[{i}]", 2)
        _at_most((lo[i], hi[i]), f"bounds[{i}]", lim)
        if not lo[i] < hi[i]:
            raise SceneError(
                f"bounds[{i}]", f"needs lo < hi, got [{float(lo[i])!r}, {float(hi[i])!r}]"
            )
    # The smallest size float64 still resolves at this scene's scale (MIN_RELATIVE_SIZE).
    scale = float(max(np.abs(lo).max(), np.abs(hi).max()))
    smallest = MIN_RELATIVE_SIZE * scale
    for i in range(dim):
        if not hi[i] - lo[i] >= smallest:
            raise SceneError(
                f"bounds[{i}]",
                f"width {float(hi[i] - lo[i])!r} is below {MIN_RELATIVE_SIZE:g} x the scene's "
                f"scale {scale:g}: too narrow to check exactly",
            )
    _at_most(start, "start", lim)
    _at_most(goal, "goal", lim)
    for i, disc in enumerate(ps.obstacles):
        _at_most(_vector(disc.center, f"obstacles[{i}].center", dim), f"obstacles[{i}].center", lim)
        radius = _positive(disc.radius, f"obstacles[{i}].radius")
        _at_most([radius], f"obstacles[{i}].radius", lim)
        if not radius >= smallest:
            raise SceneError(
                f"obstacles[{i}].radius",
                f"{radius!r} is below {MIN_RELATIVE_SIZE:g} x the scene's scale {scale:g} "
                "(a degenerate obstacle: too small to check exactly)",
            )
    for i, box in enumerate(ps.boxes):
        bmin = _vector(box.min, f"boxes[{i}].min", dim)
        bmax = _vector(box.max, f"boxes[{i}].max", dim)
        _at_most(bmin, f"boxes[{i}].min", lim)
        _at_most(bmax, f"boxes[{i}].max", lim)
        for k in range(dim):
            if not bmin[k] < bmax[k]:
                raise SceneError(
                    f"boxes[{i}].max[{k}]",
                    f"must be > min[{k}] = {float(bmin[k])!r}, got {float(bmax[k])!r}",
                )
            if not bmax[k] - bmin[k] >= smallest:
                raise SceneError(
                    f"boxes[{i}].max[{k}]",
                    f"width {float(bmax[k] - bmin[k])!r} is below {MIN_RELATIVE_SIZE:g} x the "
                    f"scene's scale {scale:g} (a degenerate obstacle: too thin to check exactly)",
                )
    for key, x in (("start", start), ("goal", goal)):
        for k in range(dim):
            if not lo[k] <= x[k] <= hi[k]:
                raise SceneError(
                    f"{key}[{k}]",
                    f"{float(x[k])!r} is outside the bounds [{float(lo[k])!r}, {float(hi[k])!r}]",
                )
        hit = _inside_obstacle(ps, x)
        if hit is not None:
            raise SceneError(key, f"is inside {hit}")
    return ps


__all__ = [
    "POINTS_FORMAT",
    "SCENE_FORMAT",
    "UR3_BASE_COLUMN_RADIUS",
    "UR3_BASE_COLUMN_TOP",
    "UR3_LOWER",
    "UR3_REACH_M",
    "UR3_SHOULDER_IN_BASE",
    "UR3_UPPER",
    "MAX_ARM_SCENE_M",
    "MAX_IMAGE_SIDE_PX",
    "MAX_POINT_COORDINATE",
    "MIN_RELATIVE_SIZE",
    "SceneError",
    "point_box_distance",
    "point_leaf_distance",
    "point_segment_distance",
    "rpy_matrix",
    "scene_obstacles",
    "shoulder_point",
    "sphere_gap",
    "validate_camera",
    "validate_point_scene",
    "validate_reach",
    "validate_scene",
    "validate_start",
    "validate_target_clear",
]
