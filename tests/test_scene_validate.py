"""One test per validation rule of both scene formats: the SceneError names the field."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scene_cases import BASE_POINTS, BASE_SCENE, POINT_CASES, SCENE_CASES, mutated

from workbench.scene import (
    Camera,
    SceneError,
    Sphere,
    point_scene_from_dict,
    scene_from_dict,
    validate_scene,
)
from workbench.scene.io import parse_text
from workbench.scene.validate import (
    UR3_LOWER,
    UR3_REACH_M,
    UR3_SHOULDER_IN_BASE,
    UR3_UPPER,
    point_box_distance,
    rpy_matrix,
)


def test_base_documents_are_valid():
    assert scene_from_dict(BASE_SCENE).name == "base"
    assert point_scene_from_dict(BASE_POINTS).dim == 2


@pytest.mark.parametrize(
    ("doc", "field"), [c[1:] for c in SCENE_CASES], ids=[c[0] for c in SCENE_CASES]
)
def test_scene_rule(doc, field):
    # Through text, as a file would be, so NaN/Infinity arrive as JSON's literals.
    from scene_cases import scene_text

    with pytest.raises(SceneError) as err:
        scene_from_dict(parse_text(scene_text(doc)))
    assert err.value.field == field
    message = str(err.value)
    assert "\n" not in message and field in message


@pytest.mark.parametrize(
    ("doc", "field"), [c[1:] for c in POINT_CASES], ids=[c[0] for c in POINT_CASES]
)
def test_point_rule(doc, field):
    from scene_cases import scene_text

    with pytest.raises(SceneError) as err:
        point_scene_from_dict(parse_text(scene_text(doc)))
    assert err.value.field == field
    assert "\n" not in str(err.value) and field in str(err.value)


def test_scene_error_is_a_value_error_with_the_field_first():
    err = SceneError("branches[2].radius", "must be > 0, got -1.0")
    assert isinstance(err, ValueError)
    assert str(err) == "branches[2].radius: must be > 0, got -1.0"
    assert str(err.with_source("a.json")) == "a.json: branches[2].radius: must be > 0, got -1.0"


def test_a_leaf_may_touch_the_target_because_leaves_do_not_block():
    doc = mutated(BASE_SCENE, ("leaves", 0, "center"), [0.32, 0.10, 0.35])
    assert scene_from_dict(doc).leaves[0].center == (0.32, 0.10, 0.35)


def test_touching_is_not_overlapping():
    # Fruit exactly r1 + r2 away along x: the gap is 0 (hand-worked), which is allowed.
    doc = mutated(BASE_SCENE, ("fruits", 0), {"center": [0.32 + 0.083, 0.10, 0.35], "radius": 0.04})
    doc["branches"] = []
    assert len(scene_from_dict(doc).fruits) == 1


def test_reach_limit_is_measured_from_the_shoulder_point():
    # Along +x at shoulder height: 0.499 m passes, 0.501 m fails.
    z = UR3_SHOULDER_IN_BASE[2]
    base = {k: v for k, v in BASE_SCENE.items() if k not in ("fruits", "branches", "leaves")}
    ok = mutated(base, ("target", "center"), [UR3_REACH_M - 0.001, 0.0, z])
    assert scene_from_dict(ok).target.center[0] == pytest.approx(0.499)
    bad = mutated(base, ("target", "center"), [UR3_REACH_M + 0.001, 0.0, z])
    with pytest.raises(SceneError, match="reach"):
        scene_from_dict(bad)


def test_reach_follows_a_rotated_base():
    # Base yawed 90 deg and moved: the target 0.3 m along the world y axis from the base is
    # 0.3 m along the base's own x axis, within reach.
    base = {
        k: v for k, v in BASE_SCENE.items() if k not in ("fruits", "branches", "leaves", "boxes")
    }
    doc = mutated(
        base, ("robot", "base"), {"position": [1.0, 2.0, 0.0], "rpy": [0, 0, math.pi / 2]}
    )
    doc = mutated(doc, ("target", "center"), [1.0, 2.3, 0.3])
    assert scene_from_dict(doc).robot.base_position == (1.0, 2.0, 0.0)


def test_validate_scene_checks_dataclasses_built_in_code():
    scene = scene_from_dict(BASE_SCENE)
    with pytest.raises(SceneError) as err:
        validate_scene(replace(scene, fruits=(Sphere(center=(0.0, 0.5, 0.3), radius=math.nan),)))
    assert err.value.field == "fruits[0].radius"
    with pytest.raises(SceneError) as err:
        validate_scene(replace(scene, camera=Camera(d_min=0.5, d_max=0.4)))
    assert err.value.field == "camera.d_max"
    with pytest.raises(SceneError) as err:
        validate_scene(scene.with_target((0.9, 0.0, 0.3)))
    assert err.value.field == "target.center"


def test_rpy_matrix_matches_pinocchio():
    import pinocchio as pin

    rpy = (0.3, -0.7, 2.1)
    np.testing.assert_allclose(rpy_matrix(rpy), pin.rpy.rpyToMatrix(*rpy), atol=1e-12)


def test_point_box_distance_hand_worked():
    from workbench.scene import Box

    box = Box(center=(0.0, 0.0, 0.0), size=(2.0, 2.0, 2.0), rpy=(0.0, 0.0, math.pi / 4))
    # (2, 0, 0) rotated into the box frame is (sqrt2, -sqrt2, 0): 0.414 from each of two faces.
    assert point_box_distance((2.0, 0.0, 0.0), box) == pytest.approx(
        math.hypot(2**0.5 - 1, 2**0.5 - 1)
    )
    assert point_box_distance((0.5, 0.5, 0.5), box) == 0.0


def test_joint_limit_table_matches_the_robot_model():
    from workbench.robot import UR3

    robot = UR3()
    np.testing.assert_allclose(UR3_LOWER, robot.lower)
    np.testing.assert_allclose(UR3_UPPER, robot.upper)
    shoulder = robot.frame_pose(np.zeros(6), "shoulder_link")[:3, 3]
    np.testing.assert_allclose(UR3_SHOULDER_IN_BASE, shoulder, atol=1e-12)


def test_reach_rule_admits_every_target_the_arm_can_pick_head_on():
    # Independent check of the rule against the kinematics: a target 0.5 m from the shoulder
    # along the arm's own plane can be reached by the tcp with the approach pointing outward.
    from workbench.robot import TCP, UR3

    robot = UR3()
    shoulder = np.asarray(UR3_SHOULDER_IN_BASE)
    direction = np.array([1.0, 0.0, 0.3]) / np.linalg.norm([1.0, 0.0, 0.3])
    target = shoulder + UR3_REACH_M * direction
    oMtcp = np.eye(4)
    z = direction
    x = np.cross([0.0, 0.0, 1.0], z)
    x /= np.linalg.norm(x)
    oMtcp[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    oMtcp[:3, 3] = target
    solutions = robot.ik(oMtcp, TCP)
    assert len(solutions) > 0
    np.testing.assert_allclose(robot.frame_pose(solutions[0], TCP)[:3, 3], target, atol=1e-6)
