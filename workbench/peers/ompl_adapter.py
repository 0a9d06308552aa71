"""OMPL's planners on our problems, through OMPL's own Python bindings (ompl 2.0.1, nanobind).

OMPL gets our problem and nothing else of ours:

- a `RealVectorStateSpace` bounded by the joint limits (`lower`, `upper`);
- our `is_state_valid` as its state-validity checker (a plain callable);
- a `MotionValidator` subclass that calls our `is_motion_valid`, so every edge is checked at
  our resolution (no joint moves more than `resolution` rad between state checks) in our
  bisection order: both sides pay exactly the same price per edge, and the comparison is about
  the planning algorithms;
- a `ProblemDefinition` with the start and the goal as a goal *state* with a small threshold
  (1e-6 rad: OMPL samples that exact state for its goal bias, so paths end on the goal);
- the path-length objective (OMPL's default) for the asymptotically optimal planners.

Planners: RRT, RRTConnect, RRTstar, InformedRRTstar, BITstar, each with OMPL's defaults except
`range`, set to our steering step (0.2 rad, `workbench.planners.options`), where the planner has
one (BIT* has none: it connects batches of samples within its own radius).

Modes (benchmarks.md): `first` stops the asymptotically optimal planners at their first
solution (a termination condition that fires once the planner's best cost is finite, or after
`time_limit_s`); `budget` lets them refine for a fixed wall-clock budget of `budget_s` seconds
(OMPL budgets are time, not samples). RRT and RRTConnect stop at their first solution in both.

Simplification: by default OMPL's `PathSimplifier.simplifyMax` (reduceVertices,
collapseCloseVertices, partial shortcuts and `smoothBSpline`, repeated until no improvement,
then a validity check with reverting), i.e. what `SimpleSetup::simplifySolution` does without a
time limit: OMPL's full-quality counterpart of our greedy shortcut + B-spline. `reduce-bspline`
(one `reduceVertices` then `smoothBSpline`) is the cheaper alternative.

OMPL's notes for 2.0.1 that this module respects: no `ScopedState` (states come from
`allocState()` and are indexed), `RNG.setSeed` before any planner or sampler exists,
`pdef.getStartState` crashes (we keep our own copies of the states).
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import ompl.base as ob
import ompl.geometric as og
import ompl.util as ou

from workbench.planners.result import Status
from workbench.smoothing.cost import joint_path_cost

log = logging.getLogger(__name__)

PLANNERS = ("RRT", "RRTConnect", "RRTstar", "InformedRRTstar", "BITstar")
ASYMPTOTICALLY_OPTIMAL = ("RRTstar", "InformedRRTstar", "BITstar")
MODES = ("first", "budget")
SIMPLIFIERS = ("simplify-max", "reduce-bspline", "none")
OMPL_VERSION = "2.0.1"  # what this adapter was written and checked against

# OMPL's default log level is debug: every planner would print its set-up and results.
ou.setLogLevel(ou.LOG_WARN)


class CountingChecker(Protocol):
    """What the adapter needs from a world: our `ValidityChecker` plus its check counter."""

    state_checks: int

    def is_state_valid(self, q: np.ndarray) -> bool: ...

    def is_motion_valid(self, q0: np.ndarray, q1: np.ndarray) -> bool: ...


@dataclass(frozen=True, kw_only=True)
class OmplOptions:
    """How OMPL is run (module docstring).

    step: OMPL's `range` (maximum motion per extension, rad, Euclidean in joint space), the
    same as our planners' `step`; ignored by BIT*.
    goal_bias: probability of sampling the goal (OMPL's default 0.05; RRT, RRT*, Informed RRT*).
    goal_threshold: distance (rad) within which a state satisfies the goal state.
    mode: `first` or `budget` (asymptotically optimal planners only).
    time_limit_s: wall-clock cap on the search for a first solution (every planner, `first`
    mode; RRT and RRTConnect in `budget` mode too); reaching it ends the run with `timeout`.
    budget_s: wall-clock refinement budget of the asymptotically optimal planners in `budget`.
    simplifier: `simplify-max`, `reduce-bspline` or `none`.
    """

    step: float = 0.2
    goal_bias: float = 0.05
    goal_threshold: float = 1e-6
    mode: str = "first"
    time_limit_s: float = 10.0
    budget_s: float = 1.0
    simplifier: str = "simplify-max"

    def __post_init__(self) -> None:
        for name in ("step", "goal_threshold", "time_limit_s", "budget_s"):
            value = getattr(self, name)
            ok = isinstance(value, int | float) and math.isfinite(value) and value > 0
            if not ok:
                raise ValueError(f"option {name}={value!r} is out of range: allowed (0, inf)")
        if not (isinstance(self.goal_bias, int | float) and 0.0 <= self.goal_bias <= 1.0):
            raise ValueError(f"option goal_bias={self.goal_bias!r} is out of range: allowed [0, 1]")
        if self.mode not in MODES:
            raise ValueError(f"option mode={self.mode!r} is out of range: allowed {MODES}")
        if self.simplifier not in SIMPLIFIERS:
            raise ValueError(
                f"option simplifier={self.simplifier!r} is out of range: allowed {SIMPLIFIERS}"
            )


@dataclass(frozen=True, kw_only=True)
class OmplResult:
    """One OMPL run on our problem.

    status: our status enum (SUCCESS only for an exact solution); raw_path (m, d) is OMPL's
    solution, path (n, d) the simplified one (both (0, d) unless SUCCESS).
    planning_time_s: planner set-up plus solve; simplification_time_s: the simplifier.
    collision_checks / simplification_checks: our world's state checks (`state_checks`) in
    each phase, the same counter our planners report.
    samples: states the planner drew, where OMPL exposes it (RRT* and Informed RRT*: their
    iterations, one sample each; BIT*: batches x samples per batch); None for RRT and
    RRTConnect, whose sample counts OMPL does not expose. tree_nodes: vertices of the planner
    data (both trees for RRTConnect; BIT*'s graph).
    raw_cost_rad / cost_rad: sum of |dq| over the raw / simplified path (paper Table 2).
    """

    planner: str
    status: Status
    ompl_status: str
    raw_path: np.ndarray
    path: np.ndarray
    planning_time_s: float
    simplification_time_s: float
    collision_checks: int | None
    simplification_checks: int | None
    samples: int | None
    tree_nodes: int
    raw_cost_rad: float
    cost_rad: float
    mode: str | None
    seed: int

    @property
    def success(self) -> bool:
        return self.status is Status.SUCCESS

    def stats(self) -> dict[str, Any]:
        return {
            "planning_time_s": self.planning_time_s,
            "simplification_time_s": self.simplification_time_s,
            "collision_checks": self.collision_checks,
            "simplification_collision_checks": self.simplification_checks,
            "samples": self.samples,
            "tree_nodes": self.tree_nodes,
            "raw_path_cost_rad": self.raw_cost_rad,
            "path_cost_rad": self.cost_rad,
            "ompl_status": self.ompl_status,
        }


def ompl_seed(seed: int) -> int:
    """OMPL's seed for our `seed` (OMPL rejects 0 and takes 32-bit seeds)."""
    return int(seed) % (2**31 - 1) + 1


def set_seed(seed: int) -> None:
    """Seed OMPL's RNG seed generator: every RNG created afterwards (planners, samplers, the
    simplifier) draws a reproducible stream. OMPL logs an error when the generator has already
    been used; re-seeding still works (the tests check it), so that message is silenced."""
    level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        ou.RNG.setSeed(ompl_seed(seed))
    finally:
        ou.setLogLevel(level)


def _to_array(state: Any, dim: int) -> np.ndarray:
    """An OMPL real-vector state -> (dim,) float64 copy (never a view of OMPL's memory)."""
    return np.array([state[i] for i in range(dim)], dtype=np.float64)


def _path_array(path: Any, dim: int) -> np.ndarray:
    """PathGeometric -> (n, dim)."""
    states = path.getStates()
    out = np.empty((len(states), dim))
    for k, s in enumerate(states):
        out[k] = [s[i] for i in range(dim)]
    return out


class _OurMotionValidator(ob.MotionValidator):
    """OMPL's motion validator answered by our world's `is_motion_valid` (same resolution and
    order as our planners). The five planners used here only call the two-state overload."""

    def __init__(self, si: Any, checker: CountingChecker, dim: int) -> None:
        super().__init__(si)
        self._checker = checker
        self._dim = dim

    def release(self) -> None:
        """Drop the world: OMPL's BIT* keeps its SpaceInformation (and with it this validator)
        alive in a shared-pointer cycle after the run; the world must not go with it."""
        self._checker = None

    def checkMotion(self, s1: Any, s2: Any, *_last_valid: Any) -> bool:  # noqa: N802 (OMPL API)
        return bool(
            self._checker.is_motion_valid(_to_array(s1, self._dim), _to_array(s2, self._dim))
        )


def _make_planner(name: str, si: Any, options: OmplOptions) -> Any:
    planner = getattr(og, name)(si)
    if name != "BITstar":
        planner.setRange(float(options.step))
    if name in ("RRT", "RRTstar", "InformedRRTstar"):
        planner.setGoalBias(float(options.goal_bias))
    return planner


def _termination(name: str, holder: list[Any], options: OmplOptions) -> Any:
    """holder: [planner]; the caller empties it after solve() so that the callback, which
    OMPL keeps alive with the planner, does not keep the planner alive in a cycle."""
    if name not in ASYMPTOTICALLY_OPTIMAL:
        return ob.timedPlannerTerminationCondition(float(options.time_limit_s))
    if options.mode == "budget":
        return ob.timedPlannerTerminationCondition(float(options.budget_s))
    # The first solution: `pdef.hasExactSolution()` only changes when solve() returns, but the
    # planner's best cost becomes finite as soon as it has one (stack-facts, OMPL 2.0.1).
    found = ob.PlannerTerminationCondition(
        lambda: bool(holder) and math.isfinite(holder[0].bestCost().value())
    )
    return ob.plannerOrTerminationCondition(
        ob.timedPlannerTerminationCondition(float(options.time_limit_s)), found
    )


def _samples(name: str, planner: Any) -> int | None:
    if name in ("RRTstar", "InformedRRTstar"):
        return int(planner.numIterations())
    if name == "BITstar":
        return int(planner.numBatches()) * int(planner.getSamplesPerBatch())
    return None


_STATUS = {
    "EXACT_SOLUTION": Status.SUCCESS,
    "INVALID_START": Status.START_IN_COLLISION,
    "INVALID_GOAL": Status.GOAL_IN_COLLISION,
    "APPROXIMATE_SOLUTION": Status.TIMEOUT,
    "TIMEOUT": Status.TIMEOUT,
}


def solve_ompl(
    planner: str,
    checker: CountingChecker,
    lower: np.ndarray,
    upper: np.ndarray,
    start: np.ndarray,
    goal: np.ndarray,
    *,
    options: OmplOptions | None = None,
    seed: int = 0,
) -> OmplResult:
    """Plan from start (d,) to goal (d,) with OMPL planner `planner` (one of PLANNERS), then
    simplify. lower, upper: (d,) joint limits. The same seed gives the same path."""
    if planner not in PLANNERS:
        raise ValueError(f"planner {planner!r} is unknown: choose one of {PLANNERS}")
    options = options or OmplOptions()
    start = np.asarray(start, dtype=np.float64).copy()
    goal = np.asarray(goal, dtype=np.float64).copy()
    dim = start.shape[0]
    mode = options.mode if planner in ASYMPTOTICALLY_OPTIMAL else None
    counted = hasattr(checker, "state_checks")

    def checks() -> int:
        return int(checker.state_checks) if counted else 0

    def failed(status: Status, ompl_status: str, **kw: Any) -> OmplResult:
        empty = np.zeros((0, dim))
        base = dict(
            planner=planner,
            status=status,
            ompl_status=ompl_status,
            raw_path=empty,
            path=empty,
            planning_time_s=0.0,
            simplification_time_s=0.0,
            collision_checks=None,
            simplification_checks=None,
            samples=None,
            tree_nodes=0,
            raw_cost_rad=math.nan,
            cost_rad=math.nan,
            mode=mode,
            seed=seed,
        )
        base.update(kw)
        return OmplResult(**base)

    set_seed(seed)  # before any OMPL object with an RNG exists
    checks0 = checks()
    t0 = time.perf_counter()
    # The same endpoint test as our planners (`Run.endpoints_status`), so that both count it.
    if not checker.is_state_valid(start):
        return failed(Status.START_IN_COLLISION, "INVALID_START", collision_checks=1)
    if not checker.is_state_valid(goal):
        return failed(Status.GOAL_IN_COLLISION, "INVALID_GOAL", collision_checks=2)

    space = ob.RealVectorStateSpace(dim)
    bounds = ob.RealVectorBounds(dim)
    for i in range(dim):
        bounds.setLow(i, float(lower[i]))
        bounds.setHigh(i, float(upper[i]))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda s: bool(checker.is_state_valid(_to_array(s, dim))))
    validator = _OurMotionValidator(si, checker, dim)
    si.setMotionValidator(validator)
    si.setup()
    start_state, goal_state = si.allocState(), si.allocState()
    for i in range(dim):
        start_state[i] = float(start[i])
        goal_state[i] = float(goal[i])
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(start_state, goal_state, float(options.goal_threshold))
    pdef.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    ompl_planner = _make_planner(planner, si, options)
    ompl_planner.setProblemDefinition(pdef)
    ompl_planner.setup()
    holder = [ompl_planner]
    status = ompl_planner.solve(_termination(planner, holder, options))
    holder.clear()
    planning_time = time.perf_counter() - t0
    planning_checks = checks() - checks0
    status_name = status.getStatus().name
    data = ob.PlannerData(si)
    ompl_planner.getPlannerData(data)
    tree_nodes = int(data.numVertices())
    samples = _samples(planner, ompl_planner)
    exact = status_name == "EXACT_SOLUTION" and pdef.hasExactSolution()
    if not exact:
        our_status = _STATUS.get(status_name, Status.GOAL_UNREACHABLE)
        if our_status is Status.SUCCESS:
            our_status = Status.TIMEOUT
        ompl_planner.clear()
        validator.release()
        return failed(
            our_status,
            status_name,
            planning_time_s=planning_time,
            collision_checks=planning_checks if counted else None,
            samples=samples,
            tree_nodes=tree_nodes,
        )
    solution = pdef.getSolutionPath()
    raw_path = _path_array(solution, dim)

    t1 = time.perf_counter()
    checks1 = checks()
    if options.simplifier != "none":
        simplifier = og.PathSimplifier(si)
        if options.simplifier == "simplify-max":
            simplifier.simplifyMax(solution)
        else:
            simplifier.reduceVertices(solution)
            simplifier.smoothBSpline(solution)
    simplification_time = time.perf_counter() - t1
    path = _path_array(solution, dim)
    ompl_planner.clear()
    validator.release()
    return OmplResult(
        planner=planner,
        status=Status.SUCCESS,
        ompl_status=status_name,
        raw_path=raw_path,
        path=path,
        planning_time_s=planning_time,
        simplification_time_s=simplification_time,
        collision_checks=planning_checks if counted else None,
        simplification_checks=checks() - checks1 if counted else None,
        samples=samples,
        tree_nodes=tree_nodes,
        raw_cost_rad=joint_path_cost(raw_path),
        cost_rad=joint_path_cost(path),
        mode=mode,
        seed=seed,
    )
