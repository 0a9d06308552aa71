"""The paper's improved RRT (IRRT), algorithm.md section 2 (paper section 2.2-2.3).

Per iteration: three-way sampling (eqs. 1-2) with the adaptive outside-probability (eqs. 3-4),
steering (clamped to X_rand as algorithm.md 2.3 writes it, or the paper's fixed step: option
`steer`), the density reduction of section 2.3, and a direct goal connection.
Each component is switchable through `IRRTOptions` for ablations.
"""

from __future__ import annotations

import math

import numpy as np

from workbench.planners._core import Nodes, Run, steer, stop_status
from workbench.planners.base import Planner
from workbench.planners.options import IRRTOptions
from workbench.planners.result import PlanResult, Status
from workbench.planners.rrt import path_from
from workbench.planners.sampling import ProlateHyperspheroid, irrt_ellipsoid
from workbench.planners.space import Space


def adaptive_p_out(
    alpha: int, distance: float, *, p_min: float, p_max: float, lam: float, theta: int
) -> float:
    """Eqs. 3-4: P_out = P_min + (P_max - P_min) / ln(1 + beta),
    beta = ||X_start - X_end|| / (alpha lambda^theta).

    [decision] (algorithm.md 2.2): alpha = 0 gives beta = inf, so P_out = P_min; the result is
    clamped to [P_min, P_max] (the formula exceeds P_max once beta < e - 1).
    """
    if alpha <= 0:
        return p_min
    beta = distance / (alpha * lam**theta)
    if beta <= 0.0:
        return p_max
    p = p_min + (p_max - p_min) / math.log1p(beta)
    return min(max(p, p_min), p_max)


def density_can_reject(space: Space, steer_rule: str) -> bool:
    """False where the density reduction provably keeps every X_new, so its nearest-neighbour
    query can be skipped without changing any result (README "Decisions").

    Under the spec's clamped steering X_new lies on the segment X_near -> X_rand, so
    ||X_new - X_rand|| = ||X_near - X_rand|| - ||X_near - X_new||, and X_near is nearest to
    X_rand: for every node y, ||y - X_new|| >= ||y - X_rand|| - ||X_new - X_rand||
    >= ||X_near - X_rand|| - ||X_new - X_rand|| = ||X_near - X_new|| (triangle inequality),
    so no node is nearer X_new than X_near and the rule cannot reject. The paper's fixed step
    (`steer=fixed`) can step past X_rand, where the argument fails, and the rule rejects. The
    shortcut is taken for the plain Euclidean metric only; weighted metrics keep the query.
    """
    return steer_rule == "fixed" or space.weighted


def density_accepts(tree: Nodes, near: int, x_new: np.ndarray) -> bool:
    """Density reduction (paper section 2.3, Fig. 5b): keep X_new only if its nearest tree node
    is X_near, its own parent. A tie in distance counts as X_near (duplicates are harmless)."""
    i, d = tree.nearest(x_new)
    if i == near:
        return True
    diff = (tree.x[near] - x_new) * (1.0 if tree._w2 is None else np.sqrt(tree._w2))
    return d >= math.sqrt(float(diff @ diff))


class IRRT(Planner):
    """Improved RRT of Xun et al. 2023 (not asymptotically optimal; stops at the first path)."""

    name = "irrt"
    options_type = IRRTOptions
    # skip the density rule's query where it cannot reject (`density_can_reject`); False runs
    # the query anyway (the test that the shortcut changes nothing)
    skip_futile_density = True

    def _solve(self, run: Run, rng: np.random.Generator) -> PlanResult:
        o: IRRTOptions = self.options
        space, chk = run.space, run.check
        start, goal, step = run.start, run.goal, o.step
        dim = space.dim
        tree = run.new_tree(start)
        theta = dim if o.theta is None else o.theta
        dist_sg = space.distance(start, goal) * o.distance_scale  # ||X_start - X_end|| of eq. 4
        ell: ProlateHyperspheroid | None = None
        if o.ellipsoid and space.distance(start, goal) > 0:
            ell = irrt_ellipsoid(start, goal, o.gamma, space.weights)
        stream = _SampleStream(rng, space, ell, o.outside_rejections)
        p_out = o.p_min if o.adaptive else o.p_out
        p_out_alpha = 0  # alpha for which p_out was computed (eq. 4 changes only with alpha)
        run.set_p_out(p_out)
        fixed_step = o.steer == "fixed"
        density = o.density_reduction and (
            density_can_reject(space, o.steer) or not self.skip_futile_density
        )
        density_first = density and o.density_before_collision
        density_after = density and not o.density_before_collision
        # The goal is sampled over and over (1 - p_goal of the draws): while its nearest node
        # stays the same, X_new and its edge are the same too, so an edge found colliding is not
        # checked again (it still counts as a colliding sample, alpha += 1).
        goal_blocked = -1

        while run.running():
            if o.adaptive and run.colliding != p_out_alpha:
                p_out_alpha = run.colliding
                p_out = adaptive_p_out(
                    p_out_alpha,
                    dist_sg,
                    p_min=o.p_min,
                    p_max=o.p_max,
                    lam=o.lambda_,
                    theta=theta,
                )
                run.set_p_out(p_out)
            p = stream.uniform01()
            # three-way sampling, algorithm.md 2.1 (eq. 2)
            is_goal = p > o.p_goal
            if is_goal:
                x_rand = goal
                run.goal_samples += 1
            elif ell is not None and p > p_out:
                x_rand = stream.inside()
            else:
                x_rand = stream.outside()
            run.samples += 1

            near, d = tree.nearest(x_rand)
            if d > 0.0:
                x_near = tree.x[near]
                if fixed_step:
                    x_new = x_near + (step / d) * (x_rand - x_near)  # the paper's fixed step
                else:
                    x_new = steer(x_near, x_rand, d, step)
                # the motion check includes both endpoints, so it also checks X_new itself
                if density_first and not density_accepts(tree, near, x_new):
                    run.density_rejected += 1
                elif (is_goal and near == goal_blocked) or not chk.motion(x_near, x_new):
                    if is_goal:
                        goal_blocked = near
                    run.record_collision(x_new)  # alpha += 1 (eq. 4)
                elif density_after and not density_accepts(tree, near, x_new):
                    run.density_rejected += 1
                else:
                    i = run.add_node(tree, x_new, near, 0.0)
                    dg = space.distance(x_new, goal)
                    if dg == 0.0 or (dg <= step and chk.motion(x_new, goal)):
                        if dg > 0.0:
                            i = run.add_node(tree, goal, i, 0.0)
                        run.iterations += 1
                        run.solution_found(0.0)
                        return run.result(Status.SUCCESS, path_from(tree, i))
            if not run.tick():
                return run.result(Status.CANCELLED, None)
        return run.result(stop_status(run), None)


