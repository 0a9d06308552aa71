"""Frozen keyword-only option dataclasses, one per planner, validated in __post_init__.

Every error names the option, its value and the allowed range (style guide). Option names are
the `--param key=value` names of the interfaces spec; the paper's lambda is spelled `lambda_`
in Python (a keyword) and accepted as `lambda` by `make_planner` and `options_from_params`.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any

STEER_MODES = ("clamped", "fixed")  # IRRT steering: algorithm.md 2.3 / the paper's fixed step


def _check(name: str, value: Any, ok: bool, allowed: str) -> None:
    if not ok:
        raise ValueError(f"option {public_name(name)}={value!r} is out of range: allowed {allowed}")


def public_name(field_name: str) -> str:
    return "lambda" if field_name == "lambda_" else field_name


def _positive(name: str, value: float) -> None:
    _check(
        name,
        value,
        isinstance(value, int | float) and math.isfinite(value) and value > 0,
        "(0, inf)",
    )


def _prob(name: str, value: float) -> None:
    _check(name, value, isinstance(value, int | float) and 0.0 <= value <= 1.0, "[0, 1]")


def _count(name: str, value: int | None, *, optional: bool) -> None:
    if value is None and optional:
        return
    _check(
        name,
        value,
        isinstance(value, int) and not isinstance(value, bool) and value >= 1,
        "integers >= 1" + (" or None" if optional else ""),
    )


def check_seed(seed: Any) -> int:
    """A seed for `numpy.random.default_rng`: an integer >= 0 (raises ValueError naming it)."""
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed: must be an integer >= 0, got {seed!r}")
    return int(seed)


@dataclass(frozen=True, kw_only=True)
class PlannerOptions:
    """Shared by every planner.

    step: steering range (space units; default 0.2 rad for the UR3's joint space, algorithm.md
    2.3; the point-space benchmark sets its own, see workbench.bench.table1).
    max_iterations / max_samples: deterministic budgets (None = no sample budget).
    time_limit_s: optional wall-clock cap; exceeding it ends the run with status `timeout`.
    try_direct: first check the straight start -> goal motion and return it when it is free,
    as BIT* does by construction (not in the paper; off by default, so every planner runs
    its own algorithm unless asked). The straight motion is the shortest path in any
    (weighted) Euclidean metric, so this is right for the optimising planners too.
    """

    step: float = 0.2
    max_iterations: int = 20000
    max_samples: int | None = None
    time_limit_s: float | None = None
    try_direct: bool = False

    def __post_init__(self) -> None:
        _positive("step", self.step)
        _check("try_direct", self.try_direct, isinstance(self.try_direct, bool), "true or false")
        _count("max_iterations", self.max_iterations, optional=False)
        _count("max_samples", self.max_samples, optional=True)
        if self.time_limit_s is not None:
            _positive("time_limit_s", self.time_limit_s)


@dataclass(frozen=True, kw_only=True)
class RRTOptions(PlannerOptions):
    """goal_bias: probability of sampling the goal (OMPL's default 0.05, algorithm.md 7)."""

    goal_bias: float = 0.05

    def __post_init__(self) -> None:
        super().__post_init__()
        _prob("goal_bias", self.goal_bias)


@dataclass(frozen=True, kw_only=True)
class RRTConnectOptions(PlannerOptions):
    """RRT-Connect (Kuffner & LaValle 2000) has no options beyond the shared ones."""


@dataclass(frozen=True, kw_only=True)
class RRTStarOptions(RRTOptions):
    """RRT* (Karaman & Frazzoli 2011).

    mode: `first` stops at the first solution, `budget` refines until the budget is spent.
    rewire_factor: multiplies the lower bound gamma* of the rewiring constant (>= 1 keeps the
    asymptotic optimality guarantee; OMPL uses 1.1).
    """

    mode: str = "first"
    rewire_factor: float = 1.1

    def __post_init__(self) -> None:
        super().__post_init__()
        _check("mode", self.mode, self.mode in ("first", "budget"), "'first' or 'budget'")
        _positive("rewire_factor", self.rewire_factor)


@dataclass(frozen=True, kw_only=True)
class RRTStarConnectOptions(PlannerOptions):
    """RRT*-Connect (Klemm et al. 2015): bidirectional, RRT* insertion in both trees."""

    mode: str = "first"
    rewire_factor: float = 1.1

    def __post_init__(self) -> None:
        super().__post_init__()
        _check("mode", self.mode, self.mode in ("first", "budget"), "'first' or 'budget'")
        _positive("rewire_factor", self.rewire_factor)


@dataclass(frozen=True, kw_only=True)
class InformedRRTStarOptions(RRTStarOptions):
    """Informed RRT* (Gammell et al. 2014): RRT* sampling the informed prolate hyperspheroid
    once a solution of cost c_best exists."""


@dataclass(frozen=True, kw_only=True)
class IRRTOptions(PlannerOptions):
    """The paper's improved RRT (algorithm.md section 2); every component is switchable.

    gamma: short-axis ratio of the sampling ellipsoid, b = gamma c (eq. 1 [decision]), (0, 1].
    lambda_ (`lambda`): environment-complexity factor of eq. 4, > 0.
    p_goal: P > p_goal samples X_end (default 0.9, i.e. 10 % goal samples).
    p_min, p_max: clamp of the adaptive P_out (eq. 3 [decision]); 0 <= p_min <= p_max < p_goal.
    p_out: the fixed P_out when `adaptive` is off; 0 <= p_out < p_goal.
    theta: the exponent of eq. 4 (degrees of freedom); None = the space's dimension.
    distance_scale: multiplies ||X_start - X_end|| in eq. 4 (algorithm.md 2.2 note).
    ellipsoid / adaptive / density_reduction: switch the three components off for ablations.
    outside_rejections: draws inside the ellipsoid rejected before accepting one (2.1: 100).
    density_before_collision: run the density test before the collision test (saves checks
    when checks are dear; off = the spec's order, which counts a colliding X_new in alpha).
    steer: `clamped` (default, algorithm.md 2.3, which binds: X_new = X_near + min(step,
    ||X_rand - X_near||) u) or `fixed` (the paper's section 2.3 and Fig. 5, whose fixed step
    "may put the new node inside the tree": X_new = X_near + step u always, past X_rand when
    X_rand is nearer than the step; X_new may then leave the bounds, and is rejected as
    invalid). The density reduction can only fire with `fixed`: with `clamped`, X_new lies on
    the segment X_near -> X_rand at distance s <= R = ||X_rand - X_near|| from X_near, and X_near
    is nearest X_rand, so every node y has ||y - X_new|| >= ||y - X_rand|| - (R - s) >= s =
    ||X_near - X_new|| (triangle inequality): X_near stays the nearest node and none is rejected.
    """

    gamma: float = 0.5
    lambda_: float = 1.25
    p_goal: float = 0.9
    p_min: float = 0.05
    p_max: float = 0.5
    p_out: float = 0.2
    theta: int | None = None
    distance_scale: float = 1.0
    ellipsoid: bool = True
    adaptive: bool = True
    density_reduction: bool = True
    outside_rejections: int = 100
    density_before_collision: bool = False
    steer: str = "clamped"

    def __post_init__(self) -> None:
        super().__post_init__()
        _check(
            "gamma",
            self.gamma,
            isinstance(self.gamma, int | float) and 0 < self.gamma <= 1,
            "(0, 1]",
        )
        _positive("lambda_", self.lambda_)
        for name in ("p_goal", "p_min", "p_max", "p_out"):
            _prob(name, getattr(self, name))
        _check(
            "p_min",
            self.p_min,
            self.p_min <= self.p_max,
            f"0 <= p_min <= p_max (p_max={self.p_max})",
        )
        _check(
            "p_max",
            self.p_max,
            self.p_max < self.p_goal,
            f"p_min <= p_max < p_goal (p_min={self.p_min}, p_goal={self.p_goal})",
        )
        _check(
            "p_out",
            self.p_out,
            self.p_out < self.p_goal,
            f"0 <= p_out < p_goal (p_goal={self.p_goal})",
        )
        if self.theta is not None:
            _count("theta", self.theta, optional=False)
        _positive("distance_scale", self.distance_scale)
        _count("outside_rejections", self.outside_rejections, optional=False)
        for name in ("ellipsoid", "adaptive", "density_reduction", "density_before_collision"):
            _check(name, getattr(self, name), isinstance(getattr(self, name), bool), "true/false")
        _check("steer", self.steer, self.steer in STEER_MODES, "'clamped' or 'fixed'")
