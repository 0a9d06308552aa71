"""The compiled renderer (workbench.kernel.raster via RGBDCamera.render) against its numpy
reference (RGBDCamera.render_reference, round 1's renderer).

Tolerance, stated once: depth and labels identical bit for bit (the per-pixel formulas are the
reference's, in the same order, and the depth noise is the same draw); colour identical except
at most one level at no more than 1 pixel in 10^4 (the reference's shading reads a dot product
through BLAS, which may sum in another order, and the compiled Lambert factor is the same
formula rearranged without divisions: either may round a shade the other way). Detection on
the two images agrees within 0.1 px.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from workbench.kernel import raster
from workbench.perception.camera import RGBDCamera, look_at
from workbench.perception.detect import detect_fruit
from workbench.robot import CAMERA, UR3
from workbench.scene import random_scene
from workbench.scene.model import Box, Capsule, Leaf, RobotPlacement, Scene, Sphere


def assert_same_frame(new, ref) -> None:
    np.testing.assert_array_equal(new.depth, ref.depth)
    np.testing.assert_array_equal(new.labels, ref.labels)
    diff = np.abs(new.color.astype(int) - ref.color.astype(int))
    assert diff.max() <= 1
    assert (diff.max(axis=2) > 0).sum() <= new.labels.size // 10_000


def poses_towards_the_fruit(scene: Scene, robot: UR3) -> list[np.ndarray]:
    """The start view, then views from a third and two thirds of the way to the fruit (the
    servo's frames get that close), each looking at the fruit's centre."""
    oMc = robot.frame_pose(np.asarray(scene.robot.start), CAMERA)
    eye, c = oMc[:3, 3], np.asarray(scene.target.center)
    return [oMc] + [look_at(eye + s * (c - eye), c, up=(0, 0, 1)) for s in (1 / 3, 2 / 3)]


@pytest.fixture(scope="module")
def robot():
    return UR3()


@pytest.mark.parametrize("seed", [0, 3, 7])
def test_orchard_frames_match_the_reference(robot, seed):
    scene = random_scene(seed)
    camera = RGBDCamera(scene.intrinsics)
    for oMc in poses_towards_the_fruit(scene, robot):
        new = camera.render(scene, oMc, np.random.default_rng(seed))
        ref = camera.render_reference(scene, oMc, np.random.default_rng(seed))
        assert_same_frame(new, ref)


def test_detection_on_the_two_renderers_agrees(robot):
    scene = random_scene(5)
    camera = RGBDCamera(scene.intrinsics)
    for oMc in poses_towards_the_fruit(scene, robot):
        new = camera.render(scene, oMc, np.random.default_rng(1))
        ref = camera.render_reference(scene, oMc, np.random.default_rng(1))
        a = detect_fruit(new.color, new.depth, scene.intrinsics)
        b = detect_fruit(ref.color, ref.depth, scene.intrinsics)
        assert a.found and b.found
        assert np.linalg.norm(a.uv - b.uv) <= 0.1
        assert a.depth == pytest.approx(b.depth, abs=1e-9)


def test_roi_frames_match_the_reference(robot):
    scene = random_scene(2)
    camera = RGBDCamera(scene.intrinsics)
    oMc = robot.frame_pose(np.asarray(scene.robot.start), CAMERA)
    roi = (90, 310, 150, 470)
    new = camera.render(scene, oMc, np.random.default_rng(4), roi=roi)
    ref = camera.render_reference(scene, oMc, np.random.default_rng(4), roi=roi)
    assert_same_frame(new, ref)


def scene_of(**kw) -> Scene:
    target = kw.pop("target", Sphere(center=(0.0, 0.0, 0.6), radius=0.04))
    return Scene(name="t", robot=RobotPlacement(), target=target, **kw)


def test_capsule_reaching_behind_the_camera_is_cast_only_where_seen():
    # from behind the camera to 1 m in front of it, off to the right: the reference casts it
    # over the whole image; the compiled renderer over the part of the image it can cover
    cap = Capsule(p0=(0.3, 0.1, -0.5), p1=(0.2, -0.1, 1.0), radius=0.02)
    scene = scene_of(branches=(cap,))
    camera = RGBDCamera()
    crop, axis = camera.capsule_crop(np.array(cap.p0), np.array(cap.p1), cap.radius)
    assert axis is not None and axis[0][2] > cap.radius  # the clipped axis is in front
    assert crop[2] > 0  # no longer the whole image: it starts right of column 0
    assert_same_frame(camera.render(scene, np.eye(4)), camera.render_reference(scene, np.eye(4)))


def test_capsule_wholly_outside_the_view_has_no_crop():
    camera = RGBDCamera()
    crop, axis = camera.capsule_crop(np.array([5.0, 0, 1.0]), np.array([6.0, 0, 2.0]), 0.02)
    assert crop is None and axis is None


def test_box_face_through_the_camera_centre_matches_the_reference():
    # the box's face plane x = 0 holds the camera centre: rays in it meet 0 * inf = NaN in
    # the slab test, which the compiled kernel takes through its exact scalar path
    box = Box(center=(0.1, 0.0, 0.8), size=(0.2, 0.4, 0.3))
    scene = scene_of(boxes=(box,), target=Sphere(center=(-0.1, 0.0, 0.7), radius=0.04))
    camera = RGBDCamera()
    assert_same_frame(camera.render(scene, np.eye(4)), camera.render_reference(scene, np.eye(4)))


def test_every_primitive_kind_in_one_frame_matches_the_reference():
    scene = scene_of(
        fruits=(Sphere(center=(0.08, 0.02, 0.5), radius=0.035),),
        branches=(Capsule(p0=(-0.4, 0.05, 0.7), p1=(0.4, 0.1, 0.5), radius=0.012),),
        boxes=(Box(center=(0.0, 0.3, 1.0), size=(2.0, 0.05, 2.0), rpy=(0.1, 0.2, 0.3)),),
        leaves=(Leaf(center=(0.02, -0.03, 0.45), normal=(0.2, 0.1, 1.0), radius=0.03),),
    )
    camera = RGBDCamera()
    new = camera.render(scene, np.eye(4), np.random.default_rng(9))
    ref = camera.render_reference(scene, np.eye(4), np.random.default_rng(9))
    assert len(np.unique(ref.labels)) == 6  # background and all five primitives are seen
    assert_same_frame(new, ref)


def box_spans(scene: Scene, camera: RGBDCamera) -> np.ndarray:
    """(H, 2) the column spans the compiled renderer casts the scene's one box over."""
    prims, crops = camera._pack(scene, np.eye(4), None)
    box = prims[:, raster.KIND] == raster.BOX
    cam = camera.camera
    return raster._spans(prims[box], crops[box], cam.fx, cam.fy, cam.cx, cam.cy, cam.height)[0]


def test_a_box_is_cast_on_each_row_over_the_columns_of_its_section():
    # a cube 0.2 m wide centred 1 m ahead: the centre row's plane cuts it in the square
    # |x| <= 0.1, 0.9 <= z <= 1.1, whose rays run over |x / z| <= 0.1 / 0.9, columns
    # 320 -+ 609 / 9 = 252.33 .. 387.67; with a pixel of margin [251, 390). The rows above
    # the cube's image (its top front edge y = -0.1 at z = 0.9: row 240 - 67.67) cast none.
    scene = scene_of(boxes=(Box(center=(0.0, 0.0, 1.0), size=(0.2, 0.2, 0.2)),))
    spans = box_spans(scene, RGBDCamera())
    assert tuple(spans[240]) == (251, 390)
    assert spans[100, 1] <= spans[100, 0]


def test_a_box_reaching_behind_the_camera_is_cast_only_near_its_image():
    # a table 0.3 m below a camera rolled 60 degrees, reaching 0.6 m behind it: on every row
    # its section runs behind the camera, yet each row is cast only up to a few pixels
    # beyond the columns it hits
    table = Box(center=(0.0, 0.3, 0.0), size=(1.2, 0.02, 1.2), rpy=(0.0, 0.0, np.pi / 3))
    scene = scene_of(boxes=(table,), target=Sphere(center=(0.0, 0.0, 5.0), radius=0.01))
    camera = RGBDCamera()
    spans = box_spans(scene, camera)
    frame = camera.render(scene, np.eye(4))
    hits = frame.labels > 0
    assert hits.sum() > 10_000
    width = np.clip(spans[:, 1] - spans[:, 0], 0, None)
    assert np.all(width <= hits.sum(axis=1) + 4)
    assert_same_frame(frame, camera.render_reference(scene, np.eye(4)))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    centre=st.tuples(st.floats(-0.8, 0.8), st.floats(-0.8, 0.8), st.floats(-0.8, 1.5)),
    size=st.tuples(st.floats(0.01, 1.5), st.floats(0.01, 1.5), st.floats(0.01, 1.5)),
    rpy=st.tuples(st.floats(-np.pi, np.pi), st.floats(-np.pi, np.pi), st.floats(-np.pi, np.pi)),
)
def test_random_boxes_about_the_camera_match_the_reference(centre, size, rpy):
    # boxes in front of, around and behind the camera, its centre inside some: the per-row
    # spans drop no pixel the reference's slab test hits over the whole crop
    scene = scene_of(boxes=(Box(center=centre, size=size, rpy=rpy),))
    camera = RGBDCamera()
    assert_same_frame(camera.render(scene, np.eye(4)), camera.render_reference(scene, np.eye(4)))


