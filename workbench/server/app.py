"""The viser server and one `Session` per connected browser tab.

Each tab gets its own session (scene, options, last result, job runner): see the package
docstring for why. All long work (planning, servoing, recording) runs on the session's
`JobRunner` thread, never on viser's callback threads.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import viser

from workbench.scene.model import PointScene, Scene
from workbench.server import backend, live_tree
from workbench.server.busy import DelayedBusy
from workbench.server.controls import Controls
from workbench.server.jobs import CancelToken, Job, JobRunner
from workbench.server.scene_view import (
    RAW_PATH,
    SHORTCUT_PATH,
    SMOOTHED_PATH,
    SceneView,
)

log = logging.getLogger(__name__)

DEFAULT_SCENE_SEED = 1

# What started a plan (Timing.reason) as the runs table names it.
CAUSES = {
    "button": "Plan",
    "drag": "drag",
    "drag-end": "drag end",
    "demo": "tour",
}


def _contact_text(contact: Any) -> str:
    """' (first contact: link / obstacle at t = ...)' of stats["true_world_contact"], or ''."""
    if not isinstance(contact, dict):
        return ""
    t = contact.get("t")
    at = f" at t = {float(t):.2f}" if isinstance(t, int | float) else ""
    return f" (first contact: {contact.get('link')} / {contact.get('obstacle')}{at})"


@dataclass
class Timing:
    """Server-side timestamps (time.perf_counter) of one plan request, for latency reports."""

    reason: str
    requested: float
    drawn: float | None = None
    status: str | None = None


def _slug(name: str) -> str:
    """A file-name-safe version of a scene name, at most 100 characters (the name itself is
    kept in the file)."""
    from workbench.fileio import safe_file_name

    return safe_file_name(name)


def default_scene() -> Scene:
    """The built-in demo scene: `scenes/demo.json` when present, else a seeded orchard."""
    from workbench.resources import scene_path
    from workbench.scene import load_scene, random_scene

    demo = scene_path("demo.json")
    if demo.exists():
        return load_scene(demo)
    return random_scene(DEFAULT_SCENE_SEED)


def parse_scene_bytes(name: str, content: bytes) -> Scene | PointScene:
    """An uploaded file -> a validated scene; ValueError (SceneError) naming the problem."""
    from workbench.fileio import MAX_READ_BYTES
    from workbench.scene import (
        point_scene_from_dict,
        scene_from_dict,
        validate_point_scene,
        validate_scene,
    )
    from workbench.scene.io import parse_text
    from workbench.server.limits import check_page_scene, check_upload_size

    if len(content) > MAX_READ_BYTES:  # the limit of scene files (workbench.fileio)
        raise ValueError(f"{name}: larger than the {MAX_READ_BYTES >> 20} MB limit for scene files")
    check_upload_size(name, len(content))  # the page's own, smaller limit (server.limits)
    try:
        text = content.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{name}: not a UTF-8 text file ({exc.reason})") from None
    try:
        doc = parse_text(text, source=name, yaml=name.endswith((".yaml", ".yml")))
        points = isinstance(doc, dict) and doc.get("format") == "vsirrt-points/1"
        scene = point_scene_from_dict(doc) if points else scene_from_dict(doc)
        check_page_scene(scene)  # before validating: that costs per object
        return validate_point_scene(scene) if points else validate_scene(scene)
    except ValueError as exc:
        text = str(exc)
        raise ValueError(text if text.startswith(f"{name}:") else f"{name}: {text}") from exc


class Session:
    """One browser tab: its scene, options, view, last result and one job at a time."""

    def __init__(self, app: Workbench, client: viser.ClientHandle, scene: Scene | PointScene):
        self.app = app
        self.client = client
        self.scene: Scene | PointScene = scene
        self.view = SceneView(client)
        self.controls = Controls(client.gui)
        from workbench.server.inputs import guard_panel

        guard_panel(self.controls)  # before any other callback: values a page cannot offer
        self.busy_view = DelayedBusy(self._on_busy)  # a short replan toggles nothing
        self.jobs = JobRunner(
            name=f"session-{client.client_id}", on_busy=self.busy_view, on_error=self._on_job_error
        )
        self.outcome: backend.Outcome | None = None
        self.plan_params: dict[str, Any] | None = None  # options of the last plan started
        self.loaded_params: dict[str, Any] = {}  # "Load parameters" options without a widget
        self.runs: list[dict[str, Any]] = []  # comparison rows on the current scene
        self.timings: list[Timing] = []
        self.gizmo: Any = None
        self._ghost_lock = threading.Lock()
        self._last_good_target: tuple[float, float, float] | None = None
        self.servo: Any = None  # workbench.server.servo_view.ServoView, built lazily
        self.last_servo: Any = None  # workbench.servo.loop.ServoResult of the last Servo
        self.last_pick: Any = None  # workbench.picking.PickResult of the last Pick
        self.ab: list[backend.Outcome] = []  # the last A/B comparison (A, B)
        self.exported: list[Path] = []  # files the last Save scene / Export / Record wrote
        self._perceived: tuple[Any, int, np.ndarray, np.ndarray] | None = None
        self.tour_state: Any = None  # workbench.server.tour.TourState of the running tour
        from workbench.server.playback import Playback

        self.playback = Playback(self)
        from workbench.server.streaming import RunPanel

        self.run_panel = RunPanel(self)  # the progress line and Cancel
        self.last_stream: Any = None  # the FrameStream of the last Servo or Pick
        self._wire()
        self.set_scene(scene, announce=False)

    # -- wiring -----------------------------------------------------------------------------
    def _wire(self) -> None:
        c = self.controls
        b = c.buttons
        b["Plan"].on_click(lambda _e: self.request_plan("button"))
        b["Animate"].on_click(lambda _e: self.animate())
        b["Random scene"].on_click(lambda _e: self.random_scene())
        b["Save scene"].on_click(lambda _e: self.save_scene())
        b["Export"].on_click(lambda _e: self.export())
        b["Record"].on_click(lambda _e: self.record())
        b["Servo"].on_click(lambda _e: self.run_servo())
        b["Pick"].on_click(lambda _e: self.run_pick())
        b["Demo"].on_click(lambda _e: self.demo())
        b["Compare A/B"].on_click(lambda _e: self.compare_ab())
        b["Reset view"].on_click(lambda _e: self.frame_view(include_path=True))
        c.upload.on_upload(lambda _e: self.load_upload(c.upload.value.name, c.upload.value.content))
        c.params_upload.on_upload(
            lambda _e: self.load_params(c.params_upload.value.name, c.params_upload.value.content)
        )
        c.show_tree.on_update(lambda _e: self._set_tree_visible(c.show_tree.value))
        c.show_ellipsoid.on_update(
            lambda _e: self.view.set_overlay_visible("ellipsoid", c.show_ellipsoid.value)
        )
        c.show_shell.on_update(
            lambda _e: self.view.set_overlay_visible("shell", c.show_shell.value)
        )
        c.show_perceived.on_update(lambda _e: self.toggle_perceived(c.show_perceived.value))
        c.collision_geometry.on_update(
            lambda _e: self.view.set_geometry(c.collision_geometry.value)
        )
        for s in c.joints:
            s.on_update(lambda _e: self._start_changed())
        from workbench.server import tour

        tour.wire(self)

    def _set_tree_visible(self, visible: bool) -> None:
        if self.view.tree is not None:
            self.view.tree.visible = visible

    def _on_busy(self, busy: bool) -> None:
        self.controls.set_busy(busy)
        self.run_panel.set_busy(busy)

    def _on_job_error(self, job: Job, exc: BaseException) -> None:
        self.controls.set_status("error", f"{job.label}: {exc}")

    def close(self) -> None:
        self.jobs.close(timeout=2.0)
        self.busy_view.close()

    # -- scene ------------------------------------------------------------------------------
    def set_scene(self, scene: Scene | PointScene, *, announce: bool = True) -> None:
        """Show a new (already validated) scene; the previous result is dropped."""
        self.scene = scene
        self.outcome = None
        self._framed_path = False  # the first path on a scene is framed too
        self.runs = []
        self.ab = []
        self._perceived = None
        self.playback.clear()
        with self.client.atomic():
            self.view.show_scene(scene)
            if self.gizmo is not None:
                self.gizmo.remove()
                self.gizmo = None
            c = self.controls
            if isinstance(scene, Scene):
                self._last_good_target = scene.target.center
                self.gizmo = self.client.scene.add_transform_controls(
                    "/target_gizmo",
                    scale=0.12,
                    disable_rotations=True,
                    position=scene.target.center,
                    depth_test=False,
                )
                # One callback for the drag's lifecycle: every move updates the ghost and
                # may replan; the release ("end") always gets a final plan.
                self.gizmo.on_update(
                    lambda e: self._gizmo_moved(final=getattr(e, "phase", "end") == "end")
                )
                c.set_start_configuration(np.asarray(scene.robot.start, float))
                step = c.sliders["step"]
                step.min, step.max, step.step, step.value = 0.02, 1.0, 0.01, 0.2
            else:
                s = backend.point_step(scene)
                step = c.sliders["step"]
                step.min, step.max, step.step = s / 10, s * 5, s / 20
                step.value = s
            self.frame_view()
            c.show_message("")
            c.set_status("idle")
            c.stats.content = "no run yet"
            c.compare.content = ""
            c.ab_table.content = ""
        if announce:
            self.controls.show_message(f"loaded scene {scene.name!r}")

    def frame_view(self, *, include_path: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Point the browser's camera at the arm and the target (and the last path, for Reset
        view) from the side of the base -> target line; returns (position, look_at)."""
        from workbench.server.framing import frame_points, point_scene_view

        if isinstance(self.scene, Scene):
            pts = self.view.points_of_interest(include_path=include_path)
            position, look_at = frame_points(
                pts, np.asarray(self.scene.robot.base_position, float), self.scene.target.center
            )
        else:
            position, look_at = point_scene_view(self.scene.dim)
        # position first: viser moves look_at along with it; look_at then turns the camera
        self.client.camera.position = tuple(position)
        self.client.camera.look_at = tuple(look_at)
        return position, look_at

    def load_upload(self, name: str, content: bytes) -> Job | None:
        """A scene file from the page; a bad one (or one too big for a tab) shows the error
        and keeps the old scene and the running job. A good one is drawn on the tab's job
        queue, as a newer job: it supersedes whatever runs."""
        try:
            scene = parse_scene_bytes(name, content)  # bounded: limits.MAX_UPLOAD_BYTES
        except ValueError as exc:
            self.controls.show_message(f"could not load {exc}")
            return None

        def work(token: CancelToken) -> None:
            self.controls.set_status("loading", name)
            if not token.cancelled:
                self.set_scene(scene)

        return self.jobs.submit(work, label="load scene")

    def load_params(self, name: str, content: bytes) -> bool:
        """A parameter file from the page onto the panel; a bad one shows the error and
        changes nothing (`workbench.server.params_upload`)."""
        from workbench.server import params_upload

        try:
            self.loaded_params = params_upload.load(self.controls, name, content)
        except ValueError as exc:
            self.controls.show_message(f"could not load parameters: {exc}")
            return False
        kept = ", ".join(f"{k}={v}" for k, v in self.loaded_params.items())
        self.controls.show_message(
            f"loaded parameters from {name}" + (f" ({kept})" if kept else "")
        )
        return True

    def random_scene(self) -> None:
        from workbench.scene import random_scene

        # The scene seed, not the planner's: each press shows the next seed's scene.
        seed = int(self.controls.scene_seed.value)
        self.controls.scene_seed.value = seed + 1

        def work(token: CancelToken) -> None:
            self.controls.set_status("generating", f"random scene, scene seed {seed}")
            scene = random_scene(seed)
            if not token.cancelled:
                self.set_scene(scene)
                self.controls.show_message(f"random scene from scene seed {seed}")

        self.jobs.submit(work, label="random scene")

    def _write_out(self, files: list[tuple[str, bytes]]) -> list[Path]:
        """Write files into the server's output directory and send each to the browser as a
        download; the page names the directory."""
        from workbench.fileio import check_output_dir, write_bytes

        written = []
        try:
            out_dir = check_output_dir(self.app.out_dir, "output directory")
        except ValueError as exc:  # OutputError: say so, still send the downloads
            out_dir = None
            self.controls.show_message(
                f"could not write {self.app.out_dir} ({exc}); the files were sent as downloads"
            )
        for name, data in files:
            if out_dir is not None:
                try:
                    written.append(write_bytes(out_dir / name, data, "output file"))
                except (OSError, ValueError) as exc:  # full disk, a FIFO in the way, ...
                    self.controls.show_message(
                        f"could not write {out_dir / name}: {exc} (sent as a download only)"
                    )
            self.client.send_file_download(name, data, save_immediately=True)
        self.exported = written
        return written

    def save_scene(self) -> list[Path]:
        from workbench.scene import dumps_point_scene, dumps_scene

        s = self.scene
        try:
            text = dumps_point_scene(s) if isinstance(s, PointScene) else dumps_scene(s)
        except ValueError as exc:  # SceneError: shown, nothing written
            self.controls.show_message(f"could not save the scene: {exc}")
            return []
        paths = self._write_out([(f"{_slug(s.name or 'scene')}.json", text.encode())])
        if paths:
            self.controls.show_message(f"scene saved to {paths[0]} (and sent as a download)")
        else:  # _write_out put the reason in the message line
            self.controls.show_message(
                f"could not save the scene: {self.controls.message.content.strip('*')}"
            )
        return paths

    def export(self) -> list[Path]:
        """The last plan's result as `vsirrt-result/1` JSON (with its tree), its paths as CSV
        and, for an arm plan that succeeded, the timed trajectory as CSV and JointTrajectory
        JSON."""
        import json

        o = self.outcome
        if o is None:
            self.controls.show_message("nothing to export: press Plan first")
            return []
        stem = f"{_slug(self.scene.name or 'scene')}-{o.planner}-seed{o.seed}"
        paths = self._write_out(
            [
                (f"{stem}-result.json", (json.dumps(o.to_json(), indent=1) + "\n").encode()),
                (f"{stem}-paths.csv", o.to_csv().encode()),
                *o.trajectory_files(stem),
            ]
        )
        if len(paths) < 2:
            return paths  # _write_out said what could not be written
        names = [p.name for p in paths]
        self.controls.show_message(
            f"exported {', '.join(names[:-1])} and {names[-1]} to {paths[0].parent} "
            "(and sent as downloads)"
        )
        return paths

    # -- the perceived world ----------------------------------------------------------------
    def perceived_world(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(points (n, 3), octree voxels (m, 4)) seen from the start camera with the panel's
        seed, as `world="perceived"` plans with them; cached per scene and seed."""
        if not isinstance(self.scene, Scene):
            return None
        seed = int(self.controls.seed.value)
        cached = self._perceived
        if cached is not None and cached[0] is self.scene and cached[1] == seed:
            return cached[2], cached[3]
        points = backend.perceived_points(self.scene, seed)
        voxels = backend.octree_voxels(points)
        self._perceived = (self.scene, seed, points, voxels)
        return points, voxels

    def show_perceived_points(self, points: np.ndarray) -> None:
        """Draw a given perceived cloud (e.g. the one a pick planned in) and its octree."""
        self.view.draw_perceived(
            points, backend.octree_voxels(points), visible=self.controls.show_perceived.value
        )

    def toggle_perceived(self, visible: bool) -> Job | None:
        if not visible or "octree" in self.view.handles:
            self.view.set_perceived_visible(visible)
            return None
        if not isinstance(self.scene, Scene):
            self.controls.show_message("point scenes have no camera: nothing is perceived")
            return None

        def work(token: CancelToken) -> None:
            self.controls.set_status("perceiving", "depth image from the start camera")
            seen = self.perceived_world()
            if seen is not None and not token.cancelled:
                self.view.draw_perceived(*seen, visible=self.controls.show_perceived.value)
            self.controls.set_status("idle" if self.outcome is None else self.outcome.status)

        return self.jobs.submit(work, label="perceive")

    # -- start configuration and the fruit gizmo ---------------------------------------------
    def _start_changed(self) -> None:
        if not isinstance(self.scene, Scene) or self.jobs.busy:
            return
        from dataclasses import replace

        q = self.controls.start_configuration()
        self.scene = replace(self.scene, robot=replace(self.scene.robot, start=tuple(q)))
        self.view.set_robot(q)
        if self.view.robot is not None:
            p = self.view.robot.frame_pose(q, "camera_optical_frame")[:3, 3]
            self.controls.camera_readout.content = (
                f"camera at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m"
            )

    def _gizmo_moved(self, *, final: bool) -> None:
        if self.gizmo is None:
            return
        self.move_target(tuple(float(v) for v in self.gizmo.position), final=final)

    def move_target(self, center: tuple[float, float, float], *, final: bool = True) -> Job | None:
        """Move the target fruit (the gizmo's drag, or a test): show the ghost X_end arm and
        replan, latest wins. A fruit out of reach or inside an obstacle keeps the last good
        scene and plan and says why; at the drag's end the gizmo snaps back to it."""
        if not isinstance(self.scene, Scene):
            return None
        from workbench.scene import validate_scene

        candidate = self.scene.with_target(center)
        try:
            validate_scene(candidate)
        except ValueError as exc:
            if not final:  # while dragging: the red ghost says "not here"
                self.controls.show_message(f"fruit not moved: {exc}")
                self.view.set_ghost(np.asarray(self.scene.robot.start, float), ok=False)
                return None
            # The drag ended somewhere invalid: the fruit goes back, and so does the page (the
            # green ghost of the last plan, no stale red one), saying what happened.
            self.controls.show_message(
                f"fruit not moved: {exc}; it is back where it was, with its last plan"
            )
            o = self.outcome
            self.view.set_ghost(o.goal if o is not None and o.success else None, ok=True)
            if self.gizmo is not None and self._last_good_target is not None:
                self.gizmo.position = self._last_good_target
            return None
        self.controls.show_message("")
        self.scene = candidate
        self._last_good_target = candidate.target.center
        self.view.move_target_mesh(candidate.target.center, candidate.target.radius)
        if self.gizmo is not None and final:
            self.gizmo.position = candidate.target.center
        self._update_ghost(candidate)
        if final or (self.controls.live_replan.value and not self.jobs.busy):
            return self.request_plan("drag-end" if final else "drag")
        return None

    def _update_ghost(self, scene: Scene) -> None:
        """IK for a quick X_end while dragging (skipped while the previous one still runs)."""
        if not self._ghost_lock.acquire(blocking=False):
            return
        try:
            from workbench.endpoint import EndpointOptions, choose_endpoint
            from workbench.world import ArmWorld

            world = ArmWorld.from_scene(scene)
            ep = choose_endpoint(
                scene,
                world.robot,
                world.is_state_valid,
                np.asarray(scene.robot.start, float),
                np.random.default_rng(int(self.controls.seed.value)),
                EndpointOptions(max_attempts=40),
            )
            if ep.success:
                self.view.set_ghost(ep.q, ok=True)
            else:
                self.view.set_ghost(np.asarray(scene.robot.start, float), ok=False)
                self.controls.show_message(f"X_end: {ep.status.value} (fruit out of reach?)")
        finally:
            self._ghost_lock.release()

    # -- planning ---------------------------------------------------------------------------
    def current_request(self) -> tuple[str, int, str, dict[str, Any]]:
        c = self.controls
        params = {**self.loaded_params, **c.params()}
        if isinstance(self.scene, Scene):
            params["orientation"] = c.endpoint_mode.value
        return c.planner.value, int(c.seed.value), c.world.value, params

    def request_plan(
        self, reason: str = "button", on_done: Callable[[backend.Outcome], None] | None = None
    ) -> Job | None:
        """Validate the panel's options and queue a plan (latest wins). Bad options show a
        message and leave the previous state as it was."""
        planner, seed, world, params = self.current_request()
        try:
            backend.validate_params(
                planner, {k: v for k, v in params.items() if k != "orientation"}
            )
        except ValueError as exc:
            self.controls.show_message(f"not planned: {exc}")
            return None
        self.controls.show_message("")
        timing = Timing(reason, time.perf_counter())
        self.timings.append(timing)
        scene = self.scene
        self.plan_params = dict(params, planner=planner, seed=seed, world=world)

        def work(token: CancelToken) -> backend.Outcome | None:
            return self._plan_job(token, scene, planner, seed, world, params, timing, on_done)

        return self.jobs.submit(work, label=f"plan ({reason})")

    def plan_now(
        self, token: CancelToken, planner: str, params: dict[str, Any], reason: str
    ) -> backend.Outcome | None:
        """Plan on the calling (job) thread with the panel's seed and world (the tour)."""
        c = self.controls
        timing = Timing(reason, time.perf_counter())
        self.timings.append(timing)
        seed, world = int(c.seed.value), c.world.value
        self.plan_params = dict(params, planner=planner, seed=seed, world=world)
        return self._plan_job(token, self.scene, planner, seed, world, params, timing, None)

    def _plan_job(self, token, scene, planner, seed, world, params, timing, on_done):
        c = self.controls
        view = self.view
        max_it = max(1, int(params.get("max_iterations", 20000)))
        self.playback.clear()
        with self.client.atomic():
            view.clear_plan()
            view.set_ghost(None)
            if self.servo is not None:
                self.servo.set_visible(False)
            c.set_status("planning", f"{planner}, seed {seed}")
        if isinstance(scene, PointScene):
            view.draw_ellipsoid(
                np.asarray(scene.start), np.asarray(scene.goal), float(params.get("gamma", 0.5))
            )

        def progress(p) -> bool:
            if token.cancelled:
                return False
            if live_tree.stream(view, p):
                c.progress.value = min(100.0, 100.0 * p.iteration / max_it)
            return not token.cancelled

        try:
            out = backend.run_plan(
                scene, planner=planner, seed=seed, world=world, params=params, callback=progress
            )
        except ValueError as exc:  # options the panel could not check alone
            c.show_message(f"not planned: {exc}")
            c.set_status("invalid_input")
            return None
        if token.cancelled or out.status == "cancelled":
            return None
        self._draw_outcome(out, scene, params, timing.reason)
        timing.drawn = time.perf_counter()
        if out.success and not self._framed_path and scene is self.scene:
            self._framed_path = True  # once per scene: later plans keep the user's view
            self.frame_view(include_path=True)
        if world == "perceived" and isinstance(scene, Scene) and scene is self.scene:
            seen = self.perceived_world()  # the cloud and octree this plan checked against
            if seen is not None:
                # What the planner planned against is shown by default, the true scene faint
                # beside it, so the user sees what the camera missed (issue 14, item 12).
                with self.client.atomic():
                    view.draw_perceived(*seen, visible=True)
                    c.show_perceived.value = True  # after drawing: the toggle only shows it
                    view.set_true_world_faint(True)
                    view.highlight_true_contact(out)
                if out.stats.get("true_world_valid") is False:
                    c.show_message(
                        "WARNING: this path is free in the perceived world but hits the true "
                        "scene" + _contact_text(out.stats.get("true_world_contact"))
                    )
        timing.status = out.status
        self.outcome = out
        if on_done is not None:
            on_done(out)
        return out

    def _draw_outcome(self, out: backend.Outcome, scene, params, reason: str = "button") -> None:
        c, view = self.controls, self.view
        with self.client.atomic():
            tries = int(out.stats.get("endpoint_tries", 1))
            live_tree.finish(view, out.tree, planner=out.planner, tries=tries)
            draw_ellipsoid = out.planner == "irrt" or isinstance(scene, PointScene)
            if out.goal is not None and draw_ellipsoid:
                view.draw_ellipsoid(out.start, out.goal, float(params.get("gamma", 0.5)))
            if out.goal is not None:
                view.draw_goals(out.goal[None, :])
            if out.shell is not None:
                view.draw_endpoint(out.oMcam_end, out.shell[0], out.shell[1], out.shell[2])
            view.draw_path("raw", out.path, RAW_PATH)
            view.draw_path("shortcut", out.shortcut_path, SHORTCUT_PATH)
            view.draw_path("smoothed", out.smoothed_path, SMOOTHED_PATH)
            if out.success and isinstance(scene, Scene):
                view.set_ghost(out.goal, ok=True)
            detail = ""
            if out.colliding_links:
                detail = "colliding: " + ", ".join(f"{a} / {b}" for a, b in out.colliding_links)
                at_goal = out.status == "goal_in_collision"
                q_bad = out.goal if at_goal else out.start
                view.set_ghost(q_bad if at_goal else None, ok=False)
                view.highlight_collision(
                    q_bad, out.colliding_links, on="ghost_bad" if at_goal else "robot"
                )
            elif out.status == "goal_unreachable":
                detail = "no camera pose in the X_end shell has a collision-free IK solution"
            elif out.status == "budget_exhausted":
                tries = out.stats.get("endpoint_tries", 1)
                detail = "the iteration budget ran out before the tree reached X_end" + (
                    f" (shared by {tries} X_end candidates)" if tries > 1 else ""
                )
            if out.world == "true":
                view.set_true_world_faint(False)
            if out.stats.get("true_world_valid") is False:
                detail = (detail + "; " if detail else "") + (
                    "WARNING: the path is free in the perceived world but hits the true scene"
                    + _contact_text(out.stats.get("true_world_contact"))
                )
            c.set_status(out.status, detail)
            cause = CAUSES.get(reason, reason)
            c.set_stats(
                [g for g in out.stats_groups() if g[0] != "run"],
                caption=f"**{out.status}**: {out.planner}, seed {out.seed}, {out.world} world "
                f"(started by {cause})",
            )
            self._add_run(out, cause)
            c.set_comparison(self.runs)

    def _add_run(self, out: backend.Outcome, cause: str) -> None:
        """A row of the runs table: what started the run, its planner, seed, changed options."""
        from workbench.server.controls import changed_options

        self.runs.append(
            {
                "n": len(self.runs) + 1,
                "cause": cause,
                "changed": changed_options(out.params),
                "planner": out.planner,
                "seed": out.seed,
                "status": out.status,
                "time_s": float(out.stats.get("planning_time_s", float("nan"))),
                "nodes": out.stats.get("tree_nodes", 0),
                "cost": float(out.stats.get("path_cost_rad", float("nan"))),
                "unit": out.cost_unit,
            }
        )

    # -- animate / servo / pick / record / demo -----------------------------------------------
    def animate(self) -> Job | None:
        """Play the smoothed, timed trajectory of the last plan on the playback timeline."""
        from workbench.server.playback import Timeline

        o = self.outcome
        if o is None or not o.success or not isinstance(self.scene, Scene):
            self.controls.show_message("nothing to animate: plan a path first")
            return None
        rows = o.trajectory
        if rows is None or len(rows) < 2:  # no timing (e.g. a single-point path)
            rows = np.column_stack([np.arange(len(o.smoothed_path)) / 30, o.smoothed_path])
        self.playback.load(Timeline.of([("plan", rows)]))
        return self.playback.play()

    # -- A/B comparison ---------------------------------------------------------------------
    def compare_ab(self) -> Job | None:
        """Run planners A and B on the same scene and seed with the panel's options; both
        smoothed paths overlaid in their own colours, their statistics side by side."""
        c = self.controls
        a, b = c.planner_a.value, c.planner_b.value
        seed, world = int(c.seed.value), c.world.value
        requests = []
        for name in (a, b):
            params = c.params(planner=name)
            if isinstance(self.scene, Scene):
                params["orientation"] = c.endpoint_mode.value
            try:
                backend.validate_params(
                    name, {k: v for k, v in params.items() if k != "orientation"}
                )
            except ValueError as exc:
                c.show_message(f"not compared: {name}: {exc}")
                return None
            requests.append((name, params))
        scene = self.scene

        def work(token: CancelToken) -> None:
            self.playback.clear()
            with self.client.atomic():
                self.view.clear_plan()
                self.view.set_ghost(None)
                if self.servo is not None:
                    self.servo.set_visible(False)
            outs = []
            for k, (name, params) in enumerate(requests):
                c.set_status("comparing", f"{'AB'[k]}: {name}, seed {seed}")
                c.progress.value = 50.0 * k
                outs.append(
                    backend.run_plan(scene, planner=name, seed=seed, world=world, params=params)
                )
                if token.cancelled:
                    return
            self.ab = outs
            for k, out in enumerate(outs):
                self._add_run(out, f"A/B {'AB'[k]}")
            with self.client.atomic():
                c.set_comparison(self.runs)
                self.view.draw_ab(
                    f"A: {a}", outs[0].smoothed_path, f"B: {b}", outs[1].smoothed_path
                )
                c.set_ab_table(outs[0].stats_rows(), outs[1].stats_rows())
                c.set_status("compared", f"A {a}: {outs[0].status}, B {b}: {outs[1].status}")

        return self.jobs.submit(work, label="compare")

    def run_servo(self) -> Job | None:
        from workbench.server import servo_view

        return servo_view.start(self)

    def run_pick(self) -> Job | None:
        from workbench.server import servo_view

        return servo_view.start_pick(self)

    def record(self) -> Job | None:
        from workbench.server import recording

        return recording.start(self, file_name=f"{_slug(self.scene.name or 'run')}.viser")

    def demo(self) -> Job | None:
        from workbench.server import tour

        return tour.start(self)


class Workbench:
    """The viser server with a session per client. `serve()` blocks; tests use it in-process."""

    def __init__(
        self,
        *,
        host: str = "127.0.0.1",
        port: int = 8080,
        scene: Scene | PointScene | None = None,
        demo: bool = False,
        out_dir: str | Path | None = None,
        allow_origins: Sequence[str] = (),
    ) -> None:
        """Raises PortInUse (workbench.server.ports) when `port` is taken (0: any free port),
        ValueError for a malformed `allow_origins` entry (see workbench.server.origin)."""
        from workbench.perception.camera import render_serially
        from workbench.server import origin, ports

        # The page's browser and viser's image encoding share the cores with the servo, and a
        # frame split over numba's threads waits for the slower one: the demo's servo took
        # 8.6 s of wall time for its 7.2 s approach, behind real time; cast serially, 3.4 s,
        # ahead throughout (scripts/servo_latency.py, round 6).
        render_serially()
        self.scene = scene if scene is not None else default_scene()
        # Save scene / Export / Record write here (and send a download): a place the user
        # can find on the server's machine, named in the page.
        self.out_dir = Path(out_dir if out_dir is not None else "workbench-output").resolve()
        self.demo_on_connect = demo
        self.origin_policy = origin.OriginPolicy.of(host, allow_origins)
        ports.check_free(host, port)
        with origin.checking(self.origin_policy):
            self.server = viser.ViserServer(host=host, port=port, label="VS-IRRT workbench")
        if port and self.server.get_port() != port:  # taken between the check and the bind
            self.server.stop()
            raise ports.in_use(host, port)
        self.server.gui.configure_theme(control_width="large")
        self.sessions: dict[int, Session] = {}
        self._lock = threading.Lock()
        self._cv = threading.Condition(self._lock)
        from workbench.server.inputs import quiet_loop_errors

        self.server.on_client_connect(quiet_loop_errors)
        self.server.on_client_connect(self._connect)
        self.server.on_client_disconnect(self._disconnect)
        from workbench.server.warm import start_warm_up

        start_warm_up()  # while the page loads: the user's first plan is not the process's

    @property
    def url(self) -> str:
        return f"http://{self.server.get_host()}:{self.server.get_port()}"

    def _connect(self, client: viser.ClientHandle) -> None:
        session = Session(self, client, self.scene)
        with self._cv:
            self.sessions[client.client_id] = session
            self._cv.notify_all()
        from workbench.server.notices import hide_software_webgl_notice

        hide_software_webgl_notice(client)
        from workbench.server import servo_view

        servo_view.prepare(session)
        if self.demo_on_connect:
            session.demo()

    def _disconnect(self, client: viser.ClientHandle) -> None:
        with self._cv:
            session = self.sessions.pop(client.client_id, None)
        if session is not None:
            session.close()

    def wait_for_sessions(self, n: int, timeout: float = 60.0) -> list[Session]:
        """Block until at least n clients are connected; their sessions in connection order."""
        with self._cv:
            ok = self._cv.wait_for(lambda: len(self.sessions) >= n, timeout)
            if not ok:
                raise TimeoutError(f"{len(self.sessions)} of {n} clients connected")
            return [self.sessions[k] for k in sorted(self.sessions)]

    def stop(self) -> None:
        for s in list(self.sessions.values()):
            s.close()
        self.server.stop()
