"""The approach of a pick in a dense cluster (issue-13): how the vs-irrt servo and slide stop
when the known scene leaves them no free motion, and the X_end the planner falls back on."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import workbench.picking.run as run
from workbench.picking import NO_ERRORS, PickFailure, PickOptions, pick
from workbench.robot.ur3 import TCP
from workbench.scene import load_scene, random_scene
from workbench.servo.loop import ServoStatus

DEMO = Path(__file__).resolve().parents[1] / "scenes" / "demo.json"


@pytest.fixture(scope="module")
def demo():
    return load_scene(DEMO)


def test_a_blocked_final_slide_is_reported_as_approach_blocked_without_contact(demo, monkeypatch):
    # No free slide in the known scene (free_slide answers None): nothing after the servo is
    # committed, so the trajectory ends where the servo converged.
    monkeypatch.setattr(run, "free_slide", lambda *args, **kwargs: None)
    out = pick(demo, method="vs-irrt", seed=1, options=PickOptions(errors=NO_ERRORS, replans=0))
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


def _candidate(name: str, success: bool = True) -> SimpleNamespace:
    return SimpleNamespace(name=name, success=success)


def test_the_last_resort_replaces_only_the_last_candidate_and_is_made_once():
    shell = [_candidate("shell 0"), _candidate("shell 1"), _candidate("shell 2")]
    made = []

    def line_of_sight():
        made.append(1)
        return _candidate("line of sight")

    candidates = run._LastResort(shell, 2, line_of_sight)
    assert [candidates[k].name for k in (0, 1, 2, 2)] == [
        "shell 0",
        "shell 1",
        "line of sight",
        "line of sight",
    ]
    assert len(made) == 1


def test_a_failed_last_resort_leaves_the_sequence_its_own_candidate():
    shell = [_candidate("shell 0"), _candidate("shell 1")]
    candidates = run._LastResort(shell, 1, lambda: _candidate("line of sight", success=False))
    assert candidates[1].name == "shell 1"


def test_dense_seed_11_plans_to_the_line_of_sight_after_the_shell_x_end_exhausts_its_share():
    # Before: the shell's X_end used a third of the budget without reaching it, the shell gave
    # no other X_end, and the rest of the budget went unused (planning_failed). Now the
    # line-of-sight X_end gets the rest: two tries, the second planned. (Round 5's schedule,
    # three candidates sharing the budget evenly, is the one where this happened.)
    out = pick(
        random_scene(11, family="dense"),
        method="vs-irrt",
        seed=11,
        endpoint_tries=3,
        try_growth=1,
    )
    assert out.plan is not None and out.plan.success
    assert out.plan.stats["endpoint_tries"] == 2


def test_a_pick_whose_every_slide_is_blocked_plans_again_and_picks_from_another_x_end():
    # Dense seed 17: after the servo no slide (turns included) keeps 2 mm from the known
    # neighbours, so round 5 failed it (approach_blocked). Planning again from there to an
    # X_end with a free slide at the centre the servo saw, and servoing again, picks it.
    out = pick(random_scene(17, family="dense"), method="vs-irrt", seed=17)
    assert out.success and not out.collided
    assert out.replans == 1
    assert out.to_json()["pick"]["replans"] == 1
    # the trajectory's clock runs on through both plans and servos
    assert np.all(np.diff(out.trajectory[:, 0]) >= 0)


def test_without_replans_the_same_pick_ends_approach_blocked():
    out = pick(
        random_scene(17, family="dense"),
        method="vs-irrt",
        seed=17,
        options=PickOptions(replans=0),
    )
    assert out.failure == PickFailure.APPROACH_BLOCKED.value
    assert out.replans == 0 and not out.collided


def test_a_negative_replans_names_the_option():
    with pytest.raises(ValueError, match="replans"):
        PickOptions(replans=-1)
