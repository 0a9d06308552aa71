"""The seeded orchard generator (`workbench scene random --seed N`) and the camera's view of the
target that it guarantees.

`random_scene(seed)` draws every number from one `numpy.random.default_rng(seed)` in a fixed
order, so the same seed gives the same scene on every machine. A scene is built in three steps,
each retried (deterministically, from the same generator) until it holds:

1. the target: 0.25-0.42 m from the shoulder point, 0.15-0.55 m high, in front of the arm
   (azimuth within +-60 deg of the base x axis), radius 35-45 mm;
2. the start view: a camera pose 0.30-0.45 m from the target, looking at it from the robot's
   side (optical axis through the fruit centre, image "up" near world up), solved with the
   UR3's closed-form IK on the camera frame;
3. the orchard around it: 2-5 other fruits near the target, 3-7 branches (1-2 of them passing
   10-40 mm from the target), the ground box just below z = 0, 0-4 leaves. No obstacle enters
   the approach corridor (a capsule of radius APPROACH_RADIUS from the start camera to the
   target centre: the gripper's width), so the fruit is never enclosed and the camera sees it.

The scene is kept only if the start configuration is collision-free (`ArmWorld`), the target is
fully in view at it (`target_visibility` with a pixel margin), a picking pose (the tcp at the
fruit centre, approaching along the start view's optical axis) has a collision-free IK solution
against the world without the target, and the scene passes `validate_scene`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from workbench.scene.model import Box, Camera, Capsule, Leaf, RobotPlacement, Scene, Sphere
from workbench.scene.validate import (
    UR3_SHOULDER_IN_BASE,
    point_box_distance,
    point_leaf_distance,
    point_segment_distance,
    sphere_gap,
    validate_scene,
)

APPROACH_RADIUS = 0.065  # m: half the gripper palm (120 mm) plus 5 mm, the corridor kept free
VIEW_MARGIN_PX = 20.0  # the target's silhouette at least this far inside the image at the start
GROUND = Box(center=(0.0, 0.0, -0.01), size=(1.2, 1.2, 0.02), rpy=(0.0, 0.0, 0.0))
MAX_ATTEMPTS = 400  # whole-scene attempts before giving up (a bug, not a user error)
_DIGITS = 4  # coordinates rounded to 0.1 mm / 0.1 mrad, so files read well; checks use these


# -- the camera's view of the target ---------------------------------------------------------


@dataclass(frozen=True)
class Visibility:
    """How the camera at a pose sees the target sphere.

    `depth` is the z of the fruit centre in the camera frame (m); `margin_px` is how far the
    silhouette stays inside the image (negative: it crosses the border); `occluded_by` names
    the first obstacle that cuts the viewing cone (None: none does).
    """

    depth: float
    margin_px: float
    depth_ok: bool
    occluded_by: str | None

    @property
    def in_image(self) -> bool:
        return self.margin_px >= 0.0

    @property
    def visible(self) -> bool:
        return self.in_image and self.depth_ok and self.occluded_by is None

    def describe(self) -> str:
        if self.visible:
            return f"target fully in view, depth {self.depth:.3f} m, {self.margin_px:.0f} px margin"
        why = []
        if not self.in_image:
            why.append("not inside the image")
        if not self.depth_ok:
            why.append(f"depth {self.depth:.3f} m outside [d_min, d_max]")
        if self.occluded_by is not None:
            why.append(f"occluded by {self.occluded_by}")
        return "target NOT fully in view: " + ", ".join(why)


def silhouette_margin_px(center_cam: np.ndarray, radius: float, camera: Camera) -> float:
    """Smallest distance (px) from the sphere's silhouette to the image border, by the tangent-
    plane test: the sphere is inside the half-space of an image-border plane through the camera
    centre (normal n) shrunk by m pixels iff n . c >= r. Bisection on m gives the margin.
    center_cam: (3,) fruit centre in the camera (OpenCV) frame."""
    c = np.asarray(center_cam, dtype=float)
    if c[2] <= radius:
        return -math.inf

    def inside(m: float) -> bool:
        normals = np.array(
            [
                [camera.fx, 0.0, camera.cx - m],  # u >= m
                [-camera.fx, 0.0, camera.width - m - camera.cx],  # u <= width - m
                [0.0, camera.fy, camera.cy - m],  # v >= m
                [0.0, -camera.fy, camera.height - m - camera.cy],  # v <= height - m
            ]
        )
        return bool(np.all(normals @ c >= radius * np.linalg.norm(normals, axis=1)))

    if not inside(0.0):
        lo, hi = -float(max(camera.width, camera.height)), 0.0
        if not inside(lo):
            return lo
    else:
        lo, hi = 0.0, 0.5 * min(camera.width, camera.height)
        if inside(hi):
            return hi
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if inside(mid) else (lo, mid)
    return lo


def _cone_occluder(scene: Scene, cam: np.ndarray, step: float = 0.002) -> str | None:
    """First obstacle (fruits, branches, boxes, leaves) within the viewing cone from the camera
    centre `cam` (3,) to the target's tangent circle, by sampling the axis every `step` m and
    comparing exact distances with the cone's radius there (plus the sampling error)."""
    c = np.asarray(scene.target.center, dtype=float)
    r = float(scene.target.radius)
    axis = c - cam
    dist = float(np.linalg.norm(axis))
    if dist <= r:
        return "target (the camera is inside it)"
    s_tangent = 1.0 - (r / dist) ** 2  # the tangent circle's plane, as a fraction of the axis
    tan_half = r / math.sqrt(dist**2 - r**2)
    n = max(2, math.ceil(s_tangent * dist / step) + 1)
    s = np.linspace(0.0, s_tangent, n)
    points = cam + s[:, None] * axis
    # A ball of radius rho(s) + slack around each axis point covers the cone's cross-section
    # there and the cone between neighbouring samples.
    slack = 0.5 * (s_tangent * dist / (n - 1)) * (1.0 + tan_half)
    need = s * dist * tan_half + slack
    shapes = [
        *[(f"fruits[{i}]", f) for i, f in enumerate(scene.fruits)],
        *[(f"branches[{i}]", b) for i, b in enumerate(scene.branches)],
        *[(f"boxes[{i}]", b) for i, b in enumerate(scene.boxes)],
        *[(f"leaves[{i}]", leaf) for i, leaf in enumerate(scene.leaves)],
    ]
    for name, shape in shapes:
        if np.any(_distances(shape, points) <= need):
            return name
    return None


