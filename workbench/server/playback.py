"""Playback of a run: one timeline over the timed trajectory and the servo approach, with play,
pause, step, speed, loop and a scrubbing slider; the camera's path is drawn as a line.

A `Timeline` is the run as frames (time, configuration, phase); `Playback` is the panel that
plays it on the session's job thread (so `Plan` or any action supersedes a playing run, latest
wins), while `Pause`, `Step` and the slider stay usable during it. Setting the slider from the
player fires its update callback with no client (viser calls it synchronously), which is how a
user's scrub is told apart from the player's own progress.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

SPEEDS = {"0.25x": 0.25, "0.5x": 0.5, "1x": 1.0, "2x": 2.0, "4x": 4.0}
TICK_S = 1 / 15  # the player redraws at most 15 times a second (the spec's 5-10 Hz is plenty)
IMAGE_EVERY_S = 0.5  # the servo camera image costs a render (~0.15 s): refresh it at 2 Hz


@dataclass(frozen=True)
class Timeline:
    """t (n,) s, non-decreasing; q (n, 6) rad; phase (n,) names ("plan", "servo",
    "approach"); servo_index (n,) the servo history row of each frame (-1 outside the servo)."""

    t: np.ndarray
    q: np.ndarray
    phase: tuple[str, ...]
    servo_index: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.t)
        if self.q.shape[0] != n or len(self.phase) != n or len(self.servo_index) != n:
            raise ValueError(
                f"timeline: t, q, phase, servo_index lengths {n}, {self.q.shape[0]}, "
                f"{len(self.phase)}, {len(self.servo_index)} differ"
            )
        if n and np.any(np.diff(self.t) < -1e-12):
            raise ValueError("timeline: t must be non-decreasing")

    def __len__(self) -> int:
        return len(self.t)

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0]) if len(self.t) else 0.0

    def index_at(self, t: float) -> int:
        """The last frame at or before time t (clamped to the timeline)."""
        k = int(np.searchsorted(self.t, t, side="right")) - 1
        return min(max(k, 0), len(self.t) - 1)

    @classmethod
    def of(cls, segments: Sequence[tuple[str, np.ndarray]]) -> Timeline:
        """Concatenate (phase, rows (m, 7): t, q) segments whose times are relative to their
        own start; each segment starts where the previous one ended. Servo frames are
        numbered in the order they come."""
        ts, qs, phases, servo = [], [], [], []
        t_end, k_servo = 0.0, 0
        for phase, rows in segments:
            rows = np.asarray(rows, float).reshape(-1, 7)
            if not len(rows):
                continue
            t = rows[:, 0] - rows[0, 0] + t_end
            ts.append(t)
            qs.append(rows[:, 1:])
            phases += [phase] * len(rows)
            if phase == "servo":
                servo.append(np.arange(k_servo, k_servo + len(rows)))
                k_servo += len(rows)
            else:
                servo.append(np.full(len(rows), -1))
            t_end = float(t[-1])
        if not ts:
            return cls(np.zeros(0), np.zeros((0, 6)), (), np.zeros(0, np.int64))
        return cls(
            np.concatenate(ts), np.vstack(qs), tuple(phases), np.concatenate(servo).astype(int)
        )


def servo_rows(history) -> np.ndarray:
    """(n, 7) t, q of a servo history (`workbench.servo.loop.ServoHistory`)."""
    return np.column_stack([np.asarray(history.t, float), np.asarray(history.q, float)])


class Playback:
    """The `Playback` folder of one session's panel."""

    def __init__(self, session) -> None:
        self.session = session
        gui = session.client.gui
        with gui.add_folder("Playback"):
            self.play_button = gui.add_button("Play", disabled=True)
            self.pause_button = gui.add_button("Pause", disabled=True)
            self.step_button = gui.add_button("Step", disabled=True)
            self.speed = gui.add_dropdown("speed", tuple(SPEEDS), initial_value="1x")
            self.loop = gui.add_checkbox("loop", False)
            self.slider = gui.add_slider("timeline", 0, 1, 1, 0, disabled=True)
            self.info = gui.add_markdown("no trajectory yet")
        self.timeline: Timeline | None = None
        self.index = 0
        self.on_frame: Callable[[int, bool], None] | None = None  # (frame, playing)
        self.playing = False
        self._seek: int | None = None
        self._lock = threading.RLock()
        self.play_button.on_click(lambda _e: self.play())
        self.pause_button.on_click(lambda _e: self.pause())
        self.step_button.on_click(lambda _e: self.step())
        self.slider.on_update(self._slider_moved)

    # -- loading --------------------------------------------------------------------------
    def load(self, timeline: Timeline, on_frame: Callable[[int, bool], None] | None = None) -> None:
        """Show a new timeline (its camera path drawn), positioned at its first frame."""
        with self._lock:
            self.timeline = timeline
            self.on_frame = on_frame
            n = len(timeline)
            for w in (self.play_button, self.step_button, self.slider):
                w.disabled = n < 2
            self.pause_button.disabled = n < 2
            self.slider.max = max(1, n - 1)
            self.session.view.draw_camera_path(timeline.q)
            self.show(0)

    def clear(self) -> None:
        with self._lock:
            self.timeline = None
            self.on_frame = None
            for w in (self.play_button, self.pause_button, self.step_button, self.slider):
                w.disabled = True
            self.info.content = "no trajectory yet"

    # -- showing one frame ----------------------------------------------------------------
    def show(self, k: int, *, playing: bool = False, image: bool = True) -> None:
        """Pose the arm at frame k, move the slider there and say where we are."""
        with self._lock:
            tl = self.timeline
            if tl is None or not len(tl):
                return
            k = min(max(int(k), 0), len(tl) - 1)
            self.index = k
            self.session.view.set_robot(tl.q[k])
            self.slider.value = k  # fires _slider_moved with no client: ignored there
            self.info.content = (
                f"t = {tl.t[k]:.2f} / {tl.t[-1]:.2f} s, frame {k + 1}/{len(tl)} ({tl.phase[k]})"
            )
            if self.on_frame is not None and image:
                self.on_frame(k, playing)

    def _slider_moved(self, event) -> None:
        if getattr(event, "client", None) is None:  # the player's own update
            return
        k = int(self.slider.value)
        if self.playing:
            self._seek = k
        else:
            self.show(k)

    # -- the player -----------------------------------------------------------------------
    def play(self):
        """Play from the current frame (from the start when at the end) on the job thread."""
        tl = self.timeline
        if tl is None or len(tl) < 2:
            self.session.controls.show_message("nothing to play: plan, servo or pick first")
            return None

        def work(token) -> None:
            self.playing = True
            try:
                self._run(token, tl)
            finally:
                self.playing = False

        return self.session.jobs.submit(work, label="play")

    def _run(self, token, tl: Timeline) -> None:
        status = self.session.controls.set_status
        status("playing")
        k = 0 if self.index >= len(tl) - 1 else self.index
        t_now = float(tl.t[k])
        last, last_image = time.monotonic(), 0.0
        while not token.cancelled:
            time.sleep(TICK_S)
            now = time.monotonic()
            t_now += (now - last) * SPEEDS.get(self.speed.value, 1.0)
            last = now
            if self._seek is not None:
                t_now, self._seek = float(tl.t[self._seek]), None
            k = tl.index_at(t_now)
            at_end = t_now >= tl.t[-1]
            image = at_end or now - last_image >= IMAGE_EVERY_S
            if image:
                last_image = now
            self.show(len(tl) - 1 if at_end else k, playing=not at_end, image=image)
            if at_end:
                if not self.loop.value:
                    break
                t_now = float(tl.t[0])
        status("paused" if token.cancelled else "played")

    def pause(self) -> None:
        """Stop a playing run where it is (the slider and Step go on from there)."""
        running = self.session.jobs.running
        if running is not None and running.label == "play":
            self.session.jobs.cancel()
            running.wait(5.0)

    def step(self, n: int = 1) -> None:
        """Pause, then one frame on (wrapping to the start when looping)."""
        self.pause()
        tl = self.timeline
        if tl is None:
            return
        k = self.index + n
        if k >= len(tl):
            k = 0 if self.loop.value else len(tl) - 1
        self.show(k)
