"""The visual-servo loop on rendered images (algorithm.md section 5), at the camera rate.

Each frame: render the true scene from the camera's pose -> detect the red target -> the
translation controller (eqs. 15, 16/19) gives the camera velocity v (3,) in the camera frame
-> joint velocities from the camera frame's LOCAL Jacobian with zero angular velocity,
J qdot = [v; 0], by damped least squares -> uniform scaling to the joint speed limits ->
q += qdot dt. The loop stops with a status: converged (||e_v1|| <= 1 px and |e_v2| <= 2 mm),
timeout, collision (the validity callable passed in says no), or the fruit lost from view.

Depth: the camera returns none below d_min; then the depth comes from the fruit's apparent size
(section 5: Z ~ f r / rho, here exactly D = r / sin alpha), and the history says which source.
The robot is anything with `frame_pose(q, frame)`, `frame_jacobian(q, frame, local=True)` and
`velocity_limits` (the UR3 of workbench.robot); this module never imports the server.
"""

from __future__ import annotations

import enum
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Protocol

import numpy as np

from workbench.perception.camera import RGBDCamera
from workbench.perception.detect import DetectOptions, center_from_radius, detect_fruit
from workbench.progress import ProgressCallback, RunProgress, report
from workbench.scene.model import Scene
from workbench.servo.controller import ControllerOptions, camera_velocity, feature_errors

CAMERA_FRAME = "camera_optical_frame"


class ServoStatus(enum.Enum):
    CONVERGED = "converged"
    TIMEOUT = "servo_timeout"
    COLLISION = "collision"
    FRUIT_LOST = "fruit_lost_from_view"
    BLOCKED = "blocked"  # the guard refused the next step; the arm stays where it is


class DepthSource(enum.Enum):
    DEPTH = "depth"  # the depth image (median over the disc's core)
    RADIUS = "radius"  # the apparent radius (no depth below d_min)
    NONE = "none"  # no detection this frame


class ServoRobot(Protocol):
    velocity_limits: np.ndarray

    def frame_pose(self, q: np.ndarray, frame: str) -> np.ndarray: ...

    def frame_jacobian(self, q: np.ndarray, frame: str, local: bool = False) -> np.ndarray: ...


@dataclass(frozen=True, kw_only=True)
class LoopOptions:
    """`controller`: gains and d_bar (its intrinsics are replaced by the scene's camera).
    `damping`: the damped-least-squares lambda (rad/s per m/s scale) that keeps qdot bounded
    near singularities. `max_lost_frames`: frames without a detection tolerated (the arm holds
    still) before FRUIT_LOST. `fruit_radius_m`: the nominal fruit radius for the radius-based
    depth; None takes the scene target's radius. `roi_margin`: after the first detection,
    render only the fruit's neighbourhood (its radius times 1 + roi_margin on every side);
    None renders whole frames (the workbench's camera view)."""

    rate_hz: float = 30.0
    timeout_s: float = 20.0
    tol_px: float = 1.0
    tol_depth_m: float = 0.002
    damping: float = 0.01
    max_lost_frames: int = 3
    fruit_radius_m: float | None = None
    controller: ControllerOptions = field(default_factory=ControllerOptions)
    detect: DetectOptions = field(default_factory=DetectOptions)
    roi_margin: float | None = None

    def __post_init__(self) -> None:
        for name in ("rate_hz", "timeout_s", "tol_px", "tol_depth_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: must be a finite number > 0")
        if not (math.isfinite(self.damping) and self.damping >= 0):
            raise ValueError(f"damping = {self.damping!r}: must be a finite number >= 0")
        if self.max_lost_frames < 0:
            raise ValueError(f"max_lost_frames = {self.max_lost_frames!r}: must be >= 0")
        if self.roi_margin is not None and not (
            math.isfinite(self.roi_margin) and self.roi_margin >= 0
        ):
            raise ValueError(f"roi_margin = {self.roi_margin!r}: must be a number >= 0 or None")
        if self.fruit_radius_m is not None and not self.fruit_radius_m > 0:
            raise ValueError(f"fruit_radius_m = {self.fruit_radius_m!r}: must be > 0 or None")


@dataclass(frozen=True)
class ServoHistory:
    """One row per frame: `t` (n,) s, `uv` (n, 2) px (nan if undetected), `depth` (n,) m,
    `depth_source` (n,) DepthSource values, `e_px` (n,), `e_depth` (n,) m, `v` (n, 3) m/s
    commanded in the camera frame, `q` (n, 6) at the frame, `qdot` (n, 6) rad/s."""

    t: np.ndarray
    uv: np.ndarray
    depth: np.ndarray
    depth_source: tuple[str, ...]
    e_px: np.ndarray
    e_depth: np.ndarray
    v: np.ndarray
    q: np.ndarray
    qdot: np.ndarray


