"""The arm's collision world over the compiled sphere kernel: the same interface as `ArmWorld`,
with certified edges (an edge reported free is free at every configuration on it, not only at
checked ones) and a uniform grid over the obstacles, so building and checking grow about
linearly with the obstacle count.

The sphere model holds the arm's true shapes (scripts/make_spheres.py), so the kernel is
conservative: a state it calls free coal calls free; it may call a state near an obstacle (within
the padding) colliding where coal does not. coal stays the exact reference: the coal world is
built lazily, for diagnostics (`colliding_pairs`) and for `coal_recheck`, which checks a path at
the old discretised resolution against only the obstacles near the path.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import coal
import numpy as np

from workbench.kernel import arm as K
from workbench.kernel.geometry import BOX, CAPSULE, RECORD, SPHERE, bounding_boxes, build_grid
from workbench.robot.ur3 import UR3, pose_from_xyz_rpy
from workbench.scene.model import Scene
from workbench.world.arm import DEFAULT_RESOLUTION, ArmWorld, check_world_options
from workbench.world.exact import CompiledFallback, ExactFallback, ExactParts
from workbench.world.shapes import (
    Obstacle,
    box_obstacle,
    capsule_obstacle,
    octree_obstacle,
    sphere_obstacle,
)
from workbench.world.spheres import SphereModel, sphere_model

GRID_MIN_OBSTACLES = 48  # fewer: every obstacle is visited (cheaper than the grid)
GRID_CELL = 0.1  # m
GRID_MAX_CELLS = 2_000_000
GRID_SPAN = 512  # an obstacle over more cells than this is visited by every query
CAP_GRID = 0.1  # m: clearances are searched up to this far with the grid (a lower bound)
CAP_ALL = 10.0  # m: without the grid every obstacle is measured
COARSE = 0.03  # m: a part whose bounding sphere is this far is not measured sphere by sphere
COARSE_SELF = 0.01  # m: the same for two parts of the arm (their motion bounds are smaller)
MIN_STEP = 1e-3  # rad: an edge segment this short that is still not certified is invalid
RECHECK_SLACK = 1e-3  # m: obstacles this near the spheres join the coal recheck world
REMEMBERED = 4096  # free states' clearances / exact verdicts kept (then forgotten at once)


_ARM_MODELS: dict[tuple[bytes, bool], tuple[SphereModel, ExactParts]] = {}
ARM_MODELS_KEPT = 16


def arm_model(robot: UR3, self_collision: bool = True) -> tuple[SphereModel, ExactParts]:
    """The kernel's sphere model of `robot` and its true parts (the exact fallback's), built
    once per base pose and self-collision switch in a process (the arm's description is
    parsed once per process; they took ~4 ms of every world's build, e.g. every replan while
    a fruit is dragged). Shared by the worlds that ask: their arrays are never written."""
    key = (np.asarray(robot.base, dtype=float).tobytes(), bool(self_collision))
    built = _ARM_MODELS.get(key)
    if built is None:
        model = sphere_model(robot, self_collision)
        built = (model, ExactParts(model))
        if len(_ARM_MODELS) >= ARM_MODELS_KEPT:
            _ARM_MODELS.pop(next(iter(_ARM_MODELS)))  # the oldest
        _ARM_MODELS[key] = built
    return built


def frame_positions(robot: UR3, qs: np.ndarray, frame: str) -> np.ndarray:
    """(n, 3) world positions of `frame` (fixed to one of the arm's joints, e.g. the camera)
    at the configurations qs (n, 6), by the kernel's compiled forward kinematics (the view
    draws every path and tree node where the camera would be: ~12 us a configuration through
    pinocchio, `UR3.frame_pose`, its reference in the tests, against well under 1 us)."""
    qs = np.ascontiguousarray(np.reshape(qs, (-1, 6)), dtype=float)
    model, _ = arm_model(robot)
    f = robot.model.frames[robot.frame_id(frame)]
    offset = np.ascontiguousarray(f.placement.translation, dtype=float)
    out = np.empty((len(qs), 3))
    K.frame_positions(qs, model.frames0, model.axes, int(f.parentJoint), offset, out)
    return out


def obstacle_records(obstacles: Iterable[Obstacle]) -> tuple[np.ndarray, np.ndarray]:
    """(n, RECORD) kernel records of coal obstacles, and the index of the obstacle each comes
    from (an octree gives one box per occupied voxel, as coal's `toBoxes`)."""
    rows, source = [], []
    for index, ob in enumerate(obstacles):
        g, M = ob.geometry, np.asarray(ob.oMobj, dtype=float)
        R, p = M[:3, :3], M[:3, 3]
        if isinstance(g, coal.Sphere):
            rows.append(_record(SPHERE, p, np.zeros(3), g.radius, np.eye(3)))
        elif isinstance(g, coal.Capsule):
            half = R[:, 2] * g.halfLength
            rows.append(_record(CAPSULE, p - half, p + half, g.radius, np.eye(3)))
        elif isinstance(g, coal.Box):
            rows.append(_record(BOX, p, np.asarray(g.halfSide), 0.0, R))
        elif isinstance(g, coal.OcTree):
            boxes = np.asarray(g.toBoxes()).reshape(-1, 6)
            for centre, size in zip(boxes[:, :3], boxes[:, 3], strict=True):
                rows.append(_record(BOX, R @ centre + p, np.full(3, size / 2), 0.0, R))
                source.append(index)
            continue
        else:
            raise ValueError(f"obstacles: {ob.name}: {type(g).__name__} is not supported")
        source.append(index)
    records = np.array(rows, dtype=float).reshape(-1, RECORD)
    return records, np.array(source, dtype=np.int64)


class SceneObstacles:
    """The scene's obstacles in `scene_obstacles` order (target, fruits, branches, boxes), each
    built as coal geometry only when first asked for: a kernel world needs coal only for the
    few obstacles near a path it rechecks, and building 10 000 coal objects takes seconds."""

    def __init__(self, scene: Scene, include_target: bool = True) -> None:
        self._items: list[tuple[str, object, object]] = []
        if include_target:
            self._items.append(("target", sphere_obstacle, scene.target))
        for kind, factory, items in (
            ("fruits", sphere_obstacle, scene.fruits),
            ("branches", capsule_obstacle, scene.branches),
            ("boxes", box_obstacle, scene.boxes),
        ):
            self._items += [(f"{kind}[{i}]", factory, item) for i, item in enumerate(items)]
        self._built: dict[int, Obstacle] = {}
        self.names = [name for name, _, _ in self._items]

    def __len__(self) -> int:
        return len(self._items)

    def __getitem__(self, i: int) -> Obstacle:
        if i not in self._built:
            name, factory, item = self._items[i]
            self._built[i] = factory(name, item)
        return self._built[i]

    def __iter__(self):
        return (self[i] for i in range(len(self)))

    def records(self) -> np.ndarray:
        """The kernel records of every obstacle, from the scene's numbers (vectorised)."""
        kinds = [name.split("[")[0] for name in self.names]
        rows = np.zeros((len(self._items), RECORD))
        rows[:, 8:17] = np.eye(3).ravel()
        balls = [i for i, k in enumerate(kinds) if k in ("target", "fruits")]
        if balls:
            rows[balls, 0] = SPHERE
            rows[balls, 1:4] = [self._items[i][2].center for i in balls]
            rows[balls, 7] = [self._items[i][2].radius for i in balls]
        sticks = [i for i, k in enumerate(kinds) if k == "branches"]
        if sticks:
            rows[sticks, 0] = CAPSULE
            rows[sticks, 1:4] = [self._items[i][2].p0 for i in sticks]
            rows[sticks, 4:7] = [self._items[i][2].p1 for i in sticks]
            rows[sticks, 7] = [self._items[i][2].radius for i in sticks]
        for i in (i for i, k in enumerate(kinds) if k == "boxes"):
            box = self._items[i][2]
            M = pose_from_xyz_rpy(box.center, box.rpy)
            rows[i] = _record(BOX, M[:3, 3], 0.5 * np.asarray(box.size), 0.0, M[:3, :3])
        return rows


def _record(kind: int, a, b, radius: float, R) -> np.ndarray:
    row = np.zeros(RECORD)
    row[0], row[1:4], row[4:7], row[7], row[8:17] = kind, a, b, radius, np.ravel(R)
    return row


class _Grid:
    """The uniform grid over the obstacle records (workbench.kernel.geometry.build_grid)."""

    def __init__(self, records: np.ndarray) -> None:
        n = len(records)
        if n < GRID_MIN_OBSTACLES:
            self.f = np.array([0.0, 0.0, 0.0, 1.0])
            self.i = np.ones(3, dtype=np.int64)
            self.cell_start = np.zeros(2, dtype=np.int64)
            self.cell_items = np.zeros(0, dtype=np.int64)
            self.global_items = np.arange(n, dtype=np.int64)
            self.cap = CAP_ALL
            return
        aabb = bounding_boxes(records)
        lo, hi = aabb[:, :3].min(axis=0), aabb[:, 3:].max(axis=0)
        extent = np.maximum(hi - lo, 1e-6)
        cell = max(GRID_CELL, float(np.prod(extent) / GRID_MAX_CELLS) ** (1 / 3))
        dims = np.maximum(1, np.ceil(extent / cell)).astype(np.int64)
        self.f = np.array([*lo, cell])
        self.i = dims
        self.cell_start, self.cell_items, self.global_items = build_grid(
            aabb, lo, cell, dims, GRID_SPAN
        )
        self.cap = CAP_GRID


class KernelWorld:
    """State and motion validity of the UR3 in a world of obstacles, by the sphere kernel.

    Same constructor and queries as `ArmWorld`. Not thread-safe: `copy()` per thread.
    """

    resolution_norm = "max"  # the coal recheck's discretisation (and smoothing's sampling)
    checker = "kernel"
    certified = True  # an edge reported free is free everywhere on it
    # What the world measured is remembered and reused: an edge from a state that ended a
    # free edge takes that state's clearances instead of evaluating it again (a tree's edges
    # start at its nodes), and an edge the exact fallback decided is not decided
    # again (the B-spline's repair rounds check the unchanged part of the curve again). The
    # answers are the same: both are functions of the states alone. False: everything is
    # measured afresh (the test that remembering changes nothing).
    remember = True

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
        exact_fallback: bool = True,
        exact_reference: bool = False,
        _shared: tuple | None = None,
    ) -> None:
        """As `ArmWorld`: margin / self_margin (m) inflate the spheres against the world / each
        other; states within `exempt_radius` (rad, max norm) of `exempt` are checked without
        them. resolution (rad) is the coal recheck's and smoothing's, not the kernel's.
        exact_fallback: where the spheres refuse a state or an edge, decide it on the true
        shapes (workbench.world.exact: compiled, GJK distances); off, the spheres alone decide
        (conservative, with false alarms within the padding). exact_reference: the fallback
        in Python with coal's distances instead (the compiled one's reference, slower)."""
        check_world_options(resolution, margin, self_margin)
        self.robot = robot
        self.obstacles = obstacles if isinstance(obstacles, SceneObstacles) else list(obstacles)
        self.resolution = float(resolution)
        self.self_collision = self_collision
        self.margin = float(margin)
        self.self_margin = float(self_margin)
        self.exempt = None if exempt is None else np.asarray(exempt, dtype=float).copy()
        self.exempt_radius = float(exempt_radius)
        if _shared is None:
            model, parts = arm_model(robot, self_collision)
            if isinstance(self.obstacles, SceneObstacles):
                records = self.obstacles.records()
                source = np.arange(len(records), dtype=np.int64)
            else:
                records, source = obstacle_records(self.obstacles)
            _shared = (model, records, source, _Grid(records), parts)
        self._shared = _shared
        self.model, self.records, self._source, self._grid, parts = _shared
        self._stamp = np.zeros(len(self.records) + 1, dtype=np.int64)
        self._counts = np.zeros(2, dtype=np.int64)
        n_clear = len(self.model.link_i) + len(self.model.self_pairs)
        self._work = np.empty((K.MAX_NODES + 1, n_clear))
        # the clearances of the ends of free edges: q.tobytes() -> its row of _kept
        self._free_states: dict[bytes, int] = {}
        self._kept = np.empty((REMEMBERED, n_clear))
        self._exact_verdicts: dict[bytes, bool] = {}  # q0.tobytes() + q1.tobytes() -> free
        self._coal: ArmWorld | None = None
        self.exact_fallback = bool(exact_fallback)
        self.exact_reference = bool(exact_reference)
        fallback = ExactFallback if exact_reference else CompiledFallback
        self._exact = fallback(self, parts) if exact_fallback else None
        self._params = self._pack_params()
        # Edges tell a collision of the true shapes from a touch of the padding by the inner
        # spheres; without the fallback the spheres are the truth (every touch collides).
        self._sph_inner = parts.inner if exact_fallback else self.model.sph
        # The kernel's arguments after the states, fixed for the world's life: packed once, as
        # the edge checks are the planners' inner loop.
        world_tail = (*self._world_args(), self._params, self._counts)
        self._state_tail = (*self._robot_args(False), *world_tail)
        self._edge_tail = (*self._robot_args(True), *world_tail, self._work)

    def _pack_params(self) -> np.ndarray:
        exempt = np.zeros(6) if self.exempt is None else self.exempt
        radius = -1.0 if self.exempt is None else self.exempt_radius
        limits = (self.robot.lower, self.robot.upper)
        head = [self.margin, self.self_margin, radius, self._grid.cap, COARSE, MIN_STEP]
        return np.concatenate([head, exempt, *limits, [COARSE_SELF]]).astype(float)

    @classmethod
    def from_scene(
        cls,
        scene: Scene,
        robot: UR3 | None = None,
        *,
        resolution: float = DEFAULT_RESOLUTION,
        include_target: bool = True,
        margin: float = 0.0,
    ) -> KernelWorld:
        if robot is None:
            robot = UR3(pose_from_xyz_rpy(scene.robot.base_position, scene.robot.base_rpy))
        return cls(
            robot, SceneObstacles(scene, include_target), resolution=resolution, margin=margin
        )

    def _options(self) -> dict:
        return dict(
            resolution=self.resolution,
            self_collision=self.self_collision,
            margin=self.margin,
            self_margin=self.self_margin,
            exempt=self.exempt,
            exempt_radius=self.exempt_radius,
        )

    def with_octree(self, points_world: np.ndarray, voxel: float = 0.02) -> KernelWorld:
        """The arm against a perceived octree plus the static boxes (as `ArmWorld`)."""
        names = getattr(self.obstacles, "names", None) or [o.name for o in self.obstacles]
        static = [self.obstacles[i] for i, n in enumerate(names) if n.startswith("boxes[")]
        obstacles = [*static, octree_obstacle(points_world, voxel)]
        return type(self)(
            self.robot.copy(),
            obstacles,
            **self._options(),
            exact_fallback=self.exact_fallback,
            exact_reference=self.exact_reference,
        )

    def copy(self) -> KernelWorld:
        return type(self)(
            self.robot.copy(),
            self.obstacles,
            **self._options(),
            exact_fallback=self.exact_fallback,
            exact_reference=self.exact_reference,
            _shared=self._shared,
        )

    # -- counters -----------------------------------------------------------------------
    @property
    def state_checks(self) -> int:
        return int(self._counts[0])

    @property
    def motion_checks(self) -> int:
        return int(self._counts[1])

    @property
    def exact_states(self) -> int:
        """States the exact fallback evaluated (their spheres did not decide)."""
        return 0 if self._exact is None else self._exact.states

    @property
    def exact_distance_calls(self) -> int:
        """coal distance queries the exact fallback made."""
        return 0 if self._exact is None else self._exact.distance_calls

    def reset_counters(self) -> None:
        """Zero the counters and forget what was remembered (`remember`), so that a plan
        started after it (every `solve` and benchmark run starts so) costs what it would in a
        fresh world, whatever was asked before."""
        self._counts[:] = 0
        self._free_states.clear()
        self._exact_verdicts.clear()
        if self._exact is not None:
            self._exact.reset_counters()

    # -- queries ------------------------------------------------------------------------
    def _robot_args(self, edges: bool) -> tuple:
        """The robot's arrays for the kernel's state functions, or (edges) its edge functions."""
        m = self.model
        head = (m.frames0, m.axes, m.sph, m.link_i, m.link_bound, m.self_pairs)
        return (*head, m.rho_world, m.rho_self, self._sph_inner) if edges else head

    def _world_args(self) -> tuple:
        g = self._grid
        return (self.records, g.f, g.i, g.cell_start, g.cell_items, g.global_items, self._stamp)

    def is_state_valid(self, q: np.ndarray) -> bool:
        """True when q (6,) is within the joint limits and every sphere is clear."""
        q = np.ascontiguousarray(q, dtype=float)
        if K.check_state(q, *self._state_tail):
            return True
        return self._exact is not None and self._exact.is_state_valid(q)

    def is_motion_valid(self, q0: np.ndarray, q1: np.ndarray) -> bool:
        """True when the whole straight edge q0 -> q1 is certified free."""
        q0 = np.ascontiguousarray(q0, dtype=float)
        q1 = np.ascontiguousarray(q1, dtype=float)
        if not self.remember:
            status = K.check_edge(q0, q1, *self._edge_tail)
            return status == K.FREE or self._exact_says_free(q0, q1, status)
        rows = self._free_states
        if len(rows) == REMEMBERED:  # the store is full: start it again
            rows.clear()
        end_row = len(rows)  # a row is never reused while rows names it
        status = K.check_edge_kept(
            q0, q1, *self._edge_tail, self._kept, rows.get(q0.tobytes(), -1), end_row
        )
        if status != K.FREE:
            return self._exact_says_free(q0, q1, status)
        rows.setdefault(q1.tobytes(), end_row)  # (an end met before keeps its row)
        return True

    def _exact_says_free(self, q0: np.ndarray, q1: np.ndarray, status: int) -> bool:
        """Whether the edge the kernel refused with `status` (its last edge) is free after all
        on the true shapes."""
        if self._exact is None or status == K.COLLISION:  # COLLISION: the true shapes too
            return False
        # TOUCH or UNCERTIFIED: the true shapes decide; a touching state is looked at first.
        touched = self._work[K.MAX_NODES, 0] if status == K.TOUCH else None
        if not self.remember:
            return self._exact.is_motion_valid(q0, q1, touched)
        edge = q0.tobytes() + q1.tobytes()  # the kernel's status and touched t: its function
        verdict = self._exact_verdicts.get(edge)
        if verdict is None:
            verdict = self._exact.is_motion_valid(q0, q1, touched)
            if len(self._exact_verdicts) >= REMEMBERED:
                self._exact_verdicts.clear()
            self._exact_verdicts[edge] = verdict
        return verdict

    def first_invalid_motion(self, origin: np.ndarray, targets: np.ndarray) -> int:
        """Index of the first target (k, d) whose straight motion from origin is invalid; k if
        none (one compiled call for the smoothing's batched shortcut checks)."""
        origin = np.ascontiguousarray(origin, dtype=float)
        targets = np.ascontiguousarray(np.reshape(targets, (-1, 6)), dtype=float)
        start = 0
        while start < len(targets):
            refused = start + int(K.first_invalid_edge(origin, targets[start:], *self._edge_tail))
            if refused == len(targets):
                return refused
            status = int(self._work[K.MAX_NODES, 1])  # the kernel's word on the refused edge
            if not self._exact_says_free(origin, targets[refused], status):
                return refused
            start = refused + 1
        return len(targets)

    def is_path_valid(self, path: np.ndarray) -> bool:
        """Every vertex and every segment of path (n, d) valid."""
        path = np.ascontiguousarray(np.reshape(path, (-1, 6)), dtype=float)
        if len(path) == 0:
            return True
        if self._exact is None:
            return bool(K.path_is_free(path, *self._edge_tail))
        if len(path) == 1:
            return self.is_state_valid(path[0])
        start, last = 0, len(path) - 1
        while start < last:  # one compiled call up to the next segment the kernel refuses
            refused = int(K.first_refused_segment(path, start, *self._edge_tail))
            if refused == last:
                return True
            status = int(self._work[K.MAX_NODES, 1])
            if not self._exact_says_free(path[refused], path[refused + 1], status):
                return False
            start = refused + 1
        return True

    def clearances(self, q: np.ndarray) -> tuple[float, float]:
        """(world, self) clearance at q (m, margins subtracted; world capped at the search
        radius): the smallest sphere-to-obstacle and sphere-to-sphere distances."""
        q = np.ascontiguousarray(q, dtype=float)
        m = self.model
        L = len(m.link_i)
        clear = np.empty(L + len(m.self_pairs))
        T, centres, bounds = np.empty((7, 3, 4)), np.empty((len(m.sph), 3)), np.empty((L, 3))
        K.state_clearance(
            q, *self._robot_args(False), *self._world_args(), self._params, False, False,
            clear, T, centres, bounds,
        )  # fmt: skip
        self_part = clear[L:]
        return float(clear[:L].min()), float(self_part.min()) if len(self_part) else math.inf

    def sphere_centres(self, q: np.ndarray) -> np.ndarray:
        """(m, 3) world centres of the spheres at q (forward kinematics in the kernel)."""
        m = self.model
        L = len(m.link_i)
        T, centres, bounds = np.empty((7, 3, 4)), np.empty((len(m.sph), 3)), np.empty((L, 3))
        K.forward(
            np.ascontiguousarray(q, dtype=float), m.frames0, m.axes, m.sph, m.link_i,
            m.link_bound, T, centres, bounds,
        )  # fmt: skip
        return centres

    def motion_steps(self, q0: np.ndarray, q1: np.ndarray) -> int:
        """Intervals of the edge at the coal recheck's resolution (as `ArmWorld`)."""
        return max(1, math.ceil(float(np.max(np.abs(np.asarray(q1) - q0))) / self.resolution))

    # -- coal, the exact reference --------------------------------------------------------
    @property
    def coal_world(self) -> ArmWorld:
        """The coal world of every obstacle, built on first use (diagnostics)."""
        if self._coal is None:
            self._coal = ArmWorld(self.robot.copy(), self.obstacles, **self._options())
        return self._coal

    def colliding_pairs(self, q: np.ndarray) -> list[tuple[str, str]]:
        return self.coal_world.colliding_pairs(q)

    def colliding_links(self, q: np.ndarray) -> list[tuple[str, str]]:
        return self.coal_world.colliding_links(q)

    def path_states(self, path: np.ndarray, resolution: float | None = None) -> np.ndarray:
        """Every state coal's discretised check visits along path (n, 6): each segment's
        ends and its interior, at most `resolution` rad apart."""
        resolution = self.resolution if resolution is None else resolution
        path = np.asarray(path, dtype=float)
        # every segment at once, with the per-segment loop's operations (its reference in
        # tests/test_kernel.py): segment i's states a + (k / n_i) (b - a), k = 1 .. n_i
        delta = np.diff(path, axis=0)
        steps = np.ceil(np.max(np.abs(delta), axis=1) / resolution)
        n = np.maximum(steps, 1).astype(np.int64)
        segment = np.repeat(np.arange(len(n)), n)
        k = np.arange(1, len(segment) + 1) - np.repeat(np.cumsum(n) - n, n)
        inner = path[:-1][segment] + (k / n[segment])[:, None] * delta[segment]
        return np.vstack([path[:1], inner])

    def local_coal_world(self, states: np.ndarray) -> ArmWorld:
        """A coal world of only the obstacles within reach of the spheres at `states`: at
        those states it answers exactly as the whole coal world (the true shapes lie inside
        the spheres), and it is built in time linear in the number of states."""
        delta = max(self.margin, self.self_margin) + RECHECK_SLACK
        m = self.model
        near = K.obstacles_near(
            np.ascontiguousarray(states, dtype=float), m.frames0, m.axes, m.sph, m.link_i,
            m.link_bound, *self._world_args(), delta,
        )  # fmt: skip
        keep = sorted(set(self._source[near].tolist()))
        return ArmWorld(self.robot.copy(), [self.obstacles[i] for i in keep], **self._options())

    def coal_recheck(self, path: np.ndarray, resolution: float | None = None) -> bool:
        """The path checked by coal as the discretised checker would (every state at most
        `resolution` rad apart, default this world's), against the obstacles near it."""
        states = self.path_states(path, resolution)
        world = self.local_coal_world(states)
        return all(world.is_state_valid(q) for q in states)


class SphereWorld(KernelWorld):
    """The kernel world without its exact fallback (`--param checker=spheres`): the padded
    spheres alone decide, so it is conservative with false alarms within the padding; for
    comparison and for the kernel's own benchmarks."""

    checker = "spheres"

    def __init__(self, robot: UR3, obstacles: Iterable[Obstacle] = (), **options) -> None:
        options.setdefault("exact_fallback", False)
        super().__init__(robot, obstacles, **options)


def coal_recheck(world, path: np.ndarray) -> bool:
    """`coal_recheck` of either checker: the kernel world's, or a coal world's own discretised
    check of every segment at its resolution."""
    if isinstance(world, KernelWorld):
        return world.coal_recheck(path)
    path = np.asarray(path, dtype=float)
    if len(path) == 1:
        return world.is_state_valid(path[0])
    return all(world.is_motion_valid(a, b) for a, b in zip(path[:-1], path[1:], strict=True))
