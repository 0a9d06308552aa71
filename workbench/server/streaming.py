"""Long runs in the page while they run (issue 13): the progress line, `Cancel`, and the
servo's camera frames and plots streamed as they are computed, not after.

The work reports through `workbench.progress` (`RunProgress(phase, fraction, eta_s, frame)`);
`FrameStream` is the callback a servo or pick job hands it. Sending is throttled (the work
runs at the camera rate, the browser needs far less): the first frame goes out at once, then
at most `IMAGE_EVERY_S` per image and `PLOT_EVERY_S` per plot update. The callback returns
False once the job's token is cancelled, which makes the run raise `Cancelled` at its next
report (within one servo frame).
"""

from __future__ import annotations

import math
import time
from typing import Any

import cv2
import numpy as np

from workbench.progress import RunProgress

IMAGE_EVERY_S = 0.1  # at most 10 camera images a second (each is a JPEG sent to the tab)
PLOT_EVERY_S = 0.25  # the three plots re-send their whole series: 4 times a second
LINE_EVERY_S = 0.2
LIVE_CAPTION = "live"  # streamed captions say so ("live frame 12, t = 0.37 s ..."); tests read it


class RunPanel:
    """The progress line and the `Cancel` button, just under the status line."""

    def __init__(self, session) -> None:
        self.session = session
        gui = session.client.gui
        base = session.controls.progress.order  # slot in before the next panel element
        self.line = gui.add_markdown("", order=base + 0.3)
        self.cancel_button = gui.add_button("Cancel", order=base + 0.6, visible=False)
        self.cancel_button.on_click(lambda _e: self.cancel())
        self.cancel_requested = False

    def cancel(self) -> None:
        """Stop the running job (it ends at its next progress report) and drop a waiting one;
        the page stays as it was before the run, apart from what was streamed."""
        if not self.session.jobs.busy:
            return
        self.cancel_requested = True
        self.line.content = "progress: cancelling"
        self.session.jobs.cancel()

    def set_busy(self, busy: bool) -> None:
        self.cancel_button.visible = busy
        if busy:
            return
        self.line.content = ""
        if self.cancel_requested:
            self.cancel_requested = False
            self.session.controls.set_status("cancelled", "stopped by Cancel; the page is ready")

    def show(self, phase: str, fraction: float, eta_s: float | None, detail: str = "") -> None:
        left = "estimating the time left" if eta_s is None else f"about {eta_s:.1f} s left"
        extra = f", {detail}" if detail else ""
        self.line.content = f"progress: **{phase}** {100 * fraction:.0f} %{extra}, {left}"
        self.session.controls.progress.value = min(100.0, max(0.0, 100.0 * fraction))


def servo_time_left(t: np.ndarray, e_px: np.ndarray, tol_px: float) -> float | None:
    """Simulated seconds until the pixel error reaches tol_px, from its decay over the last
    0.5 s: IBVS drives the error down exponentially (e(t) = e0 exp(-lambda t), algorithm.md
    section 5), so the rate is the slope of log e. None while it is not decaying."""
    ok = np.isfinite(e_px) & (e_px > 0)
    t, e = t[ok], e_px[ok]
    if len(t) < 3:
        return None
    j = int(np.searchsorted(t, t[-1] - 0.5))
    j = min(j, len(t) - 2)
    dt = t[-1] - t[j]
    rate = (math.log(e[j]) - math.log(e[-1])) / dt if dt > 0 else 0.0
    if rate <= 1e-6:
        return None
    return max(0.0, math.log(max(e[-1], tol_px) / tol_px) / rate)


