"""Collision worlds: the arm against scene primitives or a perceived octree (the compiled sphere
kernel with certified edges, or coal discretised), and the 2-D/3-D point-robot worlds of the
paper's Table 1."""

from workbench.kernel import nearest as _nearest
from workbench.planners.space import Space
from workbench.world.arm import DEFAULT_RESOLUTION, ArmWorld, disabled_link_pairs
from workbench.world.kernel_world import KernelWorld, SphereWorld, coal_recheck
from workbench.world.shapes import Obstacle, octree_obstacle, scene_obstacles

# `--param checker=...`: the arm world's class by name.
CHECKERS = {"kernel": KernelWorld, "spheres": SphereWorld, "coal": ArmWorld}
DEFAULT_CHECKER = "kernel"


def arm_space(robot) -> Space:
    """The arm's joint space for the planners: its joint limits, the Euclidean metric, and the
    compiled nearest-neighbour scan (workbench.kernel.nearest: the same answers as the trees'
    numpy scan, ~10x faster per query at the trees' usual sizes)."""
    return Space(robot.lower, robot.upper, nearest=_nearest.nearest)


def checker_class(name: str) -> type:
    """The world class of checker `name` (`kernel`, `spheres` or `coal`)."""
    if name not in CHECKERS:
        raise ValueError(f"checker: {name!r} is not one of {', '.join(CHECKERS)}")
    return CHECKERS[name]


__all__ = [
    "CHECKERS",
    "DEFAULT_CHECKER",
    "DEFAULT_RESOLUTION",
    "ArmWorld",
    "arm_space",
    "KernelWorld",
    "Obstacle",
    "SphereWorld",
    "checker_class",
    "coal_recheck",
    "disabled_link_pairs",
    "octree_obstacle",
    "scene_obstacles",
]
