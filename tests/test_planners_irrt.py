"""IRRT components: eqs. 1-4 and the density reduction, with hand-worked expectations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from planning_checks import MAZE_GOAL, MAZE_START, assert_valid_plan, discs_world, maze_2d

from workbench.planners import (
    IRRT,
    IRRTOptions,
    adaptive_p_out,
    density_accepts,
    irrt_ellipsoid,
    make_planner,
)
from workbench.planners._core import Nodes
from workbench.planners.irrt import _SampleStream
from workbench.planners.space import Space
from workbench.world.points import PointWorld

# eq. 4 with D = 100, lambda = 1.25, theta = 2: lambda^theta = 1.5625
# alpha = 10: beta = 100 / 15.625 = 6.4, ln(7.4) = 2.00148000021, P = 0.05 + 0.45 / 2.00148
P_ALPHA10 = 0.05 + 0.45 / 2.0014800002101243


def test_p_out_at_hand_computed_alpha():
    p = adaptive_p_out(10, 100.0, p_min=0.05, p_max=0.5, lam=1.25, theta=2)
    assert p == pytest.approx(P_ALPHA10, abs=1e-12)
    assert p == pytest.approx(0.274834, abs=1e-6)


def test_p_out_without_collisions_is_p_min():
    # [decision] alpha = 0: beta = inf, P_out = P_min
    assert adaptive_p_out(0, 100.0, p_min=0.05, p_max=0.5, lam=1.25, theta=2) == 0.05


def test_p_out_is_clamped_to_p_max():
    # alpha = 50: beta = 100 / 78.125 = 1.28 < e - 1, ln(2.28) = 0.8242, 0.05 + 0.546 > 0.5
    assert adaptive_p_out(50, 100.0, p_min=0.05, p_max=0.5, lam=1.25, theta=2) == 0.5


def test_p_out_rises_with_alpha():
    ps = [adaptive_p_out(a, 100.0, p_min=0.05, p_max=0.5, lam=1.25, theta=2) for a in range(60)]
    assert all(b >= a for a, b in zip(ps, ps[1:], strict=False))


def test_ellipsoid_axes_follow_the_decision():
    # start (0,0), goal (10,0): c = 5, a = 5 sqrt(1.25), b = gamma c = 2.5
    ell = irrt_ellipsoid(np.zeros(2), np.array([10.0, 0.0]), 0.5)
    assert ell.c == pytest.approx(5.0)
    assert ell.a == pytest.approx(5.0 * math.sqrt(1.25))
    assert ell.b == pytest.approx(2.5)


@pytest.mark.parametrize("dim", [2, 3, 6])
def test_every_ellipsoid_sample_satisfies_eq1(dim):
    rng = np.random.default_rng(3)
    s, g = rng.uniform(-1, 1, dim), rng.uniform(-1, 1, dim)
    ell = irrt_ellipsoid(s, g, 0.5)
    for _ in range(2000):
        x = ell.sample(rng)
        assert np.linalg.norm(x - s) + np.linalg.norm(x - g) <= 2 * ell.a * (1 + 1e-12)


def _dkw_epsilon(n: int, alpha: float) -> float:
    """Dvoretzky-Kiefer-Wolfowitz (Massart's constant): P(sup|F_n - F| > eps) <= 2 exp(-2 n
    eps^2), so eps = sqrt(ln(2 / alpha) / (2 n)) bounds the KS distance with prob. 1 - alpha."""
    return math.sqrt(math.log(2.0 / alpha) / (2.0 * n))


def _ks_uniform(u: np.ndarray) -> float:
    u = np.sort(u)
    n = u.size
    i = np.arange(1, n + 1)
    return float(max(np.max(i / n - u), np.max(u - (i - 1) / n)))


@pytest.mark.parametrize("dim", [2, 3, 6])
def test_ellipsoid_radial_distribution_is_uniform_in_volume(dim):
    # Uniform in the ellipsoid <=> its image in the unit ball (L^-1 C^T (x - centre)) is
    # uniform, whose radius has P(r <= s) = s^d: so r^d ~ U(0, 1).
    rng = np.random.default_rng(11)
    s, g = np.zeros(dim), np.ones(dim)
    ell = irrt_ellipsoid(s, g, 0.5)
    n = 4000
    x = np.array([ell.sample(rng) for _ in range(n)])
    r = np.linalg.norm(ell.to_unit_ball(x), axis=1)
    assert np.all(r <= 1 + 1e-12)
    assert _ks_uniform(r**dim) <= _dkw_epsilon(n, 1e-3)


def test_radial_test_detects_a_non_uniform_radius():
    # negative control: radius u instead of u^(1/d) puts too much mass at the centre
    rng = np.random.default_rng(11)
    n, dim = 4000, 3
    r = rng.random(n)
    assert _ks_uniform(r**dim) > _dkw_epsilon(n, 1e-3)


def test_batched_stream_inside_samples_are_uniform_and_in_bounds():
    rng = np.random.default_rng(5)
    space = Space([-10, -10, -10], [10, 10, 10])
    ell = irrt_ellipsoid(np.array([-5.0, 0, 0]), np.array([5.0, 0, 0]), 0.5)
    st = _SampleStream(rng, space, ell, 100)
    x = np.array([st.inside() for _ in range(3000)])
    r = np.linalg.norm(ell.to_unit_ball(x), axis=1)
    assert np.all(r <= 1 + 1e-12)
    assert _ks_uniform(r**3) <= _dkw_epsilon(3000, 1e-3)


def test_outside_samples_are_outside_the_ellipsoid():
    rng = np.random.default_rng(5)
    space = Space([-10, -10], [10, 10])
    ell = irrt_ellipsoid(np.array([-5.0, 0]), np.array([5.0, 0]), 0.5)
    st = _SampleStream(rng, space, ell, 100)
    for _ in range(1000):
        assert not ell.contains(st.outside())


def test_density_reduction_rejects_when_another_node_is_nearer():
    # tree (0,0) -> (10,0) and (10,10); X_near = (0,0), X_new = (7.4, 6.7): nearest is (10,10)
    t = Nodes(2, np.ones(2))
    t.add(np.array([0.0, 0.0]), -1, 0.0, 0)
    t.add(np.array([10.0, 0.0]), 0, 0.0, 1)
    t.add(np.array([10.0, 10.0]), 1, 0.0, 2)
    assert not density_accepts(t, 0, np.array([7.4, 6.7]))


def test_density_reduction_accepts_when_the_parent_is_nearest():
    t = Nodes(2, np.ones(2))
    t.add(np.array([0.0, 0.0]), -1, 0.0, 0)
    t.add(np.array([10.0, 10.0]), 0, 0.0, 1)
    assert density_accepts(t, 1, np.array([12.0, 10.0]))


def test_density_reduction_never_fires_after_exact_steering():
    # Finding: with X_near the nearest node to X_rand and X_new on the segment at distance
    # `step`, every node y has ||y - X_new|| >= ||y - X_rand|| - ||X_rand - X_new||
    # >= R - (R - step) = step = ||X_near - X_new|| (triangle inequality, any norm), so the
    # rule of section 2.3 as specified keeps every X_new. The test pins that down.
    w = maze_2d()
    res = make_planner("irrt", step=5.0).plan(
        w.space, w, MAZE_START, MAZE_GOAL, np.random.default_rng(2)
    )
    assert res.success and res.stats.iterations > 500
    assert res.stats.density_rejected == 0


def test_p_out_trace_reflects_collisions():
    w = maze_2d()
    res = IRRT(IRRTOptions(step=5.0)).plan(
        w.space, w, MAZE_START, MAZE_GOAL, np.random.default_rng(0)
    )
    assert_valid_plan(res, w, MAZE_START, MAZE_GOAL)
    tr = res.stats.p_out_trace
    assert tr.size == res.stats.iterations
    assert tr[0] == 0.05 and tr.max() <= 0.5 and tr.max() > 0.05
    assert res.stats.colliding_samples == res.tree.collided.shape[0] > 0


def test_fixed_p_out_mode_keeps_p_out():
    w = maze_2d()
    res = make_planner("irrt", step=5.0, adaptive=False, p_out=0.3).plan(
        w.space, w, MAZE_START, MAZE_GOAL, np.random.default_rng(0)
    )
    assert np.all(res.stats.p_out_trace == 0.3)


@pytest.mark.parametrize(
    "switches",
    [
        {"ellipsoid": False},
        {"adaptive": False},
        {"density_reduction": False},
        {"density_before_collision": True},
    ],
)
def test_ablations_still_solve_the_maze(switches):
    w = maze_2d()
    res = make_planner("irrt", step=5.0, **switches).plan(
        w.space, w, MAZE_START, MAZE_GOAL, np.random.default_rng(1)
    )
    assert_valid_plan(res, w, MAZE_START, MAZE_GOAL)


def test_goal_sample_share_matches_p_goal():
    # P > p_goal = 0.9 draws the goal: about 10 % of samples (binomial, 4 sigma)
    w = discs_world(2)
    res = make_planner("irrt", step=0.5, max_iterations=4000).plan(
        w.space, w, np.array([5.0, 5.0]), np.array([95.0, 95.0]), np.random.default_rng(4)
    )
    n = res.stats.samples
    assert abs(res.stats.goal_samples - 0.1 * n) <= 4 * math.sqrt(n * 0.09)


def test_fixed_steering_lands_past_a_near_sample_by_the_full_step():
    # free 100 x 100 box, start (50, 50), goal (90, 50), step 5: the first node is at exactly
    # `step` from the start whatever the sample, as the paper's fixed step says
    free = PointWorld([0, 0], [100, 100], resolution=0.5)
    res = make_planner("irrt", step=5.0, steer="fixed", max_iterations=1).plan(
        free.space, free, np.array([50.0, 50.0]), np.array([90.0, 50.0]), np.random.default_rng(0)
    )
    assert res.tree.nodes.shape[0] == 2
    assert np.linalg.norm(res.tree.nodes[1] - res.tree.nodes[0]) == pytest.approx(5.0)


def test_density_reduction_rejects_with_the_papers_fixed_step():
    # with X_new past X_rand (fixed step) another node can be nearer X_new than X_near: the
    # rule of section 2.3 then fires (Fig. 5b), unlike with clamped steering (test above)
    w = maze_2d()
    res = make_planner("irrt", step=5.0, steer="fixed").plan(
        w.space, w, MAZE_START, MAZE_GOAL, np.random.default_rng(2)
    )
    assert_valid_plan(res, w, MAZE_START, MAZE_GOAL)
    assert res.stats.density_rejected > 0


def test_density_reduction_never_fires_with_clamped_steering_seeds():
    # the rule's query runs here although IRRT skips it by default under clamped steering
    class IRRTAlwaysQuerying(IRRT):
        skip_futile_density = False

    w = maze_2d()
    for seed in range(3):
        res = IRRTAlwaysQuerying(IRRTOptions(step=5.0, steer="clamped")).plan(
            w.space, w, MAZE_START, MAZE_GOAL, np.random.default_rng(seed)
        )
        assert res.success and res.stats.density_rejected == 0


def test_an_edge_found_colliding_is_not_checked_again():
    # the goal is sampled 10 % of the time; while its nearest node is unchanged the same
    # X_near -> X_new edge would be checked again: it is remembered instead (still alpha += 1)
    w = maze_2d()
    failed: list[bytes] = []

    class Recording:
        def is_state_valid(self, x):
            return w.is_state_valid(x)

        def is_motion_valid(self, a, b):
            ok = w.is_motion_valid(a, b)
            if not ok:
                failed.append(np.concatenate([a, b]).tobytes())
            return ok

    res = make_planner("irrt", step=5.0).plan(
        w.space, Recording(), MAZE_START, MAZE_GOAL, np.random.default_rng(0)
    )
    assert res.success
    assert len(failed) == len(set(failed))
    # every colliding sample is still counted, so there are more than edges found colliding
    # (which also include the failed goal connections, not counted in alpha)
    assert res.stats.colliding_samples > len(failed)
