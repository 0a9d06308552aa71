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
