"""The compiled nearest-neighbour scan (workbench.kernel.nearest) against the planners' numpy
scan: the same node and the same distance bit for bit, hence the same plans."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from workbench import planners
from workbench.api import make_problem
from workbench.kernel.nearest import nearest
from workbench.planners._core import Nodes
from workbench.scene import random_scene
from workbench.world import arm_space


def test_the_nearest_of_three_hand_placed_nodes():
    x = np.array([[0.0, 0.0, 0.0], [3.0, 4.0, 0.0], [1.0, 1.0, 1.0]])
    i, d2 = nearest(x, 3, np.array([3.0, 4.0, 1.0]))
    assert (i, d2) == (1, 1.0)  # |(0, 0, 1)|^2


def test_a_tie_goes_to_the_first_node():
    x = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]])
    assert nearest(x, 3, np.zeros(2)) == (0, 1.0)


def test_only_the_first_n_rows_are_searched():
    x = np.array([[5.0, 5.0], [4.0, 4.0], [0.0, 0.0]])  # row 2: capacity beyond the tree
    assert nearest(x, 2, np.zeros(2))[0] == 1


@settings(max_examples=80, deadline=None)
@given(
    n=st.integers(1, 400),
    dim=st.sampled_from([2, 3, 6]),
    seed=st.integers(0, 2**32 - 1),
)
def test_the_compiled_scan_returns_the_numpy_scans_node_and_distance(n, dim, seed):
    rng = np.random.default_rng(seed)
    plain, compiled = Nodes(dim, np.ones(dim), capacity=4), Nodes(dim, np.ones(dim), capacity=4)
    compiled._scan = nearest
    pts = rng.uniform(-2 * np.pi, 2 * np.pi, (n, dim))
    pts[n // 2 :: 5] = pts[0]  # exact duplicates: the tie rule
    for k, x in enumerate(pts):
        plain.add(x, k - 1, 0.0, k)
        compiled.add(x, k - 1, 0.0, k)
    for q in np.vstack([rng.uniform(-7, 7, (25, dim)), pts[:2], pts[:1] + 1e-12]):
        i, d = compiled.nearest(q)
        j, e = plain._nearest_exact(q, n)  # the numpy scan, at every tree size
        assert i == j
        assert d == e  # bit for bit
        assert d == math.sqrt(float((pts[i] - q) @ (pts[i] - q)))


def test_the_arm_space_carries_the_scan_and_a_weighted_space_ignores_it():
    assert planners.Space([0.0], [1.0], weights=[2.0], nearest=nearest).nearest is None
    with pytest.raises(ValueError, match="nearest"):
        planners.Space([0.0], [1.0], nearest=3)


@pytest.mark.parametrize("planner", ["irrt", "rrt-connect", "rrt-star"])
def test_plans_with_the_compiled_scan_are_the_numpy_scans(planner):
    scene = random_scene(5)
    problem = make_problem(scene, np.random.default_rng(5))
    space = arm_space(problem.world.robot)
    assert space.nearest is nearest
    numpy_space = planners.Space(space.lower, space.upper)
    results = [
        planners.make_planner(planner, max_iterations=1500).plan(
            s, problem.world, problem.start, problem.goal, np.random.default_rng(3)
        )
        for s in (space, numpy_space)
    ]
    a, b = results
    assert a.status is b.status is planners.Status.SUCCESS
    assert np.array_equal(a.path, b.path)
    assert np.array_equal(a.tree.nodes, b.tree.nodes)
    assert np.array_equal(a.tree.parents, b.tree.parents)
