"""The servo view: the simulated camera image with the detected circle, the image centre and
the error vector; uPlot charts of pixel error, depth error and camera speed; a playback slider
that scrubs the approach (arm, camera path and image follow).

`start(session)` servos from the last plan's X_end; `start_pick(session)` runs the whole pick
(`workbench.picking`) and shows its servo phase. Both run on the session's job thread.
"""

from __future__ import annotations

import logging
from typing import Any

import cv2
import numpy as np
import viser.uplot as uplot

from workbench.scene.model import Scene

log = logging.getLogger(__name__)

IMAGE_WIDTH = 320  # the panel shows the camera image at half resolution
PANEL_WIDTH_PX = 330
PANEL_HEIGHT_PX = 720
PLOT_HEIGHT_PX = 90


def annotate(color_bgr: np.ndarray, detection: Any, camera) -> np.ndarray:
    """RGB image (H, W, 3) uint8: the frame with the detected circle (green), the image
    centre (white cross) and the pixel error vector from the centre to the fruit (yellow)."""
    img = np.ascontiguousarray(color_bgr).copy()
    c = (int(round(camera.cx)), int(round(camera.cy)))
    cv2.drawMarker(img, c, (255, 255, 255), cv2.MARKER_CROSS, 24, 2)
    if detection is not None and detection.found and detection.uv is not None:
        u, v = (int(round(x)) for x in detection.uv)
        r = int(round(detection.radius_px or detection.circle_radius_px or 0))
        if r > 0:
            cv2.circle(img, (u, v), r, (0, 255, 0), 2)
        cv2.arrowedLine(img, c, (u, v), (0, 255, 255), 2, tipLength=0.15)
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


class ServoView:
    """The `Camera` panel, floating at the bottom left of the 3-D view where the eye is (it
    appears with the first Servo or Pick): the camera image and the charts of a servo history.
    The session's `Playback` moves through the frames and calls `on_frame`."""

    def __init__(self, session) -> None:
        self.session = session
        gui = session.client.gui
        blank = np.zeros((240, IMAGE_WIDTH, 3), np.uint8)
        self.panel = gui.add_panel()
        with self.panel.add_tab("Camera"):
            self.image = gui.add_image(blank, format="jpeg")
            self.caption = gui.add_markdown("")
            self.summary = gui.add_markdown("")
            self.plot_px = _error_plot(gui, "pixel error", "px", "red")
            self.plot_depth = _error_plot(gui, "depth error (d_bar - d)", "mm", "blue")
            self.plot_speed = _error_plot(gui, "camera speed", "m/s", "green")
        self.panel.float(x=12, y=-12, width=PANEL_WIDTH_PX, height=PANEL_HEIGHT_PX)
        self.history: Any = None
        self.image_frames = 0  # images shown so far (tests)

    def set_visible(self, visible: bool) -> None:
        """Hide the panel while a new plan replaces the run it shows (no stale image)."""
        self.panel.visible = visible

    def load(self, history, summary: str) -> None:
        """Fill the charts from a whole history (`workbench.servo.loop.ServoHistory`)."""
        self.panel.visible = True
        self.history = history
        speed = np.linalg.norm(np.asarray(history.v, float)[:, :3], axis=1)
        self.set_plots(history.t, history.e_px, history.e_depth, speed)
        self.summary.content = summary

    def set_plots(self, t, e_px, e_depth, speed) -> None:
        """The three time plots over t (s): pixel error (px), depth error (given in m, shown
        in mm), camera speed (m/s)."""
        t = np.asarray(t, float)
        self.plot_px.data = (t, np.nan_to_num(np.asarray(e_px, float)))
        self.plot_depth.data = (t, 1e3 * np.nan_to_num(np.asarray(e_depth, float)))  # mm
        self.plot_speed.data = (t, np.asarray(speed, float))

    def clear_plots(self) -> None:
        """Empty plots and summary, as a new run starts streaming into them."""
        self.history = None
        self.set_plots(np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1))
        self.summary.content = ""

    def show_image(self, color_bgr: np.ndarray, detection: Any, caption: str) -> None:
        scene = self.session.scene
        self.show_rgb(annotate(color_bgr, detection, scene.intrinsics), caption)

    def show_rgb(self, img: np.ndarray, caption: str) -> None:
        """Show an RGB image (H, W, 3) uint8, scaled to the panel's width, with a caption."""
        w = IMAGE_WIDTH
        self.panel.visible = True
        self.image.image = cv2.resize(
            img, (w, int(img.shape[0] * w / img.shape[1])), interpolation=cv2.INTER_AREA
        )
        self.caption.content = caption
        self.image_frames += 1

    def show_servo_frame(self, j: int) -> None:
        """Render and show the camera image of servo frame j, annotated."""
        h = self.history
        scene = self.session.scene
        if h is None or not isinstance(scene, Scene) or not 0 <= j < len(h.t):
            return
        from workbench.perception.camera import RGBDCamera
        from workbench.perception.detect import detect_fruit
        from workbench.robot import CAMERA

        q = np.asarray(h.q[j], float)
        oMc = self.session.view.robot.frame_pose(q, CAMERA)
        frame = RGBDCamera(scene.intrinsics).render(scene, oMc)
        det = detect_fruit(frame.color, frame.depth, scene.intrinsics)
        e = float(h.e_px[j]) if np.isfinite(h.e_px[j]) else float("nan")
        self.show_image(frame.color, det, f"servo frame {j + 1}/{len(h.t)}, pixel error {e:.1f}")

    def on_frame(self, k: int, playing: bool) -> None:
        """Playback hook: a servo frame of the timeline shows its camera image."""
        tl = self.session.playback.timeline
        if tl is not None and 0 <= k < len(tl) and tl.servo_index[k] >= 0:
            self.show_servo_frame(int(tl.servo_index[k]))