def _distances(shape, points: np.ndarray) -> np.ndarray:
    """(n,) distances from points (n,3) to a scene shape's surface (0 inside)."""
    if isinstance(shape, Sphere):
        d = np.linalg.norm(points - np.asarray(shape.center), axis=1) - shape.radius
        return np.maximum(d, 0.0)
    if isinstance(shape, Capsule):
        a, b = np.asarray(shape.p0, dtype=float), np.asarray(shape.p1, dtype=float)
        d = np.array([point_segment_distance(p, a, b) for p in points]) - shape.radius
        return np.maximum(d, 0.0)
    if isinstance(shape, Box):
        return np.array([point_box_distance(p, shape) for p in points])
    if isinstance(shape, Leaf):
        return np.array([point_leaf_distance(p, shape) for p in points])
    raise TypeError(f"shape: unsupported type {type(shape).__name__}")


def target_visibility(
    scene: Scene, oMcam: np.ndarray, *, camera: Camera | None = None
) -> Visibility:
    """How the camera at world pose oMcam (4,4; OpenCV axes) sees the scene's target: the whole
    sphere in front of the camera within [d_min, d_max], its silhouette inside the image, and
    its viewing cone free of obstacles."""
    cam = camera if camera is not None else scene.intrinsics
    oMcam = np.asarray(oMcam, dtype=float)
    c_world = np.asarray(scene.target.center, dtype=float)
    c_cam = oMcam[:3, :3].T @ (c_world - oMcam[:3, 3])
    r = float(scene.target.radius)
    depth = float(c_cam[2])
    return Visibility(
        depth=depth,
        margin_px=silhouette_margin_px(c_cam, r, cam),
        depth_ok=cam.d_min <= depth - r and depth + r <= cam.d_max,
        occluded_by=_cone_occluder(scene, oMcam[:3, 3]),
    )


# -- geometry for placing obstacles ----------------------------------------------------------