class FrameStream:
    """The progress callback of one servo or pick job: it shows the phase, the time left and
    (for servo frames) the camera image and the plots, throttled. It keeps, per frame, the
    wall time it arrived and the simulated time it stands for (`log`), so scripts can tell
    whether the computed approach stays ahead of real time."""

    def __init__(self, session, token, view, *, tol_px: float = 1.0) -> None:
        self.session = session
        self.token = token
        self.view = view
        self.tol_px = tol_px
        self.started = time.perf_counter()
        self.log: list[tuple[float, float]] = []  # (wall s since start, simulated t)
        self.first_frame_wall: float | None = None  # wall s from start to the first image
        self.first_image_frame: int | None = None  # how many frames had come by then
        self.phases: list[str] = []  # every phase reported, in order
        self.images = 0
        self._t: list[float] = []
        self._e_px: list[float] = []
        self._e_d: list[float] = []
        self._speed: list[float] = []
        self._last_image = self._last_plot = self._last_line = -math.inf
        self._phase: str | None = None
        view.clear_plots()

    def __call__(self, event: RunProgress) -> bool:
        if self.token.cancelled:
            return False
        now = time.perf_counter()
        wall = now - self.started
        frame = event.frame
        if frame is not None:
            self._frame(frame, now, wall)
        if event.phase != self._phase:
            self.phases.append(event.phase)
        if event.phase != self._phase or now - self._last_line >= LINE_EVERY_S:
            self._phase = event.phase
            self._last_line = now
            eta = event.eta_s if event.eta_s is not None else self._eta(wall)
            detail = f"t = {self._t[-1]:.2f} s of the approach" if frame is not None else ""
            self.session.run_panel.show(event.phase, event.fraction, eta, detail)
        return not self.token.cancelled

    def _frame(self, frame: dict[str, Any], now: float, wall: float) -> None:
        t = float(frame.get("t", len(self._t)))
        self.log.append((wall, t))
        self._t.append(t)
        self._e_px.append(float(frame.get("e_px", math.nan)))
        self._e_d.append(float(frame.get("e_depth", math.nan)))
        v = np.asarray(frame.get("v", np.zeros(3)), float).reshape(-1)
        self._speed.append(float(np.linalg.norm(v[:3])))
        image = frame.get("image")
        if image is not None and now - self._last_image >= IMAGE_EVERY_S:
            self._last_image = now
            e = self._e_px[-1]
            caption = f"{LIVE_CAPTION} frame {len(self._t)}, t = {t:.2f} s, pixel error " + (
                "(no detection)" if math.isnan(e) else f"{e:.1f}"
            )
            self.view.show_rgb(mark_error(image, frame.get("uv"), self.session.scene), caption)
            self.images += 1
            if self.first_frame_wall is None:
                self.first_frame_wall, self.first_image_frame = wall, len(self._t)
        if now - self._last_plot >= PLOT_EVERY_S:
            self._last_plot = now
            self.flush_plots()

    def flush_plots(self) -> None:
        """Send the series so far to the three plots."""
        t = np.asarray(self._t, float)
        if len(t):
            self.view.set_plots(t, np.asarray(self._e_px), np.asarray(self._e_d), self._speed)

    def _eta(self, wall: float) -> float | None:
        """Wall seconds left: the simulated time left (servo_time_left) at the rate this run
        has computed simulated time so far."""
        if len(self._t) < 3 or self._t[-1] <= 0:
            return None
        left = servo_time_left(np.asarray(self._t), np.asarray(self._e_px), self.tol_px)
        first_wall, first_t = self.log[0]
        per_sim_s = (wall - first_wall) / max(self._t[-1] - first_t, 1e-9)
        return None if left is None else left * per_sim_s

    def ahead_of_real_time(self) -> tuple[float, int]:
        """(largest lag, frames behind): lag = wall time since the first frame minus the
        simulated time since it; a run ahead of real time has every lag <= 0."""
        if not self.log:
            return 0.0, 0
        w0, t0 = self.log[0]
        lags = [(w - w0) - (t - t0) for w, t in self.log]
        return max(lags), sum(lag > 0 for lag in lags)


def mark_error(image_rgb: np.ndarray, uv: Any, scene) -> np.ndarray:
    """The image centre (white cross) and the error vector to the detected fruit (yellow), on
    a copy of an RGB frame (the streamed frames carry the detection's centre, not its
    circle)."""
    img = np.ascontiguousarray(image_rgb, dtype=np.uint8).copy()
    cam = scene.intrinsics
    c = (int(round(cam.cx)), int(round(cam.cy)))
    cv2.drawMarker(img, c, (255, 255, 255), cv2.MARKER_CROSS, 24, 2)
    if uv is not None and np.all(np.isfinite(uv)):
        u, v = (int(round(float(x))) for x in np.asarray(uv).reshape(2))
        cv2.arrowedLine(img, c, (u, v), (255, 255, 0), 2, tipLength=0.15)
    return img
