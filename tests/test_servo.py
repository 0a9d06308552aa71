"""The translation controller (eqs. 15-19), the Fig. 11/12 simulation and the image loop."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from workbench.servo.controller import (
    ControllerOptions,
    camera_velocity,
    feature_errors,
    feature_rate,
)
from workbench.servo.simulate import SimOptions, project, simulate

F, CX, CY = 609.0, 320.0, 240.0
OPTS = ControllerOptions()


def features(p_cam: np.ndarray):
    uv = project(p_cam, OPTS)
    err = feature_errors(uv, p_cam[2], OPTS)
    return err.e_v1, err.e_v2


coord = st.floats(-0.3, 0.3)


@settings(derandomize=True, max_examples=60)
@given(x=coord, y=coord, z=st.floats(0.2, 1.5), vx=coord, vy=coord, vz=coord)
def test_feature_model_matches_finite_differences(x, y, z, vx, vy, vz):
    # a static point seen from a camera translating with v: the point moves by -v in the camera
    p, v, h = np.array([x, y, z]), np.array([vx, vy, vz]), 1e-6
    e1p, e2p = features(p - v * h)
    e1m, e2m = features(p + v * h)
    de1, de2 = feature_rate(project(p, OPTS), z, v, F, F, CX, CY)
    assert np.allclose((e1p - e1m) / (2 * h), de1, rtol=1e-5, atol=1e-4)
    assert (e2p - e2m) / (2 * h) == pytest.approx(de2, abs=1e-6)


def test_eq15_is_the_depth_pd_law():
    opts = ControllerOptions(kp2=2.0, kd2=3.0, d_bar=0.2)
    v = camera_velocity(np.array([CX, CY]), 0.6, opts)
    # e_v2 = 0.2 - 0.6 = -0.4; v_z = -2 / (1 + 3) * (-0.4) = 0.2; centred: v_p = 0
    assert v == pytest.approx([0.0, 0.0, 0.2])


def test_eq16_by_hand():
    opts = ControllerOptions(
        law="eq16", kp1=0.5, kd1=0.01, kp2=1.0, kd2=1.0, d_bar=0.4, max_speed=100.0
    )
    uv, d = np.array([CX + 60.9, CY - 121.8]), 0.5
    v = camera_velocity(uv, d, opts)
    vz = -1.0 / 2.0 * (0.4 - 0.5)  # 0.05
    m = np.array([60.9, -121.8])
    e1 = -m
    expected = (-0.5 * e1 + (0.01 / d) * m * vz) / (1 + (0.01 / d) * F)
    assert v[2] == pytest.approx(vz)
    assert v[:2] == pytest.approx(expected)


def test_eq19_applies_K_and_exp_minus_d():
    uv, d = np.array([CX + 100.0, CY + 50.0]), 0.5
    v19 = camera_velocity(uv, d, ControllerOptions())
    vz = -0.5 * (0.2 - d)
    m = np.array([100.0, 50.0])
    expected = 0.01 * (10.0 * m + (0.1 / d) * m * vz * math.exp(-d)) / (1 + 0.1 * F / d)
    assert v19[:2] == pytest.approx(expected)


@settings(derandomize=True, max_examples=60)
@given(x=coord, y=coord, z=st.floats(0.25, 1.5))
def test_commanded_velocity_reduces_both_errors(x, y, z):
    p = np.array([x, y, z])
    uv = project(p, OPTS)
    v = camera_velocity(uv, z, OPTS)
    e1, e2 = features(p)
    de1, de2 = feature_rate(uv, z, v, F, F, CX, CY)
    assert e1 @ de1 < 0 or np.linalg.norm(e1) < 1e-9
    assert e2 * de2 <= 0


def test_gate_holds_the_approach_until_centred():
    far_off = camera_velocity(np.array([CX + 300.0, CY]), 0.5, ControllerOptions(gate_sigma_px=30))
    centred = camera_velocity(np.array([CX, CY]), 0.5, ControllerOptions(gate_sigma_px=30))
    assert far_off[2] == pytest.approx(0.15 * math.exp(-10.0))
    assert centred[2] == pytest.approx(0.15)


def test_speed_cap_keeps_direction():
    opts = ControllerOptions(max_speed=0.05)
    uv = np.array([CX + 200.0, CY - 100.0])
    free = camera_velocity(uv, 0.8, ControllerOptions(max_speed=100.0))
    capped = camera_velocity(uv, 0.8, opts)
    assert np.linalg.norm(capped) == pytest.approx(0.05)
    assert capped / np.linalg.norm(capped) == pytest.approx(free / np.linalg.norm(free))


@pytest.mark.parametrize("gain", ["kp1", "kd1", "kp2", "kd2"])
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan])
def test_non_positive_gain_is_a_value_error_naming_it(gain, value):
    with pytest.raises(ValueError, match=gain):
        ControllerOptions(**{gain: value})


# -- the paper's simulation (section 6) -----------------------------------------------------
@pytest.fixture(scope="module")
def paper():
    return simulate()


def test_paper_case_starts_outside_the_image(paper):
    assert paper.column("v")[0] == pytest.approx(240 + 609 * 0.25 / 0.5)  # 544.5 > 480 rows


def test_pixel_error_converges_below_a_pixel_and_never_increases(paper):
    e = paper.column("e_px")
    assert e[-1] < 1.0
    assert np.all(np.diff(e) <= 0.0)


def test_image_trajectory_is_a_straight_line(paper):
    u, v = paper.column("u") - CX, paper.column("v") - CY
    assert np.allclose(u * (v[0]) - v * (u[0]), 0.0, atol=1e-6 * abs(u[0] * v[0]))


def test_depth_reaches_d_bar_without_overshoot(paper):
    d = paper.column("depth")
    assert d[-1] == pytest.approx(0.2, abs=0.002)
    assert np.all(d >= 0.2) and np.all(np.diff(d) <= 0)
    assert paper.overshoot_m == 0.0


def test_centring_finishes_before_the_depth_error_vanishes(paper):
    assert paper.centred_time_s is not None and paper.depth_time_s is not None
    assert paper.centred_time_s < paper.depth_time_s


def test_depth_time_is_the_first_order_law():
    # |e_v2(t)| = 0.3 exp(-0.5 t) with a zero-order hold at 30 Hz: (1 - 0.5/30)^k
    res = simulate()
    k = math.ceil(math.log(0.002 / 0.3) / math.log(1 - 0.5 / 30))
    assert res.depth_time_s == pytest.approx(k / 30)


def test_camera_speed_has_no_spike(paper):
    speed = np.linalg.norm(paper.history[:, 6:9], axis=1)
    assert np.all(np.diff(speed) <= 1e-12)  # it only decays from the start


def test_noise_needs_a_generator():
    with pytest.raises(ValueError, match="rng"):
        simulate(SimOptions(pixel_noise_px=1.0))


def test_noisy_simulation_is_deterministic_per_seed():
    opts = SimOptions(pixel_noise_px=1.0, depth_noise_m=0.001)
    a = simulate(opts, np.random.default_rng(4))
    b = simulate(opts, np.random.default_rng(4))
    assert np.array_equal(a.history, b.history)


# -- the CLI -------------------------------------------------------------------------------
def test_servo_sim_writes_the_csv_and_plots(tmp_path, capsys):
    from workbench.cli import main

    assert main(["servo-sim", "--out", str(tmp_path)]) == 0
    with (tmp_path / "servo.csv").open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["t", "u", "v", "depth", "e_px", "e_depth", "vx", "vy", "vz"]
    assert float(rows[1][1]) == pytest.approx(563.6)
    for name in ("pixel_trajectory", "camera_path", "errors", "velocities"):
        assert (tmp_path / f"{name}.png").stat().st_size > 1000
    assert "centred" in capsys.readouterr().out


def test_servo_sim_rejects_a_bad_gain_with_exit_2(tmp_path, capsys):
    from workbench.cli import main

    assert main(["servo-sim", "--kd2", "0", "--out", str(tmp_path)]) == 2
    assert "kd2" in capsys.readouterr().err
