"""No false successes in point spaces (issue 12): hostile 2-D and 3-D scenes (thin walls with
a small hole, tiny discs, wide bounds), every planner, small budgets; every path a planner
returns (raw, shortcut, smoothed) is checked by the independent exact reference of
`tests/exact_geometry.py`.

The default run has HOSTILE_EXAMPLES = 80 examples per dimension (fast); the acceptance run
of issue 12 sets it higher, e.g. `HOSTILE_EXAMPLES=1000` (2000 runs in all):
    HOSTILE_EXAMPLES=1000 .venv/bin/pytest -q tests/test_points_hostile.py -k property
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from exact_geometry import first_hit, segment_meets_ball, segment_meets_box
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from workbench.planners import PLANNERS
from workbench.points_api import plan_points
from workbench.scene.model import AlignedBox, Disc, PointScene
from workbench.scene.validate import SceneError, validate_point_scene

EXAMPLES = int(os.environ.get("HOSTILE_EXAMPLES", "80"))
SETTINGS = settings(
    max_examples=EXAMPLES,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)


# -- the reference itself, on hand-worked cases -----------------------------------------------


@pytest.mark.parametrize(
    ("a", "b", "hit"),
    [
        ((0, 2), (10, 2), True),  # tangent to the circle (centre (5, 1), r 1) at (5, 2)
        ((0, 2.001), (10, 2.001), False),
        ((0, 0), (4.0, 1.0), True),  # ends at (4, 1), on the circle
        ((5, 1), (5, 1), True),  # a point at the centre
        ((7, 7), (8, 8), False),
    ],
)
def test_reference_segment_disc(a, b, hit):
    assert segment_meets_ball(a, b, (5.0, 1.0), 1.0) is hit


@pytest.mark.parametrize(
    ("a", "b", "hit"),
    [
        ((0, 0), (2, 2), True),  # through the corner (1, 1) of [1, 2]^2
        ((0, 1.0), (3, 1.0), True),  # along the lower face
        ((0, 0.99), (3, 0.99), False),
        ((0, 2.5), (2.5, 0), True),  # x + y = 2.5 passes (1.25, 1.25), inside [1, 2]^2
        ((0, 3.5), (3.5, 0), True),  # x + y = 3.5 cuts it
        ((0, 4.0), (4.0, 0), True),  # x + y = 4 touches the corner (2, 2)
        ((0, 4.01), (4.01, 0), False),
    ],
)
def test_reference_segment_box_2d(a, b, hit):
    assert segment_meets_box(a, b, (1.0, 1.0), (2.0, 2.0)) is hit


def test_reference_segment_box_3d_skew_miss_and_hit():
    lo, hi = (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)
    # passes over the edge x = 1, z = 1 at height 1.1: misses (only a cross-product axis shows it)
    assert not segment_meets_box((2.0, 0.5, 0.0), (0.0, 0.5, 2.4), lo, hi)
    assert segment_meets_box((2.0, 0.5, 0.0), (0.0, 0.5, 2.0), lo, hi)  # through (1, 0.5, 1)


# -- hostile scenes ----------------------------------------------------------------------------


@st.composite
def hostile_scenes(draw, dim: int) -> PointScene:
    scale = 10.0 ** draw(st.integers(-2, 6))
    offset = draw(st.sampled_from([0.0, 0.0, 3.0])) * scale
    lo, hi = offset - scale, offset + scale
    bounds = tuple((lo, hi) for _ in range(dim))
    boxes = []
    thickness = scale * 10.0 ** draw(st.integers(-7, -2))
    wall_at = offset + draw(st.floats(-0.5, 0.5)) * scale
    hole = draw(st.sampled_from([True, True, True, False]))  # a closed wall: no way through
    hole_at = [offset + draw(st.floats(-0.8, 0.8)) * scale for _ in range(dim - 1)]
    hole_half = scale * 10.0 ** draw(st.floats(-2.5, -0.7))
    if hole:
        # the wall x in [wall_at, wall_at + thickness] minus a square hole: 2 (2-D) or 4 (3-D)
        # boxes around it
        for k in range(dim - 1):
            for side in (-1, 1):
                bmin = [wall_at] + [lo] * (dim - 1)
                bmax = [wall_at + thickness] + [hi] * (dim - 1)
                if side < 0:
                    bmax[k + 1] = hole_at[k] - hole_half
                else:
                    bmin[k + 1] = hole_at[k] + hole_half
                for j in range(k):  # later slabs only span the hole's rows already cut
                    bmin[j + 1] = hole_at[j] - hole_half
                    bmax[j + 1] = hole_at[j] + hole_half
                if all(a < b for a, b in zip(bmin, bmax, strict=True)):
                    boxes.append(AlignedBox(min=tuple(bmin), max=tuple(bmax)))
    else:
        boxes.append(
            AlignedBox(
                min=(wall_at,) + (lo,) * (dim - 1), max=(wall_at + thickness,) + (hi,) * (dim - 1)
            )
        )
    n_discs = draw(st.integers(0, 40))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    centers = rng.uniform(lo, hi, (n_discs, dim))
    radii = scale * 10.0 ** rng.uniform(-6, -1.3, n_discs)
    discs = tuple(
        Disc(center=tuple(c), radius=float(r)) for c, r in zip(centers, radii, strict=True)
    )
    start = (lo + 0.05 * scale,) + tuple(rng.uniform(lo, hi, dim - 1))
    goal = (hi - 0.05 * scale,) + tuple(rng.uniform(lo, hi, dim - 1))
    scene = PointScene(
        name="hostile",
        units="u",
        bounds=bounds,
        start=start,
        goal=goal,
        obstacles=discs,
        boxes=tuple(boxes),
    )
    try:
        return validate_point_scene(scene)
    except SceneError:
        assume(False)  # start or goal inside an obstacle
        raise


def _assert_no_false_success(scene: PointScene, planner: str, seed: int, direct: bool):
    result = plan_points(
        scene, planner=planner, seed=seed, max_iterations=800 * (scene.dim - 1), try_direct=direct
    )
    if not result.success:
        return
    discs = [(o.center, o.radius) for o in scene.obstacles]
    boxes = [(b.min, b.max) for b in scene.boxes]
    for name in ("path", "shortcut_path", "smoothed_path"):
        path = getattr(result, name)
        assert path.shape[0] >= 1
        hit = first_hit(path, scene.bounds, discs, boxes)
        assert hit is None, f"{planner}: the returned {name} is not free: {hit}"


@SETTINGS
@given(
    hostile_scenes(2),
    st.sampled_from(sorted(PLANNERS)),
    st.integers(0, 2**31),
    st.booleans(),
)
def test_property_no_false_success_2d(scene, planner, seed, direct):
    _assert_no_false_success(scene, planner, seed, direct)


@SETTINGS
@given(
    hostile_scenes(3),
    st.sampled_from(sorted(PLANNERS)),
    st.integers(0, 2**31),
    st.booleans(),
)
def test_property_no_false_success_3d(scene, planner, seed, direct):
    _assert_no_false_success(scene, planner, seed, direct)


def test_closed_wall_is_never_crossed_by_any_planner():
    # a 0.3 mm wall cutting the 100 mm square in two (issue 12): no planner may succeed
    scene = PointScene(
        name="wall",
        units="mm",
        bounds=((0.0, 100.0), (0.0, 100.0)),
        start=(10.0, 50.0),
        goal=(90.0, 50.0),
        boxes=(AlignedBox(min=(50.0, 0.0), max=(50.3, 100.0)),),
    )
    for planner in sorted(PLANNERS):
        for seed in range(3):
            result = plan_points(scene, planner=planner, seed=seed, max_iterations=500)
            assert result.status == "budget_exhausted", (planner, seed)