coord = st.floats(-0.6, 0.6, allow_nan=False)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    p0=st.tuples(coord, coord, st.floats(-0.5, 1.5)),
    p1=st.tuples(coord, coord, st.floats(-0.5, 1.5)),
    radius=st.floats(0.005, 0.05),
)
def test_random_capsules_near_the_camera_match_the_reference(p0, p1, radius):
    scene = scene_of(branches=(Capsule(p0=p0, p1=p1, radius=radius),))
    camera = RGBDCamera()
    assert_same_frame(camera.render(scene, np.eye(4)), camera.render_reference(scene, np.eye(4)))


def test_a_capsule_is_cast_on_each_row_only_where_rays_meet_its_cylinder():
    # a vertical branch 1 m ahead, r = 0.02: a ray (dx, dy, 1) meets the cylinder round its
    # axis when |dx| / sqrt(1 + dx^2) <= r, |dx| <= r / sqrt(1 - r^2) = 0.0200040, columns
    # 320 -+ 12.18 = 307.82 .. 332.18; with a pixel of margin [306, 335). The spheres that
    # cover the axis (r + L/2 = 0.03 wide) would reach 18 columns either side.
    cap = Capsule(p0=(0.0, -0.1, 1.0), p1=(0.0, 0.1, 1.0), radius=0.02)
    camera = RGBDCamera()
    prims, crops = camera._pack(scene_of(branches=(cap,)), np.eye(4), None)
    branch = prims[:, raster.KIND] == raster.CAPSULE
    c = camera.camera
    spans = raster._spans(prims[branch], crops[branch], c.fx, c.fy, c.cx, c.cy, c.height)[0]
    assert tuple(spans[240]) == (306, 335)


