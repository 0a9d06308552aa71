"""RRT (LaValle 1998) with goal bias, and RRT-Connect (Kuffner & LaValle 2000)."""

from __future__ import annotations

import numpy as np

from workbench.planners._core import Nodes, Run, steer, stop_status
from workbench.planners.base import Planner
from workbench.planners.options import RRTConnectOptions, RRTOptions
from workbench.planners.result import PlanResult, Status


def path_from(tree: Nodes, i: int) -> np.ndarray:
    """(n, d) root -> node i."""
    return tree.x[tree.path_to_root(i)[::-1]].copy()


class RRT(Planner):
    """Goal-biased RRT. The goal joins the tree when a new node lies within `step` of it and
    the edge is free (the same rule as the improved RRT, algorithm.md 2.3)."""

    name = "rrt"
    options_type = RRTOptions

    def _solve(self, run: Run, rng: np.random.Generator) -> PlanResult:
        o: RRTOptions = self.options
        space, chk, goal, step = run.space, run.check, run.goal, o.step
        tree = run.new_tree(run.start)
        while run.running():
            if rng.random() < o.goal_bias:
                x_rand = goal
                run.goal_samples += 1
            else:
                x_rand = space.sample_uniform(rng)
            run.samples += 1
            near, d = tree.nearest(x_rand)
            if d > 0.0:
                x_near = tree.x[near]
                x_new = steer(x_near, x_rand, d, step)
                if chk.motion(x_near, x_new):
                    i = run.add_node(tree, x_new, near, 0.0)
                    dg = space.distance(x_new, goal)
                    if dg == 0.0 or (dg <= step and chk.motion(x_new, goal)):
                        if dg > 0.0:
                            i = run.add_node(tree, goal, i, 0.0)
                        run.iterations += 1
                        path = path_from(tree, i)
                        run.solution_found(0.0)
                        return run.result(Status.SUCCESS, path)
                else:
                    run.record_collision(x_new)
            if not run.tick():
                return run.result(Status.CANCELLED, None)
        return run.result(stop_status(run), None)


def extend(run: Run, tree: Nodes, target: np.ndarray, step: float) -> tuple[str, int]:
    """One RRT extension of `tree` towards target: ('reached'|'advanced'|'trapped', index)."""
    near, d = tree.nearest(target)
    if d == 0.0:
        return "reached", near
    x_near = tree.x[near]
    x_new = steer(x_near, target, d, step)
    if not run.check.motion(x_near, x_new):
        run.record_collision(x_new)
        return "trapped", -1
    i = run.add_node(tree, x_new, near, 0.0)
    return ("reached" if d <= step else "advanced"), i


class RRTConnect(Planner):
    """Bidirectional RRT with the greedy CONNECT heuristic; stops at the first connection."""

    name = "rrt-connect"
    options_type = RRTConnectOptions

    def _solve(self, run: Run, rng: np.random.Generator) -> PlanResult:
        step = self.options.step
        ta, tb = run.new_tree(run.start), run.new_tree(run.goal)
        while run.running():
            x_rand = run.space.sample_uniform(rng)
            run.samples += 1
            state, ia = extend(run, ta, x_rand, step)
            if state != "trapped":
                x_new = ta.x[ia]
                while True:
                    state_b, ib = extend(run, tb, x_new, step)
                    if state_b != "advanced":
                        break
                if state_b == "reached":
                    run.iterations += 1
                    pa, pb = path_from(ta, ia), path_from(tb, ib)
                    if ta.tid == 1:
                        pa, pb = pb, pa
                    path = np.vstack([pa, pb[::-1][1:]])
                    run.solution_found(0.0)
                    return run.result(Status.SUCCESS, path)
            ta, tb = tb, ta
            if not run.tick():
                return run.result(Status.CANCELLED, None)
        return run.result(stop_status(run), None)
