"""Target-fruit detection in the colour image, and its 3-D centre from depth.

Stands in for the paper's YOLO v5 detector (section 1): the renderer paints the target red
([decision], see camera.py), so an HSV threshold, OpenCV contours and a fit find it.

Two centres, and why they differ: a sphere projects to an ellipse whose centre is *not* the
projection of the sphere's centre (off axis the ellipse is stretched outwards). We return both:
- `ellipse_center`: cv2.fitEllipse on the silhouette's edge points (what a 2-D detector sees);
- `uv`: the projection of the sphere's centre, from the silhouette's cone of tangent rays. Every
  silhouette ray s_i (unit) makes the same angle alpha with the centre direction c, so
  s_i . (c / cos alpha) = 1 is linear in c / cos alpha: one least-squares solve gives c and
  alpha. This is the feature the servo's point model (d/dt e_v1 = (F v_p - m v_z)/d) describes.

Partial occlusion: an edge point whose outside neighbour has a depth clearly in front of the
fruit's edge is an occlusion boundary, not the fruit's silhouette, and is left out of both fits.

Depth ("median depth of the visible disc + radius correction", made exact): a visible fruit pixel
on ray s with depth Z lies at range rho = Z / s_z on the sphere |x - D c| = D sin alpha, so
D = rho (s.c + sqrt((s.c)^2 - cos^2 alpha)) / cos^2 alpha (the front-surface root); the
median over the disc's core gives the centre distance D, the centre D c and its depth D c_z.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import cv2
import numpy as np

from workbench.kernel import silhouette
from workbench.scene.model import Camera


class DetectStatus(enum.Enum):
    FOUND = "found"
    NOT_FOUND = "not_found"  # no red blob large enough
    TOO_FEW_EDGES = "too_few_edges"  # a blob, but too little unoccluded silhouette to fit


@dataclass(frozen=True, kw_only=True)
class DetectOptions:
    """HSV thresholds (OpenCV ranges: H in [0, 180), S and V in [0, 255]) for the red target;
    red wraps round H = 0, hence two hue bands. `occlusion_margin_m`: an outside neighbour this
    much nearer than the edge pixel marks an occlusion boundary. `core_fraction`: depth is read
    inside this share of the silhouette's angular radius, away from the grazing rim."""

    hue_low_max: int = 8
    hue_high_min: int = 170
    s_min: int = 100
    v_min: int = 40
    min_area_px: int = 20
    min_edge_points: int = 12
    occlusion_margin_m: float = 0.01
    core_fraction: float = 0.7

    def __post_init__(self) -> None:
        if not 0 <= self.hue_low_max < self.hue_high_min <= 180:
            raise ValueError(
                f"hue_low_max = {self.hue_low_max}, hue_high_min = {self.hue_high_min}: need "
                "0 <= hue_low_max < hue_high_min <= 180"
            )
        for name in ("s_min", "v_min"):
            if not 0 <= getattr(self, name) <= 255:
                raise ValueError(f"{name} = {getattr(self, name)}: must lie in [0, 255]")
        for name in ("min_area_px", "min_edge_points"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} = {getattr(self, name)}: must be >= 1")
        if not self.occlusion_margin_m > 0:
            raise ValueError(f"occlusion_margin_m = {self.occlusion_margin_m}: must be > 0")
        if not 0 < self.core_fraction <= 1:
            raise ValueError(f"core_fraction = {self.core_fraction}: must lie in (0, 1]")


@dataclass(frozen=True)
class Detection:
    """A detection. Pixel quantities in px; `direction` (3,) unit vector to the sphere centre
    (camera frame), `alpha` its angular radius (rad). `center_cam` (3,) m and `depth` m are None
    when no fruit pixel had depth (too near or too far): then use `center_from_radius`."""

    status: DetectStatus
    uv: np.ndarray | None = None
    ellipse_center: np.ndarray | None = None
    ellipse_axes: np.ndarray | None = None
    ellipse_angle_deg: float | None = None
    circle_center: np.ndarray | None = None
    circle_radius_px: float | None = None
    radius_px: float | None = None
    direction: np.ndarray | None = None
    alpha: float | None = None
    center_cam: np.ndarray | None = None
    depth: float | None = None
    area_px: int = 0
    edge_points: int = 0
    occluded_edge_fraction: float = 0.0

    @property
    def found(self) -> bool:
        return self.status is DetectStatus.FOUND