angle = st.floats(-np.pi, np.pi)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    centre=st.tuples(st.floats(-0.5, 0.5), st.floats(-0.4, 0.4), st.floats(-0.3, 1.5)),
    yaw=angle,
    pitch=angle,
    length=st.floats(0.01, 2.0),
    radius=st.floats(0.002, 0.1),
)
def test_capsules_at_any_angle_to_the_rows_match_the_reference(centre, yaw, pitch, length, radius):
    # along the rows, across them, end on, through the camera plane: the cylinder's bound
    # on each row drops no pixel the reference hits over the whole crop
    axis = np.array([np.cos(pitch) * np.cos(yaw), np.sin(pitch), np.cos(pitch) * np.sin(yaw)])
    p0, p1 = np.asarray(centre) - 0.5 * length * axis, np.asarray(centre) + 0.5 * length * axis
    scene = scene_of(branches=(Capsule(p0=tuple(p0), p1=tuple(p1), radius=radius),))
    camera = RGBDCamera()
    assert_same_frame(camera.render(scene, np.eye(4)), camera.render_reference(scene, np.eye(4)))


class _ReferenceCamera(RGBDCamera):
    """The servo's camera with round 1's numpy renderer."""

    def render(self, scene, oMc, rng=None, roi=None):
        return self.render_reference(scene, oMc, rng, roi)