def _servo_view(session) -> ServoView:
    if session.servo is None:
        session.servo = ServoView(session)
    return session.servo


def prepare(session) -> None:
    """Build the session's Camera panel hidden, when the page connects: the page then lays out
    its image and charts before the first Servo or Pick, whose first frame would otherwise
    wait for them (issue 13: the first frame within 1 s of pressing Servo)."""
    _servo_view(session).set_visible(False)


def start(session):
    """Servo from the last successful plan's X_end (on the session's job thread)."""
    out = session.outcome
    if out is None or not out.success or not isinstance(session.scene, Scene):
        session.controls.show_message("servo needs a successful plan: press Plan first")
        return None
    seed = int(session.controls.seed.value)

    def work(token) -> None:
        servo_now(session, token, out, seed)

    return session.jobs.submit(work, label="servo")


def servo_now(session, token, out, seed: int):
    """Servo from `out.goal` (X_end) on the calling (job) thread; the timeline is the timed
    plan followed by the servo frames. Returns the ServoResult (None if cancelled)."""
    from workbench.robot import UR3, pose_from_xyz_rpy
    from workbench.server.playback import Timeline, servo_rows
    from workbench.server.streaming import FrameStream
    from workbench.servo.loop import servo
    from workbench.world import ArmWorld

    scene = session.scene
    session.controls.set_status("servoing", "rendering and detecting every frame")
    robot = UR3(pose_from_xyz_rpy(scene.robot.base_position, scene.robot.base_rpy))
    world = ArmWorld.from_scene(scene, include_target=False)
    view = _servo_view(session)
    session.last_stream = stream = FrameStream(session, token, view)
    res = servo(
        robot,
        scene,
        np.asarray(out.goal, float),
        is_valid=world.is_state_valid,
        rng=np.random.default_rng(seed),
        progress=stream,
    )
    if token.cancelled:
        return None
    view.load(res.history, f"servo: {res.status.value}, {res.frames} frames, {res.time_s:.2f} s")
    plan_rows = out.trajectory if out.trajectory is not None else np.zeros((0, 7))
    timeline = Timeline.of([("plan", plan_rows), ("servo", servo_rows(res.history))])
    session.playback.load(timeline, view.on_frame)
    session.playback.show(len(timeline) - 1)
    session.controls.set_status(res.status.value, f"{res.frames} frames, {res.time_s:.2f} s")
    session.last_servo = res
    return res


