"""The compiled B-spline curve (workbench.smoothing.spline, workbench.kernel.spline) against
scipy.interpolate.BSpline, its reference, and against hand-computed curves."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import BSpline

from workbench.smoothing.bspline import bspline_curve, clamped_knots
from workbench.smoothing.spline import BSplineCurve

SETTINGS = settings(max_examples=200, derandomize=True, deadline=None)


def test_degree_one_is_linear_interpolation():
    curve = BSplineCurve(np.array([0.0, 0.0, 1.0, 1.0]), np.array([[0.0], [2.0]]), 1)
    np.testing.assert_array_equal(curve(np.array([0.0, 0.25, 1.0])), [[0.0], [0.5], [2.0]])


def test_cubic_without_interior_knots_is_the_bezier_curve():
    c = np.array([[0.0, 1.0], [1.0, 3.0], [2.0, -1.0], [4.0, 0.0]])
    curve = BSplineCurve(np.r_[np.zeros(4), np.ones(4)], c, 3)
    # Bernstein weights at 1/2: (1, 3, 3, 1) / 8
    np.testing.assert_allclose(curve(np.array([0.5]))[0], (c[0] + 3 * c[1] + 3 * c[2] + c[3]) / 8)


def test_nan_outside_the_knot_range_and_at_nan():
    curve = bspline_curve(np.array([[0.0], [1.0], [3.0], [2.0], [5.0]]))
    out = curve(np.array([-1e-12, 1.0 + 1e-12, np.nan, 0.0, 1.0]))
    assert np.isnan(out[:3]).all()
    np.testing.assert_array_equal(out[3:, 0], [0.0, 5.0])  # clamped: the end control points


@st.composite
def curves(draw):
    """Control points (p, d) with, at times, repeated points (repeated interior knots) and knots
    rounded to tenths (several repeated knots), and parameters inside, at and outside the knots."""
    p = draw(st.integers(2, 25))
    d = draw(st.integers(1, 7))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    control = rng.normal(size=(p, d))
    if draw(st.booleans()):
        control[p // 2] = control[p // 2 - 1]
    k = min(3, p - 1)
    t = clamped_knots(control, k)
    if draw(st.booleans()):
        t = np.round(t, 1)
    x = np.concatenate([rng.uniform(-0.05, 1.05, 40), np.sort(rng.uniform(0, 1, 20)), t, [np.nan]])
    return t, control, k, x


@SETTINGS
@given(curves())
def test_every_value_is_scipys_bit_for_bit(case):
    t, control, k, x = case
    ours = BSplineCurve(t, control, k)(x)
    ref = BSpline(t, control, k, extrapolate=False)(x)
    np.testing.assert_array_equal(ours, ref)
    np.testing.assert_array_equal(np.signbit(ours), np.signbit(ref))  # -0.0 too


def test_smoothing_a_plan_does_not_import_scipy_interpolate():
    # why the curve is ours: that import is a tenth of a `workbench pick` from the shell
    script = textwrap.dedent(
        """
        import sys
        from workbench import api
        from workbench.scene import random_scene
        from workbench.server.warm import WARM_UP_SEED
        result = api.plan(random_scene(WARM_UP_SEED), "irrt", seed=WARM_UP_SEED)
        # a curve was built: more than two control points, and it was kept (no fall-back)
        curve = result.shortcut_path.shape[0] > 2 and not result.stats["smoothing_fell_back"]
        print(result.success and curve, "scipy.interpolate" in sys.modules)
        """
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["True", "False"]


def test_results_are_shaped_as_scipys():
    control = np.array([[0.0, 1.0], [1.0, 3.0], [2.0, -1.0], [4.0, 0.0], [5.0, 2.0]])
    ours, ref = bspline_curve(control), BSpline(clamped_knots(control, 3), control, 3)
    for x in (0.3, np.array([0.3]), np.linspace(0, 1, 6).reshape(2, 3)):
        assert ours(x).shape == ref(x).shape


def test_to_scipy_gives_the_same_curve_with_scipys_methods():
    control = np.array([[0.0, 1.0], [1.0, 3.0], [2.0, -1.0], [4.0, 0.0], [5.0, 2.0]])
    curve = bspline_curve(control)
    x = np.linspace(0.0, 1.0, 11)
    np.testing.assert_array_equal(curve.to_scipy()(x), curve(x))
    assert curve.to_scipy().derivative()(x).shape == (11, 2)