def test_servo_trajectory_is_the_same_with_the_reference_renderer(robot):
    from pathlib import Path

    from workbench.scene import load_scene
    from workbench.servo.loop import LoopOptions, servo

    scene = load_scene(Path(__file__).resolve().parents[1] / "scenes" / "demo.json")
    q0 = np.array(scene.robot.start)
    opt = LoopOptions(timeout_s=0.8, roi_margin=1.0)
    new = servo(robot, scene, q0, opt, rng=np.random.default_rng(3))
    ref = servo(
        robot,
        scene,
        q0,
        opt,
        rng=np.random.default_rng(3),
        camera=_ReferenceCamera(scene.intrinsics),
    )
    assert new.frames == ref.frames
    np.testing.assert_array_equal(new.history.q, ref.history.q)
    np.testing.assert_array_equal(new.history.uv, ref.history.uv)


def _cast_frame(camera: RGBDCamera, scene: Scene, oMc: np.ndarray, threads: int):
    c, o = camera.camera, camera.options
    prims, crops = camera._pack(scene, np.asarray(oMc, dtype=float), None)
    return raster.cast(
        prims, crops, camera._xs, camera._ys, (c.fx, c.fy, c.cx, c.cy), o.ambient,
        o.background_bgr, depth_range=(c.d_min, c.d_max), threads=threads,
    )  # fmt: skip


@pytest.mark.parametrize("threads", [2, 3])
def test_frames_cast_by_several_threads_are_the_serial_frames(robot, threads):
    scene = random_scene(3)
    camera = RGBDCamera(scene.intrinsics)
    for oMc in poses_towards_the_fruit(scene, robot):
        serial = _cast_frame(camera, scene, oMc, 1)
        shared = _cast_frame(camera, scene, oMc, threads)
        np.testing.assert_array_equal(shared.zbuf, serial.zbuf)
        np.testing.assert_array_equal(shared.color, serial.color)
        np.testing.assert_array_equal(shared.labels, serial.labels)
        assert shared.n_valid == serial.n_valid


@pytest.mark.parametrize("stride", [2, 3])
def test_a_threads_rows_of_spans_are_those_of_the_whole_image(robot, stride):
    # each thread of `_cast_threads` computes only its own rows' spans: on those rows they are
    # the whole computation's, every other row is left empty
    scene = random_scene(3)
    camera = RGBDCamera(scene.intrinsics)
    c = camera.camera
    prims, crops = camera._pack(scene, poses_towards_the_fruit(scene, robot)[1], None)
    whole = raster._spans(prims, crops, c.fx, c.fy, c.cx, c.cy, c.height)
    assert {int(k) for k in prims[:, raster.KIND]} >= {raster.SPHERE, raster.CAPSULE, raster.BOX}
    for first in range(stride):
        part = raster._spans(prims, crops, c.fx, c.fy, c.cx, c.cy, c.height, first, stride)
        np.testing.assert_array_equal(part[:, first::stride], whole[:, first::stride])
        others = np.ones(c.height, dtype=bool)
        others[first::stride] = False
        assert not np.any(part[:, others])


def test_a_frame_that_finds_the_thread_pool_busy_is_cast_by_its_own_thread(robot, monkeypatch):
    scene = random_scene(3)
    camera = RGBDCamera(scene.intrinsics)
    oMc = poses_towards_the_fruit(scene, robot)[1]
    expected = _cast_frame(camera, scene, oMc, 1)

    def busy(*args):
        raise AssertionError("the thread pool was entered while another frame held it")

    monkeypatch.setattr(raster, "_cast_threads", busy)
    with raster._THREAD_POOL:
        got = _cast_frame(camera, scene, oMc, 2)
    np.testing.assert_array_equal(got.color, expected.color)


