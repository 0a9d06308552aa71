"""Depth image -> point cloud -> OcTree, against a known box."""

from __future__ import annotations

import numpy as np
import pytest

from workbench.perception.camera import RenderOptions, RGBDCamera, look_at, rpy_matrix
from workbench.perception.cloud import (
    CloudOptions,
    depth_to_points,
    make_octree,
    world_cloud,
)
from workbench.scene.model import Box, Camera, RobotPlacement, Scene, Sphere

K_NOISE = 0.005


def box_signed_distance(p: np.ndarray, box: Box) -> np.ndarray:
    """Signed distance (n,) of world points (n, 3) to an oriented box's surface."""
    R = rpy_matrix(box.rpy)
    q = np.abs((p - np.asarray(box.center)) @ R) - 0.5 * np.asarray(box.size)
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
    inside = np.minimum(q.max(axis=1), 0.0)
    return outside + inside


def render_box(box: Box, oMc, rng):
    scene = Scene(
        name="b",
        robot=RobotPlacement(),
        target=Sphere(center=(0, 0, -50.0), radius=0.01),
        boxes=(box,),
    )
    cam = RGBDCamera(options=RenderOptions(depth_noise_k=K_NOISE))
    return cam.render(scene, oMc, rng)


def test_back_projection_of_a_hand_worked_pixel():
    depth = np.zeros((480, 640), np.float32)
    depth[300, 400] = 2.0
    p = depth_to_points(depth, Camera())
    assert p == pytest.approx(np.array([[(400 - 320) * 2 / 609, (300 - 240) * 2 / 609, 2.0]]))


def test_cloud_of_a_tilted_box_lies_on_the_box_within_the_noise():
    box = Box(center=(1.0, 0.2, 0.3), size=(0.4, 0.3, 0.2), rpy=(0.3, -0.2, 0.5))
    oMc = look_at((0.2, -0.3, 0.7), box.center)
    frame = render_box(box, oMc, np.random.default_rng(2))
    pts = world_cloud(frame.depth, Camera(), oMc, CloudOptions(stride=1))
    assert len(pts) > 5000
    z = depth_to_points(frame.depth, Camera())[:, 2]
    sd = box_signed_distance(pts, box)
    # depth noise sigma = k z^2 along the optical axis moves a point at most that far off
    # the surface; 5 sigma bounds every one of the samples here
    assert np.all(np.abs(sd) <= 5 * K_NOISE * z**2 + 1e-6)
    assert np.sqrt(np.mean(sd**2)) < np.sqrt(np.mean((K_NOISE * z**2) ** 2))


def test_octree_has_the_voxel_size_and_covers_the_points():
    box = Box(center=(1.0, 0.0, 0.3), size=(0.4, 0.4, 0.4))
    oMc = look_at((0.0, 0.0, 0.3), box.center)
    frame = render_box(box, oMc, None)
    pts = world_cloud(frame.depth, Camera(), oMc)
    tree = make_octree(pts, voxel=0.05)
    assert tree.getResolution() == pytest.approx(0.05)
    boxes = np.asarray(tree.toBoxes())  # rows: x, y, z, size, occupancy, threshold
    centres = boxes[:, :3]
    # every point falls in some occupied voxel (centre within half a voxel on each axis)
    sample = pts[:: max(1, len(pts) // 200)]
    inside = np.all(
        np.abs(sample[:, None, :] - centres[None]) <= boxes[None, :, 3:4] / 2 + 1e-9, axis=2
    )
    assert inside.any(axis=1).all()


def test_cloud_options_reject_bad_values():
    with pytest.raises(ValueError, match="stride"):
        CloudOptions(stride=0)
    with pytest.raises(ValueError, match="voxel"):
        make_octree(np.zeros((3, 3)), voxel=0.0)
