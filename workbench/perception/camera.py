"""A simulated eye-in-hand RGB-D camera: exact per-pixel ray casting of the true scene.

Every pixel (u, v) (integer pixel centres, the OpenCV convention) casts the camera-frame ray
d = ((u - c_x) / f_x, (v - c_y) / f_y, 1) (OpenCV axes: x right, y down, z forward), so the ray
parameter of a hit *is* its depth Z. Primitives are intersected analytically: fruits as spheres
(whose silhouette is then the exact projected conic), branches as capsules, boxes as oriented
slabs, leaves as discs. Each primitive is cast only inside the bounding box of its projection,
and the nearest hit wins (a z-buffer on Z). `render` runs the per-pixel loops compiled
(workbench.kernel.raster); `render_reference` is the numpy original, kept as its reference.

Outputs (a `Frame`):
- `color` (H, W, 3) uint8 in **BGR** order (OpenCV's), Lambert-shaded with a head light;
- `depth` (H, W) float32 metres along the optical axis, 0 where the camera returns no depth
  (nothing hit, Z < d_min or Z > d_max), with noise sigma = k Z^2 (a stereo camera's error grows
  with the square of the distance) drawn from the Generator passed in;
- `labels` (H, W) int32: which primitive each pixel sees (LABEL_* offsets + index), for tests and
  for judging the detector against ground truth. The detector never reads it.

Colours [decision]: the paper finds the target with YOLO v5; here the target is rendered red and
the other fruits orange-yellow, so that an HSV threshold stands in for the learned detector.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from workbench.scene.geometry import rpy_matrix
from workbench.scene.model import Box, Camera, Scene, Sphere

LABEL_BACKGROUND = 0
LABEL_TARGET = 1
LABEL_FRUIT = 100  # + index into scene.fruits
LABEL_BRANCH = 200
LABEL_BOX = 300
LABEL_LEAF = 400

_EPS = 1e-9
_BOX_SIGNS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
_BOX_EDGES = np.array(
    [
        (i, j)
        for i in range(8)
        for j in range(i + 1, 8)
        if np.sum(_BOX_SIGNS[i] != _BOX_SIGNS[j]) == 1
    ],
    dtype=np.int64,
)


def render_serially() -> None:
    """Cast this process's frames on the calling thread alone, unless $WORKBENCH_RENDER_THREADS
    already says how many threads (workbench.kernel.raster.render_threads). For a process that
    shares the cores with other busy threads: a frame split over threads waits for the slowest."""
    from workbench.kernel import raster

    os.environ.setdefault(raster.RENDER_THREADS_ENV, "1")


def _bgr(value: tuple[int, int, int], name: str) -> tuple[int, int, int]:
    if len(value) != 3 or any(not (0 <= int(c) <= 255) for c in value):
        raise ValueError(f"{name} = {value!r}: must be three integers in [0, 255] (BGR)")
    return value


@dataclass(frozen=True, kw_only=True)
class RenderOptions:
    """Rendering and sensor options. Colours are BGR triples in [0, 255].

    `depth_noise_k` (1/m): depth noise sigma = k Z^2 (0.005 gives 1.25 mm at 0.5 m, 20 mm at
    2 m, about a D435i's spread). `ambient` in [0, 1]: the unlit share of a surface's colour.
    """

    depth_noise_k: float = 0.005
    ambient: float = 0.35
    target_bgr: tuple[int, int, int] = (40, 40, 210)
    fruit_bgr: tuple[int, int, int] = (20, 170, 240)
    branch_bgr: tuple[int, int, int] = (40, 70, 110)
    box_bgr: tuple[int, int, int] = (70, 100, 120)
    leaf_bgr: tuple[int, int, int] = (40, 150, 50)
    background_bgr: tuple[int, int, int] = (235, 206, 150)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.depth_noise_k) and self.depth_noise_k >= 0):
            raise ValueError(f"depth_noise_k = {self.depth_noise_k!r}: must be finite and >= 0")
        if not (0.0 <= self.ambient <= 1.0):
            raise ValueError(f"ambient = {self.ambient!r}: must lie in [0, 1]")
        for name in (
            "target_bgr",
            "fruit_bgr",
            "branch_bgr",
            "box_bgr",
            "leaf_bgr",
            "background_bgr",
        ):
            _bgr(getattr(self, name), name)


@dataclass(frozen=True)
class Frame:
    """One RGB-D frame: `color` (H, W, 3) uint8 BGR, `depth` (H, W) float32 m (0 = none),
    `labels` (H, W) int32 (LABEL_*), `oMc` (4, 4) the optical frame's world pose."""

    color: np.ndarray
    depth: np.ndarray
    labels: np.ndarray
    oMc: np.ndarray


def _cos(p: np.ndarray, n: np.ndarray) -> np.ndarray:
    """|cos| of the angle between unit normals `n` (k, 3) and the rays to points `p` (k, 3):
    the Lambert factor of a head light."""
    return np.abs(np.einsum("ij,ij->i", n, p)) / np.linalg.norm(p, axis=1)


def _cut_to(crop, roi):
    """A crop (row0, row1, col0, col1) cut to `roi` (None: the whole image); None if it is None
    or nothing is left."""
    if crop is None or roi is None:
        return crop
    crop = (max(crop[0], roi[0]), min(crop[1], roi[1]), max(crop[2], roi[2]), min(crop[3], roi[3]))
    return None if crop[1] <= crop[0] or crop[3] <= crop[2] else crop


def _add_row(rows: list, crops: list, roi, kind: int, label: int, bgr, crop, params) -> None:
    """Append a primitive's raster row and crop, the crop cut to `roi` (None: the whole
    image); nothing if the crop is None or empty."""
    from workbench.kernel import raster as k

    crop = _cut_to(crop, roi)
    if crop is None:
        return
    row = np.zeros(k.PRIM_COLUMNS)
    row[k.KIND], row[k.LABEL] = kind, label
    row[k.BGR : k.BGR + 3] = np.asarray(bgr, np.float32)
    row[k.P : k.P + len(params)] = params
    rows.append(row)
    crops.append(crop)


class RGBDCamera:
    """Renders `Frame`s of a scene from optical-frame poses, for fixed intrinsics."""

    def __init__(self, camera: Camera | None = None, options: RenderOptions | None = None):
        self.camera = Camera() if camera is None else camera
        self.options = RenderOptions() if options is None else options
        cam = self.camera
        self._xs = (np.arange(cam.width, dtype=np.float64) - cam.cx) / cam.fx  # (W,)
        self._ys = (np.arange(cam.height, dtype=np.float64) - cam.cy) / cam.fy  # (H,)
        self._full = (0, cam.height, 0, cam.width)
        self._inv_len: np.ndarray | None = None  # raster.inverse_ray_lengths, made by `render`
        # the inward normals of the view's five bounding planes and their lengths, for
        # `capsule_crop` (fixed by the intrinsics, so computed once, not per capsule and frame)
        normals = np.array(
            [
                [cam.fx, 0.0, cam.cx + 1.0],  # u >= -1
                [-cam.fx, 0.0, cam.width - cam.cx],  # u <= W
                [0.0, cam.fy, cam.cy + 1.0],  # v >= -1
                [0.0, -cam.fy, cam.height - cam.cy],  # v <= H
                [0.0, 0.0, 1.0],  # z >= -r
            ]
        )
        self._view_planes = (normals, np.linalg.norm(normals, axis=1))
        # the compiled packer's camera constants, and the last scene's arrays (_scene_arrays)
        self._intr = np.array([cam.fx, cam.fy, cam.cx, cam.cy], dtype=np.float64)
        self._size = np.array([cam.width, cam.height], dtype=np.int64)
        self._planes = np.column_stack(self._view_planes)
        self._arrays: tuple[Scene, dict[str, np.ndarray]] | None = None

    # -- crops -------------------------------------------------------------------------------
    def _interval(self, a: float, z: float, r: float, f: float, c: float) -> tuple[float, float]:
        """Image-coordinate range of a sphere's projection along one axis (may exceed the
        image; +-inf when the sphere reaches 90 degrees off axis).

        The extreme image coordinates of a sphere lie on the planes through the camera centre
        that contain the other image axis and touch the sphere: angles atan2(a, z) +- asin(r/rho).
        """
        rho = math.hypot(a, z)
        phi = math.atan2(a, z)
        half = math.asin(min(1.0, r / rho))
        lo, hi = phi - half, phi + half
        p_lo = -math.inf if lo <= -math.pi / 2 else c + f * math.tan(lo)
        p_hi = math.inf if hi >= math.pi / 2 else c + f * math.tan(hi)
        return p_lo, p_hi

    def sphere_extent(self, center: np.ndarray, r: float):
        """(u0, u1, v0, v1) float image extent of a camera-frame sphere's projection, None if
        it is behind the camera, "full" if it reaches behind the camera plane."""
        x, y, z = center
        if z + r <= 0.0:
            return None
        if z - r <= 1e-6:
            return "full"
        cam = self.camera
        u0, u1 = self._interval(x, z, r, cam.fx, cam.cx)
        v0, v1 = self._interval(y, z, r, cam.fy, cam.cy)
        return u0, u1, v0, v1

    def _clip(self, ext) -> tuple[int, int, int, int] | None:
        """Pixel crop (row0, row1, col0, col1) of an extent, with a pixel of margin."""
        if ext is None:
            return None
        if isinstance(ext, str):
            return self._full
        u0, u1, v0, v1 = ext
        cam = self.camera
        c0 = 0 if u0 == -math.inf else max(0, math.floor(u0) - 1)
        c1 = cam.width if u1 == math.inf else min(cam.width, math.ceil(u1) + 2)
        r0 = 0 if v0 == -math.inf else max(0, math.floor(v0) - 1)
        r1 = cam.height if v1 == math.inf else min(cam.height, math.ceil(v1) + 2)
        if c1 <= c0 or r1 <= r0:
            return None
        return r0, r1, c0, c1

    def sphere_crop(self, center: np.ndarray, r: float) -> tuple[int, int, int, int] | None:
        """(row0, row1, col0, col1) bounding the projection of a camera-frame sphere, None if
        it cannot be seen, the full image if it reaches behind the camera."""
        return self._clip(self.sphere_extent(center, r))

    def _hull_crop(self, pts: np.ndarray, edges) -> tuple[int, int, int, int] | None:
        """Crop of a convex polytope with camera-frame vertices `pts` (n, 3) and `edges` (index
        pairs), clipped to the plane z = z_near: the projection of a convex set in front of the
        camera is the convex hull of its vertices' projections (workbench.kernel.pack's
        `hull_extent`; tests/test_camera.py checks it against the clipping written out)."""
        from workbench.kernel import pack as kp

        cam = self.camera
        extent = np.empty(4)
        pts = np.ascontiguousarray(pts, dtype=np.float64)
        edges = np.asarray(edges, dtype=np.int64)
        if not kp.hull_extent(pts, edges, 1e-3, cam.fx, cam.fy, cam.cx, cam.cy, extent):
            return None
        return self._clip(tuple(float(e) for e in extent))

    @staticmethod
    def _union(a, b):
        """Extent of the convex hull of two extents (a capsule is the hull of its end spheres)."""
        if a is None or b is None:  # one end behind the camera: the rest may still be seen
            return "full" if (a is not None or b is not None) else None
        if isinstance(a, str) or isinstance(b, str):
            return "full"
        return min(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), max(a[3], b[3])

    # -- intersections: each returns (t (h, w) with inf for no hit, normal fn) -------------
    def _rays(self, crop):
        r0, r1, c0, c1 = crop
        dx = self._xs[c0:c1][None, :]
        dy = self._ys[r0:r1][:, None]
        return dx, dy

    def _sphere(self, crop, C: np.ndarray, r: float):
        dx, dy = self._rays(crop)
        a = dx * dx + dy * dy + 1.0
        b = dx * C[0] + dy * C[1] + C[2]
        c = float(C @ C) - r * r
        disc = b * b - a * c
        with np.errstate(invalid="ignore"):
            s = np.sqrt(disc)
        t = (b - s) / a
        t = np.where((disc >= 0.0) & (t > _EPS), t, np.inf)

        def normal(win, px, py, t_hit):
            p = np.stack([px * t_hit, py * t_hit, t_hit], axis=-1)
            return _cos(p, (p - C) / r)

        return t, normal

    def _capsule(self, crop, p0: np.ndarray, p1: np.ndarray, r: float):
        # Ray (origin 0, direction d) against a capsule: the infinite cylinder first, then the
        # end sphere on the side the cylinder hit falls (Quilez's capsule intersection).
        dx, dy = self._rays(crop)
        ba = p1 - p0
        oa = -p0
        baba = float(ba @ ba)
        bard = dx * ba[0] + dy * ba[1] + ba[2]
        rdoa = dx * oa[0] + dy * oa[1] + oa[2]
        rdrd = dx * dx + dy * dy + 1.0
        baoa = float(ba @ oa)
        oaoa = float(oa @ oa)
        a = baba * rdrd - bard * bard
        b = baba * rdoa - baoa * bard
        c = baba * oaoa - baoa * baoa - r * r * baba
        h = b * b - a * c
        with np.errstate(invalid="ignore", divide="ignore"):
            t_body = (-b - np.sqrt(h)) / a
            y = baoa + t_body * bard
            body = (h >= 0.0) & (y > 0.0) & (y < baba) & (t_body > _EPS)
            oc_is_p0 = y <= 0.0
            # cap sphere centre pc: p0 where y <= 0 else p1; oc = origin - pc = -pc
            pcx = np.where(oc_is_p0, p0[0], p1[0])
            pcy = np.where(oc_is_p0, p0[1], p1[1])
            pcz = np.where(oc_is_p0, p0[2], p1[2])
            bb = -(dx * pcx + dy * pcy + pcz)
            cc = pcx * pcx + pcy * pcy + pcz * pcz - r * r
            hh = bb * bb - rdrd * cc
            t_cap = (-bb - np.sqrt(hh)) / rdrd
            cap = (h >= 0.0) & ~body & (hh >= 0.0) & (t_cap > _EPS)
        t = np.where(body, t_body, np.where(cap, t_cap, np.inf))

        def normal(win, px, py, t_hit):
            p = np.stack([px * t_hit, py * t_hit, t_hit], axis=-1)
            s = np.clip((p - p0) @ ba / baba, 0.0, 1.0)
            return _cos(p, (p - (p0 + s[..., None] * ba)) / r)

        return t, normal

    def _box(self, crop, center: np.ndarray, R: np.ndarray, half: np.ndarray):
        # Slab test in the box frame, float32 and stacked over the three axes (boxes are often
        # the ground, seen by most of the image, so this is the renderer's widest cast).
        dx, dy = self._rays(crop)
        o = R.T @ (-center)  # ray origin in the box frame
        Rf = R.astype(np.float32)
        ds = (
            Rf[0][:, None, None] * dx.astype(np.float32)
            + Rf[1][:, None, None] * dy.astype(np.float32)
            + Rf[2][:, None, None]
        )  # (3,h,w)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = np.float32(1.0) / ds
            t1 = (-half - o).astype(np.float32)[:, None, None] * inv
            t2 = (half - o).astype(np.float32)[:, None, None] * inv
        lo = np.minimum(t1, t2)
        t_near = lo.max(axis=0)
        t_far = np.maximum(t1, t2).min(axis=0)
        t = np.where((t_near <= t_far) & (t_near > _EPS), t_near.astype(np.float64), np.inf)

        def normal(win, px, py, t_hit):
            # The face hit is the slab entered last; its normal is a box axis, so
            # |n . d| / |d| is that axis' direction component over the ray's length.
            ax = lo.argmax(axis=0)
            d_ax = np.take_along_axis(ds, ax[None], axis=0)[0]
            return np.abs(d_ax[win]) / np.sqrt(px * px + py * py + 1.0)

        return t, normal

    def _disc(self, crop, center: np.ndarray, n: np.ndarray, r: float):
        dx, dy = self._rays(crop)
        nd = dx * n[0] + dy * n[1] + n[2]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = float(n @ center) / nd
        px = dx * t - center[0]
        py = dy * t - center[1]
        pz = t - center[2]
        inside = (px * px + py * py + pz * pz) <= r * r
        t = np.where(inside & (t > _EPS) & np.isfinite(t), t, np.inf)

        def normal(win, px, py, t_hit):
            return np.abs(px * n[0] + py * n[1] + n[2]) / np.sqrt(px * px + py * py + 1.0)

        return t, normal

    # -- the frame ---------------------------------------------------------------------------
    def render(
        self,
        scene: Scene,
        oMc: np.ndarray,
        rng: np.random.Generator | None = None,
        roi: tuple[int, int, int, int] | None = None,
    ) -> Frame:
        """Render `scene` seen from the optical-frame pose `oMc` (4, 4). `rng` draws the depth
        noise; None renders noise-free depth. `roi` (row0, row1, col0, col1): cast rays only
        there (the rest stays background, no depth): a servo loop that only needs the
        neighbourhood of the fruit renders several times faster.

        The compiled route (workbench.kernel.raster): the same per-pixel formulas as
        `render_reference`, each primitive cast over its crop, capsules over the crop of the
        part of them that can be seen (`capsule_crop`) instead of the whole image when they
        reach behind the camera."""
        raster = self._kernel()
        cam, opt = self.camera, self.options
        oMc = np.asarray(oMc, dtype=np.float64)
        prims, crops = self._pack(scene, oMc, roi)
        intrinsics = (cam.fx, cam.fy, cam.cx, cam.cy)
        if self._inv_len is None:  # fixed by the intrinsics: computed on the first frame
            self._inv_len = raster.inverse_ray_lengths(self._xs, self._ys)
        out = raster.cast(
            prims,
            crops,
            self._xs,
            self._ys,
            intrinsics,
            opt.ambient,
            opt.background_bgr,
            inv_len=self._inv_len,
            depth_range=(cam.d_min, cam.d_max),
        )
        depth = raster.depth_image(
            out.zbuf,
            cam.d_min,
            cam.d_max,
            opt.depth_noise_k,
            rng,
            n_valid=out.n_valid,
            row_valid=out.row_valid,
        )
        color, labels = out.color, out.labels
        return Frame(color=color, depth=depth, labels=labels, oMc=oMc)

    def _kernel(self):
        """The compiled renderer's module (workbench.kernel.raster; a benchmark may render
        with another checkout's, scripts/render_ab.py)."""
        from workbench.kernel import raster

        return raster

    def _pack(self, scene: Scene, oMc: np.ndarray, roi) -> tuple[np.ndarray, np.ndarray]:
        """The scene's primitives as raster rows (n, PRIM_COLUMNS) and their crops (n, 4), in
        the reference's drawing order (boxes, branches, fruits, target, leaves): the boxes as
        `_pack_reference` packs them, the rest by the compiled packer (workbench.kernel.pack,
        the same rows; its reference is `_pack_reference`)."""
        from workbench.kernel import pack as kp
        from workbench.kernel import raster as k

        cRo = oMc[:3, :3].T
        cto = -cRo @ oMc[:3, 3]
        box_rows: list[np.ndarray] = []
        box_crops: list[tuple[int, int, int, int]] = []
        self._pack_boxes(scene, cRo, cto, roi, box_rows, box_crops)
        arrays = self._scene_arrays(scene)
        n = len(arrays["labels"])
        rows = np.empty((len(box_rows) + n, k.PRIM_COLUMNS))
        crops = np.empty((len(box_rows) + n, 4), dtype=np.int64)
        for i, (row, crop) in enumerate(zip(box_rows, box_crops, strict=True)):
            rows[i], crops[i] = row, crop
        m = len(box_rows)
        kept = kp.pack(
            np.ascontiguousarray(cRo),
            cto,
            arrays["caps"],
            arrays["spheres"],
            arrays["discs"],
            arrays["labels"],
            arrays["colors"],
            self._intr,
            self._size,
            self._planes,
            np.full(4, -1, dtype=np.int64) if roi is None else np.array(roi, dtype=np.int64),
            rows[m:],
            crops[m:],
        )
        return rows[: m + kept], crops[: m + kept]

    def _scene_arrays(self, scene: Scene) -> dict[str, np.ndarray]:
        """The scene's capsules, spheres and discs as the compiled packer reads them (world
        frame), with each one's label and colour; kept for the last scene (scenes are frozen:
        the servo renders the same one every frame)."""
        if self._arrays is not None and self._arrays[0] is scene:
            return self._arrays[1]
        opt = self.options
        caps = [[*c.p0, *c.p1, c.radius] for c in scene.branches]
        spheres = [[*f.center, f.radius] for f in (*scene.fruits, scene.target)]
        discs = [[*leaf.center, *leaf.normal, leaf.radius] for leaf in scene.leaves]
        labels = [LABEL_BRANCH + i for i in range(len(caps))]
        labels += [LABEL_FRUIT + i for i in range(len(scene.fruits))] + [LABEL_TARGET]
        labels += [LABEL_LEAF + i for i in range(len(discs))]
        colors = [opt.branch_bgr] * len(caps) + [opt.fruit_bgr] * len(scene.fruits)
        colors += [opt.target_bgr] + [opt.leaf_bgr] * len(discs)
        arrays = {
            "caps": np.array(caps, dtype=np.float64).reshape(-1, 7),
            "spheres": np.array(spheres, dtype=np.float64).reshape(-1, 4),
            "discs": np.array(discs, dtype=np.float64).reshape(-1, 7),
            "labels": np.array(labels, dtype=np.float64),
            "colors": np.array(colors, dtype=np.float32).astype(np.float64).reshape(-1, 3),
        }
        self._arrays = (scene, arrays)
        return arrays

    def _pack_reference(self, scene: Scene, oMc: np.ndarray, roi) -> tuple[np.ndarray, np.ndarray]:
        """`_pack` with numpy, primitive by primitive (the compiled packer's reference); the
        scalar constants are computed with the numpy reference renderer's own expressions."""
        from workbench.kernel import raster as k

        opt = self.options
        cRo = oMc[:3, :3].T
        cto = -cRo @ oMc[:3, 3]
        rows: list[np.ndarray] = []
        crops: list[tuple[int, int, int, int]] = []

        def add(kind: int, label: int, bgr, crop, params) -> None:
            _add_row(rows, crops, roi, kind, label, bgr, crop, params)

        self._pack_boxes(scene, cRo, cto, roi, rows, crops)
        for i, cap in enumerate(scene.branches):
            p0 = cRo @ np.asarray(cap.p0, dtype=np.float64) + cto
            p1 = cRo @ np.asarray(cap.p1, dtype=np.float64) + cto
            r = cap.radius
            ba = p1 - p0
            oa = -p0
            baba, baoa, oaoa = float(ba @ ba), float(ba @ oa), float(oa @ oa)
            c_body = baba * oaoa - baoa * baoa - r * r * baba
            crop, axis = self.capsule_crop(p0, p1, r)
            visible = [0.0] * 7 if axis is None else [*axis[0], *axis[1], 1.0]
            params = np.concatenate([p0, p1, ba, [baba, baoa, c_body, r, r * r], visible])
            add(k.CAPSULE, LABEL_BRANCH + i, opt.branch_bgr, crop, params)
        spheres = [(f, LABEL_FRUIT + i, opt.fruit_bgr) for i, f in enumerate(scene.fruits)]
        spheres.append((scene.target, LABEL_TARGET, opt.target_bgr))
        for s, label, bgr in spheres:
            C = cRo @ np.asarray(s.center, dtype=np.float64) + cto
            params = [C[0], C[1], C[2], s.radius, float(C @ C) - s.radius * s.radius]
            add(k.SPHERE, label, bgr, self.sphere_crop(C, s.radius), params)
        for i, leaf in enumerate(scene.leaves):
            c = cRo @ np.asarray(leaf.center, dtype=np.float64) + cto
            n = cRo @ np.asarray(leaf.normal, dtype=np.float64)
            n /= np.linalg.norm(n)
            params = np.concatenate([c, n, [float(n @ c), leaf.radius * leaf.radius]])
            add(k.DISC, LABEL_LEAF + i, opt.leaf_bgr, self.sphere_crop(c, leaf.radius), params)
        if not rows:
            return np.zeros((0, k.PRIM_COLUMNS)), np.zeros((0, 4), dtype=np.int64)
        return np.array(rows), np.array(crops, dtype=np.int64)

    def _pack_boxes(self, scene: Scene, cRo, cto, roi, rows: list, crops: list) -> None:
        """Append the scene's boxes' raster rows and crops (a scene has few boxes: numpy)."""
        from workbench.kernel import raster as k

        for i, box in enumerate(scene.boxes):
            R = cRo @ rpy_matrix(box.rpy)
            c = cRo @ np.asarray(box.center, dtype=np.float64) + cto
            half = 0.5 * np.asarray(box.size, dtype=np.float64)
            corners = c + (_BOX_SIGNS * half) @ R.T
            o = R.T @ (-c)
            params = np.concatenate(
                [
                    o,
                    R.astype(np.float32).ravel(),
                    (-half - o).astype(np.float32),
                    (half - o).astype(np.float32),
                ]
            )
            crop = self._hull_crop(corners, _BOX_EDGES)
            _add_row(rows, crops, roi, k.BOX, LABEL_BOX + i, self.options.box_bgr, crop, params)

    def capsule_crop(self, p0: np.ndarray, p1: np.ndarray, r: float):
        """(crop, axis): the crop (row0, row1, col0, col1) bounding the image of the
        camera-frame capsule p0-p1 (3,) of radius r (None: not seen), and the visible part of
        its axis (a, b) when that part's capsule lies wholly in front of the camera (else None).

        A hit p = s + r w (s on the axis, |w| <= 1) lies on a pixel ray, so inside the four
        planes through the camera centre and the image's borders (inward normals n_i) and in
        front (z > 0); hence its axis point satisfies n_i . s >= -r |n_i| and s_z >= -r. The
        axis is clipped to those five half-spaces (Cyrus-Beck): the capsule of the clipped
        axis holds every visible hit, and when it lies wholly in front of the camera its image
        is bounded by its end spheres'. Only a capsule that passes within about r of the
        camera centre inside the view is cast over the whole image."""
        normals, lengths = self._view_planes
        bound = -r * lengths
        d = p1 - p0
        lo, hi = 0.0, 1.0
        for n, b in zip(normals, bound, strict=True):
            f0, fd = float(n @ p0) - b, float(n @ d)  # n . (p0 + s d) - b >= 0
            if abs(fd) < 1e-15:
                if f0 < 0.0:
                    return None, None
                continue
            s = -f0 / fd
            if fd > 0.0:
                lo = max(lo, s)
            else:
                hi = min(hi, s)
            if lo > hi:
                return None, None
        a, b = p0 + lo * d, p0 + hi * d
        ext = self._union(self.sphere_extent(a, r), self.sphere_extent(b, r))
        crop = self._clip(ext)
        in_front = crop is not None and not isinstance(ext, str)
        return crop, ((a, b) if in_front else None)

    def render_reference(
        self,
        scene: Scene,
        oMc: np.ndarray,
        rng: np.random.Generator | None = None,
        roi: tuple[int, int, int, int] | None = None,
    ) -> Frame:
        """The numpy reference of `render` (round 1's renderer, kept as it was): the same
        frame, cast with array expressions over each primitive's crop; capsules that reach
        behind the camera are cast over the whole image."""
        cam, opt = self.camera, self.options
        oMc = np.asarray(oMc, dtype=np.float64)
        cRo = oMc[:3, :3].T
        cto = -cRo @ oMc[:3, 3]

        def to_cam(p) -> np.ndarray:
            return cRo @ np.asarray(p, dtype=np.float64) + cto

        H, W = cam.height, cam.width
        zbuf = np.full((H, W), np.inf)
        labels = np.zeros((H, W), dtype=np.int32)
        color = np.empty((H, W, 3), dtype=np.uint8)
        color[:] = opt.background_bgr

        def draw(crop, hit, label: int, bgr) -> None:
            crop = _cut_to(crop, roi)
            if crop is None:
                return
            t, normal = hit(crop)
            r0, r1, c0, c1 = crop
            zb = zbuf[r0:r1, c0:c1]
            win = t < zb
            if not win.any():
                return
            rows, cols = np.nonzero(win)
            t_hit = t[win]
            px = self._xs[c0 + cols]
            py = self._ys[r0 + rows]
            lam = normal(win, px, py, t_hit)  # |cos| of the incidence: two-sided surfaces
            zb[win] = t_hit
            shade = (opt.ambient + (1.0 - opt.ambient) * lam).astype(np.float32)
            color[r0:r1, c0:c1][win] = (shade[:, None] * np.asarray(bgr, np.float32) + 0.5).astype(
                np.uint8
            )
            labels[r0:r1, c0:c1][win] = label

        for i, box in enumerate(scene.boxes):
            self._draw_box(box, i, to_cam, cRo, draw)
        for i, cap in enumerate(scene.branches):
            p0, p1 = to_cam(cap.p0), to_cam(cap.p1)
            crop = self._clip(
                self._union(self.sphere_extent(p0, cap.radius), self.sphere_extent(p1, cap.radius))
            )
            draw(
                crop,
                lambda cr, p0=p0, p1=p1, r=cap.radius: self._capsule(cr, p0, p1, r),
                LABEL_BRANCH + i,
                opt.branch_bgr,
            )
        for i, fruit in enumerate(scene.fruits):
            self._draw_sphere(fruit, LABEL_FRUIT + i, opt.fruit_bgr, to_cam, draw)
        self._draw_sphere(scene.target, LABEL_TARGET, opt.target_bgr, to_cam, draw)
        for i, leaf in enumerate(scene.leaves):
            c = to_cam(leaf.center)
            n = cRo @ np.asarray(leaf.normal, dtype=np.float64)
            n /= np.linalg.norm(n)
            draw(
                self.sphere_crop(c, leaf.radius),
                lambda cr, c=c, n=n, r=leaf.radius: self._disc(cr, c, n, r),
                LABEL_LEAF + i,
                opt.leaf_bgr,
            )

        z = zbuf
        valid = np.isfinite(z) & (z >= cam.d_min) & (z <= cam.d_max)
        depth = np.zeros((H, W), dtype=np.float32)
        zv = z[valid]
        if rng is not None and opt.depth_noise_k > 0:
            noise = rng.standard_normal(zv.shape, dtype=np.float32)
            zv = zv + noise * (opt.depth_noise_k * zv * zv)
        depth[valid] = zv
        return Frame(color=color, depth=depth, labels=labels, oMc=oMc)

    def _draw_sphere(self, s: Sphere, label: int, bgr, to_cam, draw) -> None:
        C = to_cam(s.center)
        draw(self.sphere_crop(C, s.radius), lambda cr: self._sphere(cr, C, s.radius), label, bgr)

    def _draw_box(self, box: Box, i: int, to_cam, cRo: np.ndarray, draw) -> None:
        R = cRo @ rpy_matrix(box.rpy)
        c = to_cam(box.center)
        half = 0.5 * np.asarray(box.size, dtype=np.float64)
        corners = c + (_BOX_SIGNS * half) @ R.T
        draw(
            self._hull_crop(corners, _BOX_EDGES),
            lambda cr: self._box(cr, c, R, half),
            LABEL_BOX + i,
            self.options.box_bgr,
        )


__all__ = ["RGBDCamera", "RenderOptions", "Frame", "look_at", "rpy_matrix"]


def look_at(eye, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """The optical-frame pose oMc (4, 4) at `eye` (3,) with z through `target` (3,) and the
    image's y axis (down) pointing as far against `up` as it can."""
    eye = np.asarray(eye, dtype=np.float64)
    z = np.asarray(target, dtype=np.float64) - eye
    z /= np.linalg.norm(z)
    up = np.asarray(up, dtype=np.float64)
    x = np.cross(z, up)
    if np.linalg.norm(x) < 1e-9:  # looking along `up`: any perpendicular will do
        x = np.cross(z, np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0, 1.0, 0]))
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    oMc = np.eye(4)
    oMc[:3, 0], oMc[:3, 1], oMc[:3, 2], oMc[:3, 3] = x, y, z, eye
    return oMc
