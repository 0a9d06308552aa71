"""Fruit detection against the analytic projection of a sphere."""

from __future__ import annotations

import math

import numpy as np
import pytest

from workbench.perception.camera import LABEL_TARGET, RGBDCamera
from workbench.perception.detect import (
    DetectOptions,
    DetectStatus,
    center_from_radius,
    detect_fruit,
)
from workbench.scene.model import Camera, Leaf, RobotPlacement, Scene, Sphere

F, CX, CY = 609.0, 320.0, 240.0
R = 0.04


def scene_with(C, leaves=(), fruits=()) -> Scene:
    return Scene(
        name="t",
        robot=RobotPlacement(),
        target=Sphere(center=tuple(C), radius=R),
        leaves=leaves,
        fruits=fruits,
    )


def ellipse_centre(C: np.ndarray) -> np.ndarray:
    """Centre of a sphere's image ellipse (f_x = f_y): f sin(th) cos(th) / (cos^2 th - sin^2 a)
    from the principal point, radially; th = angle off the axis, sin a = r / |C|."""
    D = float(np.linalg.norm(C))
    th = math.acos(C[2] / D)
    k = F * math.sin(th) * math.cos(th) / (math.cos(th) ** 2 - (R / D) ** 2)
    return np.array([CX, CY]) + k * C[:2] / np.linalg.norm(C[:2])


def projection(C: np.ndarray) -> np.ndarray:
    return np.array([F * C[0] / C[2] + CX, F * C[1] / C[2] + CY])


OFF_AXIS = [(0.15, 0.1, 0.4), (-0.12, 0.09, 0.3), (0.25, -0.15, 0.5), (0.05, 0.16, 0.4)]


def detect(scene, rng=None):
    f = RGBDCamera().render(scene, np.eye(4), rng)
    return detect_fruit(f.color, f.depth, Camera()), f


@pytest.mark.parametrize("C", OFF_AXIS)
def test_ellipse_centre_within_a_pixel_of_the_true_ellipse_centre(C):
    C = np.array(C)
    det, _ = detect(scene_with(C))
    assert det.status is DetectStatus.FOUND
    assert np.linalg.norm(det.ellipse_center - ellipse_centre(C)) < 1.0


@pytest.mark.parametrize("C", OFF_AXIS)
def test_ellipse_centre_is_not_the_projected_sphere_centre_but_uv_is(C):
    C = np.array(C)
    det, _ = detect(scene_with(C))
    assert np.linalg.norm(ellipse_centre(C) - projection(C)) > 2.0  # the cases differ ...
    assert np.linalg.norm(det.uv - projection(C)) < 0.5  # ... and uv is the centre's image


@pytest.mark.parametrize("C", OFF_AXIS)
def test_centre_from_noisy_depth_within_two_millimetres(C):
    C = np.array(C)
    det, _ = detect(scene_with(C), np.random.default_rng(11))
    assert np.linalg.norm(det.center_cam - C) < 0.002


def occluded_scene(fraction: float):
    """The target at (0.08, 0.05, 0.5) with a leaf in front placed (by bisection on its
    sideways offset) so that it hides `fraction` of the target's silhouette pixels."""
    C = np.array([0.08, 0.05, 0.5])
    cam = RGBDCamera()
    full = (cam.render(scene_with(C), np.eye(4)).labels == LABEL_TARGET).sum()

    def make(dx):
        leaf = Leaf(center=(0.056 + dx, 0.035, 0.35), normal=(0.0, 0.0, 1.0), radius=0.025)
        return scene_with(C, leaves=(leaf,))

    lo, hi = 0.0, 0.08  # offset 0 hides most, 0.08 hides nothing
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        hidden = 1 - (cam.render(make(mid), np.eye(4)).labels == LABEL_TARGET).sum() / full
        lo, hi = (mid, hi) if hidden > fraction else (lo, mid)
    return make(0.5 * (lo + hi)), C


def test_thirty_percent_leaf_occlusion_keeps_the_centre_within_a_pixel():
    scene, C = occluded_scene(0.30)
    det, f = detect(scene, np.random.default_rng(5))
    assert det.status is DetectStatus.FOUND
    assert det.occluded_edge_fraction > 0.2  # the leaf's edge was recognised and left out
    assert np.linalg.norm(det.uv - projection(C)) < 1.0
    assert np.linalg.norm(det.center_cam - C) < 0.003


def test_occlusion_edges_are_what_keeps_the_fit_true():
    # without the depth test (margin larger than any depth step) the leaf's edge joins the fit
    scene, C = occluded_scene(0.30)
    f = RGBDCamera().render(scene, np.eye(4))
    naive = detect_fruit(f.color, f.depth, Camera(), DetectOptions(occlusion_margin_m=10.0))
    aware = detect_fruit(f.color, f.depth, Camera())
    assert np.linalg.norm(naive.uv - projection(C)) > 3.0 * np.linalg.norm(aware.uv - projection(C))


def test_radius_gives_the_centre_when_too_near_for_depth():
    C = np.array([0.01, -0.01, 0.13])  # front surface at 0.09 m < d_min
    det, f = detect(scene_with(C))
    assert det.status is DetectStatus.FOUND and det.depth is None
    assert np.linalg.norm(center_from_radius(det, R) - C) < 0.002


def test_target_chosen_among_orange_fruits():
    C = np.array([0.05, 0.0, 0.5])
    other = Sphere(center=(-0.1, 0.0, 0.45), radius=0.05)
    det, _ = detect(scene_with(C, fruits=(other,)))
    assert np.linalg.norm(det.uv - projection(C)) < 0.5


def test_nothing_red_is_not_found():
    det, _ = detect(scene_with((0.0, 0.0, -1.0)))
    assert det.status is DetectStatus.NOT_FOUND and not det.found


def test_detect_options_reject_bad_values():
    with pytest.raises(ValueError, match="core_fraction"):
        DetectOptions(core_fraction=0.0)
    with pytest.raises(ValueError, match="s_min"):
        DetectOptions(s_min=300)
