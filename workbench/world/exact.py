"""The kernel world's exact fallback: coal's distances where the padded spheres cannot decide.

The spheres stand up to a few centimetres off the arm's true shapes (the joint housings' end
faces), so near an obstacle the kernel alone calls free states colliding and cannot certify
edges that are free. Where that happens this module answers with the true shapes:

- A state: a part (or part pair) whose sphere clearance is <= 0 is measured exactly by coal
  against the obstacles its spheres reach, unless one of its inner spheres touches too. An inner
  sphere has a sphere's centre and the radius of the largest ball about it inside the true shape
  (`inner_spheres`), so when it reaches an obstacle, so does the true shape: coal is not asked.
  Otherwise the answer is coal's.
- An edge: the kernel's bisection, with a certificate per part and pair that uses the exact
  distance where it has one. A point of a true shape lies inside one of its part's spheres, so it
  is at most rho + r_max from a joint's axis and moves at most sum_j |dq_j| (rho_kj + r_max_k)
  per unit t; with clearances c_a, c_b and motion bounds u_a, u_b at the two ends, the segment is
  free when c_a / u_a + c_b / u_b > its length (each end's clearance lasts that long).

Only states and edges the kernel refuses come here; what it calls free is free already.
"""

from __future__ import annotations

import math
from collections import deque

import coal
import numpy as np

from workbench.kernel import arm as K
from workbench.kernel import certify as C
from workbench.kernel import gjk
from workbench.kernel.geometry import BOX, CAPSULE, SPHERE
from workbench.robot.ur3 import collision_geometry
from workbench.world.shapes import rotation_z_to
from workbench.world.spheres import SphereModel, link_paddings

GJK_SLACK = 1e-6  # m: coal's distances are converged to about this; subtracted to stay safe
PADDING_SLACK = 1e-3  # m: added to the spheres' padding when searching for near obstacles
INNER_SLACK = 1e-6  # m: taken off the inner spheres' radii (rounding)
OUTSIDE = -1e9  # the inner radius of a centre outside its true shape: it never touches
EXACT_MAX_NODES = C.EXACT_MAX_NODES  # states per edge in the fallback; more: refused


def _transform(R: np.ndarray, p: np.ndarray) -> coal.Transform3s:
    return coal.Transform3s(np.ascontiguousarray(R), np.ascontiguousarray(p))


def _record_geometry(row: np.ndarray) -> tuple[coal.CollisionGeometry, coal.Transform3s]:
    """The coal shape and world pose of one kernel obstacle record."""
    kind, a, b, radius = row[0], row[1:4], row[4:7], float(row[7])
    if kind == SPHERE:
        return coal.Sphere(radius), _transform(np.eye(3), a)
    if kind == CAPSULE:
        axis = b - a
        length = float(np.linalg.norm(axis))
        R = rotation_z_to(axis) if length > 0.0 else np.eye(3)
        return coal.Capsule(radius, length), _transform(R, 0.5 * (a + b))
    if kind == BOX:
        return coal.Box(*(2.0 * b)), _transform(row[8:17].reshape(3, 3), a)
    raise ValueError(f"obstacle record kind {kind!r} is not supported")


def inscribed_radius(geometry: coal.CollisionGeometry, p: np.ndarray) -> float:
    """The radius of the largest ball about p (in the shape's frame) inside the shape; <= 0
    when p is not inside. Cylinders (coal's: axis z), boxes, spheres and capsules."""
    if isinstance(geometry, coal.Cylinder):
        radial = geometry.radius - math.hypot(p[0], p[1])
        return min(radial, geometry.halfLength - abs(p[2]))
    if isinstance(geometry, coal.Box):
        return float(np.min(geometry.halfSide - np.abs(p)))
    if isinstance(geometry, coal.Sphere):
        return geometry.radius - float(np.linalg.norm(p))
    if isinstance(geometry, coal.Capsule):
        z = min(max(p[2], -geometry.halfLength), geometry.halfLength)
        return geometry.radius - math.hypot(p[0], p[1], p[2] - z)
    return OUTSIDE  # another shape: its spheres never decide a collision alone


