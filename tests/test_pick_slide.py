"""The final slide of a vs-irrt pick is checked against the known scene (issue-13, dense
clusters): a slide that would brush an obstacle is replaced by a turn (a roll about the optical
axis, an orbit about the fruit, or both) and a free slide, or refused."""

from __future__ import annotations

import numpy as np
import pytest

from workbench.api import make_robot
from workbench.picking import pick
from workbench.picking.run import cartesian_approach, free_slide
from workbench.robot.ur3 import CAMERA, TCP
from workbench.scene import random_scene
from workbench.scene.model import Sphere
from workbench.world.arm import ArmWorld
from workbench.world.shapes import sphere_obstacle

MARGIN = 0.005


@pytest.fixture(scope="module")
def setup():
    """The start pose of orchard scene 0, a fruit 12 cm down its optical axis, and a 1 cm
    obstacle where the camera body ends the straight slide (a neighbour beside the picking
    pose): the straight slide hits it, a camera that orbits the fruit first need not."""
    scene = random_scene(0)
    robot = make_robot(scene)
    q0 = np.asarray(scene.robot.start, dtype=float)
    cam = robot.frame_pose(q0, CAMERA)
    centre = cam[:3, 3] + 0.12 * cam[:3, 2]
    d_bar = float(robot.camera_M_tcp[2, 3])
    straight = cartesian_approach(robot, q0, centre, d_bar)
    blocker = robot.frame_pose(straight[-1], "camera_link")[:3, 3]
    world = ArmWorld(
        robot.copy(),
        [sphere_obstacle("blocker", Sphere(center=tuple(blocker), radius=0.01))],
        margin=MARGIN,
    )
    return robot, q0, centre, d_bar, straight, world


def test_the_straight_slide_is_blocked_by_the_obstacle(setup):
    _, q0, _, _, straight, world = setup
    chain = np.vstack([q0, straight])
    assert world.is_state_valid(q0)
    assert not all(world.is_motion_valid(a, b) for a, b in zip(chain[:-1], chain[1:], strict=True))


def test_free_slide_orbits_the_fruit_and_ends_on_it(setup):
    robot, q0, centre, d_bar, _, world = setup
    path = free_slide(robot, q0, centre, d_bar, world.is_motion_valid)
    assert path is not None
    chain = np.vstack([q0, path])
    assert all(world.is_motion_valid(a, b) for a, b in zip(chain[:-1], chain[1:], strict=True))
    assert np.linalg.norm(robot.frame_pose(path[-1], TCP)[:3, 3] - centre) < 1e-4
    # The arm still looks at the fruit: the camera's optical axis
    # at the end points at the centre.
    cam = robot.frame_pose(path[-1], CAMERA)
    to_centre = (centre - cam[:3, 3]) / np.linalg.norm(centre - cam[:3, 3])
    assert to_centre @ cam[:3, 2] > 1 - 1e-6


def test_free_slide_keeps_the_straight_slide_when_it_is_free(setup):
    robot, q0, centre, d_bar, straight, _ = setup
    empty = ArmWorld(robot.copy(), [], margin=MARGIN)
    path = free_slide(robot, q0, centre, d_bar, empty.is_motion_valid)
    np.testing.assert_allclose(path, straight)


def test_free_slide_rolls_the_camera_about_its_axis_when_a_finger_is_blocked(setup):
    # A 3 mm ball inside a finger (62 mm off the axis, 26 mm from its tip) where the straight
    # slide ends, 35 mm beyond the tip at the start (the slide is 61 mm): turning about the
    # optical axis swings the finger away from it, the camera staying where it is.
    robot, q0, centre, d_bar, straight, _ = setup
    finger = robot.frame_pose(straight[-1], "gripper_link") @ np.array([0.062, 0.0, 0.09, 1.0])
    ball = sphere_obstacle("ball", Sphere(center=tuple(finger[:3]), radius=0.003))
    world = ArmWorld(robot.copy(), [ball], margin=MARGIN)
    assert world.is_state_valid(q0)
    chain = np.vstack([q0, straight])
    assert not all(world.is_motion_valid(a, b) for a, b in zip(chain[:-1], chain[1:], strict=True))
    path = free_slide(robot, q0, centre, d_bar, world.is_motion_valid)
    assert path is not None
    chain = np.vstack([q0, path])
    assert all(world.is_motion_valid(a, b) for a, b in zip(chain[:-1], chain[1:], strict=True))
    start = robot.frame_pose(q0, CAMERA)
    turned = [robot.frame_pose(q, CAMERA) for q in path[: len(path) - len(straight)]]
    assert len(turned) >= 5  # at least 15 degrees in 3-degree steps
    for pose in turned:  # a pure roll: the camera's position and optical axis are kept
        np.testing.assert_allclose(pose[:3, 3], start[:3, 3], atol=1e-6)
        np.testing.assert_allclose(pose[:3, 2], start[:3, 2], atol=1e-6)
    assert np.linalg.norm(robot.frame_pose(path[-1], TCP)[:3, 3] - centre) < 1e-4


def test_free_slide_refuses_when_every_line_of_approach_is_blocked(setup):
    robot, q0, centre, d_bar, _, _ = setup
    # A 3.5 cm ball 4.5 cm before the fruit: every slide ends with the camera 5.9 cm from the
    # centre within 30 degrees of the axis, at most sqrt(5.9^2 + 4.5^2 - 2 5.9 4.5 cos 30) =
    # 3.0 cm from the ball's centre, inside it; the start (camera 7.5 cm from it) is free.
    axis = robot.frame_pose(q0, CAMERA)[:3, 2]
    wall = sphere_obstacle("wall", Sphere(center=tuple(centre - 0.045 * axis), radius=0.035))
    world = ArmWorld(robot.copy(), [wall], margin=MARGIN)
    assert world.is_state_valid(q0)
    assert free_slide(robot, q0, centre, d_bar, world.is_motion_valid) is None


def test_dense_seed_0_no_longer_slides_into_a_neighbour():
    # Before issue-13d this pick converged and then collided in the final slide; the slide is
    # now checked against the known scene, and no free line was found: it fails untouched.
    scene = random_scene(0, family="dense")
    result = pick(scene, method="vs-irrt", seed=0)
    assert result.servo is not None and result.servo.success
    assert not result.collided


def test_dense_seed_9_finds_an_endpoint_with_the_slide_clearance():
    # Before issue-13d no X_end of this scene had an approach corridor at the planner's 5 mm
    # margin (300 shell positions, every IK solution refused): planning_failed.
    scene = random_scene(9, family="dense")
    result = pick(scene, method="vs-irrt", seed=9)
    assert result.plan is not None and result.plan.endpoint.success
