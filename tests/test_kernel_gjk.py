"""The compiled GJK distances (workbench.kernel.gjk) against hand-computed cases and coal."""

from __future__ import annotations

import coal
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from workbench.kernel import gjk
from workbench.kernel.geometry import CAPSULE, RECORD, SPHERE

KINDS = ("sphere", "capsule", "box", "cylinder")


def sphere_row(centre, radius):
    row = np.zeros(RECORD)
    row[0], row[1:4], row[7] = SPHERE, centre, radius
    return row


def capsule_row(a, b, radius):
    row = np.zeros(RECORD)
    row[0], row[1:4], row[4:7], row[7] = CAPSULE, a, b, radius
    return row


def distance(A, B) -> float:
    return gjk.shape_distance(A[None], 0, B[None], 0)


# -- by hand ----------------------------------------------------------------------------------
def test_a_sphere_beside_a_cylinders_side():
    cylinder = gjk.cylinder_record(np.zeros(3), np.eye(3), 0.03, 0.05)
    assert distance(cylinder, sphere_row((0.1, 0.0, 0.0), 0.02)) == pytest.approx(0.05, abs=1e-9)


def test_a_sphere_beyond_a_cylinders_rim():
    # Nearest point: the rim (0.03, 0, 0.05); the centre is 0.04 and 0.03 beyond it.
    cylinder = gjk.cylinder_record(np.zeros(3), np.eye(3), 0.03, 0.05)
    ball = sphere_row((0.07, 0.0, 0.08), 0.01)
    assert distance(cylinder, ball) == pytest.approx(0.05 - 0.01, abs=1e-9)


def test_a_capsule_across_a_rotated_box():
    R = Rotation.from_euler("z", 45, degrees=True).as_matrix()
    box = gjk.box_record(np.zeros(3), R, np.array([0.02, 0.02, 0.02]))
    # The box's corner along +x sits at 0.02 * sqrt(2); the capsule's axis is x = 0.1.
    rod = capsule_row((0.1, -0.5, 0.0), (0.1, 0.5, 0.0), 0.01)
    assert distance(box, rod) == pytest.approx(0.1 - 0.02 * np.sqrt(2) - 0.01, abs=1e-9)


def test_an_early_stop_gives_a_bound_past_stop_and_below_the_distance():
    # Sphere 0.05 from the cylinder's side (as above): stopping at 0.01 returns some lower
    # bound between 0.01 and 0.05; a stop past the distance gives the converged answer.
    cylinder = gjk.cylinder_record(np.zeros(3), np.eye(3), 0.03, 0.05)
    ball = sphere_row((0.1, 0.0, 0.0), 0.02)
    early = gjk.shape_distance_until(cylinder[None], 0, ball[None], 0, 0.01)
    assert 0.01 <= early <= 0.05 + 1e-12
    late = gjk.shape_distance_until(cylinder[None], 0, ball[None], 0, 1.0)
    assert late == distance(cylinder, ball)


def test_overlapping_cores_give_minus_the_radii():
    box = gjk.box_record(np.zeros(3), np.eye(3), np.array([0.05, 0.05, 0.05]))
    assert distance(box, sphere_row((0.01, 0.0, 0.0), 0.02)) == pytest.approx(-0.02)


def test_two_parallel_cylinders_side_by_side():
    a = gjk.cylinder_record(np.zeros(3), np.eye(3), 0.03, 0.05)
    b = gjk.cylinder_record(np.array([0.1, 0.0, 0.01]), np.eye(3), 0.02, 0.05)
    assert distance(a, b) == pytest.approx(0.05, abs=1e-9)


# -- against coal -----------------------------------------------------------------------------
def random_shape(kind: str, rng: np.random.Generator):
    R = Rotation.random(random_state=int(rng.integers(1 << 30))).as_matrix()
    c = rng.uniform(-0.1, 0.1, 3)
    if kind == "sphere":
        r = rng.uniform(0.005, 0.05)
        return sphere_row(c, r), coal.Sphere(r), coal.Transform3s(np.eye(3), c)
    if kind == "capsule":
        r, h = rng.uniform(0.005, 0.03), rng.uniform(0.01, 0.2)
        row = capsule_row(c - R[:, 2] * h / 2, c + R[:, 2] * h / 2, r)
        return row, coal.Capsule(r, h), coal.Transform3s(R, c)
    if kind == "box":
        half = rng.uniform(0.005, 0.08, 3)
        return gjk.box_record(c, R, half), coal.Box(*(2 * half)), coal.Transform3s(R, c)
    r, h = rng.uniform(0.01, 0.05), rng.uniform(0.01, 0.1)
    row = gjk.cylinder_record(c, R, r, h)
    return row, coal.Cylinder(r, 2 * h), coal.Transform3s(R, c)