def inner_spheres(model: SphereModel, geometry: list, placement: np.ndarray) -> np.ndarray:
    """(m, 4) the kernel's spheres with the radius of the largest ball about each centre inside
    its part's true shape (less INNER_SLACK; OUTSIDE for a centre outside it)."""
    inner = model.sph.copy()
    for k, (s0, s1) in enumerate(model.link_i[:, :2]):
        M = placement[k]
        local = (model.sph[s0:s1, :3] - M[:3, 3]) @ M[:3, :3]  # the shape's frame
        for s, p in zip(range(s0, s1), local, strict=True):
            rho = inscribed_radius(geometry[k], p) - INNER_SLACK
            inner[s, 3] = rho if rho > 0.0 else OUTSIDE
    return inner


def _part_record(geometry: coal.CollisionGeometry, M: np.ndarray) -> np.ndarray:
    """A part's true shape as a kernel shape record (workbench.kernel.gjk), posed by M (4, 4)."""
    if isinstance(geometry, coal.Cylinder):
        return gjk.cylinder_record(M[:3, 3], M[:3, :3], geometry.radius, geometry.halfLength)
    if isinstance(geometry, coal.Box):
        return gjk.box_record(M[:3, 3], M[:3, :3], geometry.halfSide)
    raise ValueError(f"robot: the kernel's exact fallback has no {type(geometry).__name__} shape")


class ExactParts:
    """The arm's true collision shapes, one per kernel part, and their extra motion bounds."""

    def __init__(self, model: SphereModel) -> None:
        gm = collision_geometry()
        by_link: dict[str, list] = {}
        for g in gm.geometryObjects:
            link = g.name.rsplit("_", 1)[0]
            by_link.setdefault(link, []).append(g)
        taken: dict[str, int] = {}
        self.geometry, placement = [], []
        for name in model.link_names:  # parts follow the URDF's collision shapes per link
            g = by_link[name][taken.get(name, 0)]
            taken[name] = taken.get(name, 0) + 1
            self.geometry.append(g.geometry)
            placement.append(g.placement.homogeneous)
        self.placement = np.ascontiguousarray(placement)  # (L, 4, 4) in the joint's frame
        L = len(model.link_names)
        joint = model.link_i[:, 2]
        r_max = np.array([model.sph[s0:s1, 3].max() for s0, s1 in model.link_i[:, :2]])
        padding = link_paddings()
        pad = np.array([padding[name] for name in model.link_names])
        moves = np.arange(1, 7)[None, :] <= joint[:, None]  # joint j+1 moves part k
        self.extra_world = np.where(moves, r_max[:, None], 0.0)  # (L, 6)
        lo, hi = model.self_pairs[:, 0], model.self_pairs[:, 1]
        between = (np.arange(1, 7)[None, :] > joint[lo, None]) & (
            np.arange(1, 7)[None, :] <= joint[hi, None]
        )
        self.extra_self = np.where(between, r_max[hi, None], 0.0)  # (P, 6)
        # How much farther the true shapes may be than the spheres, per clearance.
        self.padding = np.concatenate([pad, pad[lo] + pad[hi]]) + PADDING_SLACK
        self.inner = inner_spheres(model, self.geometry, self.placement)
        self.n_parts = L
        # The compiled fallback's view (workbench.kernel.certify): shapes in their joint's
        # frame, and the widening of every entry's motion bound.
        self.records = np.array(
            [_part_record(g, M) for g, M in zip(self.geometry, self.placement, strict=True)]
        )
        self.extra = np.ascontiguousarray(np.vstack([self.extra_world, self.extra_self]))


