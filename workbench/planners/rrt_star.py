"""The asymptotically optimal baselines: RRT* (Karaman & Frazzoli 2011), Informed RRT*
(Gammell et al. 2014) and RRT*-Connect (Klemm et al. 2015).

Each runs in mode `first` (stop at the first solution) or `budget` (refine until the iteration
or sample budget is spent), algorithm.md section 7.
"""

from __future__ import annotations

import math

import numpy as np

from workbench.planners._core import Nodes, Run, steer
from workbench.planners.base import Planner
from workbench.planners.options import (
    InformedRRTStarOptions,
    RRTStarConnectOptions,
    RRTStarOptions,
)
from workbench.planners.result import PlanResult, Status
from workbench.planners.rrt import path_from
from workbench.planners.sampling import ProlateHyperspheroid

_EPS = 1e-12


def unit_ball_volume(d: int) -> float:
    return math.pi ** (d / 2) / math.gamma(d / 2 + 1)


def rewire_gamma(dim: int, measure: float, factor: float) -> float:
    """Karaman & Frazzoli 2011, Thm. 38: gamma > gamma* = 2 (1 + 1/d)^(1/d) (mu(X)/zeta_d)^(1/d).

    mu(X_free) is unknown; the whole space's measure bounds it from above (as OMPL does).
    """
    return (
        factor
        * 2.0
        * (1.0 + 1.0 / dim) ** (1.0 / dim)
        * (measure / unit_ball_volume(dim)) ** (1.0 / dim)
    )


class StarTree:
    """A tree with RRT*'s choose-parent and rewire; costs are kept exact by propagating each
    rewiring's cost change down the rewired subtree."""

    def __init__(self, run: Run, root: np.ndarray, gamma: float, step: float) -> None:
        self.run = run
        self.nodes: Nodes = run.new_tree(root)
        self.children: list[list[int]] = [[]]
        self.gamma = gamma
        self.step = step
        self.inv_dim = 1.0 / run.dim

    def radius(self) -> float:
        """r = min(gamma (log n / n)^(1/d), eta) with eta the steering step (K&F 2011, Alg. 6)."""
        n = self.nodes.n + 1
        return min(self.gamma * (math.log(n) / n) ** self.inv_dim, self.step)

    def insert(self, x_new: np.ndarray, near: int, d_near: float) -> int:
        """Add x_new (d,) whose edge from `near` is known to be free; returns its index."""
        run, t = self.run, self.nodes
        idx, dist = t.within(x_new, self.radius())
        # choose parent: the cheapest neighbour with a free edge; x_near is the fall-back,
        # and candidates no cheaper than it need no collision check.
        c_near = t.cost[near] + d_near
        parent, c_best = near, c_near
        if idx.size:
            c = t.cost[idx] + dist
            for k in np.argsort(c, kind="stable"):
                if c[k] >= c_near:
                    break
                j = int(idx[k])
                if j == near:
                    break
                if run.check.motion(t.x[j], x_new):
                    parent, c_best = j, float(c[k])
                    break
        i = run.add_node(t, x_new, parent, c_best)
        self.children.append([])
        self.children[parent].append(i)
        # rewire: neighbours reached more cheaply through x_new
        for k in range(idx.size):
            j = int(idx[k])
            if j == parent:
                continue
            c_new = c_best + float(dist[k])
            if c_new < t.cost[j] - _EPS and run.check.motion(x_new, t.x[j]):
                old = int(t.parent[j])
                self.children[old].remove(j)
                self.children[i].append(j)
                t.parent[j] = i
                self._shift(j, c_new - t.cost[j])
                run.rewires += 1
        return i

    def _shift(self, j: int, delta: float) -> None:
        stack = [j]
        cost, children = self.nodes.cost, self.children
        while stack:
            k = stack.pop()
            cost[k] += delta
            stack.extend(children[k])


def _informed_sample(run: Run, rng: np.random.Generator, best: float, cache: dict) -> np.ndarray:
    """Uniform in {x : ||x - start|| + ||x - goal|| <= c_best} within the bounds (Gammell 2014,
    Alg. 2), by rejection of draws outside the box (up to 100, then a uniform draw)."""
    phs = cache.get(best)
    if phs is None:
        cache.clear()
        c_min = run.space.distance(run.start, run.goal)
        phs = ProlateHyperspheroid(run.start, run.goal, max(best, c_min) / 2.0, run.space.weights)
        cache[best] = phs
    for _ in range(100):
        x = phs.sample(rng)
        if run.space.contains(x):
            return x
    return run.space.sample_uniform(rng)


