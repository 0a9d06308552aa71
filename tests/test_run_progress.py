"""Progress of the servo loop and the pick through workbench.progress: what is reported, and
that a watcher returning False stops the run."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from workbench.perception.camera import RGBDCamera
from workbench.picking import pick
from workbench.progress import PHASES, Cancelled, RunProgress
from workbench.robot import CAMERA, UR3
from workbench.scene import load_scene
from workbench.servo.loop import LoopOptions, servo, servo_fraction

DEMO = Path(__file__).resolve().parents[1] / "scenes" / "demo.json"
SHORT = LoopOptions(timeout_s=1.0)


@pytest.fixture(scope="module")
def demo():
    return load_scene(DEMO)


@pytest.fixture(scope="module")
def watched(demo):
    events: list[RunProgress] = []
    result = servo(UR3(), demo, np.array(demo.robot.start), SHORT, progress=events.append)
    return result, events


def test_servo_reports_every_frame(watched):
    result, events = watched
    assert len(events) == result.frames
    assert all(e.phase == "servo" and 0.0 <= e.fraction <= 1.0 for e in events)
    np.testing.assert_allclose([e.frame["t"] for e in events], result.history.t)
    np.testing.assert_allclose([e.frame["e_px"] for e in events], result.history.e_px)
    np.testing.assert_allclose(np.array([e.frame["v"] for e in events]), result.history.v)


def test_servo_frame_image_is_the_rendered_frame_in_rgb(demo, watched):
    result, events = watched
    k = 7
    oMc = UR3().frame_pose(result.history.q[k], CAMERA)
    bgr = RGBDCamera(demo.intrinsics).render(demo, oMc).color
    image = events[k].frame["image"]
    assert image.shape == (demo.intrinsics.height, demo.intrinsics.width, 3)
    assert image.dtype == np.uint8
    np.testing.assert_array_equal(image, bgr[..., ::-1])


def test_watching_does_not_change_the_servo(demo, watched):
    result, _ = watched
    alone = servo(UR3(), demo, np.array(demo.robot.start), SHORT)
    np.testing.assert_array_equal(alone.history.q, result.history.q)


def test_servo_stops_when_the_watcher_says_no(demo):
    calls = []

    def stop_at_fifth(event: RunProgress) -> bool:
        calls.append(event)
        return len(calls) < 5

    with pytest.raises(Cancelled, match="servo"):
        servo(UR3(), demo, np.array(demo.robot.start), SHORT, progress=stop_at_fifth)
    assert len(calls) == 5


def test_servo_fraction_is_the_log_share_of_the_error_left():
    opt = LoopOptions(tol_px=1.0, tol_depth_m=0.002)
    # normalised error 100 at the start, 10 now: half way on a log scale
    assert servo_fraction(0, 600, 10.0, 0.0, 100.0, opt) == pytest.approx(0.5)
    # depth dominates: |e_d| / tol = 0.02 / 0.002 = 10
    assert servo_fraction(0, 600, 1.0, 0.02, 100.0, opt) == pytest.approx(0.5)
    # within tolerance: done
    assert servo_fraction(3, 600, 0.5, 0.001, 100.0, opt) == 1.0
    # nothing detected yet: the share of the timeout spent
    assert servo_fraction(150, 600, math.nan, math.nan, None, opt) == pytest.approx(0.25)


@pytest.fixture(scope="module")
def picked(demo):
    events: list[RunProgress] = []
    result = pick(demo, "vs-irrt", seed=1, progress=events.append)
    return result, events


def test_pick_reports_its_phases_in_order(picked):
    result, events = picked
    phases = [e.phase for e in events]
    seen = list(dict.fromkeys(phases))
    assert seen == list(PHASES)  # perceive, plan, execute, servo, approach, done
    assert events[-1].fraction == 1.0
    assert all(
        b.fraction >= a.fraction
        for a, b in zip(events, events[1:], strict=False)
        if a.phase != "servo" or b.phase != "servo"
    )


def test_pick_forwards_every_servo_frame(picked):
    result, events = picked
    frames = [e for e in events if e.frame is not None]
    assert result.servo is not None and len(frames) == result.servo.frames
    assert all(0.25 <= e.fraction <= 0.95 for e in frames)


def test_pick_stops_when_the_watcher_says_no_during_planning(demo):
    phases = []

    def stop_when_planning(event: RunProgress) -> bool:
        phases.append(event.phase)
        return event.phase != "plan"

    with pytest.raises(Cancelled, match="plan"):
        pick(demo, "vs-irrt", seed=1, progress=stop_when_planning)
    assert phases == ["perceive", "plan"]
