"""The configuration space and validity-checker contracts the planners see.

As OMPL separates `StateSpace`, `StateValidityChecker` and `Planner`, the planners here know a
box-bounded space (bounds, metric, interpolation, uniform sampling) and a checker that answers
"is this state valid?" and "is this straight motion valid?". Robots, scenes and viewers stay
outside: `workbench.world.ArmWorld` and `workbench.world.points.PointWorld` satisfy the checker
protocol.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class ValidityChecker(Protocol):
    """Answers collision queries. Implementations count their checks themselves."""

    def is_state_valid(self, x: np.ndarray) -> bool:
        """x: (d,). True when the state is collision-free and within limits."""
        ...

    def is_motion_valid(self, a: np.ndarray, b: np.ndarray) -> bool:
        """a, b: (d,). True when the straight motion a -> b (endpoints included) is free."""
        ...


class Space:
    """A box-bounded real vector space with a (optionally weighted) Euclidean metric.

    lower, upper: (d,) bounds, lower < upper. weights: (d,) positive per-axis metric weights
    (algorithm.md 2.3: Euclidean by default, "a weighted metric is an option").
    nearest: optionally, a faster scan for the trees' nearest-neighbour queries under the
    plain Euclidean metric, `nearest(x, n, q) -> (index, squared distance)` of the row of
    x[:n] nearest q, returning what the trees' own numpy scan returns (the arm's space gets a
    compiled one from `workbench.world.arm_space`); ignored under weights.
    """

    def __init__(
        self,
        lower: np.ndarray | list[float],
        upper: np.ndarray | list[float],
        *,
        weights: np.ndarray | list[float] | None = None,
        nearest: Callable[[np.ndarray, int, np.ndarray], tuple[int, float]] | None = None,
    ) -> None:
        lo = np.asarray(lower, dtype=np.float64).reshape(-1).copy()
        hi = np.asarray(upper, dtype=np.float64).reshape(-1).copy()
        if lo.shape != hi.shape or lo.size == 0:
            raise ValueError(f"lower/upper: shapes {lo.shape} and {hi.shape} must be equal (d,)")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo < hi)):
            raise ValueError(f"lower/upper: need finite lower < upper, got {lo} and {hi}")
        w = np.ones_like(lo) if weights is None else np.asarray(weights, dtype=np.float64)
        if w.shape != lo.shape or not np.all(np.isfinite(w)) or not np.all(w > 0):
            raise ValueError(f"weights: {w} must be (d,) with every weight in (0, inf)")
        lo.flags.writeable = False
        hi.flags.writeable = False
        w.flags.writeable = False
        self.lower = lo
        self.upper = hi
        self.weights = w
        self.weighted = bool(np.any(w != 1.0))
        if nearest is not None and not callable(nearest):
            raise ValueError(f"nearest: {nearest!r} must be callable (x, n, q) or None")
        self.nearest = None if self.weighted else nearest

    @property
    def dim(self) -> int:
        return int(self.lower.size)

    @property
    def measure(self) -> float:
        """Volume of the box in the metric's units (used by RRT*'s rewiring radius)."""
        return float(np.prod((self.upper - self.lower) * self.weights))

    def distance(self, a: np.ndarray, b: np.ndarray) -> float:
        """a, b: (d,). The (weighted) Euclidean distance."""
        if not self.weighted:
            # as lists: math.dist reads a numpy array element by element, 4x slower
            return math.dist(_floats(a), _floats(b))
        diff = (np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64)) * self.weights
        return float(np.sqrt(diff @ diff))

    def interpolate(self, a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
        """(d,) point a + t (b - a), t in [0, 1]."""
        a = np.asarray(a, dtype=np.float64)
        return a + t * (np.asarray(b, dtype=np.float64) - a)

    def sample_uniform(self, rng: np.random.Generator) -> np.ndarray:
        """(d,) uniform in the box."""
        return self.lower + rng.random(self.dim) * (self.upper - self.lower)

    def contains(self, x: np.ndarray) -> bool:
        x = np.asarray(x, dtype=np.float64)
        return bool(((x >= self.lower) & (x <= self.upper)).all())

    def __repr__(self) -> str:
        return f"Space(lower={self.lower.tolist()}, upper={self.upper.tolist()})"


def _floats(x) -> list[float]:
    return x.tolist() if isinstance(x, np.ndarray) else x


# -- batch queries -------------------------------------------------------------------------
# A checker may offer two optional batch methods (a compiled kernel checks a whole batch in one
# call); these helpers use them when present and otherwise fall back to the protocol's own
# queries, with identical answers. They are the one place where that fallback lives.


def first_invalid_motion(checker: ValidityChecker, origin: np.ndarray, targets: np.ndarray) -> int:
    """Index of the first row of targets (k, d) whose straight motion from origin (d,) is
    invalid, k if every one is valid. Motions are checked in order and the search stops at the
    first invalid one (the greedy shortcut's X_i -> X_i+2, X_i+3, ...)."""
    batch = getattr(checker, "first_invalid_motion", None)
    if batch is not None:
        return int(batch(origin, targets))
    return first_invalid_by_loop(checker.is_motion_valid, origin, targets)


def first_invalid_by_loop(is_motion_valid, origin: np.ndarray, targets: np.ndarray) -> int:
    """`first_invalid_motion` through a plain is_motion_valid(a, b) callable."""
    for k in range(targets.shape[0]):
        if not is_motion_valid(origin, targets[k]):
            return k
    return targets.shape[0]


def has_path_check(checker: ValidityChecker) -> bool:
    """True when the checker checks a whole path in one call (`is_path_valid`)."""
    return getattr(checker, "is_path_valid", None) is not None


def is_path_valid(checker: ValidityChecker, path: np.ndarray) -> bool:
    """path (n, d): every vertex and every segment between consecutive vertices valid."""
    if has_path_check(checker):
        return bool(checker.is_path_valid(path))
    if path.shape[0] == 1:
        return bool(checker.is_state_valid(path[0]))
    # a motion check includes both of its endpoints, so the segments cover the vertices
    return all(checker.is_motion_valid(a, b) for a, b in zip(path[:-1], path[1:], strict=True))
