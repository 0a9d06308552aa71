"""Where the browser's camera looks from: framing the arm, the target and the path.

A fixed viewpoint put random scenes' arms behind the fruit and the camera frustum (issue 14,
item 4). `frame_points` looks from the side of the base -> target line, a little from above and
from the arm's side, at the centre of the points' bounding box, from far enough away that a
sphere around them fills the view's height.
"""

from __future__ import annotations

import math

import numpy as np

VERTICAL_FOV_RAD = math.radians(50.0)  # viser's default perspective camera
MARGIN = 1.1  # a little room around the framed points
RIGHT_PANEL_SHIFT = 0.12  # fraction of the distance (about a quarter of the canvas width)


def frame_points(
    points: np.ndarray,
    base: np.ndarray,
    target: np.ndarray,
    *,
    fov_rad: float = VERTICAL_FOV_RAD,
) -> tuple[np.ndarray, np.ndarray]:
    """(camera position (3,), look-at point (3,)) that frames points (n, 3): the look-at is the
    centre of their bounding box; the camera sits on the side of the horizontal base -> target
    direction (rotated 90 degrees about +z), tilted 30 degrees towards the base and 30 degrees
    up, at the distance where the bounding sphere spans the vertical field of view."""
    pts = np.asarray(points, float).reshape(-1, 3)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    center = (lo + hi) / 2
    radius = max(float(np.linalg.norm(hi - lo)) / 2, 0.1)
    d = np.asarray(target, float) - np.asarray(base, float)
    d[2] = 0.0
    n = float(np.linalg.norm(d))
    d = d / n if n > 1e-9 else np.array([1.0, 0.0, 0.0])
    side = np.array([-d[1], d[0], 0.0])  # d rotated +90 degrees about z
    az, el = math.radians(30.0), math.radians(30.0)
    horizontal = math.cos(az) * side - math.sin(az) * d
    direction = math.cos(el) * horizontal + math.sin(el) * np.array([0.0, 0.0, 1.0])
    distance = MARGIN * radius / math.sin(fov_rad / 2)
    # The panel floating over the right of the canvas hides part of it: look a little to the
    # right of the centre, so the framed points sit in the free part of the view.
    right = np.cross(-direction, np.array([0.0, 0.0, 1.0]))
    right /= max(float(np.linalg.norm(right)), 1e-12)
    shift = RIGHT_PANEL_SHIFT * distance * right
    return center + distance * direction + shift, center + shift


def point_scene_view(dim: int) -> tuple[np.ndarray, np.ndarray]:
    """The viewpoint of a point scene (mapped into a 2 m box): from above for 2-D scenes."""
    if dim == 2:
        return np.array([1.0, -1.6, 2.4]), np.array([1.0, 1.0, 0.0])
    return np.array([3.0, -2.0, 2.5]), np.array([1.0, 1.0, 1.0])