def red_mask(color: np.ndarray, options: DetectOptions) -> np.ndarray:
    """(H, W) uint8 mask (255 = target red) of a BGR image (H, W, 3): OpenCV's HSV, then both
    hue bands in one compiled pass (`_red_mask_reference`'s two cv2.inRange bands, OR-ed)."""
    hsv = cv2.cvtColor(color, cv2.COLOR_BGR2HSV)
    out = np.empty(hsv.shape[:2], dtype=np.uint8)
    o = options
    silhouette.red_in_hsv(hsv, o.hue_low_max, o.hue_high_min, o.s_min, o.v_min, out)
    return out


def _red_mask_reference(color: np.ndarray, options: DetectOptions) -> np.ndarray:
    """`red_mask` with OpenCV alone: two cv2.inRange bands, OR-ed."""
    hsv = cv2.cvtColor(color, cv2.COLOR_BGR2HSV)
    lo = cv2.inRange(hsv, (0, options.s_min, options.v_min), (options.hue_low_max, 255, 255))
    hi = cv2.inRange(hsv, (options.hue_high_min, options.s_min, options.v_min), (180, 255, 255))
    return cv2.bitwise_or(lo, hi)


def _edges_reference(blob: np.ndarray, depth: np.ndarray, margin: float):
    """Sub-pixel silhouette points (n, 2) (u, v) at the midpoints between inside and outside
    pixels, and a flag (n,) for those on an occlusion boundary. The numpy reference of the
    compiled `workbench.kernel.silhouette.silhouette_edges` that `detect_fruit` uses."""
    depth = np.asarray(depth, dtype=np.float64)  # a float32 image is compared in float64
    pts, occ = [], []
    for axis in (1, 0):  # horizontal neighbours, then vertical
        a = blob[:, :-1] if axis == 1 else blob[:-1, :]
        b = blob[:, 1:] if axis == 1 else blob[1:, :]
        za = depth[:, :-1] if axis == 1 else depth[:-1, :]
        zb = depth[:, 1:] if axis == 1 else depth[1:, :]
        rows, cols = np.nonzero(a != b)
        inside_first = a[rows, cols]
        z_in = np.where(inside_first, za[rows, cols], zb[rows, cols])
        z_out = np.where(inside_first, zb[rows, cols], za[rows, cols])
        occ.append((z_out > 0) & (z_in > 0) & (z_out < z_in - margin))
        if axis == 1:
            pts.append(np.stack([cols + 0.5, rows.astype(np.float64)], axis=1))
        else:
            pts.append(np.stack([cols.astype(np.float64), rows + 0.5], axis=1))
    return np.concatenate(pts), np.concatenate(occ)


def _rays(uv: np.ndarray, camera: Camera) -> np.ndarray:
    """Unit camera-frame rays (n, 3) through pixels `uv` (n, 2)."""
    s = np.column_stack(
        [(uv[:, 0] - camera.cx) / camera.fx, (uv[:, 1] - camera.cy) / camera.fy, np.ones(len(uv))]
    )
    return s / np.linalg.norm(s, axis=1, keepdims=True)


def fit_cone(uv: np.ndarray, camera: Camera) -> tuple[np.ndarray, float]:
    """Centre direction c (3,) and half-angle alpha of the cone of silhouette rays through
    `uv` (n, 2): least squares on s_i . (c / cos alpha) = 1."""
    s = _rays(uv, camera)
    w, *_ = np.linalg.lstsq(s, np.ones(len(s)), rcond=None)
    norm = float(np.linalg.norm(w))
    return w / norm, math.acos(min(1.0, 1.0 / norm))