def segment_segment_distance(p0, p1, q0, q1) -> float:
    """Exact distance between segments p0-p1 and q0-q1 (3,) (Ericson, Real-Time Collision
    Detection, 5.1.9)."""
    p0, p1, q0, q1 = (np.asarray(v, dtype=float) for v in (p0, p1, q0, q1))
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a, e, f = float(d1 @ d1), float(d2 @ d2), float(d2 @ r)
    eps = 1e-12
    if a <= eps and e <= eps:
        return float(np.linalg.norm(r))
    if a <= eps:
        s, t = 0.0, min(1.0, max(0.0, f / e))
    else:
        c = float(d1 @ r)
        if e <= eps:
            t, s = 0.0, min(1.0, max(0.0, -c / a))
        else:
            b = float(d1 @ d2)
            denom = a * e - b * b
            s = min(1.0, max(0.0, (b * f - c * e) / denom)) if denom > eps else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                t, s = 0.0, min(1.0, max(0.0, -c / a))
            elif t > 1.0:
                t, s = 1.0, min(1.0, max(0.0, (b - c) / a))
    return float(np.linalg.norm((p0 + s * d1) - (q0 + t * d2)))


def _corridor_clear(shape, a: np.ndarray, b: np.ndarray, radius: float) -> bool:
    """True when `shape` stays more than `radius` from the segment a-b (3,)."""
    if isinstance(shape, Sphere):
        return point_segment_distance(np.asarray(shape.center), a, b) > radius + shape.radius
    if isinstance(shape, Capsule):
        return segment_segment_distance(shape.p0, shape.p1, a, b) > radius + shape.radius
    step = 0.005
    n = max(2, math.ceil(float(np.linalg.norm(b - a)) / step) + 1)
    points = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
    return bool(np.min(_distances(shape, points)) > radius + 0.5 * step)


