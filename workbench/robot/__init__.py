"""The UR3 robot model: pinocchio kinematics, frame Jacobians, limits and closed-form IK."""

from workbench.robot.ik import UR3_DH, dh_forward, solve_ik, wrap_to_pi
from workbench.robot.ur3 import (
    ASSETS,
    CAMERA,
    JOINT_NAMES,
    LINK_NAMES,
    SRDF_PATH,
    TCP,
    TOOL0,
    UR3,
    URDF_PATH,
    load_ur3,
    pose_from_xyz_rpy,
)

__all__ = [
    "ASSETS",
    "CAMERA",
    "JOINT_NAMES",
    "LINK_NAMES",
    "SRDF_PATH",
    "TCP",
    "TOOL0",
    "UR3",
    "UR3_DH",
    "URDF_PATH",
    "dh_forward",
    "load_ur3",
    "pose_from_xyz_rpy",
    "solve_ik",
    "wrap_to_pi",
]
