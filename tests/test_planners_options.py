"""Option validation, the registry and `--param` parsing."""

from __future__ import annotations

import pytest

from workbench.planners import (
    PLANNERS,
    IRRTOptions,
    RRTStarOptions,
    Status,
    make_planner,
    options_from_params,
    parse_param_strings,
)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"gamma": 0.0}, "gamma"),
        ({"gamma": 1.5}, "gamma"),
        ({"lambda_": 0.0}, "lambda"),
        ({"step": -1.0}, "step"),
        ({"p_min": 0.6, "p_max": 0.5}, "p_min"),
        ({"p_max": 0.95}, "p_max"),
        ({"p_goal": 1.2}, "p_goal"),
        ({"p_out": 0.95}, "p_out"),
        ({"max_iterations": 0}, "max_iterations"),
        ({"time_limit_s": 0.0}, "time_limit_s"),
    ],
)
def test_bad_irrt_options_raise_naming_the_option(kwargs, name):
    with pytest.raises(ValueError, match=rf"option {name}="):
        IRRTOptions(**kwargs)


def test_bad_steer_raises_naming_the_allowed_values():
    with pytest.raises(ValueError, match=r"option steer='exact'.*'clamped' or 'fixed'"):
        IRRTOptions(steer="exact")


def test_steer_parses_from_params():
    assert options_from_params("irrt", {"steer": "fixed"}).steer == "fixed"
    assert IRRTOptions().steer == "clamped"  # algorithm.md 2.3 binds the default


def test_bad_mode_raises():
    with pytest.raises(ValueError, match="option mode='best'"):
        RRTStarOptions(mode="best")


def test_options_are_frozen():
    o = IRRTOptions()
    with pytest.raises(AttributeError):
        o.gamma = 0.3  # type: ignore[misc]


def test_registry_names_match_the_spec():
    assert set(PLANNERS) == {
        "rrt",
        "rrt-connect",
        "rrt-star",
        "rrt-star-connect",
        "informed-rrt-star",
        "irrt",
    }


def test_make_planner_accepts_lambda():
    p = make_planner("irrt", **{"lambda": 2.0})
    assert p.options.lambda_ == 2.0


def test_make_planner_rejects_unknown_option():
    with pytest.raises(ValueError, match="unknown option.*gamma.*'rrt'"):
        make_planner("rrt", gamma=0.5)


def test_make_planner_rejects_unknown_planner():
    with pytest.raises(ValueError, match="planner 'prm' is unknown"):
        make_planner("prm")


def test_options_from_params_parses_types():
    o = options_from_params(
        "irrt",
        parse_param_strings(
            ["gamma=0.4", "adaptive=false", "max_iterations=500", "lambda=1.5", "theta=none"]
        ),
    )
    assert (o.gamma, o.adaptive, o.max_iterations, o.lambda_, o.theta) == (
        0.4,
        False,
        500,
        1.5,
        None,
    )
    assert isinstance(o.max_iterations, int)


def test_options_from_params_rejects_unknown_keys():
    with pytest.raises(ValueError, match="unknown option.*colour"):
        options_from_params("irrt", {"colour": "red"})


def test_options_from_params_rejects_bad_values():
    with pytest.raises(ValueError, match="option adaptive='maybe'"):
        options_from_params("irrt", {"adaptive": "maybe"})
    with pytest.raises(ValueError, match="option gamma=2.0"):
        options_from_params("irrt", {"gamma": "2"})


def test_param_strings_need_key_value():
    with pytest.raises(ValueError, match="key=value"):
        parse_param_strings(["gamma"])


def test_status_strings_match_the_interfaces_spec():
    assert {s.value for s in Status} == {
        "success",
        "start_in_collision",
        "goal_in_collision",
        "goal_unreachable",
        "budget_exhausted",
        "timeout",
        "cancelled",
    }
