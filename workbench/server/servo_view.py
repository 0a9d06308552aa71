"""The servo view: the simulated camera image with the detected circle, the image centre and
the error vector; uPlot charts of pixel error, depth error and camera speed; a playback slider
that scrubs the approach (arm, camera path and image follow).

`start(session)` servos from the last plan's X_end; `start_pick(session)` runs the whole pick
(`workbench.pick`) and shows its servo phase. Both run on the session's job thread.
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
    """Widgets in the session's panel (a `Servo` folder), filled from a servo history."""

    def __init__(self, session) -> None:
        self.session = session
        gui = session.client.gui
        blank = np.zeros((240, IMAGE_WIDTH, 3), np.uint8)
        with gui.add_folder("Servo"):
            self.image = gui.add_image(blank, label="camera", format="jpeg")
            empty = (np.zeros(1), np.zeros(1))
            self.plot_px = gui.add_uplot(
                empty,
                (
                    uplot.Series(label="t (s)"),
                    uplot.Series(label="pixel error (px)", stroke="red", width=2),
                ),
                title="pixel error",
                aspect=2.0,
            )
            self.plot_depth = gui.add_uplot(
                empty,
                (
                    uplot.Series(label="t (s)"),
                    uplot.Series(label="depth error (m)", stroke="blue", width=2),
                ),
                title="depth error",
                aspect=2.0,
            )
            self.plot_speed = gui.add_uplot(
                empty,
                (
                    uplot.Series(label="t (s)"),
                    uplot.Series(label="camera speed (m/s)", stroke="green", width=2),
                ),
                title="camera speed",
                aspect=2.0,
            )
            self.playback = gui.add_slider("playback", 0, 1, 1, 0, disabled=True)
            self.summary = gui.add_markdown("")
        self.history: Any = None
        self.playback.on_update(lambda _e: self.show_frame(int(self.playback.value)))

    def load(self, history, summary: str) -> None:
        """Show a whole history (`workbench.servo.loop.ServoHistory`)."""
        self.history = history
        n = len(history.t)
        t = np.asarray(history.t, float)
        self.plot_px.data = (t, np.nan_to_num(np.asarray(history.e_px, float)))
        self.plot_depth.data = (t, np.nan_to_num(np.asarray(history.e_depth, float)))
        speed = np.linalg.norm(np.asarray(history.v, float)[:, :3], axis=1)
        self.plot_speed.data = (t, speed)
        self.playback.max = max(1, n - 1)
        self.playback.disabled = n < 2
        self.summary.content = summary
        view = self.session.view
        cams = view.camera_positions(np.asarray(history.q, float))
        from workbench.server.scene_view import _polyline

        view._put(
            "camera_trail",
            view.scene.add_line_segments(
                "/plan/camera_trail",
                _polyline(cams),
                np.array((255, 60, 0), np.uint8),
                thickness=3,
                thickness_units="screen",
            ),
        )
        self.playback.value = max(0, n - 1)
        self.show_frame(n - 1)

    def show_frame(self, k: int) -> None:
        """Pose the arm at frame k and show its rendered, annotated camera image."""
        h = self.history
        scene = self.session.scene
        if h is None or not isinstance(scene, Scene) or not 0 <= k < len(h.t):
            return
        from workbench.perception.camera import RGBDCamera
        from workbench.perception.detect import detect_fruit
        from workbench.robot import CAMERA

        q = np.asarray(h.q[k], float)
        view = self.session.view
        view.set_robot(q)
        oMc = view.robot.frame_pose(q, CAMERA)
        cam = RGBDCamera(scene.intrinsics)
        frame = cam.render(scene, oMc)
        det = detect_fruit(frame.color, frame.depth, scene.intrinsics)
        img = annotate(frame.color, det, scene.intrinsics)
        w = IMAGE_WIDTH
        self.image.image = cv2.resize(img, (w, int(img.shape[0] * w / img.shape[1])))


def _servo_view(session) -> ServoView:
    if session.servo is None:
        session.servo = ServoView(session)
    return session.servo


def start(session):
    """Servo from the last successful plan's X_end (the arm moves there first)."""
    out = session.outcome
    if out is None or not out.success or not isinstance(session.scene, Scene):
        session.controls.show_message("servo needs a successful plan: press Plan first")
        return None
    scene = session.scene
    q0 = np.asarray(out.goal, float)
    seed = int(session.controls.seed.value)

    def work(token) -> None:
        from workbench.robot import UR3, pose_from_xyz_rpy
        from workbench.servo.loop import servo
        from workbench.world import ArmWorld

        session.controls.set_status("servoing")
        robot = UR3(pose_from_xyz_rpy(scene.robot.base_position, scene.robot.base_rpy))
        world = ArmWorld.from_scene(scene, include_target=False)
        res = servo(
            robot, scene, q0, is_valid=world.is_state_valid, rng=np.random.default_rng(seed)
        )
        if token.cancelled:
            return
        _servo_view(session).load(
            res.history, f"servo: {res.status.value}, {res.frames} frames, {res.time_s:.2f} s"
        )
        session.controls.set_status(res.status.value)

    return session.jobs.submit(work, label="servo")


def start_pick(session):
    """The whole pick (`workbench.pick.pick`, method vs-irrt) on the session's scene."""
    if not isinstance(session.scene, Scene):
        session.controls.show_message("pick needs an arm scene")
        return None
    scene = session.scene
    seed = int(session.controls.seed.value)

    def work(token) -> None:
        from workbench.pick import pick

        session.controls.set_status("picking", "perceive, X_end, plan, smooth, execute, servo")
        res = pick(scene, method="vs-irrt", seed=seed)
        if token.cancelled:
            return
        view = session.view
        if res.plan is not None:
            from workbench.server.scene_view import SMOOTHED_PATH

            view.draw_path("smoothed", res.plan.smoothed_path, SMOOTHED_PATH)
        if res.servo is not None:
            _servo_view(session).load(
                res.servo.history,
                f"pick: {res.status}, final error "
                f"{(res.final_error_m or float('nan')) * 1000:.1f} mm",
            )
        session.controls.set_status(res.status)
        err = res.final_error_m
        session.controls.set_stats(
            {
                "pick": res.status,
                "final error (m)": err,
                "time per pick (s)": res.time_per_pick_s,
                "planning time (s)": res.planning_time_s,
                "servo time (s)": res.servo_time_s,
            }
        )

    return session.jobs.submit(work, label="pick")
