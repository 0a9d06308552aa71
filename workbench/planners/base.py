"""The planner interface: options fixed at construction, `plan(...)` per problem."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from workbench.planners._core import ProgressCallback, Run
from workbench.planners.options import PlannerOptions
from workbench.planners.result import PlanResult, Status
from workbench.planners.space import Space, ValidityChecker


class Planner:
    """Base class. Subclasses set `name`, `options_type` and implement `_solve(run, rng)`."""

    name: ClassVar[str] = ""
    options_type: ClassVar[type[PlannerOptions]] = PlannerOptions

    def __init__(self, options: PlannerOptions | None = None) -> None:
        if options is None:
            options = self.options_type()
        if not isinstance(options, self.options_type):
            raise TypeError(f"{self.name}: options must be {self.options_type.__name__}")
        self.options = options

    def plan(
        self,
        space: Space,
        checker: ValidityChecker,
        start: np.ndarray,
        goal: np.ndarray,
        rng: np.random.Generator,
        *,
        callback: ProgressCallback | None = None,
        callback_every: int = 50,
    ) -> PlanResult:
        """Plan from start (d,) to goal (d,). Every random choice comes from `rng`.

        callback(progress) is called every `callback_every` iterations; returning False or
        raising `Cancelled` ends the run with status `cancelled`.
        """
        run = Run(self.name, self.options, space, checker, start, goal, callback, callback_every)
        bad = run.endpoints_status()
        if bad is not None:
            run.new_tree(run.start)
            return run.result(bad, None)
        if self.options.try_direct and run.check.motion(run.start, run.goal):
            tree = run.new_tree(run.start)
            run.add_node(tree, run.goal, 0, 0.0)
            run.solution_found(space.distance(run.start, run.goal))
            return run.result(Status.SUCCESS, np.stack([run.start, run.goal]))
        return self._solve(run, rng)

    def _solve(self, run: Run, rng: np.random.Generator) -> PlanResult:  # pragma: no cover
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.options!r})"
