"""Drawing the workbench's 3-D scene with viser: the arm, the true and perceived worlds, the
sampling ellipsoid, the live tree, the paths and the endpoint.

One scene node per kind of thing (workbench-ui spec, Behaviour): all fruits are one mesh, all
branches one mesh, and the tree is one line-segment set plus one point cloud of samples. Both
grow in fixed-size chunks (`TreeStream.CHUNK` edges) under one parent node, so an update re-sends
only the newest, partly filled chunk: a 20 000-edge tree costs ten frozen chunks and one live one.

`SceneView` draws into a viser target (a `ClientHandle` for a per-client session, or the
`ViserServer` itself when recording); it never plans. Every public method takes the view's lock,
since the session's worker thread and viser's callback threads both draw.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import trimesh
import viser
import viser.extras
import viser.transforms as vtf

from workbench.robot import CAMERA, UR3, URDF_PATH, pose_from_xyz_rpy
from workbench.scene.model import PointScene, Scene

# Colours (RGB 0-255). Paths use distinct hues so the three stages are told apart at a glance.
TARGET = (255, 150, 0)
FRUIT = (190, 30, 40)
BRANCH = (115, 80, 45)
LEAF = (70, 160, 70)
GROUND = (170, 170, 160)
START_TREE = (70, 90, 210)
GOAL_TREE = (170, 70, 200)
SAMPLE = (90, 90, 90)
COLLIDED = (255, 0, 0)
GOAL_MARK = (0, 200, 90)
RAW_PATH = (230, 0, 230)
SHORTCUT_PATH = (0, 150, 255)
SMOOTHED_PATH = (20, 190, 60)
ELLIPSOID = (255, 220, 60)
SHELL_MIN = (255, 120, 0)
SHELL_MAX = (255, 200, 120)
CAMERA_PATH = (255, 60, 0)
AB_A = (255, 140, 0)  # A/B comparison: planner A orange, planner B cyan
AB_B = (0, 200, 220)

# The path the camera sweeps is drawn through joint-space interpolation no coarser than this
# (rad), so a straight C-space edge shows as the curve the camera really follows.
PATH_DRAW_STEP = 0.05


def wxyz_of(R: np.ndarray) -> np.ndarray:
    """(4,) wxyz quaternion of a rotation matrix R (3,3)."""
    return vtf.SO3.from_matrix(np.asarray(R, dtype=float)).wxyz


def _capsule(p0: np.ndarray, p1: np.ndarray, radius: float) -> trimesh.Trimesh:
    axis = np.asarray(p1, float) - np.asarray(p0, float)
    length = float(np.linalg.norm(axis))
    mesh = trimesh.creation.capsule(height=max(length, 1e-6), radius=radius, count=[10, 10])
    T = np.eye(4)
    if length > 1e-9:
        T[:3, :3] = trimesh.geometry.align_vectors([0, 0, 1], axis / length)[:3, :3]
    T[:3, 3] = (np.asarray(p0, float) + np.asarray(p1, float)) / 2
    mesh.apply_transform(T)
    return mesh


def _sphere(center, radius: float, subdivisions: int = 2) -> trimesh.Trimesh:
    mesh = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    mesh.apply_translation(np.asarray(center, float))
    return mesh


def _disc(center, normal, radius: float, thickness: float = 0.003) -> trimesh.Trimesh:
    n = np.asarray(normal, float)
    n = n / max(np.linalg.norm(n), 1e-12)
    T = np.eye(4)
    T[:3, :3] = trimesh.geometry.align_vectors([0, 0, 1], n)[:3, :3]
    T[:3, 3] = center
    return trimesh.creation.cylinder(radius=radius, height=thickness, sections=16, transform=T)


def _merge(meshes: Sequence[trimesh.Trimesh]) -> trimesh.Trimesh | None:
    return trimesh.util.concatenate(list(meshes)) if meshes else None


def ellipsoid_mesh(f0: np.ndarray, f1: np.ndarray, gamma: float) -> trimesh.Trimesh:
    """The prolate ellipsoid with foci f0, f1 (3,) of algorithm.md eq. 1 [decision]:
    c = |f1 - f0| / 2, semi-major a = c sqrt(1 + gamma^2), semi-minor b = gamma c."""
    f0, f1 = np.asarray(f0, float), np.asarray(f1, float)
    c = float(np.linalg.norm(f1 - f0)) / 2
    a, b = c * math.sqrt(1 + gamma**2), gamma * c
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    mesh.apply_scale([max(a, 1e-6), max(b, 1e-6), max(b, 1e-6)])
    T = np.eye(4)
    if c > 1e-12:
        T[:3, :3] = trimesh.geometry.align_vectors([1, 0, 0], (f1 - f0) / (2 * c))[:3, :3]
    T[:3, 3] = (f0 + f1) / 2
    mesh.apply_transform(T)
    return mesh


def ellipse_loop(f0: np.ndarray, f1: np.ndarray, gamma: float, n: int = 96) -> np.ndarray:
    """(n, 2, 3) segments of the 2-D ellipse (in the z = 0 plane) with foci f0, f1 (3,)."""
    f0, f1 = np.asarray(f0, float), np.asarray(f1, float)
    c = float(np.linalg.norm(f1 - f0)) / 2
    a, b = c * math.sqrt(1 + gamma**2), gamma * c
    u = (f1 - f0) / max(2 * c, 1e-12)
    v = np.array([-u[1], u[0], 0.0])
    t = np.linspace(0, 2 * np.pi, n + 1)
    pts = (f0 + f1) / 2 + np.outer(a * np.cos(t), u) + np.outer(b * np.sin(t), v)
    return np.stack([pts[:-1], pts[1:]], axis=1)


def _polyline(points: np.ndarray) -> np.ndarray:
    """(n, 3) points -> (n-1, 2, 3) consecutive segments."""
    points = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    if len(points) < 2:
        return np.zeros((0, 2, 3), np.float32)
    return np.stack([points[:-1], points[1:]], axis=1)


class TreeStream:
    """The planner's tree as chunked line segments and sample points, appended live.

    `CHUNK` edges per chunk: a full chunk is frozen and never re-sent; only the newest chunk is
    updated, so the bytes per update stay bounded however big the tree grows.
    """

    CHUNK = 2048

    def __init__(self, scene: viser.SceneApi, root: str = "/tree") -> None:
        self._scene = scene
        self._root = root
        self.edge_count = 0
        self.sample_count = 0
        self.collided_count = 0
        self._edge_chunks: list[Any] = []
        self._sample_chunks: list[Any] = []
        self._edges_live = np.zeros((0, 2, 3), np.float32)
        self._edge_colors_live = np.zeros((0, 2, 3), np.uint8)
        self._samples_live = np.zeros((0, 3), np.float32)
        self._sample_colors_live = np.zeros((0, 3), np.uint8)
        self._collided: Any = None
        self._collided_pts = np.zeros((0, 3), np.float32)
        self._frame = scene.add_frame(root, show_axes=False)

    @property
    def handles(self) -> list[Any]:
        """Scene handles of every chunk (tests assert on their contents)."""
        return [*self._edge_chunks, *self._sample_chunks] + (
            [self._collided] if self._collided is not None else []
        )

    @property
    def visible(self) -> bool:
        return self._frame.visible

    @visible.setter
    def visible(self, value: bool) -> None:
        self._frame.visible = value

    def clear(self) -> None:
        for h in self.handles:
            h.remove()
        self.__init__(self._scene, self._root)  # type: ignore[misc]

    def add(
        self,
        edges: np.ndarray,
        edge_colors: np.ndarray,
        samples: np.ndarray,
        collided: np.ndarray,
    ) -> None:
        """Append edges (k, 2, 3) with colours (k, 3) uint8, sample points (k, 3) and
        colliding samples (j, 3)."""
        edges = np.asarray(edges, np.float32).reshape(-1, 2, 3)
        colors = np.repeat(np.asarray(edge_colors, np.uint8).reshape(-1, 1, 3), 2, axis=1)
        while len(edges):
            room = self.CHUNK - len(self._edges_live)
            take = min(room, len(edges))
            self._edges_live = np.concatenate([self._edges_live, edges[:take]])
            self._edge_colors_live = np.concatenate([self._edge_colors_live, colors[:take]])
            edges, colors = edges[take:], colors[take:]
            self._flush_edges()
        samples = np.asarray(samples, np.float32).reshape(-1, 3)
        while len(samples):
            room = self.CHUNK - len(self._samples_live)
            take = min(room, len(samples))
            self._samples_live = np.concatenate([self._samples_live, samples[:take]])
            self._sample_colors_live = np.concatenate(
                [self._sample_colors_live, np.tile(np.array(SAMPLE, np.uint8), (take, 1))]
            )
            samples = samples[take:]
            self._flush_samples()
        collided = np.asarray(collided, np.float32).reshape(-1, 3)
        if len(collided):
            self._collided_pts = np.concatenate([self._collided_pts, collided])
            self.collided_count = len(self._collided_pts)
            if self._collided is None:
                self._collided = self._scene.add_point_cloud(
                    f"{self._root}/collided",
                    self._collided_pts,
                    np.array(COLLIDED, np.uint8),
                    point_size=0.008,
                    point_shape="diamond",
                    precision="float32",
                )
            else:
                self._collided.points = self._collided_pts

    def _flush_edges(self) -> None:
        index = self.edge_count // self.CHUNK if len(self._edges_live) else None
        if index is None:
            return
        if index == len(self._edge_chunks):
            self._edge_chunks.append(
                self._scene.add_line_segments(
                    f"{self._root}/edges/{index:04d}",
                    self._edges_live,
                    self._edge_colors_live,
                    thickness=1.5,
                    thickness_units="screen",
                )
            )
        else:
            h = self._edge_chunks[index]
            h.points = self._edges_live
            h.colors = self._edge_colors_live
        self.edge_count = index * self.CHUNK + len(self._edges_live)
        if len(self._edges_live) == self.CHUNK:  # freeze: start the next chunk
            self._edges_live = np.zeros((0, 2, 3), np.float32)
            self._edge_colors_live = np.zeros((0, 2, 3), np.uint8)

    def _flush_samples(self) -> None:
        index = self.sample_count // self.CHUNK
        if index == len(self._sample_chunks):
            self._sample_chunks.append(
                self._scene.add_point_cloud(
                    f"{self._root}/samples/{index:04d}",
                    self._samples_live,
                    self._sample_colors_live,
                    point_size=0.005,
                    point_shape="circle",
                    precision="float32",
                )
            )
        else:
            h = self._sample_chunks[index]
            h.points = self._samples_live
            h.colors = self._sample_colors_live
        self.sample_count = index * self.CHUNK + len(self._samples_live)
        if len(self._samples_live) == self.CHUNK:
            self._samples_live = np.zeros((0, 3), np.float32)
            self._sample_colors_live = np.zeros((0, 3), np.uint8)


class SceneView:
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

    def _put(self, key: str, handle: Any) -> Any:
        old = self.handles.pop(key, None)
        if old is not None:
            old.remove()
        self.handles[key] = handle
        return handle

    def _mesh(self, key: str, name: str, mesh: trimesh.Trimesh | None, color, **kw) -> None:
        if mesh is None:
            old = self.handles.pop(key, None)
            if old is not None:
                old.remove()
            return
        self._put(
            key,
            self.scene.add_mesh_simple(
                name,
                np.asarray(mesh.vertices, np.float32),
                np.asarray(mesh.faces, np.uint32),
                color=color,
                **kw,
            ),
        )

    # -- arm scenes -----------------------------------------------------------------------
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
            ("ghost", "/ghost", (90, 220, 120)),
            ("ghost_bad", "/ghost_bad", (230, 40, 40)),
            ("collide", "/collide", (230, 20, 20)),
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
            handle = viser.extras.ViserUrdf(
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
        assert self.robot is not None
        qs = np.asarray(qs, float).reshape(-1, self.robot.nq)
        return np.array([self.robot.frame_pose(q, CAMERA)[:3, 3] for q in qs]).reshape(-1, 3)

    # -- point scenes ---------------------------------------------------------------------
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

    # -- planning overlays ----------------------------------------------------------------
    def draw_ellipsoid(self, x_start: np.ndarray, x_end: np.ndarray, gamma: float) -> None:
        """The sampling ellipsoid with foci X_start, X_end (configurations).

        Point scenes: the ellipsoid itself. The arm: its workspace shadow, the ellipsoid with the
        same gamma whose foci are the camera positions at X_start and X_end, labelled as a
        projection (the joint-space ellipsoid is 6-D and has no 3-D picture).
        """
        with self._lock:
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
                    ),
                )
            else:
                self._mesh(
                    "ellipsoid",
                    "/plan/ellipsoid",
                    ellipsoid_mesh(f[0], f[1], gamma),
                    ELLIPSOID,
                    opacity=0.25,
                    side="double",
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
                ),
            )
            text = (
                f"sampling ellipsoid (gamma={gamma:g})"
                if self.kind == "points"
                else f"projection of the C-space ellipsoid (gamma={gamma:g})"
            )
            self._put(
                "ellipsoid_label",
                self.scene.add_label(
                    "/plan/ellipsoid_label",
                    text,
                    position=(f[0] + f[1]) / 2 + np.array([0, 0, 0.05]),
                ),
            )

    def draw_endpoint(
        self,
        oMcam_end: np.ndarray | None,
        center: Sequence[float] | None,
        r_min: float | None,
        r_max: float | None,
    ) -> None:
        """The X_end shell (R_min, R_max) around the fruit and the chosen camera pose X_end."""
        with self._lock:
            for key in ("shell_min", "shell_max", "x_end"):
                old = self.handles.pop(key, None)
                if old is not None:
                    old.remove()
            if center is not None and r_min is not None and r_max is not None:
                self._mesh(
                    "shell_min",
                    "/plan/shell_min",
                    _sphere(center, r_min, 3),
                    SHELL_MIN,
                    wireframe=True,
                    opacity=0.35,
                )
                self._mesh(
                    "shell_max",
                    "/plan/shell_max",
                    _sphere(center, r_max, 3),
                    SHELL_MAX,
                    wireframe=True,
                    opacity=0.25,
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
            old = self.handles.pop(key, None)
            if old is not None:
                old.remove()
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
                self.handles.pop(key).remove()
            self.highlight_collision(None, [])
            if self.tree is not None:
                self.tree.clear()
            self._tree_pos = np.zeros((0, 3))
            self._tree_ids = np.zeros(0, np.int64)
            self._pending.clear()

    # -- the live tree --------------------------------------------------------------------
    def add_tree_nodes(
        self,
        nodes: np.ndarray,
        parents: np.ndarray,
        tree_ids: np.ndarray,
        collided: np.ndarray,
        *,
        first_index: int | None = None,
        force: bool = False,
        min_interval_s: float = 0.15,
    ) -> bool:
        """Queue new tree nodes (k, d) with parents (k,) (indices into all nodes so far) and
        tree ids (k,), and colliding samples (j, d); send them at most every
        `min_interval_s` (about 7 Hz) unless `force`. Returns True when it sent.

        first_index: the index of nodes[0] in the whole tree (`Progress.tree_nodes - k`); None
        appends. A planner reports only every N iterations, so when `api.solve` moves on to the
        next X_end candidate the earlier try's last nodes were never reported while the next
        try's indices count them: nodes are placed at their own index and the unreported ones
        are left as holes (never drawn, and no later edge starts at them)."""
        with self._lock:
            self._pending.append(
                (
                    np.asarray(nodes, float),
                    np.asarray(parents, np.int64),
                    np.asarray(tree_ids, np.int64),
                    np.asarray(collided, float),
                    first_index,
                )
            )
            now = time.monotonic()
            if not force and now - self._last_flush < min_interval_s:
                return False
            self._last_flush = now
            batch, self._pending = self._pending, []
            if self.tree is None:
                return False
            d = None
            for nodes, _p, _t, col, _f in batch:
                d = nodes.shape[1] if nodes.ndim == 2 and nodes.size else d
                d = col.shape[1] if d is None and col.ndim == 2 and col.size else d
            if d is None:
                return True
            nodes = np.concatenate([b[0].reshape(-1, d) for b in batch])
            parents = np.concatenate([b[1] for b in batch])
            tids = np.concatenate([b[2] for b in batch])
            col = np.concatenate([b[3].reshape(-1, d) for b in batch])
            pos = self.to_view(nodes) if len(nodes) else np.zeros((0, 3))
            k = 0
            for b in batch:
                n = len(b[0].reshape(-1, d))
                self._place_nodes(b[4], pos[k : k + n], b[2])
                k += n
            has = (parents >= 0) & (parents < len(self._tree_pos))
            par = self._tree_pos[parents[has]]
            has[has] = np.isfinite(par[:, 0])  # no edge from an unreported node (a hole)
            child = pos[has]
            par = self._tree_pos[parents[has]]
            colors = np.where(
                (tids[has] == 0)[:, None],
                np.array(START_TREE, np.uint8),
                np.array(GOAL_TREE, np.uint8),
            ).astype(np.uint8)
            self.tree.add(
                np.stack([par, child], axis=1),
                colors,
                pos,
                self.to_view(col) if len(col) else np.zeros((0, 3)),
            )
            return True

    @property
    def reported_nodes(self) -> int:
        """Nodes of the live tree reported so far (sent or still queued), holes included."""
        with self._lock:
            n = len(self._tree_pos)
            for b in self._pending:
                n = max(n, (n if b[4] is None else b[4]) + len(b[0]))
            return n

    def _place_nodes(self, first: int | None, pos: np.ndarray, tids: np.ndarray) -> None:
        """Store view positions (k, 3) of the nodes first .. first + k - 1 (None: appended),
        growing the index with NaN holes for nodes never reported."""
        first = len(self._tree_pos) if first is None else max(int(first), 0)
        end = first + len(pos)
        grow = end - len(self._tree_pos)
        if grow > 0:
            self._tree_pos = np.concatenate([self._tree_pos, np.full((grow, 3), np.nan)])
            self._tree_ids = np.concatenate([self._tree_ids, np.full(grow, -1, np.int64)])
        self._tree_pos[first:end] = pos
        self._tree_ids[first:end] = tids

    def draw_tree(
        self, nodes: np.ndarray, parents: np.ndarray, tree_ids: np.ndarray, collided: np.ndarray
    ) -> None:
        """Draw a finished tree at once (e.g. a run whose progress was not streamed)."""
        with self._lock:
            if self.tree is not None:
                self.tree.clear()
            self._tree_pos = np.zeros((0, 3))
            self._tree_ids = np.zeros(0, np.int64)
            self._pending.clear()
            self.add_tree_nodes(nodes, parents, tree_ids, collided, force=True)

    # -- perceived world ------------------------------------------------------------------
    def draw_perceived(
        self, points: np.ndarray | None, voxels: np.ndarray | None, visible: bool = True
    ) -> None:
        """The perceived world: the octree's occupied leaves voxels (m, 4: centre, edge) as one
        batch of cubes coloured by height (blue low, red high), and the point cloud points
        (n, 3, world frame) they were built from."""
        with self._lock:
            for key in ("octree", "cloud"):
                old = self.handles.pop(key, None)
                if old is not None:
                    old.remove()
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

    # -- failures, playback, comparison ---------------------------------------------------
    def highlight_collision(
        self, q: np.ndarray | None, pairs: Sequence[tuple[str, str]], *, on: str = "robot"
    ) -> list[str]:
        """Paint the arm links that collide at q (6,) red and name each pair beside them.
        `on`: which arm shows q ("robot" for a start in collision, "ghost_bad" for a goal).
        Returns the highlighted link names; q None (or no pairs) clears the highlight."""
        with self._lock:
            for key in ("collision_label",):
                old = self.handles.pop(key, None)
                if old is not None:
                    old.remove()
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
            source = self.urdf if on == "robot" else self.ghost_bad
            for m in source._meshes:
                if _mesh_link(m.name) in links:
                    m.visible = False
            assert self.robot is not None
            where = self.robot.frame_pose(np.asarray(q, float), links[0])[:3, 3]
            text = "collision: " + "; ".join(f"{a} / {b}" for a, b in pairs)
            self._put(
                "collision_label",
                self.scene.add_label("/plan/collision_label", text, position=where + (0, 0, 0.08)),
            )
            return links

    @staticmethod
    def _link_meshes(urdf: Any) -> set[str]:
        return {_mesh_link(m.name) for m in getattr(urdf, "_meshes", [])}

    def draw_camera_path(self, qs: np.ndarray | None, color=CAMERA_PATH) -> int:
        """The camera's path over a timeline of configurations qs (n, 6) as one polyline."""
        with self._lock:
            old = self.handles.pop("camera_trail", None)
            if old is not None:
                old.remove()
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
                old = self.handles.pop(f"{key}_label", None)
                if old is not None:
                    old.remove()
                if counts[-1]:
                    p = np.asarray(path, float)
                    mid = self.to_view(p[len(p) // 2][None, :])[0]
                    self._put(
                        f"{key}_label",
                        self.scene.add_label(f"/plan/{key}_label", label, position=mid),
                    )
            return counts[0], counts[1]


def _mesh_link(name: str) -> str:
    """The URDF link a ViserUrdf mesh node belongs to: `/root/visual/.../<link>_<k>`."""
    return name.rsplit("/", 1)[-1].rsplit("_", 1)[0]


_PLAN_KEYS = {
    "ellipsoid",
    "foci",
    "ellipsoid_label",
    "shell_min",
    "shell_max",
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