class RRTStar(Planner):
    """RRT*; with `informed=True` (Informed RRT*) it samples the informed set once solved."""

    name = "rrt-star"
    options_type = RRTStarOptions
    informed = False

    def _solve(self, run: Run, rng: np.random.Generator) -> PlanResult:
        o = self.options
        space, goal, step = run.space, run.goal, o.step
        gamma = rewire_gamma(space.dim, space.measure, o.rewire_factor)
        st = StarTree(run, run.start, gamma, step)
        t = st.nodes
        goal_i = -1
        cache: dict = {}
        cancelled = False
        while run.running():
            if rng.random() < o.goal_bias:
                x_rand = goal
                run.goal_samples += 1
            elif self.informed and goal_i >= 0:
                x_rand = _informed_sample(run, rng, float(t.cost[goal_i]), cache)
            else:
                x_rand = space.sample_uniform(rng)
            run.samples += 1
            near, d = t.nearest(x_rand)
            if d > 0.0:
                x_near = t.x[near]
                x_new = steer(x_near, x_rand, d, step)
                if run.check.motion(x_near, x_new):
                    i = st.insert(x_new, near, min(d, step))
                    if goal_i < 0:
                        dg = space.distance(x_new, goal)
                        if dg == 0.0:
                            goal_i = i
                        elif dg <= step and run.check.motion(x_new, goal):
                            goal_i = st.insert(goal.copy(), i, dg)
                else:
                    run.record_collision(x_new)
            if goal_i >= 0:
                run.solution_found(float(t.cost[goal_i]))
            if not run.tick():
                cancelled = True
                break
            if goal_i >= 0 and o.mode == "first":
                break
        if cancelled:
            return run.result(Status.CANCELLED, None)
        if goal_i >= 0:
            return run.result(Status.SUCCESS, path_from(t, goal_i))
        return run.result(Status.TIMEOUT if run.timed_out() else Status.BUDGET_EXHAUSTED, None)


class InformedRRTStar(RRTStar):
    """Informed RRT* (Gammell et al. 2014): RRT* whose samples, once a solution of cost c_best
    exists, are drawn uniformly from the prolate hyperspheroid with foci start and goal and
    transverse diameter c_best (without the optional pruning)."""

    name = "informed-rrt-star"
    options_type = InformedRRTStarOptions
    informed = True


class RRTStarConnect(Planner):
    """RRT*-Connect (Klemm et al. 2015): RRT-Connect's bidirectional greedy connection with
    RRT* choose-parent and rewiring for every node inserted in either tree."""

    name = "rrt-star-connect"
    options_type = RRTStarConnectOptions

    def _solve(self, run: Run, rng: np.random.Generator) -> PlanResult:
        o = self.options
        space, step = run.space, o.step
        gamma = rewire_gamma(space.dim, space.measure, o.rewire_factor)
        sa = StarTree(run, run.start, gamma, step)
        sb = StarTree(run, run.goal, gamma, step)
        s_tree, g_tree = sa, sb
        links: list[tuple[int, int]] = []  # (start-tree node, goal-tree node) at the same point
        cancelled = False
        while run.running():
            x_rand = space.sample_uniform(rng)
            run.samples += 1
            ta = sa.nodes
            near, d = ta.nearest(x_rand)
            if d > 0.0:
                x_near = ta.x[near]
                x_new = steer(x_near, x_rand, d, step)
                if run.check.motion(x_near, x_new):
                    ia = sa.insert(x_new, near, min(d, step))
                    ib = self._connect(run, sb, ta.x[ia].copy(), step)
                    if ib >= 0:
                        links.append((ia, ib) if sa is s_tree else (ib, ia))
                else:
                    run.record_collision(x_new)
            if links:
                costs = [s_tree.nodes.cost[i] + g_tree.nodes.cost[j] for i, j in links]
                run.solution_found(float(min(costs)))
            sa, sb = sb, sa
            if not run.tick():
                cancelled = True
                break
            if links and o.mode == "first":
                break
        if cancelled:
            return run.result(Status.CANCELLED, None)
        if links:
            costs = [s_tree.nodes.cost[i] + g_tree.nodes.cost[j] for i, j in links]
            i, j = links[int(np.argmin(costs))]
            ps, pg = path_from(s_tree.nodes, i), path_from(g_tree.nodes, j)
            return run.result(Status.SUCCESS, np.vstack([ps, pg[::-1][1:]]))
        return run.result(Status.TIMEOUT if run.timed_out() else Status.BUDGET_EXHAUSTED, None)

    @staticmethod
    def _connect(run: Run, st: StarTree, target: np.ndarray, step: float) -> int:
        """Greedy CONNECT of tree `st` to target with RRT* insertion; the index of the node at
        target when reached, else -1."""
        t = st.nodes
        while True:
            near, d = t.nearest(target)
            if d == 0.0:
                return near
            x_near = t.x[near]
            x_new = steer(x_near, target, d, step)
            if not run.check.motion(x_near, x_new):
                return -1
            i = st.insert(x_new, near, min(d, step))
            if d <= step:
                return i
