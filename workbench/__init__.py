"""VS-IRRT workbench: the improved RRT and translation-controller visual servoing of Xun et al.
(2023) for a UR3 fruit-picking arm, as a headless API, a CLI and a browser workbench.

The top-level names are imported lazily so that `import workbench` (and the CLI's start-up)
stays cheap; the server stack is never imported from here.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_LAZY = {
    "load_scene": "workbench.scene",
    "save_scene": "workbench.scene",
    "random_scene": "workbench.scene",
    "load_point_scene": "workbench.scene",
    "Scene": "workbench.scene",
    "PointScene": "workbench.scene",
    "SceneError": "workbench.scene",
    "plan": "workbench.api",
    "PlanResult": "workbench.api",
    "pick": "workbench.picking",
    "PickResult": "workbench.picking",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'workbench' has no attribute {name!r}")


__all__ = sorted(_LAZY)
