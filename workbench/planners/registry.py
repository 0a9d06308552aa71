"""Planner registry: names of the interfaces spec -> classes, and `--param` parsing."""

from __future__ import annotations

import dataclasses
import types
import typing
from typing import Any

from workbench.planners.base import Planner
from workbench.planners.irrt import IRRT
from workbench.planners.options import PlannerOptions
from workbench.planners.rrt import RRT, RRTConnect
from workbench.planners.rrt_star import InformedRRTStar, RRTStar, RRTStarConnect

PLANNERS: dict[str, type[Planner]] = {
    cls.name: cls for cls in (RRT, RRTConnect, RRTStar, RRTStarConnect, InformedRRTStar, IRRT)
}
ASYMPTOTICALLY_OPTIMAL = ("rrt-star", "rrt-star-connect", "informed-rrt-star")
_ALIASES = {"lambda": "lambda_"}
_MAX_VALUE_CHARS = 100  # longest --param value (a number needs at most ~25 characters)


def _planner_class(name: str) -> type[Planner]:
    try:
        return PLANNERS[name]
    except KeyError:
        raise ValueError(f"planner {name!r} is unknown: choose one of {sorted(PLANNERS)}") from None


def option_fields(name: str) -> dict[str, dataclasses.Field]:
    """Public option names of planner `name` (with `lambda` for `lambda_`) -> field."""
    fields = dataclasses.fields(_planner_class(name).options_type)
    return {("lambda" if f.name == "lambda_" else f.name): f for f in fields}


def make_options(name: str, **options: Any) -> PlannerOptions:
    """Validated options of planner `name`; unknown keys raise ValueError naming them."""
    cls = _planner_class(name).options_type
    known = option_fields(name)
    accepted = set(known) | {f.name for f in known.values()}
    unknown = sorted(k for k in options if k not in accepted)
    if unknown:
        raise ValueError(
            f"unknown option(s) {', '.join(unknown)} for planner {name!r}: "
            f"allowed {', '.join(sorted(known))}"
        )
    kwargs = {_ALIASES.get(k, k): v for k, v in options.items()}
    return cls(**kwargs)


def make_planner(name: str, **options: Any) -> Planner:
    """`make_planner("irrt", gamma=0.4, **{"lambda": 1.5})` -> a ready planner."""
    return _planner_class(name)(make_options(name, **options))


def field_types(options_type: type) -> dict[str, Any]:
    """Field name -> resolved type of an options dataclass (its annotations are strings under
    `from __future__ import annotations`)."""
    return typing.get_type_hints(options_type)


def parse_value(key: str, raw: str, annotation: Any) -> Any:
    """The string `raw` of option `key` parsed by the type `annotation` (bool/int/float,
    optionally None; anything else is kept as the stripped string)."""
    args = typing.get_args(annotation) if isinstance(annotation, types.UnionType) else (annotation,)
    text = raw.strip()
    if len(text) > _MAX_VALUE_CHARS:  # e.g. 5000 digits: name the option, do not echo them
        raise ValueError(
            f"option {key}: a {len(text)}-character value is out of range "
            f"(at most {_MAX_VALUE_CHARS} characters)"
        )
    if text.lower() in ("none", "null") and type(None) in args:
        return None
    if bool in args:
        low = text.lower()
        if low in ("1", "true", "yes", "on"):
            return True
        if low in ("0", "false", "no", "off"):
            return False
        raise ValueError(f"option {key}={raw!r}: expected true/false")
    if int in args:
        try:
            return int(text)
        except ValueError:
            if float not in args:
                raise ValueError(f"option {key}={raw!r}: expected an integer") from None
    if float in args:
        try:
            return float(text)
        except ValueError:
            raise ValueError(f"option {key}={raw!r}: expected a number") from None
    return text


def typed_params(name: str, params: dict[str, str | float | int | bool]) -> dict[str, Any]:
    """`--param key=value` pairs of planner `name` (values as strings or typed) with every
    string parsed by its option's type (bool/int/float). Unknown keys raise ValueError."""
    known = option_fields(name)
    unknown = sorted(k for k in params if k not in known)
    if unknown:
        raise ValueError(
            f"unknown option(s) {', '.join(unknown)} for planner {name!r}: "
            f"allowed {', '.join(sorted(known))}"
        )
    types_ = field_types(_planner_class(name).options_type)
    return {
        key: parse_value(key, value, types_[known[key].name]) if isinstance(value, str) else value
        for key, value in params.items()
    }


def options_from_params(name: str, params: dict[str, str | float | int | bool]) -> PlannerOptions:
    """Validated options of planner `name` from `--param key=value` pairs."""
    return make_options(name, **typed_params(name, params))


def parse_param_strings(items: list[str]) -> dict[str, str]:
    """['gamma=0.4', 'adaptive=false'] -> {'gamma': '0.4', 'adaptive': 'false'}."""
    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--param {item!r}: expected key=value")
        out[key.strip()] = value.strip()
    return out
