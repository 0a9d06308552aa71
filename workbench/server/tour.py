"""The teaching tour (`Demo` button, `workbench serve --demo`): plain RRT first, then the
improved RRT with its sampling ellipsoid, the effect of gamma, and the visual-servo approach with
the camera's view. A caption (the panel's message line) says what to look at in each step; the
tour runs on the session's job thread, so pressing Plan or any action ends it (latest wins)."""

from __future__ import annotations

import time

from workbench.scene.model import Scene

PAUSE_S = 5.0  # reading time per caption (Session.tour_pause_s overrides it, e.g. in tests)

CAPTIONS = (
    "Tour 1/6: the UR3 carries an eye-in-hand camera (its frustum is drawn). The orange sphere "
    "is the target fruit; red ones are other fruits, brown capsules branches, green discs leaves.",
    "Tour 2/6: plain RRT. Its tree (blue edges at the camera position of each node, red "
    "diamonds where samples collided) wanders over the whole joint space.",
    "Tour 3/6: the improved RRT (IRRT). Samples are drawn mostly inside an ellipsoid around "
    "start and X_end; yellow is its projection into the workspace. Compare nodes and time in "
    "the table.",
    "Tour 4/6: gamma = {gamma_lo:g} narrows the ellipsoid: fewer samples wasted, but a detour "
    "around an obstacle may fall outside it.",
    "Tour 5/6: gamma = {gamma_hi:g} widens it: the tree spreads again, closer to plain RRT. "
    "Magenta: raw path, blue: greedy shortcut, green: B-spline.",
    "Tour 6/6: visual servoing from X_end. The camera image shows the detected fruit circle, "
    "the image centre and the error vector; the plots show the errors converging. Press Play "
    "(Playback) to watch the whole approach again.",
)
GAMMA_LO, GAMMA_HI = 0.2, 1.0


def caption(k: int) -> str:
    return CAPTIONS[k].format(gamma_lo=GAMMA_LO, gamma_hi=GAMMA_HI)


def start(session):
    if not isinstance(session.scene, Scene):
        session.controls.show_message("the tour needs an arm scene")
        return None
    pause = float(getattr(session, "tour_pause_s", PAUSE_S))
    seed = int(session.controls.seed.value)
    session.tour_steps = []  # the captions shown so far (tests, and the page's history)

    def say(k: int) -> None:
        session.tour_steps.append(k)
        session.controls.show_message(caption(k))

    def plan_now(token, planner: str, **overrides):
        from workbench.server.app import Timing

        c = session.controls
        params = c.params(planner=planner)
        params.update({k: v for k, v in overrides.items() if k in params})
        params["orientation"] = c.endpoint_mode.value
        timing = Timing("demo", time.perf_counter())
        world = c.world.value
        return session._plan_job(token, session.scene, planner, seed, world, params, timing, None)

    def wait(token) -> bool:
        """Pause for the reader; False as soon as a newer job cancels the tour."""
        deadline = time.monotonic() + pause
        while time.monotonic() < deadline:
            if token.cancelled:
                return False
            time.sleep(0.05)
        return not token.cancelled

    def work(token) -> None:
        session.controls.set_status("demo")
        say(0)
        if not wait(token):
            return
        for k, planner, overrides in (
            (1, "rrt", {}),
            (2, "irrt", {}),
            (3, "irrt", {"gamma": GAMMA_LO}),
            (4, "irrt", {"gamma": GAMMA_HI}),
        ):
            say(k)
            plan_now(token, planner, **overrides)
            if not wait(token):
                return
        say(5)
        out = session.outcome
        if out is None or not out.success:
            out = plan_now(token, "irrt")
        if out is not None and out.success:
            from workbench.server import servo_view

            servo_view.servo_now(session, token, out, seed)

    return session.jobs.submit(work, label="demo")
