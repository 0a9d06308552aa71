"""The true-world check of a path planned in the perceived world (issue 12, item 6).

A plan in the perceived world trusts an octree built from one depth image: what the fruit
and the leaves hide is free to it. The simulation knows the true scene, so the returned path
is checked against it (coal, the scene's primitives, at DEFAULT_RESOLUTION = 0.05 rad or the
planner's finer resolution) and the result says whether it is valid there and where it first
touches. The planner's status is not changed: the plan is what it is; this is what it would
meet.

The contact is `{"link", "obstacle", "t", "q"}`: the arm link and the scene obstacle (its JSON
path, e.g. `branches[2]`, or `target`) of the first colliding state along the path, `t` the
path parameter of that state in [0, 1] (fraction of the path's joint-space length, the
summed |dq| of `path_cost_rad`), `q` the configuration (6,).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from workbench.robot.ur3 import UR3
from workbench.scene.model import Scene
from workbench.world.arm import DEFAULT_RESOLUTION, ArmWorld


@dataclass(frozen=True)
class TrueWorldCheck:
    valid: bool
    contact: dict[str, Any] | None

    def stats(self) -> dict[str, Any]:
        """The result's `stats` entries (interfaces spec, "Added in round 2")."""
        return {"true_world_valid": self.valid, "true_world_contact": self.contact}


def first_contact(world: ArmWorld, path: np.ndarray) -> tuple[float, np.ndarray] | None:
    """(t, q) of the first invalid state of the polyline `path` (n, 6), each segment sampled
    at the world's resolution (max-norm, both ends), t as in the module docstring; None when
    every state is valid."""
    path = np.asarray(path, dtype=float)
    steps = np.abs(np.diff(path, axis=0)).sum(axis=1)
    total = float(steps.sum())
    done = 0.0
    if not world.is_state_valid(path[0]):
        return 0.0, path[0]
    for i in range(path.shape[0] - 1):
        a, b = path[i], path[i + 1]
        n = world.motion_steps(a, b)
        for k in range(1, n + 1):
            q = a + (k / n) * (b - a)
            if not world.is_state_valid(q):
                t = (done + (k / n) * steps[i]) / total if total > 0 else 0.0
                return t, q
        done += float(steps[i])
    return None


def check_true_world(
    scene: Scene,
    robot: UR3,
    path: np.ndarray,
    *,
    resolution: float = DEFAULT_RESOLUTION,
) -> TrueWorldCheck:
    """Check `path` (n, 6) against the true scene (target included) at min(resolution, 0.05)."""
    world = ArmWorld.from_scene(scene, robot.copy(), resolution=min(resolution, DEFAULT_RESOLUTION))
    hit = first_contact(world, path)
    if hit is None:
        return TrueWorldCheck(valid=True, contact=None)
    t, q = hit
    pairs = world.colliding_links(q)
    link, obstacle = pairs[0] if pairs else ("", "")
    contact = {
        "link": link,
        "obstacle": obstacle,
        "t": float(t),
        "q": [float(v) for v in q],
    }
    return TrueWorldCheck(valid=False, contact=contact)
