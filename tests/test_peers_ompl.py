"""OMPL through our adapter: valid paths on our own checker, determinism, and `bench peers`."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from workbench.peers import ompl_available

pytestmark = [
    pytest.mark.peers,
    pytest.mark.skipif(not ompl_available(), reason="ompl is not importable: pip install .[peers]"),
]

# The interfaces spec's row fields for `planning` and `peers`, plus the peers ratio.
REQUIRED_ROW_FIELDS = (
    "planner",
    "runs",
    "success_rate",
    "plan_time_median_s",
    "plan_time_p90_s",
    "total_time_median_s",
    "total_time_p90_s",
    "collision_checks_median",
    "samples_median",
    "raw_cost_median_rad",
    "cost_median_rad",
    "ratio_to_best_ompl",
)


@pytest.fixture(scope="module")
def problem():
    from workbench.bench.planning import orchard_problems

    # Scene 2: the straight start -> X_end motion collides, so the planner has to search.
    case = orchard_problems(3, 0)[2]
    assert case.problem.endpoint.success
    assert not case.problem.world.is_motion_valid(case.problem.start, case.problem.goal)
    return case.problem


@pytest.fixture(scope="module")
def open_problem():
    from workbench.bench.planning import orchard_problems

    # Scene 0: few obstacles between start and X_end; unidirectional RRT solves it quickly.
    case = orchard_problems(1, 0)[0]
    assert case.problem.endpoint.success
    return case.problem


def _solve(problem, planner, seed, **options):
    from workbench.peers.ompl_adapter import OmplOptions, solve_ompl

    options.setdefault("time_limit_s", 5.0)
    return solve_ompl(
        planner,
        problem.world,
        problem.space.lower,
        problem.space.upper,
        problem.start,
        problem.goal,
        options=OmplOptions(**options),
        seed=seed,
    )


def test_ompl_path_is_valid_on_our_checker_and_joins_start_to_goal(problem):
    result = _solve(problem, "RRTConnect", seed=3)
    assert result.success
    path = result.path
    assert path.ndim == 2 and path.shape[1] == 6 and path.shape[0] >= 2
    np.testing.assert_allclose(path[0], problem.start, atol=1e-9, rtol=0)
    np.testing.assert_allclose(path[-1], problem.goal, atol=1e-6, rtol=0)
    # The path goes around the obstacle (the straight motion is invalid, fixture), and every
    # edge passes our own motion validity at our resolution.
    assert path.shape[0] >= 3
    for a, b in zip(path[:-1], path[1:], strict=True):
        assert problem.world.is_motion_valid(a, b)


def test_ompl_counts_checks_and_cost_with_our_definitions(problem):
    from workbench.smoothing.cost import joint_path_cost

    problem.world.reset_counters()
    result = _solve(problem, "RRTConnect", seed=5)
    assert result.success
    assert result.collision_checks + result.simplification_checks == problem.world.state_checks
    assert result.cost_rad == pytest.approx(float(np.abs(np.diff(result.path, axis=0)).sum()))
    assert result.raw_cost_rad == pytest.approx(joint_path_cost(result.raw_path))
    # Simplification only shortens: the raw path's cost bounds the simplified one.
    assert result.cost_rad <= result.raw_cost_rad + 1e-9


def test_same_ompl_seed_gives_the_same_path(problem):
    a = _solve(problem, "RRTConnect", seed=11)
    b = _solve(problem, "RRTConnect", seed=11)
    c = _solve(problem, "RRTConnect", seed=12)
    assert a.success and b.success and c.success
    np.testing.assert_array_equal(a.raw_path, b.raw_path)
    np.testing.assert_array_equal(a.path, b.path)
    assert a.raw_path.shape != c.raw_path.shape or not np.array_equal(a.raw_path, c.raw_path)


def test_first_mode_stops_an_anytime_planner_at_its_first_solution(open_problem):
    # RRT* with the same seed draws the same samples as RRT until its first solution (OMPL's
    # RRT* and RRT share the sampling and extension rule), so its first solution comes after
    # exactly as many collision checks as RRT's: it stopped there instead of refining.
    rrt = _solve(open_problem, "RRT", seed=7, simplifier="none", time_limit_s=5.0)
    star = _solve(open_problem, "RRTstar", seed=7, simplifier="none", time_limit_s=5.0)
    assert rrt.success and star.success
    assert star.mode == "first"
    assert star.tree_nodes == rrt.tree_nodes


def test_invalid_options_name_the_field():
    from workbench.peers.ompl_adapter import OmplOptions

    with pytest.raises(ValueError, match="simplifier='fast'"):
        OmplOptions(simplifier="fast")
    with pytest.raises(ValueError, match="budget_s=0"):
        OmplOptions(budget_s=0)


def test_bench_peers_writes_results_json_with_every_required_field(tmp_path):
    from workbench.cli import main

    out = tmp_path / "peers"
    code = main(["bench", "peers", "--runs", "2", "--out", str(out), "--time-limit", "2"])
    assert code == 0
    doc = json.loads((out / "results.json").read_text())
    assert doc["benchmark"] == "peers"
    for key in ("machine", "versions", "commit", "params"):
        assert key in doc
    assert doc["versions"]["ompl"] is not None
    names = [row["planner"] for row in doc["rows"]]
    expected_ompl = [
        "ompl:RRT",
        "ompl:RRTConnect",
        "ompl:RRTstar",
        "ompl:InformedRRTstar",
        "ompl:BITstar",
    ]
    assert set(expected_ompl) <= set(names)
    assert {"irrt", "rrt-connect", "rrt"} <= set(names)
    for row in doc["rows"]:
        missing = [k for k in REQUIRED_ROW_FIELDS if k not in row]
        assert not missing, (row["planner"], missing)
        assert row["runs"] == 2
    by_name = {row["planner"]: row for row in doc["rows"]}
    ompl_totals = [  # every OMPL row counts, its variants with options too
        row["total_time_median_s"]
        for n, row in by_name.items()
        if n.startswith("ompl:") and row["total_time_median_s"] is not None
    ]
    irrt = by_name["irrt"]
    if irrt["total_time_median_s"] is not None and ompl_totals:
        assert math.isclose(
            irrt["ratio_to_best_ompl"], irrt["total_time_median_s"] / min(ompl_totals)
        )
    assert (out / "results.md").read_text().count("ompl:") >= 5


def test_bench_peers_without_ompl_exits_2_with_the_install_hint(monkeypatch, capsys, tmp_path):
    import workbench.bench.peers as peers
    from workbench.cli import main

    monkeypatch.setattr(peers, "ompl_available", lambda: False)
    code = main(["bench", "peers", "--runs", "1", "--out", str(tmp_path / "x")])
    assert code == 2
    assert "install the peers extra: pip install .[peers]" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
