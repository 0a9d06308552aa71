"""The teaching tour (`Demo` button, `workbench serve --demo`): a narrated sequence that plans
with the full IRRT, then without its ellipsoid bias, compares them, moves the fruit and replans,
and servos onto the fruit. Each step says what to look at; the tour runs on the session's job
thread, so pressing any action (or Plan) ends it (latest wins)."""

from __future__ import annotations

import time

import numpy as np

from workbench.scene.model import Scene

STEPS = (
    "1/5 The UR3 carries an eye-in-hand camera (its frustum is drawn). The orange sphere is the "
    "target fruit; red ones are other fruits, brown capsules branches, green discs leaves.",
    "2/5 Planning with the improved RRT: the tree grows live (blue edges at the camera "
    "position of each node, red diamonds where samples collided). The yellow ellipsoid is the "
    "workspace projection of the C-space sampling ellipsoid (gamma).",
    "3/5 The same problem without the ellipsoid bias: compare tree size and time in the table.",
    "4/5 The fruit moves 3 cm: X_end (axes in the orange shell R_min..R_max) and the plan "
    "follow. Magenta: raw path, blue: greedy shortcut, green: B-spline.",
    "5/5 Visual servoing from X_end: the camera image shows the detected circle, the image "
    "centre and the error vector; the plots show the errors converging.",
)


def start(session):
    if not isinstance(session.scene, Scene):
        session.controls.show_message("the tour needs an arm scene")
        return None

    def say(text: str) -> None:
        session.controls.show_message(text)

    def plan_now(token, **overrides) -> object:
        planner, seed, world, params = session.current_request()
        params.update(overrides)
        from workbench.server.app import Timing

        timing = Timing("demo", 0.0)
        return session._plan_job(token, session.scene, planner, seed, world, params, timing, None)

    def wait(token, seconds: float) -> bool:
        """Pause for the reader; False as soon as a newer job cancels the tour."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            if token.cancelled:
                return False
            time.sleep(0.1)
        return True

    def work(token) -> None:
        session.controls.set_status("demo")
        say(STEPS[0])
        if not wait(token, 4):
            return
        say(STEPS[1])
        plan_now(token)
        if not wait(token, 5):
            return
        say(STEPS[2])
        plan_now(token, ellipsoid=False)
        if not wait(token, 5):
            return
        say(STEPS[3])
        from workbench.scene import validate_scene

        c = np.asarray(session.scene.target.center)
        for off in ((0, 0, 0.03), (0, 0.03, 0), (0.03, 0, 0), (0, 0, -0.03)):
            moved = session.scene.with_target(tuple(c + off))
            try:
                validate_scene(moved)
            except ValueError:
                continue
            session.scene = moved
            session.view.move_target_mesh(moved.target.center, moved.target.radius)
            if session.gizmo is not None:
                session.gizmo.position = moved.target.center
            break
        plan_now(token)
        if not wait(token, 5):
            return
        say(STEPS[4])
        out = session.outcome
        if out is not None and out.success:
            from workbench.server import servo_view

            servo_view.start(session)  # queued after the tour, which ends here

    return session.jobs.submit(work, label="demo")
