"""Perceive from a camera pose (paper Fig. 9, step 1): one RGB-D image of the true scene, its
point cloud in the world as the robot believes it, and the target fruit's estimated centre."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from workbench.perception.camera import Frame, RGBDCamera
from workbench.perception.cloud import CloudOptions, to_world, world_cloud
from workbench.perception.detect import Detection, center_from_radius, detect_fruit
from workbench.robot.ur3 import CAMERA, UR3
from workbench.scene.model import Scene


@dataclass(frozen=True)
class Perception:
    """frame: the rendered image; points_world (n, 3): the cloud placed with the believed camera
    pose; detection; fruit_center (3,) world estimate (None when the target was not found);
    depth_source: "depth" or "radius" (the fruit nearer than d_min)."""

    frame: Frame
    points_world: np.ndarray
    detection: Detection
    fruit_center: np.ndarray | None
    depth_source: str | None


def perceive(
    scene: Scene,
    oMcam_true: np.ndarray,
    oMcam_believed: np.ndarray,
    rng: np.random.Generator | None,
    *,
    cloud: CloudOptions | None = None,
) -> Perception:
    """Render from the true camera pose; place what is seen with the believed one (the error
    between the two is the hand-eye and joint error of the error model)."""
    camera = RGBDCamera(scene.intrinsics)
    frame = camera.render(scene, oMcam_true, rng)
    points = world_cloud(frame.depth, scene.intrinsics, oMcam_believed, cloud)
    detection = detect_fruit(frame.color, frame.depth, scene.intrinsics)
    center, source = None, None
    if detection.found:
        if detection.center_cam is not None:
            center_cam, source = detection.center_cam, "depth"
        else:
            center_cam, source = center_from_radius(detection, scene.target.radius), "radius"
        center = to_world(center_cam[None, :], oMcam_believed)[0]
    return Perception(frame, points, detection, center, source)


def perceive_points(
    scene: Scene, robot: UR3, q: np.ndarray, rng: np.random.Generator | None
) -> np.ndarray:
    """The world point cloud (n, 3) the camera sees at configuration q (no pose error)."""
    oMcam = robot.frame_pose(q, CAMERA)
    return perceive(scene, oMcam, oMcam, rng).points_world
