"""The approach of a vs-irrt pick after the plan (issue-13, dense clusters): how it stops when
the known scene leaves it no free motion, and the turns it may make before the final slide."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import workbench.picking.run as run
from workbench.picking import NO_ERRORS, PickFailure, PickOptions, pick
from workbench.scene import load_scene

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