class ExactFallback:
    """Exact state and edge checks for one `KernelWorld` (its arrays, margins and counters)."""

    def __init__(self, world, parts: ExactParts) -> None:
        self.world = world
        self.parts = parts
        self._obstacle_cache: dict[int, tuple] = {}
        self._request = coal.DistanceRequest()
        self._result = coal.DistanceResult()
        m = world.model
        self._L = len(m.link_i)
        self._n = self._L + len(m.self_pairs)
        self._no_shift = np.zeros(self._n)
        self._scratch = np.empty(self._n)
        self.distance_calls = 0
        self.states = 0

    def reset_counters(self) -> None:
        self.states = self.distance_calls = 0

    # -- one state --------------------------------------------------------------------------
    def _evaluate(self, q: np.ndarray) -> _Node:
        w, m = self.world, self.world.model
        node = _Node(self._n, len(m.sph), self._L)
        node.exempt = bool(K._is_exempt(q, w._params))
        K.state_clearance(
            q, *w._robot_args(False), *w._world_args(), w._params, node.exempt, False,
            node.clear, node.T, node.centres, node.bounds,
        )  # fmt: skip
        self.states += 1
        return node

    def _margins(self, exempt: bool) -> tuple[float, float]:
        return (0.0, 0.0) if exempt else (self.world.margin, self.world.self_margin)

    def _part_pose(self, node: _Node, k: int) -> coal.Transform3s:
        if node.poses[k] is None:
            if node.placed is None:
                node.placed = np.empty((self._L, 3, 4))
                K.part_poses(node.T, self.world.model.link_i, self.parts.placement, node.placed)
            M = node.placed[k]
            node.poses[k] = coal.Transform3s(M[:, :3], M[:, 3])
        return node.poses[k]

    def _obstacle(self, o: int) -> tuple:
        if o not in self._obstacle_cache:
            self._obstacle_cache[o] = _record_geometry(self.world.records[o])
        return self._obstacle_cache[o]

    def _distance(self, g1, T1, g2, T2) -> float:
        self._result.clear()
        self.distance_calls += 1
        return coal.distance(g1, T1, g2, T2, self._request, self._result) - GJK_SLACK

    def exact(self, node: _Node, i: int) -> float:
        """Entry i's clearance at the node measured on the true shapes (margins subtracted)."""
        if not math.isnan(node.exact[i]):
            return node.exact[i]
        w, m = self.world, self.world.model
        mw, ms = self._margins(node.exempt)
        geometry = self.parts.geometry
        if i < self._L:  # a part against the world
            # Every obstacle nearer to the true shape than `reach` is within reach of its
            # spheres; farther ones are farther from the true shape as well.
            reach = node.clear[i] + mw + self.parts.padding[i]
            g = w._grid
            near = K.part_obstacles(
                i, node.centres, node.bounds, m.sph, m.link_i, m.link_bound, w.records, g.f,
                g.i, g.cell_start, g.cell_items, g.global_items, reach,
            )  # fmt: skip
            value = reach
            pose = self._part_pose(node, i)
            for o in near:
                shape, placed = self._obstacle(int(o))
                value = min(value, self._distance(geometry[i], pose, shape, placed))
            value -= mw
        else:  # a self pair
            a, b = m.self_pairs[i - self._L]
            value = self._distance(
                geometry[a], self._part_pose(node, a), geometry[b], self._part_pose(node, b)
            )
            value -= ms
        node.exact[i] = value
        return value

    def collides(self, node: _Node) -> bool:
        """True when the state collides with the true shapes (decided once per node)."""
        if node.collides is None:
            node.collides = self._collides(node)
        return node.collides

    def _collides(self, node: _Node) -> bool:
        touching = np.flatnonzero(node.clear <= 0.0)
        if len(touching) == 0:
            return False
        w, m = self.world, self.world.model
        if K.placed_clearance(
            self.parts.inner, m.link_i, m.link_bound, m.self_pairs, *w._world_args(),
            w._params, node.exempt, True, self._scratch, node.centres, node.bounds,
        ):  # fmt: skip
            return True  # an inner sphere touches: the true shape does too
        return any(self.exact(node, int(i)) <= 0.0 for i in touching)

    def is_state_valid(self, q: np.ndarray) -> bool:
        if not K._within_limits(q, self.world._params):
            return False
        return not self.collides(self._evaluate(q))

    # -- one edge ---------------------------------------------------------------------------
    def is_motion_valid(self, q0: np.ndarray, q1: np.ndarray, touched: float | None = None) -> bool:
        """True when every configuration on q0 -> q1 is certified free (true shapes where the
        spheres do not suffice); bisection in the kernel's order, q1 then q0 first. At most
        EXACT_MAX_NODES states: an edge that needs more is refused (conservative).
        touched: the t where the kernel's spheres touched, checked first (most such edges do
        collide there, and then one state decides)."""
        params = self.world._params
        if not (K._within_limits(q1, params) and K._within_limits(q0, params)):
            return False
        seen: dict[float, _Node] = {}  # states by t: the touched one is met again below

        def state(t: float) -> _Node:
            if t not in seen:
                # the kernel's rule (kernel.arm.on_edge): the end state is q1 itself
                seen[t] = self._evaluate(q1 if t == 1.0 else q0 + t * (q1 - q0))
                seen[t].t = t
            return seen[t]

        if touched is not None and self.collides(state(touched)):
            return False
        m = self.world.model
        dq = np.abs(q1 - q0)
        span = float(dq.max())
        unit_spheres = np.concatenate([m.rho_world @ dq, m.rho_self @ dq])
        unit_exact = unit_spheres + np.concatenate(
            [self.parts.extra_world @ dq, self.parts.extra_self @ dq]
        )
        margins = np.where(np.arange(self._n) < self._L, self.world.margin, self.world.self_margin)
        for t in (1.0, 0.0):
            if self.collides(state(t)):
                return False
        queue = deque([(seen[0.0], seen[1.0])])
        budget = EXACT_MAX_NODES - 2
        failing = np.empty(self._n, dtype=np.int64)
        while queue:
            a, b = queue.popleft()
            length = b.t - a.t
            if self._certified(a, b, length, unit_spheres, unit_exact, margins, failing):
                continue
            if length * span < params[5] or budget == 0:
                return False
            budget -= 1
            mid = state(0.5 * (a.t + b.t))
            if self.collides(mid):
                return False
            queue.extend(((a, mid), (mid, b)))
        return True

    def _certified(self, a, b, length, unit_spheres, unit_exact, margins, failing) -> bool:
        n = self._count_failing(a, b, length, unit_spheres, unit_exact, margins, failing)
        if n == 0:
            return True
        for i in failing[:n].tolist():  # the true shapes may be farther than the spheres
            self.exact(a, i)
            self.exact(b, i)
        return self._count_failing(a, b, length, unit_spheres, unit_exact, margins, failing) == 0

    def _count_failing(self, a, b, length, unit_spheres, unit_exact, margins, out) -> int:
        # An exempt end's clearances lack the margins: against a non-exempt end they count less.
        mixed = a.exempt != b.exempt
        a_shift = margins if mixed and a.exempt else self._no_shift
        b_shift = margins if mixed and b.exempt else self._no_shift
        return int(
            K.segment_failing(
                a.clear,
                a.exact,
                b.clear,
                b.exact,
                unit_spheres,
                unit_exact,
                a_shift,
                b_shift,
                length,
                out,
            )  # fmt: skip
        )


