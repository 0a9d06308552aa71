"""The worlds in the 3-D view: the true scene (target, fruit, branches, ground, leaves), point
scenes mapped into a 2 m box, and the perceived world (octree voxels and their point cloud)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import trimesh

from workbench.robot import pose_from_xyz_rpy
from workbench.scene.model import PointScene, Scene
from workbench.server.palette import BRANCH, FRUIT, GOAL_MARK, GROUND, LEAF, START_TREE, TARGET
from workbench.server.view_layer import ViewLayer
from workbench.server.view_shapes import _capsule, _disc, _merge, _sphere


class WorldLayer(ViewLayer):
    """The true and perceived worlds of a `SceneView`."""

    point_map: tuple[np.ndarray, float, int] | None

    def draw_true_world(self, scene: Scene) -> None:
        """Target (highlighted and labelled), fruits, branches, boxes (ground), leaves."""
        with self._lock:
            t = scene.target
            self._mesh("target", "/world/target", _sphere(t.center, t.radius, 3), TARGET)
            self._put(
                "target_label",
                self.scene.add_label(
                    "/world/target_label", "target", position=np.add(t.center, (0, 0, t.radius * 2))
                ),
            )
            self._mesh(
                "fruits",
                "/world/fruits",
                _merge([_sphere(f.center, f.radius) for f in scene.fruits]),
                FRUIT,
            )
            self._mesh(
                "branches",
                "/world/branches",
                _merge([_capsule(b.p0, b.p1, b.radius) for b in scene.branches]),
                BRANCH,
            )
            boxes = []
            for b in scene.boxes:
                T = pose_from_xyz_rpy(b.center, b.rpy)
                boxes.append(trimesh.creation.box(extents=b.size, transform=T))
            self._mesh("boxes", "/world/boxes", _merge(boxes), GROUND)
            self._mesh(
                "leaves",
                "/world/leaves",
                _merge([_disc(lf.center, lf.normal, lf.radius) for lf in scene.leaves]),
                LEAF,
                opacity=0.75,
                side="double",
            )

    def move_target_mesh(self, center: Sequence[float], radius: float) -> None:
        with self._lock:
            self._mesh("target", "/world/target", _sphere(center, radius, 3), TARGET)
            self.handles["target_label"].position = np.add(center, (0, 0, radius * 2))

    def to_view(self, xs: np.ndarray) -> np.ndarray:
        """(n, d) configurations -> (n, 3) view positions (camera positions for the arm)."""
        xs = np.asarray(xs, float)
        if self.kind == "arm":
            return self.camera_positions(xs)
        assert self.point_map is not None
        lo, s, d = self.point_map
        xs = xs.reshape(-1, d)
        out = np.zeros((len(xs), 3))
        out[:, :d] = (xs - lo) * s
        return out

    def _draw_points(self, ps: PointScene) -> None:
        self.kind = "points"
        self.robot = None
        d = ps.dim
        lo = np.array([b[0] for b in ps.bounds], float)
        hi = np.array([b[1] for b in ps.bounds], float)
        s = 2.0 / float(np.max(hi - lo))  # the environment fills a 2 m box
        self.point_map = (lo, s, d)
        corners = self.to_view(np.array([lo, hi]))
        size = np.maximum(corners[1] - corners[0], 0.002)
        if d == 2:
            size[2] = 0.002
        box = trimesh.creation.box(extents=size)
        drop = np.array([0, 0, 0.002 if d == 2 else 0])
        box.apply_translation((corners[0] + corners[1]) / 2 - drop)
        self._mesh("bounds", "/points/bounds", box, (235, 235, 235), wireframe=d == 3, opacity=0.4)
        meshes = []
        for ob in ps.obstacles:
            c = self.to_view(np.array([ob.center]))[0]
            r = ob.radius * s
            meshes.append(_sphere(c, r) if d == 3 else _disc(c, (0, 0, 1), r, 0.01))
        for b in ps.boxes:
            c0, c1 = self.to_view(np.array([b.min, b.max]))
            ext = np.maximum(c1 - c0, 0.01)
            if d == 2:
                ext[2] = 0.01
            m = trimesh.creation.box(extents=ext)
            m.apply_translation((c0 + c1) / 2)
            meshes.append(m)
        self._mesh("obstacles", "/points/obstacles", _merge(meshes), (110, 110, 120))
        ends = self.to_view(np.array([ps.start, ps.goal]))
        self._put(
            "start",
            self.scene.add_icosphere(
                "/points/start", radius=0.025, color=START_TREE, position=ends[0]
            ),
        )
        self._put(
            "goal",
            self.scene.add_icosphere(
                "/points/goal", radius=0.025, color=GOAL_MARK, position=ends[1]
            ),
        )

    # -- perceived world ------------------------------------------------------------------
    def draw_perceived(
        self, points: np.ndarray | None, voxels: np.ndarray | None, visible: bool = True
    ) -> None:
        """The perceived world: the octree's occupied leaves voxels (m, 4: centre, edge) as one
        batch of cubes coloured by height (blue low, red high), and the point cloud points
        (n, 3, world frame) they were built from."""
        with self._lock:
            for key in ("octree", "cloud"):
                self._drop(key)
            if points is None or len(points) == 0:
                return
            if voxels is not None and len(voxels):
                v = np.asarray(voxels, float)
                z = v[:, 2]
                t = (z - z.min()) / max(float(np.ptp(z)), 1e-9)
                cmap = np.stack(
                    [255 * t, 80 + 120 * (1 - np.abs(2 * t - 1)), 255 * (1 - t)], axis=1
                ).astype(np.uint8)
                cube = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
                n = len(v)
                self._put(
                    "octree",
                    self.scene.add_batched_meshes_simple(
                        "/perceived/octree",
                        np.asarray(cube.vertices, np.float32),
                        np.asarray(cube.faces, np.uint32),
                        batched_wxyzs=np.tile(np.array([1.0, 0, 0, 0], np.float32), (n, 1)),
                        batched_positions=v[:, :3].astype(np.float32),
                        batched_scales=(v[:, 3] * 0.95).astype(np.float32),
                        batched_colors=cmap,
                        opacity=0.55,
                        flat_shading=True,
                        cast_shadow=False,
                        receive_shadow=False,
                        visible=visible,
                    ),
                )
            self._put(
                "cloud",
                self.scene.add_point_cloud(
                    "/perceived/cloud",
                    np.asarray(points, np.float32),
                    np.array((40, 40, 40), np.uint8),
                    point_size=0.003,
                    precision="float32",
                    visible=visible,
                ),
            )

    def set_perceived_visible(self, visible: bool) -> None:
        with self._lock:
            for key in ("octree", "cloud"):
                if key in self.handles:
                    self.handles[key].visible = visible
