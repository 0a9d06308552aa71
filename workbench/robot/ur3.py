"""The UR3 with its eye-in-hand camera and gripper, over pinocchio.

Names carry their frames (pinocchio's habit): ``oMf`` is the pose of frame f in the world,
``tool0Mcam`` the camera's pose in tool0, so a transform's direction is never a guess.
"""

from __future__ import annotations

import functools
from functools import cached_property

import numpy as np
import pinocchio as pin

from workbench.resources import asset_path
from workbench.robot.ik import (
    nearest_within_limits,
    rigid_inverse,
    solve_ik,
    solve_ik_within_limits,
)

ASSETS = asset_path("ur3")  # the repository's assets/ur3, shipped inside the package
URDF_PATH = ASSETS / "ur3.urdf"
SRDF_PATH = ASSETS / "ur3.srdf"

TOOL0 = "tool0"
CAMERA = "camera_optical_frame"
TCP = "tcp"
JOINT_NAMES = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
LINK_NAMES = (
    "base_link",
    "shoulder_link",
    "upper_arm_link",
    "forearm_link",
    "wrist_1_link",
    "wrist_2_link",
    "wrist_3_link",
    "tool0",
)


@functools.lru_cache(maxsize=1)
def _parsed_model() -> pin.Model:
    """The URDF, parsed once per process. Never handed out: every UR3 gets its own copy."""
    return pin.buildModelFromUrdf(str(URDF_PATH))


@functools.lru_cache(maxsize=1)
def _parsed_collision_geometry() -> pin.GeometryModel:
    return pin.buildGeomFromUrdf(_parsed_model(), str(URDF_PATH), pin.COLLISION)


def collision_geometry() -> pin.GeometryModel:
    """A fresh copy of the arm's collision GeometryModel (the URDF's collision shapes, parsed
    once per process); the caller may add obstacles and pairs to it and create its own data.
    The coal shapes themselves are shared, and never modified."""
    return _parsed_collision_geometry().copy()


def pose_from_xyz_rpy(xyz, rpy) -> np.ndarray:
    """(4,4) homogeneous transform from a position and roll-pitch-yaw (URDF convention)."""
    T = np.eye(4)
    T[:3, :3] = pin.rpy.rpyToMatrix(*map(float, rpy))
    T[:3, 3] = np.asarray(xyz, dtype=float)
    return T


