"""Closed-form IK: every solution reproduces the pose, and the source configuration is found."""

import numpy as np
import pytest

from workbench.robot import CAMERA, TOOL0, UR3, wrap_to_pi


@pytest.fixture(scope="module")
def robot() -> UR3:
    return UR3()


@pytest.mark.parametrize("frame", [TOOL0, CAMERA])
def test_ik_reproduces_1000_random_poses_and_finds_their_source(robot, frame):
    rng = np.random.default_rng(3 if frame == TOOL0 else 4)
    for q in rng.uniform(robot.lower, robot.upper, size=(1000, 6)):
        target = robot.frame_pose(q, frame)
        solutions = robot.ik(target, frame)
        assert 1 <= len(solutions) <= 8
        for s in solutions:
            np.testing.assert_allclose(robot.frame_pose(s, frame), target, atol=1e-9)
        assert min(np.abs(wrap_to_pi(solutions - q)).max(axis=1)) < 1e-7


def test_generic_pose_has_eight_distinct_solutions(robot):
    q = np.array([0.4, -1.1, 1.3, -0.7, 1.1, 0.3])
    solutions = robot.ik(robot.frame_pose(q), TOOL0)
    assert len(solutions) == 8
    assert np.all(solutions > -np.pi) and np.all(solutions <= np.pi)


def test_pose_out_of_reach_has_no_solution(robot):
    far = np.eye(4)
    far[:3, 3] = [1.0, 0.0, 0.3]  # the UR3 reaches about 0.5 m
    assert robot.ik(far).shape == (0, 6)


def test_within_limits_solutions_are_sorted_by_distance_and_shifted_near_reference(robot):
    q = np.array([5.5, -1.1, 1.3, -0.7, 1.1, -5.9])  # beyond +-pi on joints 1 and 6
    solutions = robot.ik_within_limits(robot.frame_pose(q), q_ref=q)
    np.testing.assert_allclose(solutions[0], q, atol=1e-7)
    distances = np.linalg.norm(solutions - q, axis=1)
    assert np.all(np.diff(distances) >= 0)
    assert all(robot.within_limits(s) for s in solutions)


def test_ik_follows_a_base_moved_in_place():
    # the base's inverse is kept between IK calls, by the base's value: moving the base in
    # place must not leave the IK solving for the old one
    robot = UR3()
    q = np.array([0.4, -1.2, 1.0, -1.3, 1.1, 0.3])
    assert np.allclose(robot.ik_within_limits(robot.frame_pose(q, CAMERA), q, CAMERA)[0], q)
    robot.base[:3, 3] += [0.1, -0.05, 0.2]
    robot.base[:3, :3] = robot.base[:3, :3] @ np.array(
        [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0, 0, 1]]
    )
    moved = robot.frame_pose(q, CAMERA)
    assert np.allclose(robot.ik_within_limits(moved, q, CAMERA)[0], q, atol=1e-9)
    assert np.allclose(robot.frame_pose(robot.ik(moved, CAMERA)[0], CAMERA), moved, atol=1e-9)
