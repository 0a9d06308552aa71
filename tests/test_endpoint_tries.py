"""X_end candidates sharing one planner budget (`workbench.api.solve`, endpoint_tries)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from workbench.api import make_problem, plan, solve, try_share
from workbench.endpoint import EndpointOptions
from workbench.planners import make_options
from workbench.scene import random_scene
from workbench.smoothing import SmoothingOptions

# random_scene(129)'s first X_end lies where neither IRRT nor RRT-Connect reaches it within
# 20k iterations from any of 4 seeds, in either direction (found by the 300-scene survey).
UNREACHED = 129


@pytest.fixture(scope="module")
def scene():
    return random_scene(UNREACHED)


def test_the_budget_is_split_among_the_candidates_and_never_exceeded(scene):
    # 7 iterations over 3 candidates: shares ceil(7/3) = 3, ceil(4/2) = 2, 2. No candidate is
    # within two steps of the start, so no try of 3 or fewer iterations can reach it.
    result = plan(scene, "irrt", seed=3, max_iterations=7, endpoint_tries=3, try_growth=1)
    assert result.status == "budget_exhausted"
    assert result.stats["iterations"] == 7
    assert result.stats["endpoint_tries"] == 3


def test_each_try_aims_at_its_own_candidate(scene):
    options = EndpointOptions(endpoint_tries=3, try_growth=1.0)
    problem = make_problem(scene, np.random.default_rng(3), endpoint_options=options)
    options = make_options("irrt", max_iterations=6)
    result = solve(problem, "irrt", options, SmoothingOptions(), np.random.default_rng(3))
    goals = [problem.endpoints[k].q for k in range(3)]
    assert all(np.linalg.norm(g - problem.start) > 2 * options.step for g in goals)
    assert len({tuple(g) for g in goals}) == 3
    np.testing.assert_array_equal(result.goal, goals[2])


def test_every_planner_meets_the_same_candidates(scene):
    a = make_problem(scene, np.random.default_rng(5))
    b = make_problem(scene, np.random.default_rng(5))
    solve(
        a,
        "rrt",
        make_options("rrt", max_iterations=3),
        SmoothingOptions(),
        np.random.default_rng(1),
    )
    np.testing.assert_array_equal(a.endpoints[1].q, b.endpoints[1].q)
    np.testing.assert_array_equal(a.endpoints[2].q, b.endpoints[2].q)


def test_a_later_candidate_is_reached_when_the_first_is_not(scene):
    # The survey that chose this scene used coal; the kernel's padded spheres reach none of
    # its candidates within the budget, so this behaviour is shown with coal.
    alone = plan(scene, "irrt", seed=UNREACHED, endpoint_tries=1, checker="coal")
    shared = plan(scene, "irrt", seed=UNREACHED, endpoint_tries=3, checker="coal")
    assert alone.status == "budget_exhausted"
    assert shared.status == "success"
    assert shared.stats["endpoint_tries"] >= 2
    assert shared.stats["iterations"] <= make_options("irrt").max_iterations
    np.testing.assert_array_equal(shared.smoothed_path[-1], shared.goal)
    assert not np.array_equal(shared.goal, alone.goal)


def test_progress_of_later_tries_continues_the_earlier_counts(scene):
    snaps = []
    plan(
        scene,
        "irrt",
        seed=3,
        max_iterations=30,
        endpoint_tries=3,
        try_growth=1,
        callback=snaps.append,
        callback_every=1,
    )
    iterations = [p.iteration for p in snaps]
    assert iterations == list(range(1, 31))
    sent = 0
    roots = 0
    for p in snaps:
        for k, parent in enumerate(p.new_parents):
            assert parent < sent + k  # a parent is drawn before its child
            roots += parent < 0
        sent += len(p.new_nodes)
    assert sent == snaps[-1].tree_nodes
    assert roots == 3  # one tree per candidate


def test_bad_endpoint_tries_names_the_option():
    with pytest.raises(ValueError, match="endpoint_tries"):
        EndpointOptions(endpoint_tries=0)


def test_an_even_split_rounds_each_share_up():
    # growth 1: ceil(7/3) = 3, then ceil(4/2) = 2, then 2
    assert [try_share(7, 3, 1.0), try_share(4, 2, 1.0), try_share(2, 1, 1.0)] == [3, 2, 2]


def test_the_first_geometric_share_is_the_budget_over_the_series():
    # 1 + 1.25 + ... + 1.25^15 = (1.25^16 - 1) / 0.25 = (35.52713679 - 1) / 0.25 = 138.1085;
    # 20000 / 138.1085 = 144.81, rounded up
    assert try_share(20000, 16, 1.25) == 145


def test_the_last_try_gets_all_that_is_left():
    assert try_share(1234, 1, 1.25) == 1234


@given(
    st.integers(min_value=1, max_value=100_000),
    st.integers(min_value=1, max_value=40),
    st.floats(min_value=1.0, max_value=3.0),
)
def test_the_shares_spend_the_whole_budget_and_never_more(budget, tries, growth):
    left = budget
    for n in range(tries, 0, -1):
        share = try_share(left, n, growth)
        assert 0 <= share <= left
        left -= share
    assert left == 0


def test_a_try_growth_below_one_names_the_option():
    with pytest.raises(ValueError, match="try_growth"):
        EndpointOptions(try_growth=0.9)
