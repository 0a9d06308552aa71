"""The collision world of the arm: the UR3 (camera and gripper included) against the scene's
primitives or a perceived octree, over pinocchio's GeometryModel and coal.

Motion validity is discretised by joint angle: between consecutive checks no joint moves more
than `resolution` radians (default 0.05 rad, about 3 degrees; at the UR3's 0.5 m reach that is
at most ~25 mm of tool travel between checks, below the 12-20 mm branch radii times two).
"""

from __future__ import annotations

import functools
import math
import xml.etree.ElementTree as ET
from collections.abc import Iterable

import numpy as np
import pinocchio as pin

from workbench.robot.ik import rigid_inverse
from workbench.robot.ur3 import SRDF_PATH, UR3, collision_geometry, pose_from_xyz_rpy
from workbench.scene.model import Scene
from workbench.world.shapes import Obstacle, octree_obstacle, scene_obstacles

_KNOWN_VALID_CAPACITY = 4096
DEFAULT_RESOLUTION = 0.05  # rad, largest joint change between two state checks on an edge

# Links that never move: their contact with static obstacles does not depend on q, and the
# ground box touches the base by design, so they are left out of arm-vs-world pairs.
_STATIC_LINKS = ("base_link",)


def disabled_link_pairs(srdf_path=SRDF_PATH) -> set[frozenset[str]]:
    """Link pairs whose self-collision is not checked, read from the SRDF (once per process
    and file; the caller gets its own set)."""
    return set(_disabled_link_pairs(str(srdf_path)))


@functools.lru_cache(maxsize=8)
def _disabled_link_pairs(srdf_path: str) -> frozenset[frozenset[str]]:
    root = ET.parse(srdf_path).getroot()
    return frozenset(
        frozenset((e.get("link1"), e.get("link2"))) for e in root.iter("disable_collisions")
    )


@functools.lru_cache(maxsize=8)
def _self_pairs(
    links: tuple[str, ...], bodies: tuple[int, ...], srdf_path
) -> list[tuple[int, int]]:
    """The arm's self-collision pairs (a, b), a < b, over its geometries 0 .. n-1 (their
    links and joints given): not on one body, not disabled by the SRDF. The same for every
    world (the arm's geometry is parsed once per process), so computed once."""
    disabled = _disabled_link_pairs(str(srdf_path))
    n = len(links)
    return [
        (a, b)
        for a in range(n)
        for b in range(a + 1, n)
        if bodies[a] != bodies[b] and frozenset((links[a], links[b])) not in disabled
    ]


def check_world_options(resolution: float, margin: float, self_margin: float) -> None:
    """The options every arm world shares (coal's and the kernel's): ValueError naming the
    first one out of range."""
    if not resolution > 0.0:
        raise ValueError(f"resolution: must be > 0 rad, got {resolution!r}")
    if not margin >= 0.0:
        raise ValueError(f"margin: must be >= 0 m, got {margin!r}")
    if not self_margin >= 0.0:
        raise ValueError(f"self_margin: must be >= 0 m, got {self_margin!r}")


