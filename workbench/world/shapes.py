"""Scene primitives as coal collision geometry, each with its pose in the world."""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np

from workbench.robot.ur3 import pose_from_xyz_rpy
from workbench.scene.model import Box, Capsule, Scene, Sphere


@dataclass(frozen=True)
class Obstacle:
    """A named piece of the world: coal geometry and its world pose oMobj (4,4)."""

    name: str
    geometry: coal.CollisionGeometry
    oMobj: np.ndarray


def rotation_z_to(direction: np.ndarray) -> np.ndarray:
    """(3,3) rotation taking the z axis onto the unit vector `direction`."""
    z = np.asarray(direction, dtype=float)
    z = z / np.linalg.norm(z)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def sphere_obstacle(name: str, sphere: Sphere) -> Obstacle:
    oM = np.eye(4)
    oM[:3, 3] = sphere.center
    return Obstacle(name, coal.Sphere(float(sphere.radius)), oM)


def capsule_obstacle(name: str, capsule: Capsule) -> Obstacle:
    p0, p1 = np.asarray(capsule.p0, dtype=float), np.asarray(capsule.p1, dtype=float)
    length = float(np.linalg.norm(p1 - p0))
    oM = np.eye(4)
    oM[:3, 3] = 0.5 * (p0 + p1)
    if length > 0.0:
        oM[:3, :3] = rotation_z_to(p1 - p0)
    # coal's Capsule(radius, lz): lz is the length of the cylindrical part, along z.
    return Obstacle(name, coal.Capsule(float(capsule.radius), length), oM)


def box_obstacle(name: str, box: Box) -> Obstacle:
    return Obstacle(name, coal.Box(*map(float, box.size)), pose_from_xyz_rpy(box.center, box.rpy))


def scene_obstacles(scene: Scene, include_target: bool = True) -> list[Obstacle]:
    """Every obstacle of the scene in a fixed order (target, fruits, branches, boxes).

    Leaves occlude the camera but do not block the arm (scene format), so they are left out.
    """
    obstacles = [sphere_obstacle("target", scene.target)] if include_target else []
    obstacles += [sphere_obstacle(f"fruits[{i}]", f) for i, f in enumerate(scene.fruits)]
    obstacles += [capsule_obstacle(f"branches[{i}]", b) for i, b in enumerate(scene.branches)]
    obstacles += [box_obstacle(f"boxes[{i}]", b) for i, b in enumerate(scene.boxes)]
    return obstacles


def octree_obstacle(points_world: np.ndarray, voxel: float, name: str = "octree") -> Obstacle:
    """A coal OcTree of the perceived point cloud (n,3), world frame, voxel edge `voxel` (m)."""
    points = np.ascontiguousarray(np.asarray(points_world, dtype=float).reshape(-1, 3))
    return Obstacle(name, coal.makeOctree(points, float(voxel)), np.eye(4))
