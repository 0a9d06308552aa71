"""The detector's compiled blob passes (workbench.kernel.silhouette) against their numpy
references: the same points, flags and pixels, in the same order, to the last bit."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from workbench.kernel.silhouette import pixels_with_depth, silhouette_edges
from workbench.perception.detect import _edges_reference

MARGIN = 0.01


def test_a_single_pixel_blob_has_four_edge_midpoints():
    # pixel (row 1, col 1) inside a 3 x 3 image: left/right midpoints at u = 0.5, 1.5 on v = 1,
    # then top/bottom at v = 0.5, 1.5 on u = 1
    blob = np.zeros((3, 3), dtype=bool)
    blob[1, 1] = True
    pts, occ = silhouette_edges(blob, np.zeros((3, 3)), MARGIN)
    np.testing.assert_array_equal(pts, [[0.5, 1.0], [1.5, 1.0], [1.0, 0.5], [1.0, 1.5]])
    assert not occ.any()


def test_an_outside_neighbour_nearer_by_more_than_the_margin_marks_an_occlusion():
    # inside at 0.50 m; the right neighbour at 0.48 m (0.02 nearer > 0.01), the left at 0.495
    blob = np.array([[False, True, False]])
    z = np.array([[0.495, 0.50, 0.48]])
    _, occ = silhouette_edges(blob, z, MARGIN)
    np.testing.assert_array_equal(occ, [False, True])


@settings(max_examples=200, deadline=None)
@given(
    arrays(bool, st.tuples(st.integers(1, 12), st.integers(1, 12))),
    st.data(),
)
def test_edges_match_the_numpy_reference(blob, data):
    z = data.draw(arrays(np.float64, blob.shape, elements=st.sampled_from([0.0, 0.3, 0.305, 0.5])))
    pts, occ = silhouette_edges(blob, z, MARGIN)
    ref_pts, ref_occ = _edges_reference(blob, z, MARGIN)
    np.testing.assert_array_equal(pts, ref_pts)
    np.testing.assert_array_equal(occ, ref_occ)


@settings(max_examples=100, deadline=None)
@given(arrays(bool, st.tuples(st.integers(1, 10), st.integers(1, 10))), st.data())
def test_pixels_with_depth_match_numpy_s_nonzero(blob, data):
    z = data.draw(arrays(np.float64, blob.shape, elements=st.sampled_from([0.0, 0.2])))
    rows, cols = pixels_with_depth(blob, z)
    ref_rows, ref_cols = np.nonzero(blob & (z > 0))
    np.testing.assert_array_equal(rows, ref_rows)
    np.testing.assert_array_equal(cols, ref_cols)


def test_detections_on_orchard_frames_are_the_reference_s(monkeypatch):
    from workbench.perception import detect
    from workbench.perception.camera import RGBDCamera, look_at
    from workbench.robot import CAMERA, UR3
    from workbench.scene import random_scene

    scene, robot = random_scene(5), UR3()
    camera = RGBDCamera(scene.intrinsics)
    eye = robot.frame_pose(np.asarray(scene.robot.start), CAMERA)[:3, 3]
    centre = np.asarray(scene.target.center)
    frames = [
        camera.render(scene, look_at(eye + s * (centre - eye), centre, up=(0, 0, 1)), rng)
        for s, rng in ((0.0, np.random.default_rng(1)), (0.5, np.random.default_rng(2)))
    ]
    compiled = [detect.detect_fruit(f.color, f.depth, scene.intrinsics) for f in frames]
    monkeypatch.setattr(detect, "red_mask", detect._red_mask_reference)
    monkeypatch.setattr(detect.silhouette, "silhouette_edges", _edges_reference)
    monkeypatch.setattr(
        detect.silhouette, "pixels_with_depth", lambda blob, z: np.nonzero(blob & (z > 0))
    )
    reference = [detect.detect_fruit(f.color, f.depth, scene.intrinsics) for f in frames]
    for a, b in zip(compiled, reference, strict=True):
        assert a.found and b.found
        np.testing.assert_array_equal(a.uv, b.uv)
        assert (a.depth, a.edge_points, a.area_px) == (b.depth, b.edge_points, b.area_px)


def test_red_mask_is_opencvs_two_bands_on_every_colour():
    from workbench.perception.detect import DetectOptions, _red_mask_reference, red_mask

    code = np.arange(1 << 24, dtype=np.uint32)  # every BGR colour once
    image = np.stack([code >> 16, (code >> 8) & 255, code & 255], axis=-1).astype(np.uint8)
    image = image.reshape(4096, 4096, 3)
    for options in (
        DetectOptions(),
        DetectOptions(hue_low_max=0, hue_high_min=179, s_min=0, v_min=0),
        DetectOptions(hue_low_max=20, hue_high_min=150, s_min=255, v_min=255),
    ):
        expected = _red_mask_reference(image, options)
        assert 0 < np.count_nonzero(expected) < expected.size
        np.testing.assert_array_equal(red_mask(image, options), expected)


def test_a_float32_depth_image_gives_the_float64_detection():
    from workbench.perception import detect
    from workbench.perception.camera import RGBDCamera, look_at
    from workbench.robot import CAMERA, UR3
    from workbench.scene import random_scene

    scene, robot = random_scene(7), UR3()
    eye = robot.frame_pose(np.asarray(scene.robot.start), CAMERA)[:3, 3]
    centre = np.asarray(scene.target.center)
    frame = RGBDCamera(scene.intrinsics).render(
        scene, look_at(eye + 0.6 * (centre - eye), centre, up=(0, 0, 1)), np.random.default_rng(3)
    )
    assert frame.depth.dtype == np.float32
    a = detect.detect_fruit(frame.color, frame.depth, scene.intrinsics)
    b = detect.detect_fruit(frame.color, frame.depth.astype(np.float64), scene.intrinsics)
    assert a.found and b.found and a.occluded_edge_fraction == b.occluded_edge_fraction
    np.testing.assert_array_equal(a.uv, b.uv)
    np.testing.assert_array_equal(a.center_cam, b.center_cam)