def test_render_threads_follow_the_environment(monkeypatch):
    monkeypatch.setenv(raster.RENDER_THREADS_ENV, "3")
    assert raster.render_threads() == 3
    monkeypatch.delenv(raster.RENDER_THREADS_ENV)
    assert raster.render_threads() == raster.numba.get_num_threads()


@pytest.mark.parametrize("value", ["0", "two"])
def test_a_bad_render_thread_count_names_the_variable(monkeypatch, value):
    monkeypatch.setenv(raster.RENDER_THREADS_ENV, value)
    with pytest.raises(ValueError, match="WORKBENCH_RENDER_THREADS"):
        raster.render_threads()


def test_a_process_that_renders_serially_keeps_an_explicit_thread_count(monkeypatch):
    from workbench.perception.camera import render_serially

    monkeypatch.delenv(raster.RENDER_THREADS_ENV, raising=False)
    render_serially()
    assert raster.render_threads() == 1
    monkeypatch.setenv(raster.RENDER_THREADS_ENV, "2")
    render_serially()
    assert raster.render_threads() == 2


# -- the compiled packer (workbench.kernel.pack) against `_pack_reference` ---------------------


def assert_same_pack(camera: RGBDCamera, scene: Scene, oMc: np.ndarray, roi=None) -> None:
    rows, crops = camera._pack(scene, oMc, roi)
    ref_rows, ref_crops = camera._pack_reference(scene, oMc, roi)
    assert rows.view(np.uint64).tolist() == ref_rows.view(np.uint64).tolist()  # bit for bit
    np.testing.assert_array_equal(crops, ref_crops)


@pytest.mark.parametrize("seed", [0, 3, 7])
@pytest.mark.parametrize("roi", [None, (120, 300, 200, 520)])
def test_packed_orchard_frames_are_the_references_rows(robot, seed, roi):
    scene = random_scene(seed)
    camera = RGBDCamera(scene.intrinsics)
    for oMc in poses_towards_the_fruit(scene, robot):
        assert_same_pack(camera, scene, oMc, roi)


def test_packed_dense_cluster_rows_are_the_references(robot):
    scene = random_scene(4, family="dense")
    camera = RGBDCamera(scene.intrinsics)
    for oMc in poses_towards_the_fruit(scene, robot):
        assert_same_pack(camera, scene, oMc)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    p0=st.tuples(coord, coord, st.floats(-0.5, 1.5)),
    p1=st.tuples(coord, coord, st.floats(-0.5, 1.5)),
    radius=st.floats(0.005, 0.05),
    centre=st.tuples(coord, coord, st.floats(-0.2, 1.5)),
    normal=st.tuples(coord, coord, st.floats(0.1, 1.0)),
)
def test_random_capsules_spheres_and_discs_pack_as_the_reference(p0, p1, radius, centre, normal):
    # capsules and spheres behind, across and in front of the camera plane, discs at any tilt
    scene = scene_of(
        branches=(Capsule(p0=p0, p1=p1, radius=radius),),
        fruits=(Sphere(center=centre, radius=radius),),
        leaves=(Leaf(center=centre, normal=normal, radius=radius),),
    )
    assert_same_pack(RGBDCamera(), scene, np.eye(4))


def test_a_new_scene_is_packed_from_its_own_primitives(robot):
    a, b = random_scene(1), random_scene(2)
    camera = RGBDCamera(a.intrinsics)
    oMc = poses_towards_the_fruit(a, robot)[0]
    camera._pack(a, oMc, None)
    assert_same_pack(camera, b, oMc)  # not a's arrays, kept from the frame before


