"""Rendering only the fruit's neighbourhood leaves the servo's trajectory unchanged."""

from pathlib import Path

import numpy as np

from workbench.perception.camera import RGBDCamera
from workbench.robot import CAMERA, UR3
from workbench.scene import load_scene
from workbench.servo.loop import LoopOptions, servo

DEMO = Path(__file__).resolve().parents[1] / "scenes" / "demo.json"


def test_roi_render_matches_the_full_frame_inside_the_roi():
    scene = load_scene(DEMO)
    oMc = UR3().frame_pose(np.array(scene.robot.start), CAMERA)
    camera = RGBDCamera(scene.intrinsics)
    full = camera.render(scene, oMc)
    roi = (100, 300, 200, 420)
    part = camera.render(scene, oMc, roi=roi)
    r0, r1, c0, c1 = roi
    np.testing.assert_array_equal(part.color[r0:r1, c0:c1], full.color[r0:r1, c0:c1])
    np.testing.assert_array_equal(part.depth[r0:r1, c0:c1], full.depth[r0:r1, c0:c1])
    assert not part.depth[:r0].any()  # outside: nothing cast, no depth


def test_servo_with_roi_follows_the_same_trajectory():
    scene = load_scene(DEMO)
    robot = UR3()
    q0 = np.array(scene.robot.start)
    a = servo(robot, scene, q0, LoopOptions(timeout_s=1.0))
    b = servo(robot, scene, q0, LoopOptions(timeout_s=1.0, roi_margin=1.0))
    assert a.frames == b.frames > 20
    np.testing.assert_allclose(b.history.q, a.history.q, atol=1e-9)
