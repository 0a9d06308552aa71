"""The teaching tour (`Demo` button, `workbench serve --demo`): plain RRT first, then the
improved RRT with its sampling ellipsoid, the effect of gamma, and the visual-servo approach with
the camera's view. A caption (the panel's message line) says what to look at in each step; the
tour's folder has `Back`, `Pause tour` (then `Resume tour`) and `Next`. Before each plan the panel
is set to what the tour uses (planner, gamma), so the controls never contradict the picture. The
tour runs on the session's job thread, so pressing Plan or any action ends it (latest wins).

The session is passed in and used through its public surface (`controls`, `plan_now`,
`outcome`, `jobs`, `scene`); this module imports nothing of `workbench.server.app`.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import Any

from workbench.scene.model import Scene

PAUSE_S = 5.0  # reading time per caption (Session.tour_pause_s overrides it, e.g. in tests)
GAMMA_LO, GAMMA_HI, GAMMA_DEFAULT = 0.2, 1.0, 0.5


@dataclass(frozen=True)
class Step:
    caption: str
    planner: str | None = None  # None: no plan in this step
    gamma: float | None = None
    servo: bool = False


STEPS = (
    Step(
        "Tour 1/6: the UR3 carries an eye-in-hand camera (its frustum is drawn). The red sphere "
        "is the target fruit; orange ones are other fruits, brown capsules branches, green "
        "discs leaves (the Legend on the left names every colour)."
    ),
    Step(
        "Tour 2/6: plain RRT. Its tree (blue edges at the camera position of each node, black "
        "diamonds where samples collided) wanders over the whole joint space.",
        planner="rrt",
    ),
    Step(
        "Tour 3/6: the improved RRT (IRRT), gamma = {gamma:g}. Samples are drawn mostly inside an "
        "ellipsoid around start and X_end; the yellow one is its projection into the workspace "
        "(the teal rings are the X_end shell around the fruit). Compare nodes and time in the "
        "runs table on the left.",
        planner="irrt",
        gamma=GAMMA_DEFAULT,
    ),
    Step(
        "Tour 4/6: gamma = {gamma:g} (see the gamma slider) narrows the ellipsoid: fewer samples "
        "wasted, but a detour around an obstacle may fall outside it.",
        planner="irrt",
        gamma=GAMMA_LO,
    ),
    Step(
        "Tour 5/6: gamma = {gamma:g} widens it: the tree spreads again, closer to plain RRT. "
        "Magenta: raw path, blue: greedy shortcut, green: B-spline.",
        planner="irrt",
        gamma=GAMMA_HI,
    ),
    Step(
        "Tour 6/6: visual servoing from X_end. The Camera panel (bottom left of the view) shows "
        "the detected fruit circle, the image centre and the error vector; its plots show the "
        "errors converging over time (s). Press Play (Playback) to watch the whole approach "
        "again.",
        planner="irrt",
        gamma=GAMMA_DEFAULT,
        servo=True,
    ),
)
CAPTIONS = tuple(s.caption for s in STEPS)  # (unformatted; `caption(k)` fills them in)


def caption(k: int) -> str:
    return STEPS[k].caption.format(gamma=STEPS[k].gamma or GAMMA_DEFAULT)


@dataclass
class TourState:
    """The reader's controls of a running tour: paused, and a pending jump (+1 Next, -1
    Back). Set from viser's callback threads, read by the tour's job."""

    paused: bool = False
    jump: int = 0
    lock: threading.Lock = field(default_factory=threading.Lock)

    def take_jump(self) -> int:
        with self.lock:
            j, self.jump = self.jump, 0
            return j


def wire(session) -> None:
    """Connect the tour folder's buttons (once per session)."""
    b = session.controls.tour_buttons
    b["Back"].on_click(lambda _e: _jump(session, -1))
    b["Next"].on_click(lambda _e: _jump(session, +1))
    b["Pause tour"].on_click(lambda _e: toggle_pause(session))


def _state(session) -> TourState:
    if getattr(session, "tour_state", None) is None:
        session.tour_state = TourState()
    return session.tour_state


def _jump(session, j: int) -> None:
    st = _state(session)
    with st.lock:
        st.jump = j


def toggle_pause(session) -> bool:
    """Pause a running tour (the caption stays) or resume it; returns paused."""
    st = _state(session)
    st.paused = not st.paused
    session.controls.tour_buttons["Pause tour"].label = "Resume tour" if st.paused else "Pause tour"
    return st.paused


def _show_in_panel(session, step: Step) -> dict[str, Any]:
    """Set the panel to what the step plans with; returns those options."""
    c = session.controls
    if step.planner is not None:
        c.planner.value = step.planner
    if step.gamma is not None:
        c.sliders["gamma"].value = step.gamma
    params = c.params(planner=step.planner)
    params["orientation"] = c.endpoint_mode.value
    return params


def start(session):
    if not isinstance(session.scene, Scene):
        session.controls.show_message("the tour needs an arm scene")
        return None
    session.tour_steps = []  # the captions shown so far (tests, and the page's history)
    session.tour_state = TourState()
    c = session.controls

    def say(k: int) -> None:
        session.tour_steps.append(k)
        c.show_message(caption(k))

    def wait(token) -> int:
        """Hold the caption for the reader (indefinitely while paused); the step to go to
        next (+1 on, -1 back), or 0 when a newer job cancelled the tour."""
        st = session.tour_state

        def pause() -> float:  # read each time: a test may shorten it mid-tour
            return float(getattr(session, "tour_pause_s", PAUSE_S))

        deadline = time.monotonic() + pause()
        while not token.cancelled:
            j = st.take_jump()
            if j:
                return j
            if st.paused:
                deadline = time.monotonic() + pause()  # the full reading time after Resume
            elif time.monotonic() >= deadline:
                return +1
            time.sleep(0.05)
        return 0

    def work(token) -> None:
        c.tour_folder.visible = True
        try:
            c.set_status("demo")
            k = 0
            while 0 <= k < len(STEPS) and not token.cancelled:
                step = STEPS[k]
                say(k)
                if step.planner is not None:
                    params = _show_in_panel(session, step)
                    out = session.plan_now(token, step.planner, params, "demo")
                    if step.servo and out is not None and out.success and not token.cancelled:
                        from workbench.server import servo_view

                        servo_view.servo_now(session, token, out, int(c.seed.value))
                if k == len(STEPS) - 1:
                    break
                j = wait(token)
                if j == 0:
                    return
                k = max(0, k + j)
        finally:
            c.tour_folder.visible = False
            if session.tour_state.paused:
                toggle_pause(session)

    return session.jobs.submit(work, label="demo")
