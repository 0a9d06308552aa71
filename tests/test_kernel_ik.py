"""The compiled IK (workbench.kernel.ik) against its plain-Python reference (workbench.robot.ik):
the same solutions bit for bit, and the two CPython functions it re-implements (math.hypot,
float ** 2) as CPython computes them."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from workbench.kernel import ik as compiled
from workbench.robot import CAMERA, TOOL0, UR3
from workbench.robot.ik import (
    nearest_within_limits,
    solve_ik,
    solve_ik_within_limits,
)


@pytest.fixture(scope="module")
def robot() -> UR3:
    return UR3()


def _bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64).view(np.int64)


def _reference(base_M_tool0, q_ref, robot) -> np.ndarray:
    rows = [
        s
        for q in solve_ik(base_M_tool0)
        if (s := nearest_within_limits(q, q_ref, robot.lower, robot.upper)) is not None
    ]
    return np.array(rows).reshape(-1, 6)


finite = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False)


@settings(max_examples=2000, deadline=None)
@given(finite, finite)
def test_hypot_is_cpythons_bit_for_bit(x, y):
    assert compiled._py_hypot(x, y) == math.hypot(x, y)


def test_hypot_matches_cpython_where_libm_does_not():
    # 1 in ~200 pairs: libm's hypot rounds these differently from CPython's vector_norm
    rng = np.random.default_rng(0)
    pairs = rng.uniform(-0.7, 0.7, size=(20000, 2))
    ours = np.array([compiled._py_hypot(x, y) for x, y in pairs])
    expected = np.array([math.hypot(x, y) for x, y in pairs])
    assert np.array_equal(ours, expected)
    assert math.hypot(0.0, 0.0) == compiled._py_hypot(0.0, -0.0) == 0.0
    assert compiled._py_hypot(5e-324, 5e-324) == math.hypot(5e-324, 5e-324)  # subnormal


@pytest.mark.parametrize("frame", [TOOL0, CAMERA])
def test_compiled_solutions_equal_the_reference_on_random_poses(robot, frame):
    rng = np.random.default_rng(11 if frame == TOOL0 else 12)
    rows = 0
    for trial in range(3000):
        q = rng.uniform(robot.lower, robot.upper)
        if trial % 4 == 0:
            q[4] = rng.choice([0.0, 1e-12, np.pi, -np.pi])  # wrist singular: q6 from the caller
        target = robot.frame_pose(q, frame)
        if trial % 9 == 0:
            target[:3, 3] *= rng.uniform(0.5, 3.0)  # some out of reach
        base_M_tool0 = robot._base_M_tool0(target, frame)
        q_ref = rng.uniform(robot.lower, robot.upper)
        expected = _reference(base_M_tool0, q_ref, robot)
        got = solve_ik_within_limits(base_M_tool0, q_ref, robot.lower, robot.upper)
        assert got.shape == expected.shape
        assert np.array_equal(_bits(got), _bits(expected))
        rows += len(got)
    assert rows > 3000  # most poses have several solutions within the limits


def test_ik_within_limits_equals_its_reference_order_included(robot):
    rng = np.random.default_rng(5)
    for q in rng.uniform(robot.lower, robot.upper, size=(300, 6)):
        target = robot.frame_pose(q, CAMERA)
        q_ref = q + rng.normal(0.0, 0.3, 6)
        got = robot.ik_within_limits(target, q_ref, CAMERA)
        expected = robot._ik_within_limits_reference(target, q_ref, CAMERA)
        assert np.array_equal(_bits(got), _bits(expected))


def test_repeats_within_tolerance_mod_two_pi_are_kept_once():
    base = np.array([0.1, -0.2, 0.3, -0.4, 0.5, -0.6])
    other = base + np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1e-3])  # differs: kept
    solutions = np.zeros((8, 6))
    solutions[:5] = [base, base + 1e-10, other, base - 2 * np.pi, other + 1e-12]
    out = np.empty((5, 6))
    wide = np.full(6, 10.0)
    kept = compiled.unique_within_limits(solutions, 5, np.zeros(6), -wide, wide, 1e-9, out)
    assert kept == 2  # rows 0 and 2; 1, 3 repeat row 0 and 4 repeats row 2
    for row, q in zip(out[:2], (base, other), strict=True):  # each as the reference shifts it
        np.testing.assert_array_equal(row, nearest_within_limits(q, np.zeros(6), -wide, wide))


def test_a_joint_without_an_equivalent_in_its_limits_drops_the_solution():
    solutions = np.zeros((8, 6))
    solutions[0] = [0.0, 0.0, 0.0, 0.0, 0.0, 3.0]
    solutions[1] = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
    lower, upper = np.full(6, -2.0), np.full(6, 2.0)  # 3.0 - 2 pi = -3.28: outside too
    out = np.empty((2, 6))
    assert compiled.unique_within_limits(solutions, 2, np.zeros(6), lower, upper, 1e-9, out) == 1
    shifted = nearest_within_limits(solutions[1], np.zeros(6), lower, upper)
    np.testing.assert_array_equal(out[0], shifted)
    assert nearest_within_limits(solutions[0], np.zeros(6), lower, upper) is None


def test_out_of_reach_has_no_solution():
    far = np.eye(4)
    far[:3, 3] = [1.0, 0.0, 0.3]
    limits = np.full(6, 7.0)
    assert solve_ik_within_limits(far, np.zeros(6), -limits, limits).shape == (0, 6)
