"""The approach of a vs-irrt pick after the plan (issue-13, dense clusters): how it stops when
the known scene leaves it no free motion, and the turns it may make before the final slide."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import workbench.picking.run as run
from workbench.picking import NO_ERRORS, PickFailure, PickOptions, pick
from workbench.robot.ur3 import TCP
from workbench.scene import load_scene
from workbench.servo.loop import ServoStatus

DEMO = Path(__file__).resolve().parents[1] / "scenes" / "demo.json"


@pytest.fixture(scope="module")
def demo():
    return load_scene(DEMO)


def test_a_blocked_final_slide_is_reported_as_approach_blocked_without_contact(demo, monkeypatch):
    # No free slide in the known scene (free_slide answers None): nothing after the servo is
    # committed, so the trajectory ends where the servo converged.
    monkeypatch.setattr(run, "free_slide", lambda *args, **kwargs: None)
    out = pick(demo, method="vs-irrt", seed=1, options=PickOptions(errors=NO_ERRORS))
    assert out.failure == PickFailure.APPROACH_BLOCKED.value == "approach_blocked"
    assert not out.success and not out.collided
    assert out.servo is not None and out.servo.success
    np.testing.assert_array_equal(out.trajectory[-1, 1:], out.servo.history.q[-1])


def test_a_servo_the_guard_stops_hands_over_to_the_slide_from_where_it_stopped(demo, monkeypatch):
    # The servo's guard refuses every step after the 15th: the servo stops short of its
    # depth (BLOCKED) and the slide starts there, towards the centre seen in the last frame.
    # Without errors that centre is the true one to within the servo's depth and pixel
    # tolerances, and the slide ends with the TCP on it.
    servo = run.servo

    def guarded(*args, guard=None, **kwargs):
        steps = iter(range(10_000))
        return servo(*args, guard=lambda q: next(steps) < 15 and guard(q), **kwargs)

    monkeypatch.setattr(run, "servo", guarded)
    out = pick(demo, method="vs-irrt", seed=1, options=PickOptions(errors=NO_ERRORS))
    assert out.servo.status is ServoStatus.BLOCKED and out.servo.frames == 16
    assert out.success and not out.collided
    at_stop = np.flatnonzero((out.trajectory[:, 1:] == out.servo.q).all(axis=1))
    assert at_stop[-1] < len(out.trajectory) - 1  # the slide's rows follow the servo's stop
    robot = run.make_robot(demo)
    tcp = robot.frame_pose(out.trajectory[-1, 1:], TCP)[:3, 3]
    assert np.linalg.norm(tcp - np.asarray(demo.target.center)) < 0.002
