"""The compiled float32 normals (workbench.kernel.normal) against numpy's own
`Generator.standard_normal(n, dtype=np.float32)`: the same draws bit for bit, and the
generator left in the same state."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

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


# -- the threaded draw (normal.fill_threads) ------------------------------------------------


def _numpys_and_ours(seed: int, n: int, threads: int, predrawn: int = 0):
    ours, theirs = np.random.default_rng(seed), np.random.default_rng(seed)
    for g in (ours, theirs):
        g.standard_normal(predrawn, dtype=np.float32)
    got = normal.standard_normal_threads(ours, n, threads)
    return got, theirs.standard_normal(n, dtype=np.float32), ours, theirs


@pytest.mark.parametrize("threads", [2, 3, 8])
def test_threads_draw_numpys_normals_and_leave_its_state(threads):
    got, expected, ours, theirs = _numpys_and_ours(21, 300_001, threads)
    assert same_bits(got, expected)
    assert ours.bit_generator.state == theirs.bit_generator.state


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(0, 40_000),
    threads=st.integers(1, 6),
    predrawn=st.integers(0, 3),
)
def test_threaded_draws_are_the_serial_draws(seed, n, threads, predrawn):
    got, expected, ours, theirs = _numpys_and_ours(seed, n, threads, predrawn)
    assert same_bits(got, expected)
    assert ours.bit_generator.state == theirs.bit_generator.state


def _first_words(seed: int, n: int) -> set[int]:
    # the word at which each of the first n normals starts, by the serial parse
    words = normal.PCG64State(np.random.default_rng(seed)).words
    st_ = tuple(words)
    vals, pos = np.empty(2 * n, np.float32), np.empty(2 * n + 1, np.int64)
    count = normal._parse(st_, 0, 2 * n, vals, pos)
    return set(pos[: count + 1].tolist())


def test_a_thread_that_begins_inside_a_rejected_draw_joins_the_serial_parse():
    # find a draw whose second share begins on a word that no normal starts at (inside a
    # ziggurat rejection, ~1 share in 80): that thread's first normals are not numpy's
    n, threads = 20_000, 2
    total = n + n // 64 + 16
    for seed in range(400):
        begin = int(normal._begins(total, threads, 0)[1])
        if begin not in _first_words(seed, n):
            break
    else:
        pytest.fail("no share began inside a rejection in 400 seeds")
    got, expected, ours, theirs = _numpys_and_ours(seed, n, threads)
    assert same_bits(got, expected)
    assert ours.bit_generator.state == theirs.bit_generator.state


def test_words_estimated_short_are_drawn_on_serially():
    rng, ref = np.random.default_rng(8), np.random.default_rng(8)
    n = 30_000
    state = normal.PCG64State(rng)
    out = np.empty(n, np.float32)
    assert normal._fill_threads(state.words, out, n // 2, 64, *normal._space(3, n // 2))
    state.store(rng)
    assert same_bits(out, ref.standard_normal(n, dtype=np.float32))
    assert rng.bit_generator.state == ref.bit_generator.state


def test_parses_that_do_not_meet_give_up_and_change_nothing():
    # with no overlap a parse stops before the next one begins: they cannot meet
    state = normal.PCG64State(np.random.default_rng(4))
    before = state.words.copy()
    out = np.empty(30_000, np.float32)
    total = 30_000 + 30_000 // 64 + 16
    assert not normal._fill_threads(state.words, out, total, 0, *normal._space(2, total))
    np.testing.assert_array_equal(state.words, before)


def test_a_busy_thread_pool_draws_serially_the_same_normals(monkeypatch):
    def busy(*args):
        raise AssertionError("the thread pool was entered while another call held it")

    monkeypatch.setattr(normal, "_fill_threads", busy)
    ours, theirs = np.random.default_rng(6), np.random.default_rng(6)
    with normal.THREAD_POOL:
        got = normal.standard_normal_threads(ours, 50_000, 2)
    assert same_bits(got, theirs.standard_normal(50_000, dtype=np.float32))


def test_depth_noise_drawn_by_threads_is_the_serial_frames():
    rng = np.random.default_rng(0)
    zbuf = rng.uniform(0.05, 3.0, (240, 320))  # some below d_min (0.1), none above d_max
    zbuf[rng.random((240, 320)) < 0.1] = np.inf
    gens = [np.random.default_rng(13) for _ in range(2)]
    serial = raster.depth_image(zbuf, 0.1, 10.0, 0.01, gens[0], threads=1)
    shared = raster.depth_image(zbuf, 0.1, 10.0, 0.01, gens[1], threads=2)
    assert same_bits(shared, serial)
    assert gens[0].bit_generator.state == gens[1].bit_generator.state


def test_depth_rows_shared_by_threads_take_the_serial_frames_normals():
    rng = np.random.default_rng(1)
    zbuf = rng.uniform(0.05, 3.0, (240, 320))
    zbuf[rng.random((240, 320)) < 0.3] = np.inf
    row_valid = np.count_nonzero(np.isfinite(zbuf) & (zbuf >= 0.1) & (zbuf <= 10.0), axis=1)
    gens = [np.random.default_rng(17) for _ in range(2)]
    serial = raster.depth_image(zbuf, 0.1, 10.0, 0.01, gens[0], threads=1)
    shared = raster.depth_image(
        zbuf, 0.1, 10.0, 0.01, gens[1], threads=3, row_valid=row_valid.astype(np.int64)
    )
    assert same_bits(shared, serial)
    assert gens[0].bit_generator.state == gens[1].bit_generator.state
