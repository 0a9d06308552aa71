"""The dense scene family (`scene random --family dense`), and the orchard family unchanged."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from workbench.robot import CAMERA, UR3
from workbench.scene import dumps_scene, random_scene, target_visibility
from workbench.scene.generate import (
    DENSE_MIN_BRANCHES,
    DENSE_MIN_FRUITS,
    DENSE_PICK_CLEARANCE,
    crowding,
)
from workbench.scene.model import Capsule, RobotPlacement, Scene, Sphere
from workbench.world import ArmWorld

# sha256 of `workbench scene random --seed N` written by round 1's generator (commit 4991fad)
ORCHARD_SHA256 = {
    0: "cd7aec8d17697716a220b6d3d23affac2c0a611d6a220fdeaf837ec75f7d0656",
    3: "15c05dc7988269d4bcb329de2d9a37122a3aa6c03c382de68e74343ed455c24c",
}


@pytest.mark.parametrize("seed", sorted(ORCHARD_SHA256))
def test_orchard_scenes_are_byte_identical_to_round_one(seed):
    text = dumps_scene(random_scene(seed))
    assert hashlib.sha256(text.encode()).hexdigest() == ORCHARD_SHA256[seed]


@pytest.fixture(scope="module")
def dense():
    return {seed: random_scene(seed, family="dense") for seed in (2, 5)}


def test_dense_scenes_crowd_the_target(dense):
    for scene in dense.values():
        fruits, branches = crowding(scene)
        assert fruits >= DENSE_MIN_FRUITS and branches >= DENSE_MIN_BRANCHES
        assert len(scene.leaves) >= 3


def test_dense_scene_is_seeded(dense):
    assert dumps_scene(random_scene(5, family="dense")) == dumps_scene(dense[5])
    assert dense[5].name == "dense-5"


def test_dense_start_is_free_and_sees_the_target(dense):
    robot = UR3()
    for scene in dense.values():
        q = np.asarray(scene.robot.start)
        assert ArmWorld.from_scene(scene, robot).is_state_valid(q)
        assert target_visibility(scene, robot.frame_pose(q, CAMERA)).visible


def test_unknown_family_is_refused():
    with pytest.raises(ValueError, match="family"):
        random_scene(1, family="jungle")


def test_crowding_counts_surfaces_within_ten_centimetres():
    target = Sphere(center=(0.0, 0.0, 0.5), radius=0.04)
    near = Sphere(center=(0.0, 0.15, 0.5), radius=0.03)  # gap 0.15 - 0.07 = 0.08 m
    far = Sphere(center=(0.0, 0.25, 0.5), radius=0.03)  # gap 0.18 m
    branch = Capsule(p0=(0.13, -1.0, 0.5), p1=(0.13, 1.0, 0.5), radius=0.01)  # gap 0.08 m
    scene = Scene(
        name="c",
        robot=RobotPlacement(),
        target=target,
        fruits=(near, far),
        branches=(branch,),
    )
    assert crowding(scene) == (1, 1)


def test_dense_picking_pose_keeps_its_clearance_from_the_neighbours(dense):
    for scene in dense.values():
        robot = UR3()
        view = robot.frame_pose(np.asarray(scene.robot.start), CAMERA)
        oMtcp = view @ robot.camera_M_tcp
        oMtcp[:3, 3] = scene.target.center
        clear = ArmWorld.from_scene(scene, robot, include_target=False, margin=DENSE_PICK_CLEARANCE)
        assert any(clear.is_state_valid(q) for q in robot.ik(oMtcp, "tcp"))
