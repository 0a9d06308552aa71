"""`--grid KEY=VALUES`: the swept parameters, typed and validated as `--param` is.

    gamma=0.2:1.0:5        start:stop:count, both ends included -> 0.2, 0.4, 0.6, 0.8, 1.0
    p_goal=0.8,0.9,0.95    a list
    gamma=0.2:1.0          a range without a count: only for `--search optuna` (continuous)

Every value goes through `workbench.api.typed_plan_params` (so `max_iterations=0.5` or an
unknown key is refused naming it) and every setting of the grid through the options'
constructors (so a cross-field rule such as P_min <= P_max < P_goal is checked before any
run starts, naming the setting).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from workbench.api import split_params, typed_plan_params


@dataclass(frozen=True)
class Axis:
    """One swept parameter: its grid `values`, or (for Optuna) a continuous `low`..`high`."""

    name: str
    values: tuple[Any, ...] = ()
    low: Any = None
    high: Any = None

    @property
    def continuous(self) -> bool:
        return not self.values


def _number_text(value: float) -> str:
    """12 significant digits: 0.4000000000000001 -> '0.4', 1000.0 -> '1000' (an int option
    then parses)."""
    return f"{value:.12g}"


def _typed(planner: str, name: str, texts: Sequence[str]) -> list[Any]:
    return [typed_plan_params(planner, {name: text})[name] for text in texts]


def parse_axis(planner: str, spec: str, *, allow_continuous: bool = False) -> Axis:
    """One `--grid` argument -> an Axis; ValueError naming `--grid`, the key and the reason."""
    name, sep, values = spec.partition("=")
    name = name.strip()
    if not sep or not name or not values.strip():
        raise ValueError(f"--grid {spec!r}: expected KEY=START:STOP:COUNT or KEY=V1,V2,...")
    try:
        if ":" in values:
            parts = [p.strip() for p in values.split(":")]
            if len(parts) == 2 and allow_continuous:
                low, high = _typed(planner, name, parts)
                if isinstance(low, bool) or not isinstance(low, int | float) or low >= high:
                    raise ValueError(f"range {values!r}: expected numbers START < STOP")
                return Axis(name, low=low, high=high)
            if len(parts) != 3:
                raise ValueError(f"{values!r}: expected START:STOP:COUNT (both ends included)")
            try:
                start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
            except ValueError:
                raise ValueError(f"{values!r}: START and STOP numbers, COUNT an integer") from None
            if count < 1 or (count == 1 and start != stop):
                raise ValueError(f"{values!r}: COUNT must be >= 2 (or 1 with START == STOP)")
            texts = [_number_text(v) for v in np.linspace(start, stop, count)]
        else:
            texts = [v.strip() for v in values.split(",")]
            if any(not t for t in texts):
                raise ValueError(f"{values!r}: an empty value in the list")
        typed = _typed(planner, name, texts)
    except ValueError as exc:
        raise ValueError(f"--grid {name}: {exc}") from None
    if len(set(map(repr, typed))) != len(typed):
        raise ValueError(f"--grid {name}: values {values!r} repeat")
    return Axis(name, values=tuple(typed))


def parse_axes(planner: str, specs: Sequence[str], *, allow_continuous: bool = False) -> list[Axis]:
    axes = [parse_axis(planner, s, allow_continuous=allow_continuous) for s in specs]
    names = [a.name for a in axes]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise ValueError(f"--grid {', '.join(repeated)}: given more than once")
    return axes


def settings(axes: Sequence[Axis], fixed: Mapping[str, Any] | None = None) -> list[dict[str, Any]]:
    """The grid's settings: every combination of the axes' values (the last axis varies
    fastest), each on top of the fixed `--param` options."""
    fixed = dict(fixed or {})
    clash = sorted(a.name for a in axes if a.name in fixed)
    if clash:
        raise ValueError(f"--grid {', '.join(clash)}: also given as --param")
    names = [a.name for a in axes]
    return [
        {**fixed, **dict(zip(names, combo, strict=True))}
        for combo in itertools.product(*(a.values for a in axes))
    ]


def validate_setting(planner: str, params: Mapping[str, Any], *, points: bool = False) -> None:
    """Build the setting's options once (ValueError naming the field): nothing runs with
    options the API would refuse. points: the sweep's scenes are point scenes (only planner,
    smoothing and `resolution` options apply there)."""
    from workbench.api import check_pipeline_params
    from workbench.endpoint import EndpointOptions
    from workbench.planners import make_options
    from workbench.smoothing import SmoothingOptions, TimingOptions
    from workbench.world import checker_class

    planner_kw, endpoint_kw, smoothing_kw, timing_kw, pipeline_kw = split_params(params)
    if points:
        refused = sorted({*endpoint_kw, *timing_kw, *(set(pipeline_kw) - {"resolution"})})
        if refused:
            raise ValueError(f"{', '.join(refused)}: not an option of point-scene planning")
    make_options(planner, **planner_kw)
    EndpointOptions(**endpoint_kw)
    SmoothingOptions(**smoothing_kw)
    TimingOptions(**timing_kw)
    if points:  # `resolution` alone, in the scene's units
        for key, value in pipeline_kw.items():
            if not (isinstance(value, int | float) and value > 0):
                raise ValueError(f"option {key}={value!r}: must be > 0")
        return
    check_pipeline_params(pipeline_kw)  # resolution (rad) and voxel (m) in their ranges
    if "checker" in pipeline_kw:
        checker_class(pipeline_kw["checker"])  # a checker by name


def parse_fixed(planner: str, pairs: Sequence[str]) -> dict[str, Any]:
    """`--param KEY=VALUE` options held fixed over the sweep (typed as `workbench plan`)."""
    from workbench.planners import parse_param_strings

    return typed_plan_params(planner, parse_param_strings(list(pairs)))