def test_noisy_frames_rendered_by_threads_are_the_serial_frames(robot, monkeypatch):
    scene = random_scene(6)
    camera = RGBDCamera(scene.intrinsics)
    for oMc in poses_towards_the_fruit(scene, robot):
        frames = []
        for threads in ("1", "2"):
            monkeypatch.setenv(raster.RENDER_THREADS_ENV, threads)
            frames.append(camera.render(scene, oMc, np.random.default_rng(4)))
        serial, shared = frames
        np.testing.assert_array_equal(shared.depth, serial.depth)
        np.testing.assert_array_equal(shared.color, serial.color)
        np.testing.assert_array_equal(shared.labels, serial.labels)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    st.lists(
        st.one_of(st.floats(1e-6, 50.0), st.just(np.inf), st.just(np.nan), st.floats(-1.0, 0.0)),
        min_size=1,
        max_size=40,
    ),
    st.integers(0, 5),
    st.integers(1, 9),
)
def test_the_first_span_of_a_row_is_z_tested_as_any_other(ts, start, label):
    # `_zfirst` writes a fresh row (every z inf) with selects instead of `_ztest`'s
    # conditional writes: the same z and winners, and the same shading where a winner is set
    W = start + len(ts) + 3
    trow = np.full(W, 7.0)
    trow[start : start + len(ts)] = ts
    lrow = np.linspace(0.0, 1.0, W)
    c0, c1 = start, start + len(ts)
    rows = []
    for fn in (raster._ztest, raster._zfirst):
        zrow, lam, win = np.full(W, np.inf), np.full(W, -1.0), np.zeros(W, dtype=np.int32)
        fn(label, c0, c1, trow, lrow, zrow, lam, win)
        rows.append((zrow, lam, win))
    (z0, lam0, w0), (z1, lam1, w1) = rows
    assert z0.tobytes() == z1.tobytes()
    np.testing.assert_array_equal(w0, w1)
    np.testing.assert_array_equal(lam0[w0 != 0], lam1[w1 != 0])


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    st.lists(
        st.tuples(
            st.one_of(st.floats(1e-6, 50.0), st.just(np.inf), st.just(np.nan)),
            st.one_of(st.floats(1e-6, 50.0), st.just(np.inf)),
            st.integers(0, 4),
        ),
        min_size=1,
        max_size=40,
    ),
    st.integers(0, 5),
)
def test_the_masked_z_test_keeps_what_the_scalar_one_keeps(pixels, start):
    # the z-test vectorised with masked stores (AVX-512 machines) against the scalar loop, over
    # a row already drawn to (its z so far and winners) with ties, inf and NaN among the hits
    W = start + len(pixels) + 2
    t_new, z_so_far, winners = (np.array(v) for v in zip(*pixels, strict=True))
    c0, c1 = start, start + len(pixels)
    trow = np.full(W, 3.0)
    trow[c0:c1] = t_new
    lrow = np.linspace(0.0, 1.0, W)
    rows = []
    for fn in (raster._ztest_scalar, raster._ztest_masked):
        zrow, lam, win = np.full(W, np.inf), np.full(W, -1.0), np.zeros(W, dtype=np.int32)
        zrow[c0:c1], win[c0:c1] = z_so_far, winners
        fn(7, c0, c1, trow, lrow, zrow, lam, win)
        rows.append((zrow, lam, win))
    (z0, lam0, w0), (z1, lam1, w1) = rows
    assert z0.tobytes() == z1.tobytes()
    np.testing.assert_array_equal(w0, w1)
    assert lam0.tobytes() == lam1.tobytes()
    assert (w0 == 7).sum() == np.count_nonzero(t_new < z_so_far)  # strict: a tie is not taken