@dataclass(frozen=True)
class ServoResult:
    status: ServoStatus
    q: np.ndarray
    time_s: float
    frames: int
    history: ServoHistory

    @property
    def success(self) -> bool:
        return self.status is ServoStatus.CONVERGED


def _roi(det, camera, margin: float | None) -> tuple[int, int, int, int] | None:
    """The image region around the last detection, grown by `margin` times its radius on
    every side (None: the whole image, also before the first detection)."""
    if margin is None or det is None or det.radius_px is None:
        return None
    half = (1.0 + margin) * det.radius_px + 8.0
    u, v = det.uv
    return (
        max(0, int(v - half)),
        min(camera.height, int(math.ceil(v + half))),
        max(0, int(u - half)),
        min(camera.width, int(math.ceil(u + half))),
    )


def _grown(roi, camera, px: int = 2) -> tuple[int, int, int, int]:
    """`roi` grown by `px` on every side inside the image: outside the rendered region the
    image is background without depth, so detection on this crop sees what it would see on
    the whole frame (a blob's bounding box plus one pixel never leaves it)."""
    r0, r1, c0, c1 = roi
    return max(0, r0 - px), min(camera.height, r1 + px), max(0, c0 - px), min(camera.width, c1 + px)


def servo_fraction(k: int, n_max: int, e_px: float, e_d: float, first, opt) -> float:
    """How far the approach has come (0..1): the larger of the share of the timeout spent and
    the share of the way, on a log scale, from the first frame's normalised error to the
    tolerance (the errors decay about exponentially, eqs. 16/19)."""
    spent = k / max(n_max, 1)
    if first is None or not math.isfinite(e_px):
        return min(1.0, spent)
    err = max(e_px / opt.tol_px, abs(e_d) / opt.tol_depth_m)
    if first <= 1.0 or err <= 1.0:
        return 1.0
    way = 1.0 - math.log(err) / math.log(first)
    return min(1.0, max(spent, way, 0.0))


def joint_velocity(
    J: np.ndarray, twist: np.ndarray, damping: float, limits: np.ndarray
) -> np.ndarray:
    """qdot (6,) = J^T (J J^T + lambda^2 I)^-1 twist (damped least squares), scaled as a whole
    so that |qdot_i| <= limits_i (keeps the camera's direction of motion)."""
    JJt = J @ J.T + (damping**2) * np.eye(J.shape[0])
    qdot = J.T @ np.linalg.solve(JJt, twist)
    ratio = float(np.max(np.abs(qdot) / np.asarray(limits)))
    return qdot / ratio if ratio > 1.0 else qdot


