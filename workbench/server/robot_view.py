"""The UR3 in the 3-D view: the arm at its configuration with the camera frustum, the ghost arm
(X_end, red when unreachable) and the opaque red copy that shows only colliding links."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import viser
import viser.extras

from workbench.robot import CAMERA, UR3, URDF_PATH, pose_from_xyz_rpy
from workbench.scene.model import Scene
from workbench.server.palette import COLLIDING_LINK, GHOST, GHOST_BAD
from workbench.server.view_layer import ViewLayer
from workbench.server.view_shapes import wxyz_of


class PosedUrdf(viser.extras.ViserUrdf):
    """viser's URDF scene with a leaner `update_cfg`: after the first call (which poses every
    joint frame, as viser's does) only the frames of moving joints are posed again, since a
    fixed joint's frame never changes, and the quaternions come from `wxyz_of`. The arm's
    robot copy holds 22 joint frames (visual and collision), 12 of them on revolute joints;
    viser's own update posed all 22 with its vectorised conversion, 4-8 ms a call, once per
    plan (the ghost) and once per animation or servo frame (the arm). It reads viser's own
    attributes of the scene (`_urdf`, `_joint_map_values`, `_joint_frames`, `_load_meshes`,
    `_scale`, viser 1.1); tests/test_server_view.py holds every frame to where `ViserUrdf`
    puts it, so a viser that changes them fails there."""

    _posed_once = False

    def update_cfg(self, configuration: np.ndarray) -> None:
        if not self._posed_once:
            super().update_cfg(configuration)
            self._posed_once = True
            return
        self._urdf.update_cfg(configuration)
        for joint, frame in zip(self._joint_map_values, self._joint_frames, strict=True):
            if joint.type == "fixed":
                continue
            T = self._urdf.get_transform(
                joint.child, joint.parent, collision_geometry=not self._load_meshes
            )
            frame.wxyz = wxyz_of(T[:3, :3])
            frame.position = T[:3, 3] * self._scale


class RobotLayer(ViewLayer):
    """The arm of a `SceneView` (arm scenes only)."""

    robot: UR3 | None
    urdf: Any
    ghost: Any
    ghost_bad: Any
    collide: Any
    q: np.ndarray | None

    def _draw_arm_scene(self, scene: Scene) -> None:
        import yourdfpy

        self.kind = "arm"
        self.point_map = None
        base = pose_from_xyz_rpy(scene.robot.base_position, scene.robot.base_rpy)
        self.robot = UR3(base)
        self._put("grid", self.scene.add_grid("/grid", width=2.0, height=2.0, cell_size=0.1))
        self.draw_true_world(scene)
        urdf = yourdfpy.URDF.load(
            str(URDF_PATH), load_collision_meshes=True, build_collision_scene_graph=True
        )
        for key, name, color in (
            ("robot", "/robot", None),
            ("ghost", "/ghost", GHOST),
            ("ghost_bad", "/ghost_bad", GHOST_BAD),
            ("collide", "/collide", COLLIDING_LINK),
        ):
            self._put(
                f"{key}_root",
                self.scene.add_frame(
                    name,
                    show_axes=False,
                    position=base[:3, 3],
                    wxyz=wxyz_of(base[:3, :3]),
                    visible=key == "robot",
                ),
            )
            handle = PosedUrdf(
                self.target,
                urdf,
                root_node_name=name,
                mesh_color_override=None
                if color is None
                else (*color, 1.0 if key == "collide" else 0.45),
                load_collision_meshes=key == "robot",
            )
            if key == "robot":
                handle.show_collision = False
            setattr(self, "urdf" if key == "robot" else key, handle)
        cam = scene.intrinsics
        self._put(
            "frustum",
            self.scene.add_camera_frustum(
                "/camera",
                fov=2 * math.atan2(cam.height / 2, cam.fy),
                aspect=cam.width / cam.height,
                scale=0.05,
                thickness=1.5,
                thickness_units="screen",
                color=(30, 30, 30),
            ),
        )
        self.set_robot(np.asarray(scene.robot.start, float))

    def set_robot(self, q: np.ndarray) -> None:
        """Pose the arm and its camera frustum at q (6,)."""
        with self._lock:
            if self.urdf is None or self.robot is None:
                return
            self.q = np.asarray(q, float).copy()
            self.urdf.update_cfg(self.q)
            oMcam = self.robot.frame_pose(q, CAMERA)
            h = self.handles["frustum"]
            h.position = oMcam[:3, 3]
            h.wxyz = wxyz_of(oMcam[:3, :3])

    def set_ghost(self, q: np.ndarray | None, ok: bool = True) -> None:
        """Show the X_end configuration q (6,) as a translucent arm (red when not reachable)."""
        with self._lock:
            if self.ghost is None:
                return
            self.handles["ghost_root"].visible = q is not None and ok
            self.handles["ghost_bad_root"].visible = q is not None and not ok
            if q is not None:
                (self.ghost if ok else self.ghost_bad).update_cfg(np.asarray(q, float))

    def set_geometry(self, collision: bool) -> None:
        with self._lock:
            if self.urdf is not None:
                self.urdf.show_visual = not collision
                self.urdf.show_collision = collision

    def camera_positions(self, qs: np.ndarray) -> np.ndarray:
        """(n, 3) camera optical-frame positions of configurations qs (n, 6)."""
        from workbench.world.kernel_world import frame_positions

        assert self.robot is not None
        return frame_positions(self.robot, qs, CAMERA)

    # -- failures ----------------------------------------------------------------------
    def highlight_collision(
        self,
        q: np.ndarray | None,
        pairs: Sequence[tuple[str, str]],
        *,
        on: str = "robot",
        prefix: str = "collision",
    ) -> list[str]:
        """Paint the arm links that collide at q (6,) red and name each pair beside them.
        `on`: which arm shows q and hides its own copy of those links ("robot" for a start in
        collision, "ghost_bad" for a goal, "none" for a moment along the path). Returns the
        highlighted link names; q None (or no pairs) clears the highlight."""
        with self._lock:
            for key in ("collision_label",):
                self._drop(key)
            for urdf in (self.urdf, self.ghost_bad):
                for m in getattr(urdf, "_meshes", []):
                    m.visible = True
            links = sorted({a for a, _b in pairs} & set(self._link_meshes(self.urdf)))
            collide = self.handles.get("collide_root")
            if collide is None or q is None or not links:
                if collide is not None:
                    collide.visible = False
                return []
            self.collide.update_cfg(np.asarray(q, float))
            for m in self.collide._meshes:
                m.visible = _mesh_link(m.name) in links
            collide.visible = True
            source = {"robot": self.urdf, "ghost_bad": self.ghost_bad}.get(on)
            for m in getattr(source, "_meshes", []):
                if _mesh_link(m.name) in links:
                    m.visible = False
            assert self.robot is not None
            where = self.robot.frame_pose(np.asarray(q, float), links[0])[:3, 3]
            text = f"{prefix}: " + "; ".join(f"{a} / {b}" for a, b in pairs)
            self._put(
                "collision_label",
                self.scene.add_label("/plan/collision_label", text, position=where + (0, 0, 0.08)),
            )
            return links

    @staticmethod
    def _link_meshes(urdf: Any) -> set[str]:
        return {_mesh_link(m.name) for m in getattr(urdf, "_meshes", [])}


def _mesh_link(name: str) -> str:
    """The URDF link a ViserUrdf mesh node belongs to: `/root/visual/.../<link>_<k>`."""
    return name.rsplit("/", 1)[-1].rsplit("_", 1)[0]