def _unit(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _round(v) -> tuple[float, ...]:
    return tuple(round(float(x), _DIGITS) for x in v)


def _look_at(cam: np.ndarray, target: np.ndarray, roll: float) -> np.ndarray | None:
    """(4,4) camera pose at `cam` with its optical (z) axis through `target`, image down (y)
    near world -z, turned by `roll` about the optical axis; None when looking nearly straight
    up or down (the image's 'up' is undefined)."""
    z = target - cam
    z /= np.linalg.norm(z)
    if abs(z[2]) > 0.9:
        return None
    down = np.array([0.0, 0.0, -1.0])
    y = down - (down @ z) * z
    y /= np.linalg.norm(y)
    x = np.cross(y, z)
    cr, sr = math.cos(roll), math.sin(roll)
    x, y = cr * x + sr * y, -sr * x + cr * y
    oMcam = np.eye(4)
    oMcam[:3, :3] = np.column_stack([x, y, z])
    oMcam[:3, 3] = cam
    return oMcam


# -- the generator ---------------------------------------------------------------------------


def _sample_target(rng: np.random.Generator) -> Sphere:
    shoulder = np.asarray(UR3_SHOULDER_IN_BASE)
    while True:
        dist = rng.uniform(0.25, 0.42)
        z = rng.uniform(0.15, 0.55)
        azimuth = rng.uniform(-math.pi / 3, math.pi / 3)
        rho2 = dist**2 - (z - shoulder[2]) ** 2
        if rho2 >= 0.18**2:  # well in front of the base column, not overhead
            rho = math.sqrt(rho2)
            center = (rho * math.cos(azimuth), rho * math.sin(azimuth), z)
            return Sphere(center=_round(center), radius=round(rng.uniform(0.035, 0.045), _DIGITS))


def _sample_view(rng: np.random.Generator, target: Sphere) -> np.ndarray | None:
    """A candidate start camera pose (4,4) looking at the target from the robot's side and
    above (elevation 25-60 deg, within +-50 deg of the direction back to the base axis), where
    the arm reaches it with its elbow up; None when the draw is out of the arm's comfort."""
    c = np.asarray(target.center)
    back = math.atan2(-c[1], -c[0]) + rng.uniform(-0.87, 0.87)
    elevation = rng.uniform(0.44, 1.05)
    u = np.array(
        [
            math.cos(elevation) * math.cos(back),
            math.cos(elevation) * math.sin(back),
            math.sin(elevation),
        ]
    )
    cam = c + rng.uniform(0.26, 0.40) * u
    roll = rng.uniform(-0.35, 0.35)
    shoulder = np.asarray(UR3_SHOULDER_IN_BASE)
    if cam[2] < 0.10 or math.hypot(cam[0], cam[1]) < 0.12 or np.linalg.norm(cam - shoulder) > 0.45:
        return None
    return _look_at(cam, c, roll)


def _clear_of(shape, target: Sphere, cam: np.ndarray, min_gap: float, short: float = 0.0) -> bool:
    """The shape keeps `min_gap` from the target and out of the approach corridor, which runs
    from the camera to `short` m before the target's centre."""
    c = np.asarray(target.center, dtype=float)
    if isinstance(shape, Leaf):
        if point_leaf_distance(c, shape) < target.radius + min_gap:
            return False
    elif sphere_gap(target, shape) < min_gap:
        return False
    end = c - short * (c - cam) / np.linalg.norm(c - cam) if short else c
    return _corridor_clear(shape, cam, end, APPROACH_RADIUS)


def _away_from_robot(shape, min_distance: float) -> bool:
    """The shape keeps `min_distance` from the robot's vertical axis segment (0 to 0.6 m)."""
    a, b = np.zeros(3), np.array([0.0, 0.0, 0.6])
    if isinstance(shape, Sphere):
        return point_segment_distance(np.asarray(shape.center), a, b) - shape.radius >= min_distance
    return segment_segment_distance(shape.p0, shape.p1, a, b) - shape.radius >= min_distance


def _sample_fruits(rng, target: Sphere, cam: np.ndarray) -> list[Sphere]:
    fruits: list[Sphere] = []
    for _ in range(int(rng.integers(2, 6))):
        for _try in range(40):
            r = rng.uniform(0.03, 0.045)
            center = np.asarray(target.center) + _unit(rng) * (
                target.radius + r + rng.uniform(0.01, 0.10)
            )
            f = Sphere(center=_round(center), radius=round(r, _DIGITS))
            if (
                f.center[2] - f.radius > 0.02
                and _clear_of(f, target, cam, 0.005)
                and all(sphere_gap(f, g) > 0.003 for g in fruits)
                and _away_from_robot(f, 0.15)
            ):
                fruits.append(f)
                break
    return fruits


def _near_branch(rng, target: Sphere) -> Capsule:
    """A branch whose closest point to the target centre is m, 10-40 mm from its surface."""
    rb = rng.uniform(0.008, 0.016)
    d = _unit(rng)
    m = np.asarray(target.center) + d * (target.radius + rb + rng.uniform(0.01, 0.04))
    e = _unit(rng)
    e = e - (e @ d) * d
    e /= np.linalg.norm(e)
    length = rng.uniform(0.3, 0.6)
    offset = rng.uniform(-0.3, 0.3) * length  # m stays inside the segment
    p0 = m + (offset - 0.5 * length) * e
    p1 = m + (offset + 0.5 * length) * e
    return Capsule(p0=_round(p0), p1=_round(p1), radius=round(rb, _DIGITS))


def _structural_branch(rng, target: Sphere, trunk: bool) -> Capsule:
    c = np.asarray(target.center)
    azimuth = math.atan2(c[1], c[0])
    rho = math.hypot(c[0], c[1])
    if trunk:  # a near-vertical stem behind the fruit, from the ground up
        a = azimuth + rng.uniform(-0.35, 0.35)
        r = rho + rng.uniform(0.08, 0.22)
        base = np.array([r * math.cos(a), r * math.sin(a), 0.0])
        top = base + np.array([rng.normal(0, 0.08), rng.normal(0, 0.08), rng.uniform(0.55, 0.8)])
        return Capsule(
            p0=_round(base), p1=_round(top), radius=round(rng.uniform(0.016, 0.02), _DIGITS)
        )
    start = (
        c
        + rng.uniform(-0.2, 0.2, size=3)
        + np.array([0.08 * math.cos(azimuth), 0.08 * math.sin(azimuth), 0.0])
    )
    end = start + _unit(rng) * rng.uniform(0.15, 0.4)
    start[2], end[2] = max(start[2], 0.03), max(end[2], 0.03)
    return Capsule(
        p0=_round(start), p1=_round(end), radius=round(rng.uniform(0.008, 0.015), _DIGITS)
    )


def _sample_branches(rng, target: Sphere, cam: np.ndarray, fruits: list[Sphere]) -> list[Capsule]:
    n_near = int(rng.integers(1, 3))
    n_total = int(rng.integers(3, 8))
    branches: list[Capsule] = []
    for k in range(n_total):
        for _try in range(40):
            if k < n_near:
                b = _near_branch(rng, target)
            else:
                b = _structural_branch(rng, target, trunk=k == n_near)
            if (
                _clear_of(b, target, cam, 0.01)
                and all(sphere_gap(f, b) > 0.002 for f in fruits)
                and _away_from_robot(b, 0.15)
            ):
                branches.append(b)
                break
    return branches


def _sample_leaves(rng, target: Sphere, cam: np.ndarray, branches: list[Capsule]) -> list[Leaf]:
    leaves: list[Leaf] = []
    for _ in range(int(rng.integers(0, 5))):
        for _try in range(20):
            b = branches[int(rng.integers(0, len(branches)))]
            t = rng.uniform(0.0, 1.0)
            on_branch = np.asarray(b.p0) + t * (np.asarray(b.p1) - np.asarray(b.p0))
            r = rng.uniform(0.02, 0.035)
            center = on_branch + _unit(rng) * (b.radius + r * rng.uniform(0.3, 1.0))
            leaf = Leaf(center=_round(center), normal=_round(_unit(rng)), radius=round(r, _DIGITS))
            if center[2] > 0.02 and _clear_of(leaf, target, cam, 0.005):
                leaves.append(leaf)
                break
    return leaves


# -- the dense family: a crowded cluster round the target ------------------------------------

DENSE_NEAR = 0.10  # m from the target's surface: "within about 10 cm" (issue 13)
DENSE_MIN_FRUITS, DENSE_MIN_BRANCHES = 5, 6
# [decision] issue-13: the picking pose of a dense scene keeps this clearance from the
# neighbours (round 2 asked for none: in most failed picks the only free picking pose passed
# within 0-2 mm of a neighbour, which a 3-10 mm centre estimate cannot hit without contact).
DENSE_PICK_CLEARANCE = 0.004


def _dense_fruits(rng, target: Sphere, cam: np.ndarray) -> list[Sphere]:
    """5-8 neighbours, their surfaces 3-40 mm from the target's."""
    fruits: list[Sphere] = []
    for _ in range(int(rng.integers(5, 9))):
        for _try in range(60):
            r = rng.uniform(0.03, 0.045)
            center = np.asarray(target.center) + _unit(rng) * (
                target.radius + r + rng.uniform(0.003, 0.04)
            )
            f = Sphere(center=_round(center), radius=round(r, _DIGITS))
            if (
                f.center[2] - f.radius > 0.02
                and _clear_of(f, target, cam, 0.003, target.radius)
                and all(sphere_gap(f, g) > 0.002 for g in fruits)
                and _away_from_robot(f, 0.15)
            ):
                fruits.append(f)
                break
    return fruits


def _dense_branches(rng, target: Sphere, cam: np.ndarray, fruits) -> list[Capsule]:
    """6-9 branches passing 10-40 mm from the target's surface, then a trunk and a limb."""
    n_near = int(rng.integers(6, 10))
    branches: list[Capsule] = []
    for k in range(n_near + 2):
        for _try in range(60):
            if k < n_near:
                b = _near_branch(rng, target)
            else:
                b = _structural_branch(rng, target, trunk=k == n_near)
            if (
                _clear_of(b, target, cam, 0.008, target.radius)
                and all(sphere_gap(f, b) > 0.002 for f in fruits)
                and _away_from_robot(b, 0.15)
            ):
                branches.append(b)
                break
    return branches


def _dense_leaves(rng, target: Sphere, cam: np.ndarray, branches) -> list[Leaf]:
    """3-8 leaves on the branches nearest the target."""
    c = np.asarray(target.center)
    near = [b for b in branches if point_segment_distance(c, b.p0, b.p1) < 0.1] or branches
    leaves: list[Leaf] = []
    for _ in range(int(rng.integers(3, 9))):
        for _try in range(30):
            b = near[int(rng.integers(0, len(near)))]
            t = rng.uniform(0.0, 1.0)
            on_branch = np.asarray(b.p0) + t * (np.asarray(b.p1) - np.asarray(b.p0))
            r = rng.uniform(0.02, 0.035)
            center = on_branch + _unit(rng) * (b.radius + r * rng.uniform(0.3, 1.0))
            leaf = Leaf(center=_round(center), normal=_round(_unit(rng)), radius=round(r, _DIGITS))
            if center[2] > 0.02 and _clear_of(leaf, target, cam, 0.004, target.radius):
                leaves.append(leaf)
                break
    return leaves


def crowding(scene: Scene, within: float = DENSE_NEAR) -> tuple[int, int]:
    """(fruits, branches) whose surfaces come within `within` m of the target's surface."""
    t = scene.target
    fruits = sum(sphere_gap(t, f) <= within for f in scene.fruits)
    branches = sum(sphere_gap(t, b) <= within for b in scene.branches)
    return int(fruits), int(branches)


def _nominal(target: Sphere) -> np.ndarray:
    """An elbow-up configuration facing the target: IK solutions near it look natural."""
    return np.array([math.atan2(target.center[1], target.center[0]), -1.6, 1.4, -1.4, -1.57, 0.0])


FAMILIES = ("orchard", "dense")


def random_scene(seed: int, family: str = "orchard") -> Scene:
    """A seeded random orchard scene that passes `validate_scene`, whose start configuration
    is collision-free and sees the whole target, and whose fruit can be picked.

    family "orchard" (the default; its scenes are a contract, unchanged since round 1) or
    "dense": a crowded cluster, at least DENSE_MIN_FRUITS fruits and DENSE_MIN_BRANCHES
    branches within DENSE_NEAR of the target's surface, leaves on them; the gripper-wide
    corridor from the start view is kept free only up to the target's front surface, so
    neighbours crowd its sides and back (where the fingers close)."""
    from workbench.robot import CAMERA, TCP, UR3
    from workbench.world import ArmWorld

    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: must be an integer >= 0, got {seed!r}")
    if family not in FAMILIES:
        raise ValueError(f"family: {family!r} is not one of {', '.join(FAMILIES)}")
    dense = family == "dense"
    rng = np.random.default_rng(int(seed))
    robot = UR3()
    camera_M_tcp = robot.camera_M_tcp
    for _attempt in range(MAX_ATTEMPTS):
        target = _sample_target(rng)
        oMcam = _sample_view(rng, target)
        if oMcam is None:
            continue
        solutions = robot.ik(oMcam, CAMERA)
        if len(solutions) == 0:
            continue
        nominal = _nominal(target)
        wrapped = (solutions - nominal + math.pi) % (2 * math.pi) - math.pi
        order = np.argsort(np.linalg.norm(wrapped, axis=1), kind="stable")
        cam = oMcam[:3, 3]
        if dense:
            fruits = _dense_fruits(rng, target, cam)
            branches = _dense_branches(rng, target, cam, fruits)
            leaves = _dense_leaves(rng, target, cam, branches) if branches else []
        else:
            fruits = _sample_fruits(rng, target, cam)
            branches = _sample_branches(rng, target, cam, fruits)
            leaves = _sample_leaves(rng, target, cam, branches) if branches else []
        base = Scene(
            name=f"{family}-{int(seed)}",
            robot=RobotPlacement(),
            target=target,
            fruits=tuple(fruits),
            branches=tuple(branches),
            boxes=(GROUND,),
            leaves=tuple(leaves),
        )
        if dense:
            n_fruits, n_branches = crowding(base)
            if n_fruits < DENSE_MIN_FRUITS or n_branches < DENSE_MIN_BRANCHES:
                continue
        world = ArmWorld.from_scene(base, robot)
        for i in order:
            q = np.array(_round(solutions[i]))
            if not world.is_state_valid(q):
                continue
            if target_visibility(base, robot.frame_pose(q, CAMERA)).margin_px < VIEW_MARGIN_PX:
                continue
            scene = replace(base, robot=RobotPlacement(start=tuple(q)))
            if not target_visibility(scene, robot.frame_pose(q, CAMERA)).visible:
                continue
            clearance = DENSE_PICK_CLEARANCE if dense else 0.0
            if not _pickable(scene, robot, oMcam, camera_M_tcp, TCP, ArmWorld, clearance):
                break  # the pick pose does not depend on the start: try another scene
            return validate_scene(scene)
    raise RuntimeError(f"random_scene: no valid scene for seed {seed} in {MAX_ATTEMPTS} attempts")


def _pickable(
    scene: Scene, robot, oMcam: np.ndarray, camera_M_tcp, tcp: str, arm_world, clearance=0.0
) -> bool:
    """A collision-free IK solution puts the tcp at the fruit centre, approaching along the
    start view's optical axis, against the world without the target (the gripper holds it),
    keeping `clearance` (m) from it."""
    oMtcp = oMcam @ camera_M_tcp
    oMtcp[:3, 3] = scene.target.center
    world = arm_world.from_scene(scene, robot, include_target=False, margin=clearance)
    return any(world.is_state_valid(q) for q in robot.ik(oMtcp, tcp))
