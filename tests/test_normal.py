"""The compiled float32 normals (workbench.kernel.normal) against numpy's own
`Generator.standard_normal(n, dtype=np.float32)`: the same draws bit for bit, and the
generator left in the same state."""

from __future__ import annotations

import numpy as np

from workbench.kernel import normal, raster
from workbench.perception.camera import RGBDCamera
from workbench.scene.model import Box, RobotPlacement, Scene, Sphere


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.dtype == b.dtype and np.array_equal(a.view(np.uint32), b.view(np.uint32))


def test_draws_are_numpys_bit_for_bit():
    ours, theirs = np.random.default_rng(11), np.random.default_rng(11)
    assert same_bits(
        normal.standard_normal(ours, 300_000), theirs.standard_normal(300_000, np.float32)
    )


def test_the_generator_continues_where_numpy_would_leave_it():
    ours, theirs = np.random.default_rng(5), np.random.default_rng(5)
    normal.standard_normal(ours, 1001)  # odd: half of a 64-bit draw is kept for the next
    theirs.standard_normal(1001, dtype=np.float32)
    assert ours.bit_generator.state == theirs.bit_generator.state
    assert ours.random() == theirs.random()


def test_a_kept_half_draw_is_used_first():
    ours, theirs = np.random.default_rng(2), np.random.default_rng(2)
    for g in (ours, theirs):
        g.standard_normal(3, dtype=np.float32)
    assert ours.bit_generator.state["has_uint32"] == 1
    assert same_bits(normal.standard_normal(ours, 50), theirs.standard_normal(50, np.float32))


def test_the_tail_beyond_the_last_layer_is_numpys():
    # |x| > r (3.654) comes only from the ziggurat's tail branch (log1pf draws): about 1 draw
    # in 4000, so 400 000 draws hold about a hundred
    ours, theirs = np.random.default_rng(7), np.random.default_rng(7)
    a, b = normal.standard_normal(ours, 400_000), theirs.standard_normal(400_000, np.float32)
    assert np.count_nonzero(np.abs(b) > 3.6541529) > 20
    assert same_bits(a, b)


def test_a_generator_other_than_pcg64_is_not_claimed():
    assert normal.supports(np.random.default_rng(0))
    assert not normal.supports(np.random.Generator(np.random.MT19937(0)))


def test_depth_noise_from_another_bit_generator_matches_the_reference():
    scene = Scene(
        name="t",
        robot=RobotPlacement(),
        target=Sphere(center=(0.0, 0.0, 0.6), radius=0.04),
        boxes=(Box(center=(0.0, 0.0, 1.2), size=(3.0, 3.0, 0.1)),),
    )
    camera = RGBDCamera()
    rng = [np.random.Generator(np.random.MT19937(4)) for _ in range(2)]
    new = camera.render(scene, np.eye(4), rng[0])
    ref = camera.render_reference(scene, np.eye(4), rng[1])
    np.testing.assert_array_equal(new.depth, ref.depth)
    assert rng[0].random() == rng[1].random()


def test_depth_image_counts_valid_pixels_itself_when_not_told():
    zbuf = np.array([[0.05, 0.5, np.inf], [1.0, 12.0, 2.0]])
    rng = [np.random.Generator(np.random.MT19937(1)) for _ in range(2)]
    depth = raster.depth_image(zbuf, 0.1, 10.0, 0.01, rng[0])
    noise = rng[1].standard_normal(3, dtype=np.float32)  # 0.5, 1.0 and 2.0 are in range
    z = np.array([0.5, 1.0, 2.0])
    expected = (z + noise.astype(np.float64) * (0.01 * z * z)).astype(np.float32)
    np.testing.assert_array_equal(depth[[0, 1, 1], [1, 0, 2]], expected)
    assert depth[0, 0] == depth[0, 2] == depth[1, 1] == 0.0