class ArmWorld:
    """State and motion validity of the UR3 in a world of obstacles.

    Not thread-safe (pinocchio data are shared): give each thread its own world (`copy()`).
    """

    resolution_norm = "max"  # edges are discretised by the largest joint change (smoothing)
    checker = "coal"
    certified = False  # edges are checked at discrete states only

    def __init__(
        self,
        robot: UR3,
        obstacles: Iterable[Obstacle] = (),
        *,
        resolution: float = DEFAULT_RESOLUTION,
        self_collision: bool = True,
        margin: float = 0.0,
        self_margin: float = 0.0,
        exempt: np.ndarray | None = None,
        exempt_radius: float = 0.0,
    ) -> None:
        """margin / self_margin (m): clearance kept from the world / between the arm's own
        links (coal's security margin). exempt (6,), exempt_radius (rad): states within that
        max-norm joint distance of `exempt` (where the robot stands at the start, known free)
        are checked without the clearances, so a start nearer than them can still leave."""
        check_world_options(resolution, margin, self_margin)
        self.margin = float(margin)
        self.self_margin = float(self_margin)
        self.exempt = None if exempt is None else np.asarray(exempt, dtype=float).copy()
        self.exempt_radius = float(exempt_radius)
        self.robot = robot
        self.resolution = float(resolution)
        self.self_collision = self_collision
        self.obstacles = list(obstacles)
        self.state_checks = 0
        self.motion_checks = 0
        self._lower = robot.lower.copy()
        self._upper = robot.upper.copy()
        # States known to be valid, by their bytes: an edge's start is usually a tree node or
        # the previous sample of a path, checked already. Validity never changes in a world.
        self._known_valid: dict[bytes, None] = {}
        self._build()

    @classmethod
    def from_scene(
        cls,
        scene: Scene,
        robot: UR3 | None = None,
        *,
        resolution: float = DEFAULT_RESOLUTION,
        include_target: bool = True,
        margin: float = 0.0,
    ) -> ArmWorld:
        """margin (m): pairs nearer than this count as colliding (coal's security margin),
        a clearance that absorbs small execution errors."""
        if robot is None:
            robot = UR3(pose_from_xyz_rpy(scene.robot.base_position, scene.robot.base_rpy))
        return cls(
            robot, scene_obstacles(scene, include_target), resolution=resolution, margin=margin
        )

    def with_octree(self, points_world: np.ndarray, voxel: float = 0.02) -> ArmWorld:
        """The arm against a perceived octree (plus the static boxes, e.g. the ground, which a
        robot cell knows without seeing), instead of the true fruits and branches."""
        static = [o for o in self.obstacles if o.name.startswith("boxes[")]
        return ArmWorld(
            self.robot.copy(),
            [*static, octree_obstacle(points_world, voxel)],
            resolution=self.resolution,
            self_collision=self.self_collision,
            margin=self.margin,
            self_margin=self.self_margin,
            exempt=self.exempt,
            exempt_radius=self.exempt_radius,
        )

    def copy(self) -> ArmWorld:
        return ArmWorld(
            self.robot.copy(),
            self.obstacles,
            resolution=self.resolution,
            self_collision=self.self_collision,
            margin=self.margin,
            self_margin=self.self_margin,
            exempt=self.exempt,
            exempt_radius=self.exempt_radius,
        )

    # -- construction -------------------------------------------------------------------
    def _build(self) -> None:
        model = self.robot.model
        gm = collision_geometry()
        arm_ids = list(range(gm.ngeoms))
        link_of = {i: model.frames[gm.geometryObjects[i].parentFrame].name for i in arm_ids}
        # Fixed links (camera, gripper) belong to the body of the joint that carries them.
        body_of = {i: gm.geometryObjects[i].parentJoint for i in arm_ids}
        baseMworld = rigid_inverse(self.robot.base)
        obstacle_ids = []
        for ob in self.obstacles:
            placement = pin.SE3(baseMworld @ ob.oMobj)
            obstacle_ids.append(
                gm.addGeometryObject(pin.GeometryObject(ob.name, 0, 0, placement, ob.geometry))
            )
        pairs: list[tuple[int, int]] = []
        for i in arm_ids:  # arm against the world first: that is where most contacts are
            if link_of[i] in _STATIC_LINKS:
                continue
            pairs += [(i, j) for j in obstacle_ids]
        n_world = len(pairs)
        if self.self_collision:
            links = tuple(link_of[i] for i in arm_ids)
            pairs += _self_pairs(links, tuple(body_of[i] for i in arm_ids), SRDF_PATH)
        for i, j in pairs:
            gm.addCollisionPair(pin.CollisionPair(i, j))
        self.geometry_model = gm
        self.geometry_data = gm.createData()
        self.link_of_geometry = link_of
        self._names = [o.name for o in gm.geometryObjects]
        # pinocchio's requests ask for one contact and no margin (a test holds it to that):
        # only margins need setting, the world's on the first n_world pairs
        if self.margin > 0.0 or self.self_margin > 0.0:
            for k, request in enumerate(self.geometry_data.collisionRequests):
                request.security_margin = self.margin if k < n_world else self.self_margin
        # A dynamic AABB tree skips far-apart pairs before the narrow phase: 3x faster than
        # testing every pair on orchard scenes (11 vs 33 us a state); the tests check that it
        # agrees with the all-pairs test.
        self._broadphase = pin.BroadPhaseManager_DynamicAABBTreeCollisionManager(
            self.robot.model, self.geometry_model, self.geometry_data
        )
        self._plain_broadphase = self._broadphase
        if self.exempt is not None and (self.margin > 0 or self.self_margin > 0):
            self._plain_data = gm.createData()
            for request in self._plain_data.collisionRequests:
                request.num_max_contacts = 1
            self._plain_broadphase = pin.BroadPhaseManager_DynamicAABBTreeCollisionManager(
                self.robot.model, self.geometry_model, self._plain_data
            )

    # -- queries ------------------------------------------------------------------------
    def is_state_valid(self, q: np.ndarray) -> bool:
        """True when q (6,) is within the joint limits and collision-free."""
        self.state_checks += 1
        q = np.asarray(q, dtype=float)
        if not ((q >= self._lower).all() and (q <= self._upper).all()):
            return False
        manager = self._broadphase
        if self.exempt is not None and np.abs(q - self.exempt).max() <= self.exempt_radius:
            manager = self._plain_broadphase
        free = not pin.computeCollisions(self.robot.model, self.robot.data, manager, q, True)
        if free:
            self._remember(q)
        return free

    def _remember(self, q: np.ndarray) -> None:
        if len(self._known_valid) >= _KNOWN_VALID_CAPACITY:
            self._known_valid.pop(next(iter(self._known_valid)))  # oldest first
        self._known_valid[q.tobytes()] = None

    def _is_known_valid(self, q: np.ndarray) -> bool:
        return q.tobytes() in self._known_valid

    def is_state_valid_all_pairs(self, q: np.ndarray) -> bool:
        """`is_state_valid` without the broad phase: every collision pair is tested. Slower; an
        independent check of the fast path."""
        q = np.asarray(q, dtype=float)
        if not self.robot.within_limits(q):
            return False
        return not pin.computeCollisions(
            self.robot.model, self.robot.data, self.geometry_model, self.geometry_data, q, True
        )

    def motion_steps(self, q0: np.ndarray, q1: np.ndarray) -> int:
        """Number of intervals for the edge q0 -> q1 at this world's resolution."""
        return max(1, math.ceil(float(np.max(np.abs(np.asarray(q1) - q0))) / self.resolution))

    def is_motion_valid(self, q0: np.ndarray, q1: np.ndarray) -> bool:
        """True when every state on the straight joint-space edge q0 -> q1, at most
        `resolution` rad apart and both ends included, is valid. The end is checked first and
        the interior in bisection order, which finds a collision sooner on average."""
        self.motion_checks += 1
        q0 = np.asarray(q0, dtype=float)
        q1 = np.asarray(q1, dtype=float)
        n = self.motion_steps(q0, q1)
        if not self.is_state_valid(q1):
            return False
        if not self._is_known_valid(q0) and not self.is_state_valid(q0):
            return False
        delta = q1 - q0
        for k in _bisection_order(n):
            if not self.is_state_valid(q0 + (k / n) * delta):
                return False
        return True

    def colliding_pairs(self, q: np.ndarray) -> list[tuple[str, str]]:
        """Every colliding pair at q, as (arm geometry, other geometry) names."""
        q = np.asarray(q, dtype=float)
        pin.computeCollisions(
            self.robot.model, self.robot.data, self.geometry_model, self.geometry_data, q, False
        )
        hits = []
        for k, cp in enumerate(self.geometry_model.collisionPairs):
            if self.geometry_data.collisionResults[k].isCollision():
                hits.append((self._names[cp.first], self._names[cp.second]))
        return hits

    def colliding_links(self, q: np.ndarray) -> list[tuple[str, str]]:
        """Like `colliding_pairs`, with arm geometries named by their link."""
        link = {self._names[i]: name for i, name in self.link_of_geometry.items()}
        return [(link.get(a, a), link.get(b, b)) for a, b in self.colliding_pairs(q)]

    def reset_counters(self) -> None:
        self.state_checks = 0
        self.motion_checks = 0


def _bisection_order(n: int) -> list[int]:
    """Interior indices 1..n-1 in breadth-first bisection order (as OMPL's
    DiscreteMotionValidator), e.g. n=8 -> 4, 2, 6, 1, 3, 5, 7."""
    order: list[int] = []
    spans = [(0, n)]
    while spans:
        nxt = []
        for lo, hi in spans:
            if hi - lo < 2:
                continue
            mid = (lo + hi) // 2
            order.append(mid)
            nxt += [(lo, mid), (mid, hi)]
        spans = nxt
    return order
