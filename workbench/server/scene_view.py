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

from workbench.robot import CAMERA, LINK_NAMES, UR3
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
            # Each arm goes with its root frame (in `handles`): removing the root removes every
            # frame and mesh under it. `ViserUrdf.remove()` would remove those children one by
            # one after their parents and log an "already removed" warning for each.
            self.urdf = self.ghost = self.ghost_bad = self.collide = None
            for h in self.handles.values():
                if not getattr(getattr(h, "_impl", None), "removed", False):
                    h.remove()
            self.handles.clear()
            if self.tree is not None:
                self.tree.remove()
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

    # -- framing and the true-world check -------------------------------------------------
    def points_of_interest(self, *, include_path: bool = False) -> np.ndarray:
        """(n, 3) what the browser's camera should frame: the arm's links at its shown
        configuration, the target, and (include_path) the drawn paths."""
        with self._lock:
            pts: list[np.ndarray] = []
            if self.robot is not None and self.q is not None:
                poses = self.robot.frame_poses(self.q, LINK_NAMES)
                pts += [T[:3, 3] for T in poses.values()]
                pts.append(self.robot.frame_pose(self.q, CAMERA)[:3, 3])
            if "target" in self.handles:
                v = np.asarray(self.handles["target"].vertices, float)
                pts += [v.min(axis=0), v.max(axis=0)]
            if include_path:
                for key in ("smoothed", "shortcut", "raw", "ab_a", "ab_b"):
                    if key in self.handles:
                        pts += list(np.asarray(self.handles[key].points, float).reshape(-1, 3))
            return np.array(pts, float).reshape(-1, 3)

    def set_true_world_faint(self, faint: bool) -> None:
        """Draw the true scene faint (planning in the perceived world: the voxels are what the
        planner saw, the true geometry beside them shows what the camera missed)."""
        with self._lock:
            for key, opaque in TRUE_WORLD_OPACITY.items():
                if key in self.handles:
                    self.handles[key].opacity = FAINT_OPACITY if faint else opaque

    def highlight_true_contact(self, out: Any) -> list[str]:
        """Paint the link of the first contact with the true scene (stats
        `true_world_contact` = {"link", "obstacle", "t", "q"} of a perceived-world plan whose
        `true_world_valid` is False) red at that moment of the path; an absent or unknown
        report draws nothing. Returns the highlighted links."""
        stats = getattr(out, "stats", {}) or {}
        contact = stats.get("true_world_contact")
        if stats.get("true_world_valid") is not False or not isinstance(contact, dict):
            return []
        q = contact_configuration(out, contact)
        if q is None or not contact.get("link"):
            return []
        pair = (str(contact["link"]), str(contact.get("obstacle", "true scene")))
        return self.highlight_collision(q, [pair], on="none", prefix="first true-scene contact")


# The true world's meshes and their normal opacities (None: opaque), for `set_true_world_faint`.
TRUE_WORLD_OPACITY = {
    "target": None,
    "fruits": None,
    "branches": None,
    "boxes": None,
    "leaves": 0.75,
}
FAINT_OPACITY = 0.25


def contact_configuration(out: Any, contact: dict) -> np.ndarray | None:
    """The configuration of the first true-scene contact: the report's own `q` when it has one
    (workbench.true_world), else its `t`, the fraction of the smoothed path's joint-space length
    (summed |dq|, as `path_cost_rad`) in [0, 1]; None when neither gives a configuration."""
    q = contact.get("q")
    if q is not None and np.shape(q) == (6,) and np.all(np.isfinite(q)):
        return np.asarray(q, float)
    t = contact.get("t")
    path = np.asarray(getattr(out, "smoothed_path", np.zeros((0, 6))), float)
    if not isinstance(t, int | float) or not 0.0 <= t <= 1.0 or len(path) == 0:
        return None
    if len(path) == 1:
        return path[0]
    s = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(path, axis=0)).sum(axis=1))])
    target = t * s[-1]
    return np.array([np.interp(target, s, path[:, j]) for j in range(path.shape[1])])
