"""Plans in the perceived world are checked against the true scene (issue 12, item 6)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import workbench
from workbench.scene import Sphere, random_scene
from workbench.true_world import check_true_world, first_contact
from workbench.world import ArmWorld


@pytest.fixture(scope="module")
def perceived():
    scene = random_scene(1)
    return scene, workbench.plan(scene, planner="irrt", seed=1, world="perceived")


def test_perceived_result_says_whether_the_path_is_valid_in_the_true_scene(perceived):
    scene, result = perceived
    assert result.success
    valid = result.stats["true_world_valid"]
    assert isinstance(valid, bool)
    # independently: every state of the smoothed path, 4x finer than the check, in the true scene
    truth = ArmWorld.from_scene(scene, result.world.robot.copy(), resolution=0.0125)
    path = result.smoothed_path
    fine_ok = truth.is_state_valid(path[0]) and all(
        truth.is_motion_valid(a, b) for a, b in zip(path[:-1], path[1:], strict=True)
    )
    if valid:
        assert result.stats["true_world_contact"] is None and fine_ok
    else:
        assert not fine_ok


def test_true_world_plan_has_no_true_world_fields():
    result = workbench.plan(random_scene(1), planner="irrt", seed=1)
    assert "true_world_valid" not in result.stats


def test_a_hidden_fruit_on_the_path_is_reported_with_link_obstacle_and_t(perceived):
    scene, result = perceived
    path = result.smoothed_path
    robot = result.world.robot
    # a fruit the camera never saw, around the elbow halfway along the path
    mid = path[len(path) // 2]
    hidden = Sphere(center=tuple(robot.frame_position(mid, "forearm_link")), radius=0.03)
    truth = replace(scene, fruits=(*scene.fruits, hidden))
    check = check_true_world(truth, robot, path)
    assert check.valid is False
    contact = check.contact
    assert set(contact) == {"link", "obstacle", "t", "q"}
    assert contact["obstacle"] == f"fruits[{len(scene.fruits)}]"
    assert contact["link"] and 0.0 < contact["t"] <= 1.0
    world = ArmWorld.from_scene(truth, robot.copy())
    assert not world.is_state_valid(np.array(contact["q"]))
    assert check.stats() == {"true_world_valid": False, "true_world_contact": contact}


def test_first_contact_t_is_the_fraction_of_the_joint_path_length():
    # a free world except joint limits: a path leaving the limits halfway along its length
    scene = random_scene(1)
    robot = workbench.api.make_robot(scene)
    world = ArmWorld(robot, [], self_collision=False)
    q0 = np.zeros(6)
    q1 = q0.copy()
    q1[0] = robot.upper[0] - 0.5
    q2 = q1.copy()
    q2[0] = robot.upper[0] + 0.5  # leaves the limit 0.5 rad into the 1 rad second leg
    t, q = first_contact(world, np.array([q0, q1, q2]))
    total = (robot.upper[0] - 0.5) + 1.0
    expected = (robot.upper[0] - 0.5 + 0.5) / total
    assert q[0] > robot.upper[0]
    assert abs(t - expected) <= 0.05 / total + 1e-12  # within one check of the crossing
