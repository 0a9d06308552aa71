"""Drawing the workbench's 3-D scene with viser: the arm, the true and perceived worlds, the
sampling ellipsoid, the live tree, the paths and the endpoint.

One scene node per kind of thing (workbench-ui spec, Behaviour): all fruits are one mesh, all
branches one mesh, and the tree is one line-segment set plus one point cloud of samples
(`workbench.server.tree_view`).

`SceneView` draws into a viser target (a `ClientHandle` for a per-client session, or the
`ViserServer` itself when recording); it never plans. Every public method takes the view's lock,
since the session's worker thread and viser's callback threads both draw. It is composed of one
layer per kind of thing drawn: `robot_view` (the arm, ghost, collision highlight), `world_view`
(true, point and perceived worlds), `tree_view` (the live tree), `overlay_view` (ellipsoid,
X_end shell, paths, A/B); colours live in `palette`, meshes in `view_shapes`.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np
import viser

from workbench.robot import UR3
from workbench.scene.model import PointScene, Scene
from workbench.server.overlay_view import OverlayLayer
from workbench.server.palette import RAW_PATH, SHORTCUT_PATH, SMOOTHED_PATH
from workbench.server.robot_view import RobotLayer
from workbench.server.tree_view import TreeLayer, TreeStream
from workbench.server.view_shapes import _polyline, ellipse_loop, ellipsoid_mesh, wxyz_of
from workbench.server.world_view import WorldLayer

__all__ = [
    "RAW_PATH",
    "SHORTCUT_PATH",
    "SMOOTHED_PATH",
    "SceneView",
    "TreeStream",
    "_polyline",
    "ellipse_loop",
    "ellipsoid_mesh",
    "wxyz_of",
]


class SceneView(RobotLayer, WorldLayer, TreeLayer, OverlayLayer):
    """Everything in the 3-D view for one viewer (a client, or the recording server).

    Arm scenes show configurations through the camera optical frame's position (the point the
    tree and paths are drawn at); point scenes map their coordinates into a 2 m box, 2-D scenes
    in the z = 0 plane.
    """

    def __init__(self, target: viser.ViserServer | viser.ClientHandle) -> None:
        self.target = target
        self.scene = target.scene
        self._lock = threading.RLock()
        self.kind: str | None = None  # "arm" or "points"
        self.robot: UR3 | None = None
        self.urdf: Any = None
        self.ghost: Any = None
        self.ghost_bad: Any = None
        self.q: np.ndarray | None = None  # the configuration the arm is shown at
        self.collide: Any = None  # opaque red copy of the arm: only colliding links shown
        self.handles: dict[str, Any] = {}
        self.tree: TreeStream | None = None
        self._tree_pos = np.zeros((0, 3))
        self._tree_ids = np.zeros(0, np.int64)
        self._last_flush = 0.0
        self._pending: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        self.point_map: tuple[np.ndarray, float, int] | None = None
        self.scene.set_up_direction("+z")

    # -- whole-scene ----------------------------------------------------------------------
    def clear(self) -> None:
        with self._lock:
            # The arms first: their root frames are in `handles`, and removing a root first
            # would leave the URDF helpers removing nodes already gone.
            for urdf in (self.urdf, self.ghost, self.ghost_bad, self.collide):
                if urdf is not None:
                    urdf.remove()
            self.urdf = self.ghost = self.ghost_bad = self.collide = None
            for h in self.handles.values():
                try:
                    h.remove()
                except Exception:  # a child removed with its parent already
                    pass
            self.handles.clear()
            if self.tree is not None:
                self.tree.clear()
            self.tree = None

    def show_scene(self, scene: Scene | PointScene) -> None:
        """Replace the view's contents with `scene` (the arm at its start configuration)."""
        with self._lock:
            self.clear()
            if isinstance(scene, PointScene):
                self._draw_points(scene)
            else:
                self._draw_arm_scene(scene)
            self.tree = TreeStream(self.scene)
