"""Property tests (hypothesis, derandomized) in 2-D/3-D point spaces: valid paths, same seed
gives the same result bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from planning_checks import assert_same_result, assert_valid_plan

from workbench.planners import PLANNERS, Status, make_planner
from workbench.planners._core import Nodes
from workbench.world.points import PointWorld

SETTINGS = settings(
    max_examples=12, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)


@st.composite
def problems(draw):
    dim = draw(st.sampled_from([2, 3]))
    k = draw(st.integers(0, 5))
    centers = draw(
        st.lists(st.lists(st.floats(20, 80), min_size=dim, max_size=dim), min_size=k, max_size=k)
    )
    radii = draw(st.lists(st.floats(3, 12), min_size=k, max_size=k))
    start = np.full(dim, 4.0)
    goal = np.full(dim, 96.0)
    world = PointWorld(
        [0] * dim, [100] * dim, disc_centers=centers, disc_radii=radii, resolution=0.5
    )
    seed = draw(st.integers(0, 2**31))
    name = draw(st.sampled_from(sorted(PLANNERS)))
    return world, start, goal, seed, name


@SETTINGS
@given(problems())
def test_every_returned_path_is_valid(problem):
    world, start, goal, seed, name = problem
    res = make_planner(name, step=8.0, max_iterations=3000).plan(
        world.space, world, start, goal, np.random.default_rng(seed)
    )
    if res.status is Status.SUCCESS:
        assert_valid_plan(res, world, start, goal)
    else:
        assert res.status is Status.BUDGET_EXHAUSTED and res.path.shape == (0, start.size)


@SETTINGS
@given(problems())
def test_same_seed_same_result(problem):
    world, start, goal, seed, name = problem
    opts = {"step": 8.0, "max_iterations": 600}
    if name in ("rrt-star", "rrt-star-connect", "informed-rrt-star"):
        opts.update(mode="budget", max_samples=300)
    r1 = make_planner(name, **opts).plan(
        world.space, world, start, goal, np.random.default_rng(seed)
    )
    r2 = make_planner(name, **opts).plan(
        world.space, world, start, goal, np.random.default_rng(seed)
    )
    assert_same_result(r1, r2)


def test_tree_edges_are_collision_free():
    world = PointWorld([0, 0], [100, 100], disc_centers=[[50, 50]], disc_radii=[20], resolution=0.5)
    res = make_planner("irrt", step=8.0).plan(
        world.space, world, np.array([5.0, 5.0]), np.array([95.0, 95.0]), np.random.default_rng(0)
    )
    for a, b in res.tree.edges():
        assert world.is_motion_valid(a, b)


@settings(max_examples=30, derandomize=True, deadline=None)
@given(st.integers(1, 3000), st.integers(0, 2**31), st.booleans())
def test_nearest_agrees_with_the_plain_scan(n, seed, weighted):
    # the screened query must return the node (and distance) of the exact ||y - q||^2 scan,
    # across array growth, with and without metric weights; duplicates test the tie rule
    rng = np.random.default_rng(seed)
    d = 6
    w = rng.uniform(0.5, 2.0, d) if weighted else np.ones(d)
    t = Nodes(d, w, capacity=4)
    pts = rng.uniform(-2 * np.pi, 2 * np.pi, (n, d))
    pts[n // 2 :: 7] = pts[0]  # exact duplicates of node 0
    for k, x in enumerate(pts):
        t.add(x, k - 1, 0.0, k)
    queries = np.vstack([rng.uniform(-7, 7, (20, d)), pts[:3], pts[:1] + 1e-9])
    for q in queries:
        diff = (pts - q) * w
        d2 = np.einsum("ij,ij->i", diff, diff)
        i, dist = t.nearest(q)
        assert i == int(np.argmin(d2))
        assert dist == pytest.approx(np.sqrt(d2.min()), rel=1e-12, abs=1e-15)
