"""PointWorld: a point robot in a 2-D or 3-D box among discs/balls and axis-aligned boxes.

The world of the paper's Table 1 (point spaces). It satisfies the planners' `ValidityChecker`
protocol. Checks are exact, not sampled [decision, issue 12]: a state collides when it lies in
a closed disc/ball or box; an edge collides when the segment meets one, decided in closed form
(the segment's closest point to each centre against the radius; the slab test for boxes), so a
0.3 mm wall or a 1 um disc is never crossed, whatever the scale. Numpy over the obstacles,
in chunks, so 10 000 discs cost one pass of array arithmetic per edge.

`resolution` no longer affects validity: it is kept as the spacing at which the smoothing
samples its B-spline (`workbench.smoothing`), whose sample segments are then checked exactly
through `segments_valid`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from workbench.planners.space import Space

# Obstacles tested per numpy pass in the batched edge check: bounds the temporaries at
# about CHUNK_PAIRS * 8 bytes per array however many segments and discs there are.
CHUNK_PAIRS = 1 << 18
# With more discs than this, a segment is tested only against the discs whose centre's first
# coordinate lies within its own x range widened by the largest radius (a sorted sweep):
# the others cannot touch it. Samples of a curve are tested in runs of SWEEP_GROUP segments.
SWEEP_MIN_DISCS = 64
SWEEP_GROUP = 16


def _rows(values, d: int, name: str) -> np.ndarray:
    arr = np.asarray(values, dtype=np.float64).reshape(-1, d)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: every coordinate must be a finite number")
    return arr


class PointWorld:
    """lower, upper: (d,) bounds; discs: centres (k, d) and radii (k,); boxes: (j, d) corners.

    A state is valid when inside the bounds and strictly outside every obstacle (a point on a
    disc's circle or a box's face collides); an edge when both ends are in the bounds (a
    convex box, so the whole segment is) and the closed segment meets no obstacle.
    `state_checks` counts state queries, `motion_checks` edge queries (each edge is one exact
    test, not a row of sampled states).
    """

    resolution_norm = "euclidean"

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
        self.centers = _rows(disc_centers, d, "disc_centers")
        self.radii = np.asarray(disc_radii, dtype=np.float64).reshape(-1)
        if (
            self.radii.size != self.centers.shape[0]
            or not np.all(np.isfinite(self.radii))
            or np.any(self.radii <= 0)
        ):
            raise ValueError("disc_radii: need one finite radius > 0 per disc centre")
        # Discs sorted by the first coordinate of their centre, for the sweep.
        order = np.argsort(self.centers[:, 0], kind="stable")
        self.centers, self.radii = self.centers[order], self.radii[order]
        self._r2 = self.radii**2
        self._x_sorted = self.centers[:, 0].copy()
        # The sweep's margin: the largest radius plus a hair of the scene's scale, so that
        # rounding in `x - margin` never drops a disc that touches.
        scale = float(np.max(np.abs(np.concatenate([self.space.lower, self.space.upper]))))
        self._sweep_margin = (float(self.radii.max()) if self.radii.size else 0.0) * (
            1.0 + 1e-9
        ) + 1e-9 * scale
        self.box_min = _rows(box_mins, d, "box_mins")
        self.box_max = _rows(box_maxs, d, "box_maxs")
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

    # -- exact geometry ----------------------------------------------------------------------
    def _in_bounds(self, pts: np.ndarray) -> np.ndarray:
        return np.all((pts >= self.space.lower) & (pts <= self.space.upper), axis=1)

    def _points_free(self, pts: np.ndarray) -> np.ndarray:
        """pts (n, d) -> (n,) True where the point is in no closed disc/ball or box."""
        free = np.ones(pts.shape[0], dtype=bool)
        if self.radii.size:
            for lo, hi in self._chunks(pts.shape[0], self.radii.size):
                diff = pts[:, None, :] - self.centers[None, lo:hi, :]
                hit = np.einsum("nkd,nkd->nk", diff, diff) <= self._r2[lo:hi]
                free &= ~hit.any(axis=1)
        if self.box_min.shape[0]:
            for lo, hi in self._chunks(pts.shape[0], self.box_min.shape[0]):
                p = pts[:, None, :]
                inside = (p >= self.box_min[lo:hi]) & (p <= self.box_max[lo:hi])
                free &= ~inside.all(axis=2).any(axis=1)
        return free

    @staticmethod
    def _chunks(n_segments: int, n_obstacles: int):
        step = max(1, CHUNK_PAIRS // max(1, n_segments))
        for lo in range(0, n_obstacles, step):
            yield lo, min(lo + step, n_obstacles)

    def _segments_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """a, b (n, d) -> (n,) True where the closed segment a_i b_i meets no obstacle."""
        free = np.ones(a.shape[0], dtype=bool)
        d = b - a  # (n, dim)
        dd = np.einsum("nd,nd->n", d, d)
        if self.radii.size > SWEEP_MIN_DISCS:
            for s in range(0, a.shape[0], SWEEP_GROUP):
                group = slice(s, s + SWEEP_GROUP)
                x = np.concatenate([a[group, 0], b[group, 0]])
                lo = np.searchsorted(self._x_sorted, x.min() - self._sweep_margin, "left")
                hi = np.searchsorted(self._x_sorted, x.max() + self._sweep_margin, "right")
                if hi > lo:
                    free[group] &= self._misses_discs(a[group], d[group], dd[group], lo, hi)
        elif self.radii.size:
            free &= self._misses_discs(a, d, dd, 0, self.radii.size)
        if self.box_min.shape[0]:
            # Slab test on closed boxes: the parameter interval [t_in, t_out] inside every
            # slab must meet [0, 1]. An axis along which the segment does not move keeps
            # all t when a lies in the slab and none otherwise.
            moving = d != 0.0
            safe_d = np.where(moving, d, 1.0)
            for lo, hi in self._chunks(a.shape[0], self.box_min.shape[0]):
                bmin, bmax = self.box_min[None, lo:hi, :], self.box_max[None, lo:hi, :]
                aa, dk, mv = a[:, None, :], safe_d[:, None, :], moving[:, None, :]
                with np.errstate(over="ignore"):
                    t1 = (bmin - aa) / dk
                    t2 = (bmax - aa) / dk
                in_slab = (aa >= bmin) & (aa <= bmax)
                t_in = np.where(mv, np.minimum(t1, t2), np.where(in_slab, -np.inf, np.inf))
                t_out = np.where(mv, np.maximum(t1, t2), np.where(in_slab, np.inf, -np.inf))
                enter = np.maximum(t_in.max(axis=2), 0.0)
                leave = np.minimum(t_out.min(axis=2), 1.0)
                free &= ~(enter <= leave).any(axis=1)
        return free

    def _misses_discs(
        self, a: np.ndarray, d: np.ndarray, dd: np.ndarray, first: int, last: int
    ) -> np.ndarray:
        """(n,) True where segment a_i + t d_i, t in [0, 1], meets none of discs first..last-1.

        The closest point of the segment to each centre is a + t d, t the clamped projection
        (a point segment, dd = 0, has t = 0); measured from the centre, so the numbers stay of
        the size of the scene, not of its coordinates."""
        free = np.ones(a.shape[0], dtype=bool)
        safe_dd = np.where(dd > 0.0, dd, 1.0)
        for lo, hi in self._chunks(a.shape[0], last - first):
            lo, hi = lo + first, hi + first
            p = self.centers[None, lo:hi, :] - a[:, None, :]  # (n, k, dim)
            t = np.einsum("nkd,nd->nk", p, d) / safe_dd[:, None]
            t = np.clip(np.where(dd[:, None] > 0.0, t, 0.0), 0.0, 1.0)
            gap = p - t[:, :, None] * d[:, None, :]
            hit = np.einsum("nkd,nkd->nk", gap, gap) <= self._r2[lo:hi]
            free &= ~hit.any(axis=1)
        return free

    # -- the checker protocol ------------------------------------------------------------------
    def is_state_valid(self, x: np.ndarray) -> bool:
        """x: (d,)."""
        self.state_checks += 1
        pts = np.asarray(x, dtype=np.float64).reshape(1, -1)
        return bool(self._in_bounds(pts)[0]) and bool(self._points_free(pts)[0])

    def is_motion_valid(self, a: np.ndarray, b: np.ndarray) -> bool:
        """a, b: (d,). The closed segment a -> b lies in the bounds and meets no obstacle."""
        self.motion_checks += 1
        ends = np.stack([np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)])
        if not self._in_bounds(ends).all():
            return False
        return bool(self._segments_free(ends[:1], ends[1:])[0])

    def segments_valid(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """a, b: (n, d) -> (n,) `is_motion_valid` of every segment a_i -> b_i, in one pass
        (the smoothing checks its sampled curve this way); counts n motion checks."""
        a = np.asarray(a, dtype=np.float64).reshape(-1, self.dim)
        b = np.asarray(b, dtype=np.float64).reshape(-1, self.dim)
        self.motion_checks += a.shape[0]
        ok = self._in_bounds(a) & self._in_bounds(b)
        if ok.any():
            ok[ok] = self._segments_free(a[ok], b[ok])
        return ok

    def is_path_valid(self, path: np.ndarray) -> bool:
        """path: (n, d); every segment valid."""
        path = np.asarray(path, dtype=np.float64)
        if path.shape[0] == 1:
            return self.is_state_valid(path[0])
        return bool(self.segments_valid(path[:-1], path[1:]).all())
