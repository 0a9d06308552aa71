"""The base of the view's layers: one lock, one dict of scene handles by key, and helpers that
replace a handle by key (the old node removed first)."""

from __future__ import annotations

import threading
from typing import Any

import numpy as np
import trimesh
import viser


class ViewLayer:
    """State every layer of `workbench.server.scene_view.SceneView` shares."""

    target: viser.ViserServer | viser.ClientHandle
    scene: viser.SceneApi
    _lock: threading.RLock
    handles: dict[str, Any]
    kind: str | None

    def _put(self, key: str, handle: Any) -> Any:
        self._drop(key)
        self.handles[key] = handle
        return handle

    def _mesh(self, key: str, name: str, mesh: trimesh.Trimesh | None, color, **kw) -> None:
        if mesh is None:
            self._drop(key)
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

    def _drop(self, key: str) -> None:
        """Remove the handle stored under key, if any (and not removed with a parent)."""
        old = self.handles.pop(key, None)
        if old is not None and not getattr(getattr(old, "_impl", None), "removed", False):
            old.remove()