def test_the_z_test_is_chosen_by_the_compile_targets_features(monkeypatch):
    from numba.core import config

    monkeypatch.setattr(config, "CPU_FEATURES", "+avx,+avx2,+fma,-avx512f")
    assert not raster._masked_stores_are_cheap()
    monkeypatch.setattr(config, "CPU_FEATURES", "+avx2,+avx512f,+avx512vl")
    assert raster._masked_stores_are_cheap()


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1), st.integers(1, 40), st.integers(0, 5))
def test_the_masked_capsule_ends_hit_what_the_scalar_ones_hit(seed, width, start):
    # the end-sphere pass vectorised with masked stores (AVX-512 machines) against the scalar
    # loop: only the flagged pixels written, each with the same t (inf where it misses)
    rng = np.random.default_rng(seed)
    prim = np.zeros(raster.PRIM_COLUMNS)
    prim[raster.P : raster.P + 6] = rng.uniform(-0.3, 0.3, 6) + [0, 0, 0.5, 0, 0, 0.6]
    prim[raster.P + 13] = rng.uniform(0.0, 0.05) ** 2
    W = start + width + 2
    xs = rng.uniform(-0.6, 0.6, W)
    cap = rng.random(W) < 0.4
    lrow = (rng.random(W) < 0.5).astype(np.float64)  # which end, as the body pass leaves it
    rows = []
    for fn in (raster._capsule_ends_scalar, raster._capsule_ends_masked):
        trow = np.full(W, -2.0)
        fn(prim, xs, 0.1, start, start + width, trow, lrow, cap)
        rows.append(trow)
    assert rows[0].tobytes() == rows[1].tobytes()
    inside = np.zeros(W, dtype=bool)
    inside[start : start + width] = cap[start : start + width]
    assert np.all(rows[0][~inside] == -2.0)


@settings(max_examples=80, deadline=None, derandomize=True)
@given(
    st.lists(
        st.tuples(
            st.one_of(st.floats(0.05, 12.0), st.just(np.inf), st.just(np.nan), st.just(-np.inf)),
            st.integers(1, 40),
        ),
        min_size=1,
        max_size=12,
    ),
    st.integers(1, 6),
    st.sampled_from([10.0, np.inf]),
)
def test_the_noisy_depth_pass_is_numpys_formula_on_its_valid_pixels(runs, n_rows, d_max):
    # the pass finds the runs of valid pixels (finite, within [0.1, d_max]) and gives the
    # m-th of them, row-major, z + noise[m] (k z^2): numpy's masked formula, bit for bit.
    # Runs of one value up to 40 long (longer than a vector), cut into rows anywhere.
    values = np.concatenate([np.full(length, z) for z, length in runs])
    values += np.linspace(0.0, 1e-3, len(values))  # a different z at each pixel of a run
    width = max(1, len(values) // n_rows)
    zbuf = values[: width * (len(values) // width)].reshape(-1, width)
    valid = np.isfinite(zbuf) & (zbuf >= 0.1) & (zbuf <= d_max)
    noise = np.random.default_rng(len(runs)).standard_normal(int(valid.sum()), np.float32)
    expected = np.zeros(zbuf.shape, dtype=np.float32)
    zv = zbuf[valid]
    expected[valid] = zv + noise * (0.01 * zv * zv)
    depth = np.full(zbuf.shape, -1.0, dtype=np.float32)
    raster._depth(zbuf, 0.1, d_max, noise, 0.01, depth)
    assert depth.tobytes() == expected.tobytes()
    starts = np.concatenate([[0], np.cumsum(valid.sum(axis=1))[:-1]]).astype(np.int64)
    shared = np.full(zbuf.shape, -1.0, dtype=np.float32)
    raster._depth_threads(zbuf, 0.1, d_max, noise, 0.01, shared, starts, 2)
    assert shared.tobytes() == expected.tobytes()


@settings(max_examples=40, deadline=None, derandomize=True)
@given(
    st.lists(
        st.one_of(st.floats(0.05, 12.0), st.just(np.inf), st.just(np.nan), st.just(-np.inf)),
        min_size=1,
        max_size=90,
    ),
    st.sampled_from([10.0, np.inf]),
)
def test_the_noise_free_depth_is_z_on_the_valid_pixels_and_0_elsewhere(values, d_max):
    zbuf = np.array(values, dtype=np.float64).reshape(1, -1)
    valid = np.isfinite(zbuf) & (zbuf >= 0.1) & (zbuf <= d_max)
    expected = np.where(valid, zbuf, 0.0).astype(np.float32)
    depth = np.full(zbuf.shape, -1.0, dtype=np.float32)
    raster._depth(zbuf, 0.1, d_max, np.zeros(0, np.float32), 0.01, depth)
    assert depth.tobytes() == expected.tobytes()
