"""Collision worlds: the arm against scene primitives or a perceived octree (coal), and the
2-D/3-D point-robot worlds of the paper's Table 1."""

from workbench.world.arm import DEFAULT_RESOLUTION, ArmWorld, disabled_link_pairs
from workbench.world.shapes import Obstacle, octree_obstacle, scene_obstacles

__all__ = [
    "DEFAULT_RESOLUTION",
    "ArmWorld",
    "Obstacle",
    "disabled_link_pairs",
    "octree_obstacle",
    "scene_obstacles",
]