class _SampleStream:
    """The random draws of the three-way sampling, generated in vectorised batches.

    Semantics per draw are those of algorithm.md 2.1: an ellipsoid sample outside the bounds is
    redrawn (after 100 failures a uniform box sample is taken); an outside sample is a uniform
    box draw, redrawn while inside the ellipsoid (eq. 1), accepted after `rejections` redraws.
    Drawing in batches only changes the order in which the generator's numbers are used, so
    runs stay deterministic for a given seed; it removes most per-iteration Python overhead.
    """

    _BATCH = 128

    def __init__(
        self,
        rng: np.random.Generator,
        space,
        ell: ProlateHyperspheroid | None,
        rejections: int,
    ) -> None:
        self.rng = rng
        self.lower = space.lower
        self.upper = space.upper
        self.span = space.upper - space.lower
        self.dim = space.dim
        self.ell = ell
        self.rejections = rejections
        self._u: list[float] = []
        self._in: list[np.ndarray] = []
        self._out: list[np.ndarray] = []
        self._in_fail = 0  # consecutive out-of-bounds ellipsoid draws carried across batches
        self._out_fail = 0

    def uniform01(self) -> float:
        if not self._u:
            self._u = self.rng.random(self._BATCH).tolist()[::-1]
        return self._u.pop()

    def _box(self, n: int) -> np.ndarray:
        return self.lower + self.rng.random((n, self.dim)) * self.span

    def _ball(self, n: int) -> np.ndarray:
        v = self.rng.standard_normal((n, self.dim))
        norm = np.linalg.norm(v, axis=1)
        norm[norm == 0.0] = 1.0
        r = self.rng.random(n) ** (1.0 / self.dim)  # P(||x|| <= r) = r^d
        return v * (r / norm)[:, None]

    def inside(self) -> np.ndarray:
        """Uniform in the ellipsoid and the bounds (Gammell 2014 construction, batched)."""
        while not self._in:
            ell = self.ell
            y = ell.centre + self._ball(self._BATCH) @ ell._cl.T
            x = y / ell.weights
            ok = np.all((x >= self.lower) & (x <= self.upper), axis=1)
            out = []
            for k in range(self._BATCH):
                if ok[k]:
                    out.append(x[k])
                    self._in_fail = 0
                else:
                    self._in_fail += 1
                    if self._in_fail >= 100:
                        out.append(self._box(1)[0])
                        self._in_fail = 0
            self._in = out[::-1]
        return self._in.pop()

    def outside(self) -> np.ndarray:
        """Uniform in the bounds; with an ellipsoid, outside it (rejection as in 2.1)."""
        while not self._out:
            x = self._box(self._BATCH)
            if self.ell is None:
                self._out = list(x[::-1])
                break
            y = x * self.ell.weights
            sums = np.linalg.norm(y - self.ell.f1, axis=1) + np.linalg.norm(y - self.ell.f2, axis=1)
            inside = sums <= 2.0 * self.ell.a  # eq. 1
            out = []
            for k in range(self._BATCH):
                if not inside[k] or self._out_fail >= self.rejections:
                    out.append(x[k])
                    self._out_fail = 0
                else:
                    self._out_fail += 1
            self._out = out[::-1]
        return self._out.pop()