class _Node:
    """One checked state: kernel clearances, exact ones where measured, the placed arm."""

    __slots__ = (
        "bounds", "centres", "clear", "collides", "exact", "exempt", "placed", "poses", "T", "t"
    )  # fmt: skip

    def __init__(self, n: int, spheres: int, parts: int) -> None:
        self.t = 0.0
        self.exempt = False
        self.collides: bool | None = None  # under the true shapes, once decided
        self.clear = np.empty(n)
        self.exact = np.full(n, np.nan)
        self.T = np.empty((7, 3, 4))
        self.centres = np.empty((spheres, 3))
        self.bounds = np.empty((parts, 3))
        self.placed: np.ndarray | None = None  # (parts, 3, 4) shape poses, on first need
        self.poses: list = [None] * parts


class CompiledFallback:
    """`ExactFallback`'s algorithm compiled (workbench.kernel.certify, GJK distances): the
    kernel world's default. Same interface; its distances are certified lower bounds within
    1e-9 m of the truth where coal's are within its GJK tolerance (1e-6), so the two can differ
    on a clearance that close to zero."""

    def __init__(self, world, parts: ExactParts) -> None:
        m = world.model
        self.world = world
        self._robot = (
            m.frames0, m.axes, m.sph, m.link_i, m.link_bound, m.self_pairs, parts.inner,
            parts.records, parts.padding,
        )  # fmt: skip
        self._rho = (m.rho_world, m.rho_self, parts.extra)
        self._counts = np.zeros(2, dtype=np.int64)

    @property
    def states(self) -> int:
        return int(self._counts[0])

    @property
    def distance_calls(self) -> int:
        return int(self._counts[1])

    def reset_counters(self) -> None:
        self._counts[:] = 0

    def is_state_valid(self, q: np.ndarray) -> bool:
        w = self.world
        return bool(C.exact_state_valid(q, self._robot, w._world_args(), w._params, self._counts))

    def is_motion_valid(self, q0: np.ndarray, q1: np.ndarray, touched: float | None = None) -> bool:
        w = self.world
        t = -1.0 if touched is None else float(touched)
        return bool(
            C.exact_edge(
                q0, q1, t, self._robot, self._rho, w._world_args(), w._params, self._counts
            )
        )
