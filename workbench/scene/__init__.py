"""Scenes: the dataclasses every layer shares, their files (`vsirrt-scene/1`,
`vsirrt-points/1`), validation, and the seeded orchard generator.

`random_scene` needs the robot and the collision world; it imports them when called, so that
`workbench.world` (which imports `workbench.scene.model`) and this package do not import each
other at start-up.
"""

from workbench.scene.generate import Visibility, random_scene, target_visibility
from workbench.scene.io import (
    dumps_point_scene,
    dumps_scene,
    load_any,
    load_point_scene,
    load_scene,
    point_scene_from_dict,
    point_scene_to_dict,
    save_point_scene,
    save_scene,
    scene_from_dict,
    scene_to_dict,
)
from workbench.scene.model import (
    AlignedBox,
    Box,
    Camera,
    Capsule,
    Disc,
    Leaf,
    PointScene,
    RobotPlacement,
    Scene,
    Sphere,
)
from workbench.scene.validate import (
    POINTS_FORMAT,
    SCENE_FORMAT,
    SceneError,
    validate_point_scene,
    validate_scene,
)

__all__ = [
    "POINTS_FORMAT",
    "SCENE_FORMAT",
    "AlignedBox",
    "Box",
    "Camera",
    "Capsule",
    "Disc",
    "Leaf",
    "PointScene",
    "RobotPlacement",
    "Scene",
    "SceneError",
    "Sphere",
    "Visibility",
    "dumps_point_scene",
    "dumps_scene",
    "load_any",
    "load_point_scene",
    "load_scene",
    "point_scene_from_dict",
    "point_scene_to_dict",
    "random_scene",
    "save_point_scene",
    "save_scene",
    "scene_from_dict",
    "scene_to_dict",
    "target_visibility",
    "validate_point_scene",
    "validate_scene",
]
