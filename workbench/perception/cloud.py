"""Depth image -> point cloud -> coal OcTree (the paper's Octomap, section 1 step 1).

Back-projection with the pinhole model: a pixel (u, v) with depth Z is the camera-frame point
((u - c_x) Z / f_x, (v - c_y) Z / f_y, Z); the optical-frame pose oMc takes it to the world.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from workbench.scene.model import Camera


@dataclass(frozen=True, kw_only=True)
class CloudOptions:
    """`stride`: keep every stride-th pixel in each direction (1 = all); `voxel` (m): the
    OcTree's leaf size."""

    stride: int = 2
    voxel: float = 0.02

    def __post_init__(self) -> None:
        if self.stride < 1:
            raise ValueError(f"stride = {self.stride}: must be >= 1")
        if not (math.isfinite(self.voxel) and self.voxel > 0):
            raise ValueError(f"voxel = {self.voxel}: must be a finite number > 0")


def depth_to_points(
    depth: np.ndarray, camera: Camera, stride: int = 1, mask: np.ndarray | None = None
) -> np.ndarray:
    """Camera-frame points (n, 3) of the pixels of `depth` (H, W) m with depth > 0, every
    `stride`-th pixel, optionally only where `mask` (H, W) bool is True."""
    z = np.asarray(depth, dtype=np.float64)[::stride, ::stride]
    vs, us = np.mgrid[0 : depth.shape[0] : stride, 0 : depth.shape[1] : stride]
    keep = z > 0
    if mask is not None:
        keep &= np.asarray(mask, dtype=bool)[::stride, ::stride]
    zk = z[keep]
    x = (us[keep] - camera.cx) * zk / camera.fx
    y = (vs[keep] - camera.cy) * zk / camera.fy
    return np.column_stack([x, y, zk])


def to_world(points_cam: np.ndarray, oMc: np.ndarray) -> np.ndarray:
    """World points (n, 3) of camera-frame points (n, 3) seen from the pose oMc (4, 4)."""
    return points_cam @ oMc[:3, :3].T + oMc[:3, 3]


def world_cloud(
    depth: np.ndarray,
    camera: Camera,
    oMc: np.ndarray,
    options: CloudOptions | None = None,
    mask: np.ndarray | None = None,
) -> np.ndarray:
    """The depth image's point cloud (n, 3) in the world frame."""
    opt = CloudOptions() if options is None else options
    return to_world(depth_to_points(depth, camera, opt.stride, mask), oMc)


def make_octree(points_world: np.ndarray, voxel: float = 0.02):
    """A coal.OcTree of world points (n, 3) with leaf size `voxel` (m)."""
    import coal

    if not (math.isfinite(voxel) and voxel > 0):
        raise ValueError(f"voxel = {voxel}: must be a finite number > 0")
    pts = np.ascontiguousarray(points_world, dtype=np.float64)
    return coal.makeOctree(pts, float(voxel))
