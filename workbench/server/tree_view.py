"""The planner's tree in the 3-D view: one line-segment set plus one point cloud of samples,
grown live in fixed-size chunks (`TreeStream.CHUNK` edges) under one parent node, so an update
re-sends only the newest, partly filled chunk: a 20 000-edge tree costs ten frozen chunks and
one live one (workbench-ui spec, Behaviour)."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import viser

from workbench.server.palette import COLLIDED, GOAL_TREE, SAMPLE, START_TREE
from workbench.server.view_layer import ViewLayer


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
        """Remove every chunk and start empty (the shown/hidden state is kept)."""
        visible = self.visible
        for h in self.handles:
            h.remove()
        self.__init__(self._scene, self._root)  # type: ignore[misc]
        self.visible = visible

    def remove(self) -> None:
        """Remove the tree's root node (and with it every chunk)."""
        self._frame.remove()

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


class TreeLayer(ViewLayer):
    """The live tree of a `SceneView` (configurations drawn at their view points)."""

    tree: TreeStream | None
    _tree_pos: np.ndarray
    _tree_ids: np.ndarray
    _last_flush: float
    _pending: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int | None]]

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
            has[has] = np.isfinite(self._tree_pos[parents[has], 0])  # no edge from a hole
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
