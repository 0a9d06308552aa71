"""The one result type every planner returns, its status enum and the live-progress snapshot."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any

import numpy as np


class Status(enum.Enum):
    """Why a run ended. Values are the interfaces spec's status strings."""

    SUCCESS = "success"
    START_IN_COLLISION = "start_in_collision"
    GOAL_IN_COLLISION = "goal_in_collision"
    GOAL_UNREACHABLE = "goal_unreachable"
    BUDGET_EXHAUSTED = "budget_exhausted"
    TIMEOUT = "timeout"
    CANCELLED = "cancelled"


class Cancelled(Exception):
    """Raise from a progress callback to cancel the run (status `cancelled`)."""


@dataclass(frozen=True, kw_only=True)
class PlanStats:
    """Counts of one run. `p_out_trace` is P_out per iteration (IRRT; empty for others)."""

    iterations: int = 0
    samples: int = 0
    goal_samples: int = 0
    tree_nodes: int = 0
    collision_checks: int = 0  # state + motion queries issued by the planner
    state_checks: int = 0
    motion_checks: int = 0
    colliding_samples: int = 0  # alpha of eq. 4: X_new or its edge collided
    density_rejected: int = 0
    rewires: int = 0
    solutions: int = 0  # improvements of the best solution (asymptotically optimal planners)
    first_solution_iteration: int | None = None
    first_solution_samples: int | None = None
    path_cost: float = float("nan")  # in the space's metric
    planning_time_s: float = 0.0
    p_out_trace: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def to_dict(self) -> dict[str, Any]:
        d = {k: getattr(self, k) for k in self.__dataclass_fields__ if k != "p_out_trace"}
        d["p_out_trace"] = self.p_out_trace.tolist()
        return d


@dataclass(frozen=True, kw_only=True)
class Tree:
    """The search tree(s), for drawing.

    nodes: (m, d); parents: (m,) index of each node's parent, -1 for a root; tree_ids: (m,)
    0 for the start tree, 1 for the goal tree (bidirectional planners); collided: (k, d) the
    X_new that collided (or whose edge did).
    """

    nodes: np.ndarray
    parents: np.ndarray
    tree_ids: np.ndarray
    collided: np.ndarray

    def to_json(self) -> dict[str, list]:
        """The result JSON's `tree` field (interfaces.md): nodes, parent, tree_id, collided."""
        return {
            "nodes": np.asarray(self.nodes, dtype=float).tolist(),
            "parent": np.asarray(self.parents, dtype=int).tolist(),
            "tree_id": np.asarray(self.tree_ids, dtype=int).tolist(),
            "collided": np.asarray(self.collided, dtype=float).tolist(),
        }

    def edges(self) -> np.ndarray:
        """(e, 2, d) parent -> child segments."""
        child = np.flatnonzero(self.parents >= 0)
        return np.stack([self.nodes[self.parents[child]], self.nodes[child]], axis=1)


@dataclass(frozen=True, kw_only=True)
class PlanResult:
    """status; path (n, d) from start to goal (shape (0, d) unless SUCCESS); stats; tree."""

    planner: str
    status: Status
    path: np.ndarray
    stats: PlanStats
    tree: Tree
    options: Any = None

    @property
    def success(self) -> bool:
        return self.status is Status.SUCCESS


@dataclass(frozen=True, kw_only=True)
class Progress:
    """Snapshot handed to the progress callback every N iterations.

    new_nodes: (k, d) nodes added since the last call; new_parents: (k,) their parents'
    indices into the whole tree (nodes are indexed in insertion order, see `Tree`), new_tree_ids
    (k,); new_collided: (j, d); best_cost: inf until a solution exists.
    """

    iteration: int
    samples: int
    tree_nodes: int
    new_nodes: np.ndarray
    new_parents: np.ndarray
    new_tree_ids: np.ndarray
    new_collided: np.ndarray
    p_out: float
    best_cost: float
    elapsed_s: float