def detect_fruit(
    color: np.ndarray,
    depth: np.ndarray,
    camera: Camera,
    options: DetectOptions | None = None,
    hint_uv: np.ndarray | None = None,
    *,
    origin: tuple[int, int] = (0, 0),
) -> Detection:
    """Find the red target in `color` (H, W, 3) BGR uint8 with `depth` (H, W) m (0 = none).

    With several red blobs, the one nearest `hint_uv` (2,) (e.g. the last frame's) is taken,
    else the largest. `origin` (row, col): where `color` and `depth` start in the camera's
    image when they are a crop of it (the servo's region of interest); pixel results are in
    the whole image's coordinates all the same, and the fits see the same points.
    """
    row0, col0 = int(origin[0]), int(origin[1])
    opt = DetectOptions() if options is None else options
    mask = red_mask(color, opt)
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    contours = [c for c in contours if cv2.contourArea(c) >= opt.min_area_px]
    if not contours:
        return Detection(DetectStatus.NOT_FOUND)
    if hint_uv is not None and len(contours) > 1:
        hint = (float(hint_uv[0]) - col0, float(hint_uv[1]) - row0)
        contour = min(contours, key=lambda c: -cv2.pointPolygonTest(c, hint, True))
    else:
        contour = max(contours, key=cv2.contourArea)
    x, y, w, h = cv2.boundingRect(contour)
    x0, y0 = max(0, x - 1), max(0, y - 1)
    x1, y1 = min(mask.shape[1], x + w + 1), min(mask.shape[0], y + h + 1)
    filled = np.zeros((y1 - y0, x1 - x0), np.uint8)
    cv2.drawContours(filled, [contour], -1, 255, thickness=-1, offset=(-x0, -y0))
    # Holes (an occluder inside the outline) stay holes: their edges are occlusion boundaries.
    blob = (filled > 0) & (mask[y0:y1, x0:x1] > 0)
    z = np.ascontiguousarray(depth[y0:y1, x0:x1])  # float32 as rendered: read as float64
    pts, occluded = silhouette.silhouette_edges(blob, z, float(opt.occlusion_margin_m))
    pts += (x0 + col0, y0 + row0)
    good = pts[~occluded]
    occ_frac = float(occluded.mean()) if len(occluded) else 0.0
    area = int(blob.sum())
    if len(good) < max(opt.min_edge_points, 5):
        return Detection(
            DetectStatus.TOO_FEW_EDGES,
            area_px=area,
            edge_points=len(good),
            occluded_edge_fraction=occ_frac,
        )
    (ex, ey), (ea, eb), angle = cv2.fitEllipse(good.astype(np.float32))
    (cx_, cy_), rad = cv2.minEnclosingCircle(contour)
    cx_, cy_ = cx_ + col0, cy_ + row0
    c, alpha = fit_cone(good, camera)
    uv = np.array([camera.fx * c[0] / c[2] + camera.cx, camera.fy * c[1] / c[2] + camera.cy])

    # Depth from the disc's core: pixels within core_fraction * alpha of the centre ray.
    rows, cols = silhouette.pixels_with_depth(blob, z)
    center_cam = depth_m = None
    if rows.size:
        s = _rays(np.column_stack([cols + x0 + col0, rows + y0 + row0]).astype(np.float64), camera)
        sc = s @ c
        core = sc >= math.cos(opt.core_fraction * alpha)
        if core.any():
            rho = z[rows[core], cols[core]] / s[core, 2]
            cos2 = math.cos(alpha) ** 2
            dist = rho * (sc[core] + np.sqrt(np.maximum(sc[core] ** 2 - cos2, 0.0))) / cos2
            center_cam = float(np.median(dist)) * c
            depth_m = float(center_cam[2])
    return Detection(
        DetectStatus.FOUND,
        uv=uv,
        ellipse_center=np.array([ex, ey]),
        ellipse_axes=np.array([ea, eb]) / 2.0,
        ellipse_angle_deg=float(angle),
        circle_center=np.array([cx_, cy_]),
        circle_radius_px=float(rad),
        radius_px=float(camera.fx * math.tan(alpha)),
        direction=c,
        alpha=alpha,
        center_cam=center_cam,
        depth=depth_m,
        area_px=area,
        edge_points=len(good),
        occluded_edge_fraction=occ_frac,
    )


def center_from_radius(det: Detection, radius_m: float) -> np.ndarray:
    """The fruit centre (3,) m from its known radius and apparent size alone (no depth): the
    silhouette's half-angle alpha gives D = r / sin alpha (the exact form of Z ~ f r / rho)."""
    if det.direction is None or det.alpha is None or det.alpha <= 0:
        raise ValueError("det: a detection with a fitted silhouette is required")
    return (radius_m / math.sin(det.alpha)) * det.direction
