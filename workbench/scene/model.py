"""The scene as plain frozen dataclasses (metres, radians, world frame = robot base frame, z up).

These types are the vocabulary every layer shares: the collision world, the camera renderer, the
planner endpoint and the server all read them; only `workbench.scene.io` turns them into files.
"""

from __future__ import annotations

from dataclasses import dataclass, field

Vec3 = tuple[float, float, float]


@dataclass(frozen=True, kw_only=True)
class Sphere:
    """A fruit: `center` (3,), `radius` > 0."""

    center: Vec3
    radius: float


@dataclass(frozen=True, kw_only=True)
class Capsule:
    """A branch: a cylinder from `p0` to `p1` with hemispherical caps of `radius`."""

    p0: Vec3
    p1: Vec3
    radius: float


@dataclass(frozen=True, kw_only=True)
class Box:
    """An oriented box: `center`, full edge lengths `size`, orientation `rpy` (roll, pitch, yaw)."""

    center: Vec3
    size: Vec3
    rpy: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True, kw_only=True)
class Leaf:
    """A thin disc that occludes the camera but does not block the arm."""

    center: Vec3
    normal: Vec3
    radius: float


@dataclass(frozen=True, kw_only=True)
class Camera:
    """Pinhole intrinsics of the eye-in-hand RGB-D camera and its depth range (m)."""

    width: int = 640
    height: int = 480
    fx: float = 609.0
    fy: float = 609.0
    cx: float = 320.0
    cy: float = 240.0
    d_min: float = 0.16
    d_max: float = 2.0


@dataclass(frozen=True, kw_only=True)
class RobotPlacement:
    """Which robot, where its base stands, and its start configuration `start` (6,)."""

    model: str = "ur3"
    base_position: Vec3 = (0.0, 0.0, 0.0)
    base_rpy: Vec3 = (0.0, 0.0, 0.0)
    start: tuple[float, ...] = (0.0, -1.57, 1.2, -1.2, -1.57, 0.0)


@dataclass(frozen=True, kw_only=True)
class Scene:
    """One picking problem: the target fruit among obstacles, seen by the arm's camera."""

    name: str
    robot: RobotPlacement
    target: Sphere
    fruits: tuple[Sphere, ...] = ()
    branches: tuple[Capsule, ...] = ()
    boxes: tuple[Box, ...] = ()
    leaves: tuple[Leaf, ...] = ()
    camera: Camera | None = None  # None: the default intrinsics, and the key is not written

    @property
    def intrinsics(self) -> Camera:
        return self.camera if self.camera is not None else Camera()

    def with_target(self, center: Vec3) -> Scene:
        """The same scene with the target fruit moved (the workbench's drag)."""
        from dataclasses import replace

        return replace(self, target=replace(self.target, center=tuple(float(c) for c in center)))


@dataclass(frozen=True, kw_only=True)
class Disc:
    """A circular (2-D) or spherical (3-D) obstacle of a point-space scene."""

    center: tuple[float, ...]
    radius: float


@dataclass(frozen=True, kw_only=True)
class AlignedBox:
    """An axis-aligned box obstacle of a point-space scene, corners `min` and `max`."""

    min: tuple[float, ...]
    max: tuple[float, ...]


@dataclass(frozen=True, kw_only=True)
class PointScene:
    """A `vsirrt-points/1` environment: a point robot in a 2-D or 3-D box (paper Table 1)."""

    name: str
    units: str
    bounds: tuple[tuple[float, float], ...]
    start: tuple[float, ...]
    goal: tuple[float, ...]
    obstacles: tuple[Disc, ...] = ()
    boxes: tuple[AlignedBox, ...] = field(default_factory=tuple)

    @property
    def dim(self) -> int:
        return len(self.start)