class UR3:
    """Kinematics of our UR3: FK for any frame, frame Jacobians, limits, closed-form IK.

    `base` (4,4) is the pose of ``base_link`` in the world (the scene's `robot.base`).
    Not thread-safe: each thread that computes kinematics needs its own `UR3` (or `copy()`):
    each has its own model copy and data (the URDF itself is parsed once per process).
    """

    def __init__(self, base: np.ndarray | None = None) -> None:
        self.model = _parsed_model().copy()
        self.data = self.model.createData()
        self.base = np.eye(4) if base is None else np.asarray(base, dtype=float).copy()
        self.lower = self.model.lowerPositionLimit.copy()
        self.upper = self.model.upperPositionLimit.copy()
        self.velocity_limits = self.model.velocityLimit.copy()
        self._frame_ids: dict[str, int] = {}
        self._fixed: dict[tuple[str, str], np.ndarray] = {}
        self._frame_M_tool0: dict[str, np.ndarray] = {}  # IK: inverses of tool0Mframe
        self._base_inverse: tuple[bytes, np.ndarray | None] = (b"", None)  # (base bytes, inverse)

    def copy(self) -> UR3:
        return UR3(self.base)

    @property
    def nq(self) -> int:
        return self.model.nq

    def frame_id(self, frame: str) -> int:
        if frame not in self._frame_ids:
            if not self.model.existFrame(frame):
                raise ValueError(f"frame: unknown frame {frame!r}")
            self._frame_ids[frame] = self.model.getFrameId(frame)
        return self._frame_ids[frame]

    def within_limits(self, q: np.ndarray, tol: float = 0.0) -> bool:
        q = np.asarray(q, dtype=float)
        return bool(np.all(q >= self.lower - tol) and np.all(q <= self.upper + tol))

    # -- forward kinematics -------------------------------------------------------------
    def frame_pose(self, q: np.ndarray, frame: str = TOOL0) -> np.ndarray:
        """(4,4) world pose oMf of `frame` at configuration q (6,)."""
        fid = self.frame_id(frame)
        pin.forwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        return self.base @ pin.updateFramePlacement(self.model, self.data, fid).homogeneous

    def frame_poses(self, q: np.ndarray, frames: tuple[str, ...]) -> dict[str, np.ndarray]:
        """World poses of several frames with one forward-kinematics pass."""
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        return {f: self.base @ self.data.oMf[self.frame_id(f)].homogeneous for f in frames}

    def frame_position(self, q: np.ndarray, frame: str = TOOL0) -> np.ndarray:
        return self.frame_pose(q, frame)[:3, 3]

    def fixed_transform(self, parent: str, child: str) -> np.ndarray:
        """(4,4) parentMchild between two frames fixed to each other (e.g. tool0Mcamera)."""
        key = (parent, child)
        if key not in self._fixed:  # computed once: every IK call needs one
            q0 = pin.neutral(self.model)
            pin.framesForwardKinematics(self.model, self.data, q0)
            oMp = self.data.oMf[self.frame_id(parent)]
            oMc = self.data.oMf[self.frame_id(child)]
            self._fixed[key] = (oMp.inverse() * oMc).homogeneous
        return self._fixed[key].copy()

    @cached_property
    def tool0_M_camera(self) -> np.ndarray:
        return self.fixed_transform(TOOL0, CAMERA)

    @cached_property
    def camera_M_tcp(self) -> np.ndarray:
        return self.fixed_transform(CAMERA, TCP)

    # -- Jacobians ----------------------------------------------------------------------
    def frame_jacobian(self, q: np.ndarray, frame: str = TOOL0, local: bool = False) -> np.ndarray:
        """(6,6) Jacobian [linear; angular] of `frame`.

        local=False: velocities of the frame origin in world axes (LOCAL_WORLD_ALIGNED);
        local=True: in the frame's own axes (LOCAL), e.g. camera-frame twists for servoing.
        """
        ref = pin.ReferenceFrame.LOCAL if local else pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        J = pin.computeFrameJacobian(
            self.model, self.data, np.asarray(q, dtype=float), self.frame_id(frame), ref
        )
        if not local:
            R = self.base[:3, :3]
            J = np.vstack([R @ J[:3], R @ J[3:]])
        return J

    # -- inverse kinematics -------------------------------------------------------------
    def ik(self, oMf: np.ndarray, frame: str = TOOL0) -> np.ndarray:
        """All closed-form solutions (k, 6), k <= 8, wrapped to (-pi, pi], placing `frame` at
        the world pose oMf. `frame` must be fixed to tool0 (tool0, camera, tcp, gripper)."""
        return solve_ik(self._base_M_tool0(oMf, frame))

    def _base_M_tool0(self, oMf: np.ndarray, frame: str) -> np.ndarray:
        """tool0's pose in base_link that puts `frame` (fixed to tool0) at the world pose oMf."""
        frame_M_tool0 = self._frame_M_tool0.get(frame)
        if frame_M_tool0 is None:  # fixed: inverted once per frame
            frame_M_tool0 = self._frame_M_tool0[frame] = rigid_inverse(
                self.fixed_transform(TOOL0, frame)
            )
        key = self.base.tobytes()  # `base` may be changed in place: its inverse by its value
        if self._base_inverse[0] != key:
            self._base_inverse = (key, rigid_inverse(self.base))
        oMtool0 = np.asarray(oMf, dtype=float) @ frame_M_tool0
        return self._base_inverse[1] @ oMtool0

    def ik_within_limits(
        self, oMf: np.ndarray, q_ref: np.ndarray, frame: str = TOOL0
    ) -> np.ndarray:
        """IK solutions (k, 6) shifted by multiples of 2*pi to lie within the joint limits as
        near q_ref as possible, sorted by distance to q_ref (Euclidean in joint space)."""
        q_ref = np.asarray(q_ref, dtype=float)
        out = solve_ik_within_limits(self._base_M_tool0(oMf, frame), q_ref, self.lower, self.upper)
        return out[np.argsort(np.linalg.norm(out - q_ref, axis=1), kind="stable")]

    def _ik_within_limits_reference(
        self, oMf: np.ndarray, q_ref: np.ndarray, frame: str = TOOL0
    ) -> np.ndarray:
        """`ik_within_limits` through the plain-Python solver (the compiled one's reference)."""
        q_ref = np.asarray(q_ref, dtype=float)
        shifted = [
            s
            for q in self.ik(oMf, frame)
            if (s := nearest_within_limits(q, q_ref, self.lower, self.upper)) is not None
        ]
        if not shifted:
            return np.zeros((0, self.nq))
        out = np.array(shifted)
        return out[np.argsort(np.linalg.norm(out - q_ref, axis=1), kind="stable")]


def load_ur3(base: np.ndarray | None = None) -> UR3:
    return UR3(base)