def servo(
    robot: ServoRobot,
    scene: Scene,
    q0: np.ndarray,
    options: LoopOptions | None = None,
    *,
    is_valid: Callable[[np.ndarray], bool] | None = None,
    guard: Callable[[np.ndarray], bool] | None = None,
    camera: RGBDCamera | None = None,
    rng: np.random.Generator | None = None,
    progress: ProgressCallback | None = None,
) -> ServoResult:
    """Servo from q0 (6,) until a stop condition; `rng` draws the depth noise (None: none).

    `is_valid(q)` judges each state the arm reaches (False: it collided there, COLLISION).
    `guard(q)` is asked before each step about the state it would reach (False: the step is
    not taken and the loop stops with BLOCKED, the arm at the last frame's q).

    `progress` (workbench.progress) hears of every frame: phase "servo", the fraction done
    (`servo_fraction`), the wall-clock seconds left at the pace so far, and the frame
    {"t": s, "image": RGB uint8 (H, W, 3) (a view of the rendered frame), "uv": the detected
    centre (2,) or None, "e_px", "e_depth", "v": the commanded camera velocity (3,)}. If it
    returns False the loop stops and `Cancelled` is raised."""
    opt = LoopOptions() if options is None else options
    cam = camera if camera is not None else RGBDCamera(scene.intrinsics)
    K = cam.camera
    ctl = replace(opt.controller, fx=K.fx, fy=K.fy, cx=K.cx, cy=K.cy)
    radius = opt.fruit_radius_m if opt.fruit_radius_m is not None else scene.target.radius
    dt = 1.0 / opt.rate_hz
    n_max = int(math.ceil(opt.timeout_s * opt.rate_hz))
    q = np.asarray(q0, dtype=np.float64).copy()
    lower = getattr(robot, "lower", None)
    upper = getattr(robot, "upper", None)
    rows: dict[str, list] = {
        k: [] for k in ("t", "uv", "depth", "src", "e_px", "e_d", "v", "q", "qdot")
    }
    lost = 0
    last_uv = None
    last_det = None
    status = ServoStatus.TIMEOUT
    zero6 = np.zeros(6)
    first_err = None
    wall0 = time.perf_counter()
    k = 0
    for k in range(n_max + 1):
        oMc = robot.frame_pose(q, CAMERA_FRAME)
        roi = _roi(last_det, K, opt.roi_margin)
        frame = cam.render(scene, oMc, rng, roi=roi)
        if roi is None:
            det = detect_fruit(frame.color, frame.depth, K, opt.detect, hint_uv=last_uv)
        else:
            r0, r1, c0, c1 = _grown(roi, K)
            det = detect_fruit(
                frame.color[r0:r1, c0:c1],
                frame.depth[r0:r1, c0:c1],
                K,
                opt.detect,
                hint_uv=last_uv,
                origin=(r0, c0),
            )
        last_det = det if det.found else None
        v = np.zeros(3)
        qdot = np.zeros(len(q))
        if det.found:
            lost = 0
            last_uv = det.uv
            if det.depth is not None:
                depth, src = det.depth, DepthSource.DEPTH
            else:
                depth, src = float(center_from_radius(det, radius)[2]), DepthSource.RADIUS
            err = feature_errors(det.uv, depth, ctl)
            uv, e_px, e_d = det.uv, err.e_px, err.e_v2
        else:
            lost += 1
            uv, depth, src, e_px, e_d = (
                np.full(2, np.nan),
                math.nan,
                DepthSource.NONE,
                math.nan,
                math.nan,
            )
        done = det.found and e_px <= opt.tol_px and abs(e_d) <= opt.tol_depth_m
        if det.found and not done:
            v = camera_velocity(det.uv, depth, ctl)
            J = robot.frame_jacobian(q, CAMERA_FRAME, local=True)
            twist = zero6.copy()
            twist[:3] = v
            qdot = joint_velocity(J, twist, opt.damping, robot.velocity_limits)
        for key, val in (
            ("t", k * dt),
            ("uv", uv),
            ("depth", depth),
            ("src", src.value),
            ("e_px", e_px),
            ("e_d", e_d),
            ("v", v),
            ("q", q.copy()),
            ("qdot", qdot),
        ):
            rows[key].append(val)
        if progress is not None:
            if first_err is None and det.found:
                first_err = max(e_px / opt.tol_px, abs(e_d) / opt.tol_depth_m)
            fraction = servo_fraction(k, n_max, e_px, e_d, first_err, opt)
            elapsed = time.perf_counter() - wall0
            report(
                progress,
                RunProgress(
                    "servo",
                    fraction,
                    elapsed * (1.0 - fraction) / fraction if fraction > 0 else None,
                    {
                        "t": k * dt,
                        "image": frame.color[..., ::-1],
                        "uv": None if not det.found else np.asarray(det.uv, dtype=float),
                        "e_px": e_px,
                        "e_depth": e_d,
                        "v": v,
                    },
                ),
            )
        if done:
            status = ServoStatus.CONVERGED
            break
        if lost > opt.max_lost_frames:
            status = ServoStatus.FRUIT_LOST
            break
        if k == n_max:
            status = ServoStatus.TIMEOUT
            break
        q_next = q + qdot * dt
        if lower is not None and upper is not None:
            q_next = np.clip(q_next, lower, upper)
        if guard is not None and not guard(q_next):
            status = ServoStatus.BLOCKED
            break
        q = q_next
        if is_valid is not None and not is_valid(q):
            status = ServoStatus.COLLISION
            break
    history = ServoHistory(
        t=np.array(rows["t"]),
        uv=np.array(rows["uv"]).reshape(-1, 2),
        depth=np.array(rows["depth"]),
        depth_source=tuple(rows["src"]),
        e_px=np.array(rows["e_px"]),
        e_depth=np.array(rows["e_d"]),
        v=np.array(rows["v"]).reshape(-1, 3),
        q=np.array(rows["q"]),
        qdot=np.array(rows["qdot"]),
    )
    t_end = (k + 1) * dt if status is ServoStatus.COLLISION else k * dt
    return ServoResult(status=status, q=q, time_s=t_end, frames=len(history.t), history=history)
