"""The error model of a picking trial: what vision and joints get wrong (seeded).

Defaults, documented for the harvest benchmark (benchmarks.md):
- joint encoder bias: each joint's true angle differs from the measured one by a constant
  drawn from N(0, (0.3 deg)^2); at the UR3's 0.5 m reach that moves the tool by a few mm;
- hand-eye calibration bias: the camera's true pose in tool0 differs from the calibrated one
  by a translation from N(0, (2 mm)^2) per axis and a rotation from N(0, (0.5 deg)^2) per axis;
- depth noise: the simulated camera's sigma = 0.005 Z^2 (workbench.perception.camera).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from workbench.robot.ur3 import CAMERA, TOOL0, UR3


@dataclass(frozen=True, kw_only=True)
class ErrorModel:
    joint_bias_deg: float = 0.3
    hand_eye_translation_m: float = 0.002
    hand_eye_rotation_deg: float = 0.5
    depth_noise: bool = True

    def __post_init__(self) -> None:
        for name in ("joint_bias_deg", "hand_eye_translation_m", "hand_eye_rotation_deg"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and np.isfinite(value) and value >= 0):
                raise ValueError(f"{name}: {value!r} must be a finite number >= 0")

    def sample(self, rng: np.random.Generator) -> ErrorSample:
        bias = np.radians(self.joint_bias_deg) * rng.standard_normal(6)
        rotvec = np.radians(self.hand_eye_rotation_deg) * rng.standard_normal(3)
        offset = np.eye(4)
        offset[:3, :3] = _rotation(rotvec)
        offset[:3, 3] = self.hand_eye_translation_m * rng.standard_normal(3)
        return ErrorSample(joint_bias=bias, camera_offset=offset)


NO_ERRORS = ErrorModel(
    joint_bias_deg=0.0, hand_eye_translation_m=0.0, hand_eye_rotation_deg=0.0, depth_noise=False
)


@dataclass(frozen=True)
class ErrorSample:
    """joint_bias (6,): q_true = q_measured + joint_bias; camera_offset (4,4): the true camera
    pose is the calibrated one times this (calibMtrue)."""

    joint_bias: np.ndarray
    camera_offset: np.ndarray


def _rotation(rotvec: np.ndarray) -> np.ndarray:
    """Rodrigues' formula: the rotation matrix of a rotation vector (3,)."""
    angle = float(np.linalg.norm(rotvec))
    if angle < 1e-15:
        return np.eye(3)
    k = rotvec / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


class TrueArm:
    """The arm as the world sees it while the controller believes the nominal model.

    frame_pose(q) is the *true* pose of a frame at the measured configuration q (the joint bias
    and, for the camera, the hand-eye bias applied): what the camera renders from and what the
    judge checks. frame_jacobian(q) is the nominal model's: what the controller computes with.
    """

    def __init__(self, robot: UR3, errors: ErrorSample) -> None:
        self.robot = robot
        self.errors = errors
        self.velocity_limits = robot.velocity_limits
        self.lower = robot.lower
        self.upper = robot.upper
        self._tool0Mcam_true = robot.tool0_M_camera @ errors.camera_offset

    def true_q(self, q: np.ndarray) -> np.ndarray:
        return np.asarray(q, dtype=float) + self.errors.joint_bias

    def frame_pose(self, q: np.ndarray, frame: str) -> np.ndarray:
        if frame == CAMERA:
            return self.robot.frame_pose(self.true_q(q), TOOL0) @ self._tool0Mcam_true
        return self.robot.frame_pose(self.true_q(q), frame)

    def believed_pose(self, q: np.ndarray, frame: str) -> np.ndarray:
        return self.robot.frame_pose(q, frame)

    def frame_jacobian(self, q: np.ndarray, frame: str, local: bool = False) -> np.ndarray:
        return self.robot.frame_jacobian(q, frame, local=local)
