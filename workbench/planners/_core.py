"""Machinery shared by the planners: node storage with vectorised nearest neighbours, the
checker wrapper that counts queries, and the run context (budgets, callback, result)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from workbench.planners.options import PlannerOptions
from workbench.planners.result import (
    Cancelled,
    PlanResult,
    PlanStats,
    Progress,
    Status,
    Tree,
)
from workbench.planners.space import Space, ValidityChecker

ProgressCallback = Callable[[Progress], "bool | None"]

# Trees up to this size are searched by one exact scan; larger ones by the screened search
# (measured crossover on 6-D trees: 100-200 nodes, best of 5 over 3000 queries, round 5;
# the screen's transposed product moved it down from 300-500).
BRUTE_FORCE_MAX = 128


class Nodes:
    """One tree: a growing preallocated (capacity, d) array with parents and costs.

    Nearest-neighbour queries are brute force, vectorised with numpy: for the tree sizes
    sampling planners reach here (up to ~20k nodes) that beats a kd-tree rebuilt on insertion.
    Small trees (up to `BRUTE_FORCE_MAX` nodes, most plans) get one plain ||y - q||^2 scan and
    its argmin. Larger ones are screened with ||y||^2 - 2 y.q (one vector-matrix product, y =
    the weighted coordinates), the near-ties of that screen settled exactly, so it returns what
    the plain scan returns, three times faster on large trees. The screen reads y transposed
    (d, capacity): a (d,) @ (d, n) product runs twice as fast as (n, d) @ (d,) here.
    `scan`: the space's own scan (`Space.nearest`), used instead at every size when given.
    """

    def __init__(
        self,
        dim: int,
        weights: np.ndarray,
        capacity: int = 1024,
        scan: Callable[[np.ndarray, int, np.ndarray], tuple[int, float]] | None = None,
    ) -> None:
        self.dim = dim
        self.x = np.empty((capacity, dim))
        self.parent = np.empty(capacity, dtype=np.int64)
        self.cost = np.empty(capacity)
        self.gid = np.empty(capacity, dtype=np.int64)  # index in the run's global node log
        self.sq = np.empty(capacity)  # ||w x||^2 of each node
        self.n = 0
        self.tid = 0  # 0: the start tree, 1: the goal tree
        self._w = None if np.all(weights == 1.0) else np.asarray(weights, dtype=np.float64)
        self._w2 = None if self._w is None else self._w**2
        self.yT = np.empty((dim, capacity))  # (w x)^T, for the screen
        self._sq_max = 0.0
        self._scan = scan if self._w is None else None

    def _grow(self) -> None:
        cap = 2 * self.x.shape[0]
        for name in ("x", "parent", "cost", "gid", "sq"):
            old = getattr(self, name)
            new = np.empty((cap,) + old.shape[1:], dtype=old.dtype)
            new[: self.n] = old[: self.n]
            setattr(self, name, new)
        yT = np.empty((self.dim, cap))
        yT[:, : self.n] = self.yT[:, : self.n]
        self.yT = yT

    def add(self, x: np.ndarray, parent: int, cost: float, gid: int) -> int:
        if self.n == self.x.shape[0]:
            self._grow()
        i = self.n
        self.x[i] = x
        self.parent[i] = parent
        self.cost[i] = cost
        self.gid[i] = gid
        if self._scan is None:  # the screen's columns (a space's own scan needs none)
            y = self.x[i] if self._w is None else self.x[i] * self._w
            self.yT[:, i] = y
            sq = float(y @ y)
            self.sq[i] = sq
            self._sq_max = max(self._sq_max, sq)
        self.n += 1
        return i

    def sq_dists(self, q: np.ndarray) -> np.ndarray:
        diff = self.x[: self.n] - q
        if self._w2 is None:
            return np.einsum("ij,ij->i", diff, diff)
        return (diff * diff) @ self._w2

    def nearest(self, q: np.ndarray) -> tuple[int, float]:
        """Index of the node nearest q (d,), and its distance (the lowest index on a tie)."""
        n = self.n
        if self._scan is not None:
            i, d2 = self._scan(self.x, n, q)
            return int(i), math.sqrt(d2)
        if n <= BRUTE_FORCE_MAX:
            return self._nearest_exact(q, n)
        return self._nearest_screened(q, n)

    def _nearest_exact(self, q: np.ndarray, n: int) -> tuple[int, float]:
        # one fused squared-distance pass and its argmin: at small trees the screen's extra
        # passes cost more than they save
        diff = self.x[:n] - q
        if self._w2 is None:
            i = int(np.einsum("ij,ij->i", diff, diff).argmin())
            r = diff[i]
            return i, math.sqrt(float(r @ r))
        i = int(((diff * diff) @ self._w2).argmin())
        r = diff[i]
        return i, math.sqrt(float((r * r) @ self._w2))

    def _nearest_screened(self, q: np.ndarray, n: int) -> tuple[int, float]:
        qy = q if self._w is None else q * self._w
        screen = qy @ self.yT[:, :n]  # ||y - q||^2 - ||q||^2 = ||y||^2 - 2 y.q
        screen *= -2.0
        screen += self.sq[:n]
        i = int(screen.argmin())
        # The screen's rounding error is below ~(d + 2) eps (||y||^2 + 2 ||y|| ||q||) (Higham,
        # dot products, in any order of summation), far below this margin: every node the exact
        # scan could pick lies within it of the screen's minimum.
        margin = 1e-12 * (1.0 + 2.0 * self._sq_max + float(qy @ qy))
        close = screen <= screen[i] + margin
        if np.count_nonzero(close) > 1:  # rare: settle the near-ties exactly
            near = np.flatnonzero(close)
            diff = self.x[near] - q
            d2 = np.einsum("ij,ij->i", diff, diff) if self._w2 is None else (diff * diff) @ self._w2
            k = int(np.argmin(d2))
            return int(near[k]), math.sqrt(float(d2[k]))
        diff = self.x[i] - q
        d2 = float(diff @ diff) if self._w2 is None else float((diff * diff) @ self._w2)
        return i, math.sqrt(d2)

    def within(self, q: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
        """Indices of nodes with distance <= radius from q, and those distances."""
        d2 = self.sq_dists(q)
        idx = np.flatnonzero(d2 <= radius * radius)
        return idx, np.sqrt(d2[idx])

    def path_to_root(self, i: int) -> list[int]:
        out = []
        while i >= 0:
            out.append(i)
            i = int(self.parent[i])
        return out


class CountingChecker:
    """Wraps a ValidityChecker and counts the queries the planner issues."""

    __slots__ = ("_state", "_motion", "state_checks", "motion_checks")

    def __init__(self, checker: ValidityChecker) -> None:
        self._state = checker.is_state_valid
        self._motion = checker.is_motion_valid
        self.state_checks = 0
        self.motion_checks = 0

    def state(self, x: np.ndarray) -> bool:
        self.state_checks += 1
        return bool(self._state(x))

    def motion(self, a: np.ndarray, b: np.ndarray) -> bool:
        self.motion_checks += 1
        return bool(self._motion(a, b))


class Run:
    """State of one planning run: counters, node log for drawing, budgets and callback."""

    def __init__(
        self,
        name: str,
        options: PlannerOptions,
        space: Space,
        checker: ValidityChecker,
        start: np.ndarray,
        goal: np.ndarray,
        callback: ProgressCallback | None,
        callback_every: int,
    ) -> None:
        if callback_every < 1:
            raise ValueError(f"callback_every={callback_every} is out of range: allowed >= 1")
        self.name = name
        self.options = options
        self.space = space
        self.dim = space.dim
        self.start = np.array(start, dtype=np.float64).reshape(-1)
        self.goal = np.array(goal, dtype=np.float64).reshape(-1)
        if self.start.size != self.dim or self.goal.size != self.dim:
            raise ValueError(
                f"start/goal: sizes {self.start.size}/{self.goal.size} must equal dim={self.dim}"
            )
        self.check = CountingChecker(checker)
        self.callback = callback
        self.callback_every = callback_every
        self.t0 = time.perf_counter()
        self.deadline = (
            None if options.time_limit_s is None else self.t0 + float(options.time_limit_s)
        )
        self.iterations = 0
        self.samples = 0
        self.goal_samples = 0
        self.colliding = 0
        self.density_rejected = 0
        self.rewires = 0
        self.solutions = 0
        self.first_iter: int | None = None
        self.first_samples: int | None = None
        self.best_cost = math.inf
        self.p_out = float("nan")
        # P_out per iteration, run-length encoded: (first iteration, value) at each change,
        # expanded in the result (P_out changes only when alpha does, eq. 4)
        self._p_out_changes: list[tuple[int, float]] = []
        # global node log (insertion order) for the drawn tree and progress snapshots: which
        # tree (the coordinates stay in the trees, found by their gid), parent at insertion
        self.log_tree: list[int] = []
        self.log_parent: list[int] = []
        self.collided: list[np.ndarray] = []
        self._sent_nodes = 0
        self._sent_collided = 0
        self.trees: list[Nodes] = []

    # -- trees ---------------------------------------------------------------------------
    def new_tree(self, root: np.ndarray) -> Nodes:
        tree = Nodes(self.dim, self.space.weights, scan=self.space.nearest)
        tree.tid = len(self.trees)
        self.trees.append(tree)
        self.add_node(tree, root, -1, 0.0)
        return tree

    def add_node(self, tree: Nodes, x: np.ndarray, parent: int, cost: float) -> int:
        gid = len(self.log_tree)
        i = tree.add(x, parent, cost, gid)
        self.log_tree.append(tree.tid)
        self.log_parent.append(-1 if parent < 0 else int(tree.gid[parent]))
        return i

    def set_p_out(self, p_out: float) -> None:
        """P_out of the current iteration (IRRT's trace, eqs. 3-4)."""
        if p_out != self.p_out or not self._p_out_changes:
            self._p_out_changes.append((self.iterations, p_out))
        self.p_out = p_out

    def p_out_trace(self) -> np.ndarray:
        """(iterations,) P_out of every iteration (empty for planners without one)."""
        changes = self._p_out_changes
        if not changes:
            return np.zeros(0)
        starts = [k for k, _ in changes] + [self.iterations]
        counts = np.diff(np.array(starts, dtype=np.int64))
        return np.repeat(np.array([p for _, p in changes], dtype=np.float64), counts)

    def log_nodes(self, lo: int, hi: int) -> np.ndarray:
        """(hi - lo, d) coordinates of the logged nodes lo..hi-1, in insertion order."""
        if len(self.trees) == 1:  # one tree logs its nodes in its own order: gid = index
            return self.trees[0].x[lo:hi].copy()
        out = np.empty((hi - lo, self.dim))
        for tree in self.trees:
            gid = tree.gid[: tree.n]
            mine = (gid >= lo) & (gid < hi)
            out[gid[mine] - lo] = tree.x[: tree.n][mine]
        return out

    def record_collision(self, x: np.ndarray) -> None:
        self.colliding += 1
        self.collided.append(x.copy())

    def solution_found(self, cost: float) -> None:
        if cost < self.best_cost:
            if self.first_iter is None:
                self.first_iter = self.iterations
                self.first_samples = self.samples
            self.best_cost = cost
            self.solutions += 1

    # -- budgets -------------------------------------------------------------------------
    def budget_left(self) -> bool:
        o = self.options
        if self.iterations >= o.max_iterations:
            return False
        return not (o.max_samples is not None and self.samples >= o.max_samples)

    def running(self) -> bool:
        """The loop condition of every planner: budgets left and not timed out."""
        o = self.options
        if self.iterations >= o.max_iterations:
            return False
        if o.max_samples is not None and self.samples >= o.max_samples:
            return False
        return self.deadline is None or time.perf_counter() <= self.deadline

    def timed_out(self) -> bool:
        return self.deadline is not None and time.perf_counter() > self.deadline

    def tick(self) -> bool:
        """End of an iteration. False when the callback asked to cancel."""
        self.iterations += 1
        if self.callback is not None and self.iterations % self.callback_every == 0:
            return self._call_back()
        return True

    def _call_back(self) -> bool:
        n0, c0 = self._sent_nodes, self._sent_collided
        n1, c1 = len(self.log_tree), len(self.collided)
        snap = Progress(
            iteration=self.iterations,
            samples=self.samples,
            tree_nodes=n1,
            new_nodes=self.log_nodes(n0, n1),
            new_parents=np.array(self.log_parent[n0:n1], dtype=np.int64),
            new_tree_ids=np.array(self.log_tree[n0:n1], dtype=np.int64),
            new_collided=_stack(self.collided[c0:c1], self.dim),
            p_out=self.p_out,
            best_cost=self.best_cost,
            elapsed_s=time.perf_counter() - self.t0,
        )
        self._sent_nodes, self._sent_collided = n1, c1
        try:
            keep = self.callback(snap)
        except Cancelled:
            return False
        return keep is not False

    # -- result --------------------------------------------------------------------------
    def endpoints_status(self) -> Status | None:
        if not (self.space.contains(self.start) and self.check.state(self.start)):
            return Status.START_IN_COLLISION
        if not (self.space.contains(self.goal) and self.check.state(self.goal)):
            return Status.GOAL_IN_COLLISION
        return None

    def result(self, status: Status, path: np.ndarray | None) -> PlanResult:
        n = len(self.log_tree)
        nodes = self.log_nodes(0, n)
        tree_ids = np.array(self.log_tree, dtype=np.int64).reshape(n)
        if len(self.trees) == 1:  # final parents (RRT* rewiring changes them), gid = index
            parents = self.trees[0].parent[:n].copy()
        else:
            parents = np.full(n, -1, dtype=np.int64)
            for tree in self.trees:
                m = tree.n
                par = tree.parent[:m]
                has = par >= 0
                parents[tree.gid[:m][has]] = tree.gid[par[has]]
        if status is not Status.SUCCESS or path is None:
            path = np.zeros((0, self.dim))
            cost = float("nan")
        else:
            seg = (path[1:] - path[:-1]) * self.space.weights  # np.diff's own subtraction
            cost = float(np.sqrt(np.einsum("ij,ij->i", seg, seg)).sum())
        stats = PlanStats(
            iterations=self.iterations,
            samples=self.samples,
            goal_samples=self.goal_samples,
            tree_nodes=n,
            collision_checks=self.check.state_checks + self.check.motion_checks,
            state_checks=self.check.state_checks,
            motion_checks=self.check.motion_checks,
            colliding_samples=self.colliding,
            density_rejected=self.density_rejected,
            rewires=self.rewires,
            solutions=self.solutions,
            first_solution_iteration=self.first_iter,
            first_solution_samples=self.first_samples,
            path_cost=cost,
            planning_time_s=time.perf_counter() - self.t0,
            p_out_trace=self.p_out_trace(),
        )
        tree = Tree(
            nodes=nodes,
            parents=parents,
            tree_ids=tree_ids,
            collided=_stack(self.collided, self.dim),
        )
        return PlanResult(
            planner=self.name,
            status=status,
            path=path,
            stats=stats,
            tree=tree,
            options=self.options,
        )


def _stack(rows: list[np.ndarray], dim: int) -> np.ndarray:
    return np.array(rows, dtype=np.float64).reshape(len(rows), dim)


def steer(x_near: np.ndarray, x_rand: np.ndarray, dist: float, step: float) -> np.ndarray:
    """X_new = X_near + min(step, d) unit(X_rand - X_near) (algorithm.md 2.3)."""
    if dist <= step:
        return x_rand.copy()
    return x_near + (step / dist) * (x_rand - x_near)


def stop_status(run: Run) -> Status:
    return Status.TIMEOUT if run.timed_out() else Status.BUDGET_EXHAUSTED


def any_to_status(value: Any) -> Status:
    return value if isinstance(value, Status) else Status(value)
