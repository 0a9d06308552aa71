"""The simulated RGB-D camera against analytic geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from workbench.perception.camera import (
    _BOX_EDGES,
    _BOX_SIGNS,
    LABEL_BOX,
    LABEL_LEAF,
    LABEL_TARGET,
    RenderOptions,
    RGBDCamera,
    look_at,
)
from workbench.scene.model import Box, Camera, Capsule, Leaf, RobotPlacement, Scene, Sphere

F, CX, CY = 609.0, 320.0, 240.0


def scene_with(target_cam, radius=0.04, **kw) -> Scene:
    return Scene(
        name="t",
        robot=RobotPlacement(),
        target=Sphere(center=tuple(target_cam), radius=radius),
        **kw,
    )


def analytic_ellipse(C: np.ndarray, r: float):
    """Centre (2,), semi-axes (a, b) and unit major-axis direction (2,) of a sphere's image.

    Closed form for a pinhole with f_x = f_y = f: with theta the centre's angle off the axis and
    sin(alpha) = r / |C|, the ellipse's centre is f sin(theta) cos(theta) / (cos^2 theta -
    sin^2 alpha) from the principal point along the radial direction, its semi-major axis (radial)
    is f sin(alpha) cos(alpha) / (cos^2 theta - sin^2 alpha) and its semi-minor axis
    f sin(alpha) / sqrt(cos^2 theta - sin^2 alpha).
    """
    D = float(np.linalg.norm(C))
    th = math.acos(C[2] / D)
    sa = r / D
    ca = math.sqrt(1 - sa * sa)
    den = math.cos(th) ** 2 - sa * sa
    radial = C[:2] / np.linalg.norm(C[:2]) if np.linalg.norm(C[:2]) > 0 else np.array([1.0, 0])
    centre = np.array([CX, CY]) + F * math.sin(th) * math.cos(th) / den * radial
    return centre, F * sa * ca / den, F * sa / math.sqrt(den), radial


def ellipse_level(C, r):
    """(H, W) value of ((x - c) A (x - c)): <= 1 inside the analytic ellipse."""
    centre, a, b, e1 = analytic_ellipse(C, r)
    e2 = np.array([-e1[1], e1[0]])
    v, u = np.mgrid[0:480, 0:640].astype(float)
    du, dv = u - centre[0], v - centre[1]
    p1 = du * e1[0] + dv * e1[1]
    p2 = du * e2[0] + dv * e2[1]
    return (p1 / a) ** 2 + (p2 / b) ** 2, centre, a, b


CENTRES = [(0.0, 0.0, 0.5), (0.15, 0.1, 0.4), (-0.12, 0.09, 0.3), (0.25, -0.15, 0.5)]


@pytest.mark.parametrize("C", CENTRES)
def test_sphere_silhouette_matches_the_analytic_ellipse(C):
    C = np.array(C)
    frame = RGBDCamera().render(scene_with(C), np.eye(4))
    mask = frame.labels == LABEL_TARGET
    level, _, a, b = ellipse_level(C, 0.04)
    ref = level <= 1.0
    iou = (mask & ref).sum() / (mask | ref).sum()
    assert iou > 0.98
    # Every pixel whose label differs from the analytic ellipse lies within 1 px of its boundary
    # (the level set changes by about 2 d / b per pixel d from the boundary).
    wrong = mask != ref
    assert np.all(np.abs(np.sqrt(level[wrong]) - 1.0) * min(a, b) <= 1.0)


def test_sphere_depth_is_the_front_surface():
    C = np.array([0.05, -0.02, 0.6])
    frame = RGBDCamera().render(scene_with(C), np.eye(4))
    # the ray through the sphere centre's projection hits at distance |C| - r along that ray
    u, v = F * C[0] / C[2] + CX, F * C[1] / C[2] + CY
    assert u == pytest.approx(round(u), abs=0.5)
    z = frame.depth[round(v), round(u)]
    ray = np.array([(round(u) - CX) / F, (round(v) - CY) / F, 1.0])
    d = ray / np.linalg.norm(ray)
    b = d @ C
    t = b - math.sqrt(b * b - (C @ C - 0.04**2))
    assert z == pytest.approx(t * d[2], abs=1e-6)


def test_pose_moves_the_image_as_the_inverse_transform():
    world_C = np.array([1.0, 2.0, 0.5])
    oMc = look_at((1.0, 1.6, 0.5), world_C, up=(0, 0, 1))
    frame = RGBDCamera().render(scene_with(world_C), oMc)
    rows, cols = np.nonzero(frame.labels == LABEL_TARGET)
    # on the optical axis the silhouette is a circle centred on the principal point
    assert cols.mean() == pytest.approx(CX, abs=0.05)
    assert rows.mean() == pytest.approx(CY, abs=0.05)


def test_nearest_surface_wins_and_leaf_occludes():
    C = np.array([0.0, 0.0, 0.5])
    leaf = Leaf(center=(0.0, 0.0, 0.4), normal=(0.0, 0.0, 1.0), radius=0.02)
    frame = RGBDCamera().render(scene_with(C, leaves=(leaf,)), np.eye(4))
    assert frame.labels[240, 320] == LABEL_LEAF
    assert frame.depth[240, 320] == pytest.approx(0.4, abs=1e-6)
    # a leaf of radius 2 cm at 0.4 m covers a disc of radius 609 * 0.02 / 0.4 = 30.45 px
    assert frame.labels[240, 320 + 29] == LABEL_LEAF
    assert frame.labels[240, 320 + 32] == LABEL_TARGET


def test_box_face_depth_is_a_plane():
    box = Box(center=(0.0, 0.0, 1.05), size=(2.0, 2.0, 0.1))  # front face at z = 1.0
    frame = RGBDCamera().render(scene_with((0.0, 0.0, -1.0), boxes=(box,)), np.eye(4))
    assert np.all(frame.labels == LABEL_BOX)
    assert np.allclose(frame.depth, 1.0, atol=1e-6)


def test_capsule_crossing_the_view_is_drawn_even_with_both_ends_outside():
    cap = Capsule(p0=(-2.0, 0.0, 0.5), p1=(2.0, 0.0, 0.5), radius=0.01)
    frame = RGBDCamera().render(scene_with((0.0, 0.0, -1.0), branches=(cap,)), np.eye(4))
    # the cylinder's nearest line is z = 0.5 - 0.01 at the image row of y = 0
    assert frame.depth[240, 320] == pytest.approx(0.49, abs=1e-6)
    assert frame.depth[240, 5] > 0


def test_no_depth_outside_the_sensor_range():
    cam = Camera()
    near = RGBDCamera().render(scene_with((0.0, 0.0, 0.15)), np.eye(4))  # surface at 0.11 m
    assert near.depth[240, 320] == 0.0 and near.labels[240, 320] == LABEL_TARGET
    far = RGBDCamera().render(scene_with((0.0, 0.0, 2.5)), np.eye(4))
    assert far.depth[240, 320] == 0.0
    assert cam.d_min == 0.16 and cam.d_max == 2.0


def test_depth_noise_grows_with_the_square_of_depth():
    k = 0.005
    cam = RGBDCamera(options=RenderOptions(depth_noise_k=k))
    stds = []
    for z in (0.5, 1.0):
        box = Box(center=(0.0, 0.0, z + 0.05), size=(4.0, 4.0, 0.1))
        f = cam.render(scene_with((0, 0, -1.0), boxes=(box,)), np.eye(4), np.random.default_rng(3))
        stds.append(float(np.std(f.depth[f.depth > 0] - z)))
    assert stds[0] == pytest.approx(k * 0.25, rel=0.02)
    assert stds[1] == pytest.approx(k * 1.0, rel=0.02)


def test_same_seed_same_frame():
    box = Box(center=(0.0, 0.0, 1.05), size=(4.0, 4.0, 0.1))
    sc = scene_with((0.0, 0.0, 0.5), boxes=(box,))
    a = RGBDCamera().render(sc, np.eye(4), np.random.default_rng(7))
    b = RGBDCamera().render(sc, np.eye(4), np.random.default_rng(7))
    assert np.array_equal(a.depth, b.depth) and np.array_equal(a.color, b.color)


def test_colour_is_bgr_red_for_the_target():
    frame = RGBDCamera().render(scene_with((0.0, 0.0, 0.5)), np.eye(4))
    b, g, r = frame.color[240, 320]
    assert r > 150 and b < 60 and g < 60


def test_render_options_reject_bad_values():
    with pytest.raises(ValueError, match="depth_noise_k"):
        RenderOptions(depth_noise_k=-1.0)
    with pytest.raises(ValueError, match="ambient"):
        RenderOptions(ambient=1.5)


def _hull_crop_by_edges(camera: RGBDCamera, pts: np.ndarray):
    # the polytope clipped to z = 1e-3 edge by edge: the vertices in front and every edge's
    # crossing of the plane, projected; their bounding box with the crop's margin
    front = [p for p in pts if p[2] >= 1e-3]
    if not front:
        return None
    for i, j in _BOX_EDGES:
        zi, zj = pts[i, 2], pts[j, 2]
        if (zi - 1e-3) * (zj - 1e-3) < 0.0:
            s = (1e-3 - zi) / (zj - zi)
            front.append(pts[i] + s * (pts[j] - pts[i]))
    c = camera.camera
    u = [c.fx * p[0] / p[2] + c.cx for p in front]
    v = [c.fy * p[1] / p[2] + c.cy for p in front]
    return camera._clip((min(u), max(u), min(v), max(v)))


@settings(max_examples=200, deadline=None)
@given(
    centre=st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-0.5, 2.0)),
    half=st.tuples(*[st.floats(0.01, 1.5)] * 3),
    seed=st.integers(0, 2**32 - 1),
)
def test_a_boxs_crop_is_its_clipped_hulls_bounding_box(centre, half, seed):
    # boxes in front of, behind and across the camera plane, at any orientation
    rotation, _ = np.linalg.qr(np.random.default_rng(seed).standard_normal((3, 3)))
    corners = np.asarray(centre) + (_BOX_SIGNS * np.asarray(half)) @ rotation.T
    camera = RGBDCamera()
    assert camera._hull_crop(corners, _BOX_EDGES) == _hull_crop_by_edges(camera, corners)
