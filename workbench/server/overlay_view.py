"""The planning overlays in the 3-D view: the sampling ellipsoid, the X_end shell and pose, the
raw / shortcut / smoothed paths, the goal samples, the camera's path and the A/B comparison."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from workbench.server.palette import (
    AB_A,
    AB_B,
    CAMERA_PATH,
    ELLIPSOID,
    GOAL_MARK,
    SHELL_MAX,
    SHELL_MIN,
    START_TREE,
)
from workbench.server.view_layer import ViewLayer
from workbench.server.view_shapes import (
    PATH_DRAW_STEP,
    _polyline,
    ellipse_loop,
    ellipse_section,
    ellipsoid_mesh,
    ring_segments,
    wxyz_of,
)


class OverlayLayer(ViewLayer):
    """Paths and overlays of the last run in a `SceneView`."""

    # Overlays the user can hide (View folder): group name -> the handle keys it covers.
    GROUPS = {
        "ellipsoid": ("ellipsoid", "ellipsoid_outline", "foci", "ellipsoid_label"),
        "shell": ("shell", "shell_label"),
    }

    def _shown(self, group: str) -> bool:
        return getattr(self, "_hidden", set()).isdisjoint({group})

    def set_overlay_visible(self, group: str, visible: bool) -> None:
        """Show or hide an overlay group ("ellipsoid" or "shell"), now and for later runs."""
        with self._lock:
            hidden = getattr(self, "_hidden", set())
            (hidden.discard if visible else hidden.add)(group)
            self._hidden = hidden
            for key in self.GROUPS[group]:
                if key in self.handles:
                    self.handles[key].visible = visible

    def draw_ellipsoid(self, x_start: np.ndarray, x_end: np.ndarray, gamma: float) -> None:
        """The sampling ellipsoid with foci X_start, X_end (configurations).

        Point scenes: the ellipsoid itself. The arm: its workspace shadow, the ellipsoid with the
        same gamma whose foci are the camera positions at X_start and X_end, labelled as a
        projection (the joint-space ellipsoid is 6-D and has no 3-D picture).
        """
        with self._lock:
            shown = self._shown("ellipsoid")
            f = self.to_view(np.array([x_start, x_end]))
            if self.kind == "points" and self.point_map is not None and self.point_map[2] == 2:
                self._put(
                    "ellipsoid",
                    self.scene.add_line_segments(
                        "/plan/ellipsoid",
                        ellipse_loop(f[0], f[1], gamma),
                        np.array(ELLIPSOID, np.uint8),
                        thickness=3,
                        thickness_units="screen",
                        visible=shown,
                    ),
                )
            else:
                self._mesh(
                    "ellipsoid",
                    "/plan/ellipsoid",
                    ellipsoid_mesh(f[0], f[1], gamma),
                    ELLIPSOID,
                    opacity=0.3,
                    side="double",
                    visible=shown,
                )
                # Two outlines through the foci (vertical and horizontal sections): a faint
                # translucent solid alone was hard to see against the ground.
                self._put(
                    "ellipsoid_outline",
                    self.scene.add_line_segments(
                        "/plan/ellipsoid_outline",
                        np.concatenate(
                            [ellipse_section(f[0], f[1], gamma, up) for up in ((0, 0, 1), None)]
                        ).astype(np.float32),
                        np.array(ELLIPSOID, np.uint8),
                        thickness=2.5,
                        thickness_units="screen",
                        visible=shown,
                    ),
                )
            self._put(
                "foci",
                self.scene.add_point_cloud(
                    "/plan/foci",
                    f.astype(np.float32),
                    np.array([START_TREE, GOAL_MARK], np.uint8),
                    point_size=0.03,
                    point_shape="circle",
                    precision="float32",
                    visible=shown,
                ),
            )
            text = (
                f"sampling ellipsoid, gamma {gamma:g}"
                if self.kind == "points"
                else f"sampling ellipsoid (workspace projection), gamma {gamma:g}"
            )
            # The label sits on the ellipsoid's top, not in its middle where the shell is.
            c = float(np.linalg.norm(f[1] - f[0])) / 2
            self._put(
                "ellipsoid_label",
                self.scene.add_label(
                    "/plan/ellipsoid_label",
                    text,
                    position=(f[0] + f[1]) / 2 + np.array([0, 0, gamma * c + 0.03]),
                    visible=shown,
                ),
            )

    def draw_endpoint(
        self,
        oMcam_end: np.ndarray | None,
        center: Sequence[float] | None,
        r_min: float | None,
        r_max: float | None,
    ) -> None:
        """The X_end shell (R_min, R_max) around the fruit, as a horizontal and a vertical ring
        per radius (thin lines: a wireframe sphere hid everything inside it), labelled, and
        the chosen camera pose X_end."""
        with self._lock:
            for key in ("shell", "shell_label", "x_end"):
                self._drop(key)
            if center is not None and r_min is not None and r_max is not None:
                shown = self._shown("shell")
                c = np.asarray(center, float)
                segs, colors = [], []
                for r, rgb in ((r_min, SHELL_MIN), (r_max, SHELL_MAX)):
                    for normal in ((0, 0, 1), (1, 0, 0), (0, 1, 0)):
                        ring = ring_segments(c, r, normal)
                        segs.append(ring)
                        colors.append(np.tile(np.array(rgb, np.uint8), (len(ring), 2, 1)))
                self._put(
                    "shell",
                    self.scene.add_line_segments(
                        "/plan/shell",
                        np.concatenate(segs).astype(np.float32),
                        np.concatenate(colors),
                        thickness=1.5,
                        thickness_units="screen",
                        visible=shown,
                    ),
                )
                self._put(
                    "shell_label",
                    self.scene.add_label(
                        "/plan/shell_label",
                        f"X_end shell: R_min {r_min:.2f} m, R_max {r_max:.2f} m",
                        position=c - np.array([0, 0, r_max + 0.02]),  # below: the
                        # ellipsoid's label is on top
                        visible=shown,
                    ),
                )
            if oMcam_end is not None:
                T = np.asarray(oMcam_end, float)
                self._put(
                    "x_end",
                    self.scene.add_frame(
                        "/plan/x_end",
                        axes_length=0.05,
                        axes_radius=0.003,
                        position=T[:3, 3],
                        wxyz=wxyz_of(T[:3, :3]),
                    ),
                )

    def draw_path(self, key: str, path: np.ndarray | None, color) -> int:
        """Draw a configuration path (n, d) as the polyline its view point sweeps. Returns the
        number of segments drawn (0 removes the node)."""
        with self._lock:
            self._drop(key)
            if path is None or len(path) < 2:
                return 0
            path = np.asarray(path, float)
            if self.kind == "arm":
                dense = [path[0]]
                for a, b in zip(path[:-1], path[1:], strict=True):
                    n = max(1, math.ceil(float(np.max(np.abs(b - a))) / PATH_DRAW_STEP))
                    dense += [a + (k / n) * (b - a) for k in range(1, n + 1)]
                path = np.array(dense)
            seg = _polyline(self.to_view(path))
            self._put(
                key,
                self.scene.add_line_segments(
                    f"/plan/{key}",
                    seg,
                    np.array(color, np.uint8),
                    thickness=4,
                    thickness_units="screen",
                ),
            )
            return len(seg)

    def draw_goals(self, goals: np.ndarray) -> None:
        with self._lock:
            pts = self.to_view(np.asarray(goals, float)).astype(np.float32)
            self._put(
                "goals",
                self.scene.add_point_cloud(
                    "/plan/goals",
                    pts,
                    np.array(GOAL_MARK, np.uint8),
                    point_size=0.02,
                    point_shape="sparkle",
                    precision="float32",
                ),
            )

    def clear_plan(self) -> None:
        """Remove the tree and every path and overlay of the last run."""
        with self._lock:
            for key in [k for k in self.handles if k in _PLAN_KEYS]:
                self._drop(key)
            self.highlight_collision(None, [])
            if self.tree is not None:
                self.tree.clear()
            self._tree_pos = np.zeros((0, 3))
            self._tree_ids = np.zeros(0, np.int64)
            self._pending.clear()

    def draw_camera_path(self, qs: np.ndarray | None, color=CAMERA_PATH) -> int:
        """The camera's path over a timeline of configurations qs (n, 6) as one polyline."""
        with self._lock:
            self._drop("camera_trail")
            if qs is None or len(qs) < 2 or self.kind != "arm":
                return 0
            seg = _polyline(self.camera_positions(qs))
            self._put(
                "camera_trail",
                self.scene.add_line_segments(
                    "/plan/camera_trail",
                    seg,
                    np.array(color, np.uint8),
                    thickness=3,
                    thickness_units="screen",
                ),
            )
            return len(seg)

    def draw_ab(self, label_a: str, path_a, label_b: str, path_b) -> tuple[int, int]:
        """Two planners' smoothed paths overlaid in their own colours, each labelled at its
        midpoint. Returns the segments drawn per path."""
        with self._lock:
            counts = []
            for key, label, path, color in (
                ("ab_a", label_a, path_a, AB_A),
                ("ab_b", label_b, path_b, AB_B),
            ):
                counts.append(self.draw_path(key, path, color))
                self._drop(f"{key}_label")
                if counts[-1]:
                    # A's label a third of the way, B's at two thirds: paths that share their
                    # ends and middle would stack the labels on one another.
                    p = np.asarray(path, float)
                    frac = 1 / 3 if key == "ab_a" else 2 / 3
                    mid = self.to_view(p[int(frac * (len(p) - 1))][None, :])[0]
                    self._put(
                        f"{key}_label",
                        self.scene.add_label(f"/plan/{key}_label", label, position=mid),
                    )
            return counts[0], counts[1]


_PLAN_KEYS = {
    "ellipsoid",
    "ellipsoid_outline",
    "foci",
    "ellipsoid_label",
    "shell",
    "shell_label",
    "x_end",
    "raw",
    "shortcut",
    "smoothed",
    "goals",
    "camera_trail",
    "collision_label",
    "ab_a",
    "ab_b",
    "ab_a_label",
    "ab_b_label",
}