def tight_coal_distance(a, Ta, b, Tb) -> float:
    request = coal.DistanceRequest()
    request.gjk_tolerance, request.gjk_max_iterations = 1e-12, 1000
    return coal.distance(a, Ta, b, Tb, request, coal.DistanceResult())


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(KINDS), st.sampled_from(KINDS), st.integers(0, 2**31))
def test_the_distance_agrees_with_coals_within_ten_nanometres(kind_a, kind_b, seed):
    rng = np.random.default_rng(seed)
    (ra, ga, Ta), (rb, gb, Tb) = random_shape(kind_a, rng), random_shape(kind_b, rng)
    ours, reference = distance(ra, rb), tight_coal_distance(ga, Ta, gb, Tb)
    # Within 10 nm of coal's answer. Coal's own is not exact either: its witness points can lie
    # a few nanometres outside its cylinders (seen: 2.6e-9 m, where a brute-force search found
    # the true distance 5e-11 m above ours), so ours may be above coal's by that much.
    if reference > 0.0:
        assert abs(ours - reference) <= 1e-8
    else:  # they overlap: ours says so too
        assert ours <= 1e-8


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 2**31))
def test_the_distance_is_below_that_of_two_points_of_the_shapes(seed):
    """A lower bound: no pair of points, one in each cylinder, is nearer than it says."""
    rng = np.random.default_rng(seed)
    a, b = random_shape("cylinder", rng)[0], random_shape("cylinder", rng)[0]

    def points(row, n):  # random points of the solid cylinder
        R, c, radius, half = row[8:17].reshape(3, 3), row[1:4], row[4], row[5]
        rho, phi = radius * np.sqrt(rng.uniform(0, 1, n)), rng.uniform(0, 2 * np.pi, n)
        local = np.column_stack([rho * np.cos(phi), rho * np.sin(phi), rng.uniform(-half, half, n)])
        return c + local @ R.T

    pa, pb = points(a, 400), points(b, 400)
    nearest = np.min(np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=2))
    assert distance(a, b) <= nearest + 1e-12


# -- the simplex step -------------------------------------------------------------------------


def nearest_on_hull(points: np.ndarray) -> np.ndarray:
    """The point of the convex hull of points (k, 3), k <= 4, nearest the origin: every face's
    affine projection, kept where its barycentric weights are >= 0 (numpy, all faces)."""
    best = points[np.argmin(np.linalg.norm(points, axis=1))]
    k = len(points)
    for mask in range(1, 1 << k):
        face = points[[j for j in range(k) if mask >> j & 1]]
        if len(face) < 2:
            continue
        E = (face[1:] - face[0]).T  # min |face[0] + E mu|
        mu, *_ = np.linalg.lstsq(E, -face[0], rcond=None)
        if np.all(mu >= 0) and mu.sum() <= 1:
            p = face[0] + E @ mu
            if np.linalg.norm(p) < np.linalg.norm(best):
                best = p
    return best


@settings(max_examples=300, deadline=None)
@given(st.integers(1, 3), st.integers(0, 2**31))
def test_a_gjk_step_finds_the_simplexs_nearest_point_among_the_newest_points_faces(k, seed):
    """The step looks only at the faces that hold the newest point; after a face whose nearest
    point is v and a new point w past GJK's stopping test (w . v < |v|^2), the whole simplex's
    nearest point is among them, as an exhaustive search over every face finds."""
    rng = np.random.default_rng(seed)
    face = rng.normal(size=(k, 3)) + rng.normal(size=3) * 2.0
    v = nearest_on_hull(face)
    while True:
        w = rng.normal(size=3) * 2.0
        if w @ v < (v @ v) * (1.0 - 1e-3):
            break
    W = np.zeros((4, 3))
    W[:k], W[k] = face, w
    out = np.empty(3)
    scratch = (np.empty(4, dtype=np.int64), np.empty((3, 3)), np.empty(3), np.empty(3))
    gjk._closest_on_simplex(W, k + 1, out, *scratch)
    expected = nearest_on_hull(np.vstack([face, w]))
    assert np.linalg.norm(out - expected) <= 1e-9 * (1.0 + np.linalg.norm(expected))
