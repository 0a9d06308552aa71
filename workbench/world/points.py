"""PointWorld: a point robot in a 2-D or 3-D box among discs/balls and axis-aligned boxes.

The world of the paper's Table 1 (point spaces). It satisfies the planners' `ValidityChecker`
protocol; edges are checked at `resolution` (in the space's units, e.g. mm), endpoints
included, vectorised with numpy.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from workbench.planners.space import Space


class PointWorld:
    """lower, upper: (d,) bounds; discs: centres (k, d) and radii (k,); boxes: (j, d) corners.

    A state is valid when inside the bounds and strictly outside every obstacle (a point on a
    disc's circle or a box's face collides). `state_checks` counts states evaluated (each
    discretisation point of an edge counts), `motion_checks` counts edges.
    """

    def __init__(
        self,
        lower: Sequence[float] | np.ndarray,
        upper: Sequence[float] | np.ndarray,
        *,
        disc_centers: Sequence[Sequence[float]] | np.ndarray = (),
        disc_radii: Sequence[float] | np.ndarray = (),
        box_mins: Sequence[Sequence[float]] | np.ndarray = (),
        box_maxs: Sequence[Sequence[float]] | np.ndarray = (),
        resolution: float = 0.5,
    ) -> None:
        self.space = Space(lower, upper)
        d = self.space.dim
        if not (
            isinstance(resolution, int | float) and math.isfinite(resolution) and resolution > 0
        ):
            raise ValueError(f"resolution={resolution!r} is out of range: allowed (0, inf)")
        self.resolution = float(resolution)
        self.centers = np.asarray(disc_centers, dtype=np.float64).reshape(-1, d)
        self.radii = np.asarray(disc_radii, dtype=np.float64).reshape(-1)
        if self.radii.size != self.centers.shape[0] or np.any(self.radii <= 0):
            raise ValueError("disc_radii: need one radius > 0 per disc centre")
        self._r2 = self.radii**2
        self.box_min = np.asarray(box_mins, dtype=np.float64).reshape(-1, d)
        self.box_max = np.asarray(box_maxs, dtype=np.float64).reshape(-1, d)
        if self.box_min.shape != self.box_max.shape or np.any(self.box_min >= self.box_max):
            raise ValueError("box_mins/box_maxs: need one max > min corner per box")
        self.state_checks = 0
        self.motion_checks = 0

    @classmethod
    def from_scene(cls, scene, *, resolution: float = 0.5) -> PointWorld:
        """From a `workbench.scene.model.PointScene` (units as in the file)."""
        lower = [b[0] for b in scene.bounds]
        upper = [b[1] for b in scene.bounds]
        return cls(
            lower,
            upper,
            disc_centers=[o.center for o in scene.obstacles],
            disc_radii=[o.radius for o in scene.obstacles],
            box_mins=[b.min for b in scene.boxes],
            box_maxs=[b.max for b in scene.boxes],
            resolution=resolution,
        )

    @property
    def dim(self) -> int:
        return self.space.dim

    def reset_counters(self) -> None:
        self.state_checks = 0
        self.motion_checks = 0

    def _in_bounds(self, pts: np.ndarray) -> np.ndarray:
        return np.all((pts >= self.space.lower) & (pts <= self.space.upper), axis=1)

    def _obstacle_free(self, pts: np.ndarray) -> bool:
        """pts: (n, d); True when no point touches a disc/ball or a box."""
        if self.radii.size:
            diff = pts[:, None, :] - self.centers[None, :, :]
            if (np.einsum("nkd,nkd->nk", diff, diff) <= self._r2).any():
                return False
        if self.box_min.shape[0]:
            p = pts[:, None, :]
            if ((p >= self.box_min) & (p <= self.box_max)).all(axis=2).any():
                return False
        return True

    def is_state_valid(self, x: np.ndarray) -> bool:
        """x: (d,)."""
        self.state_checks += 1
        pts = np.asarray(x, dtype=np.float64).reshape(1, -1)
        return bool(self._in_bounds(pts)[0]) and self._obstacle_free(pts)

    def edge_points(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """(n, d) points a .. b (both included) no more than `resolution` apart."""
        a = np.asarray(a, dtype=np.float64)
        b = np.asarray(b, dtype=np.float64)
        n = max(1, math.ceil(math.dist(a, b) / self.resolution))
        t = np.arange(n + 1, dtype=np.float64) / n
        return a + t[:, None] * (b - a)

    def is_motion_valid(self, a: np.ndarray, b: np.ndarray) -> bool:
        """a, b: (d,). Every point of the discretised edge (endpoints included) is valid.

        The bounds are a convex box, so checking them at the endpoints covers the edge.
        """
        self.motion_checks += 1
        pts = self.edge_points(a, b)
        self.state_checks += pts.shape[0]
        return bool(self._in_bounds(pts[[0, -1]]).all()) and self._obstacle_free(pts)

    def is_path_valid(self, path: np.ndarray) -> bool:
        """path: (n, d); every segment valid (an independent dense check)."""
        path = np.asarray(path, dtype=np.float64)
        if path.shape[0] == 1:
            return self.is_state_valid(path[0])
        return all(self.is_motion_valid(p, q) for p, q in zip(path[:-1], path[1:], strict=True))