def pick_timeline(res):
    """The timeline of a pick: the timed plan, the servo frames, the final straight approach
    (`PickResult.trajectory` holds them in this order)."""
    from workbench.server.playback import Timeline

    traj = np.asarray(res.trajectory, float).reshape(-1, 7)
    n_plan = 0
    if res.plan is not None and res.plan.trajectory is not None:
        n_plan = min(len(res.plan.trajectory), len(traj))
    n_servo = 0 if res.servo is None else min(len(res.servo.history.t), len(traj) - n_plan)
    return Timeline.of(
        [
            ("plan", traj[:n_plan]),
            ("servo", traj[n_plan : n_plan + n_servo]),
            ("approach", traj[n_plan + n_servo :]),
        ]
    )


def start_pick(session):
    """The whole pick (`workbench.picking.pick`, method vs-irrt) on the session's scene: its
    status (success, or the failure), the start camera image, the perceived world it planned
    in, the smoothed path, the servo charts and the whole run on the playback timeline."""
    if not isinstance(session.scene, Scene):
        session.controls.show_message("pick needs an arm scene")
        return None
    scene = session.scene
    seed = int(session.controls.seed.value)

    def work(token) -> None:
        from workbench.picking import PickOptions, pick
        from workbench.server.streaming import FrameStream

        c = session.controls
        view = session.view
        with session.client.atomic():
            view.clear_plan()
            view.set_ghost(None)
            c.set_status("picking", "perceive, X_end, plan, smooth, execute, servo")
        sv = _servo_view(session)
        session.last_stream = stream = FrameStream(session, token, sv)
        res = pick(scene, method="vs-irrt", seed=seed, options=PickOptions(), progress=stream)
        if token.cancelled:
            return
        session.last_pick = res
        if res.perception is not None:
            seen = res.perception
            sv.show_image(seen.frame.color, seen.detection, "start image (perception)")
            session.show_perceived_points(seen.points_world)
        if res.plan is not None and res.plan.success:
            from workbench.server.scene_view import SMOOTHED_PATH

            view.draw_path("smoothed", res.plan.smoothed_path, SMOOTHED_PATH)
        err = res.final_error_m
        if res.servo is not None:
            sv.load(
                res.servo.history,
                f"servo: {res.servo.status.value}, {len(res.servo.history.t)} frames",
            )
        timeline = pick_timeline(res)
        if len(timeline):
            session.playback.load(timeline, sv.on_frame)
            session.playback.show(len(timeline) - 1, image=False)
        detail = f"final error {err * 1000:.1f} mm" if err is not None else "no final pose reached"
        c.set_status(res.status, detail)
        c.set_stats(
            {
                "pick": res.status,
                "final error (m)": float("nan") if err is None else err,
                "estimate error (m)": float("nan")
                if res.estimate_error_m is None
                else res.estimate_error_m,
                "time per pick (s)": res.time_per_pick_s,
                "planning time (s)": res.planning_time_s,
                "execution time (s)": res.execution_time_s,
                "servo time (s)": res.servo_time_s,
            }
        )

    return session.jobs.submit(work, label="pick")


def _error_plot(gui, title: str, unit: str, stroke: str):
    """An empty plot of one quantity against time in seconds (filled as the servo runs).

    uPlot reads x as Unix timestamps unless the x scale says `time: False` (it then printed
    ":00", ":05" and "1/1/70"); both axes are labelled with their units, and the top padding
    keeps the highest tick label inside the plot."""
    return gui.add_uplot(
        (np.zeros(1), np.zeros(1)),
        (uplot.Series(label="t (s)"), uplot.Series(label=unit, stroke=stroke, width=2)),
        title=f"{title} ({unit})",
        scales={"x": uplot.Scale(time=False, auto=True), "y": uplot.Scale(auto=True)},
        axes=(uplot.Axis(label="time (s)", size=36), uplot.Axis(label=unit, size=52, space=18)),
        height=PLOT_HEIGHT_PX,
        padding=(14, 16, 0, 0),
    )
