"""Replays (.viser files) of a planning and servo run, for teaching: they play in viser's
single-file client without a planning server; `workbench replay FILE.viser` serves that client
and the file and prints the URL (`workbench.server.replay`).

viser's serializer records the server-wide scene, while workbench tabs draw into their own
client scope; so a recording draws the run again on a private loopback server of its own with
the same `SceneView`, spacing the updates with `insert_sleep` (the tree grows, the paths appear,
the arm follows the smoothed path, then servos).
"""

from __future__ import annotations

import contextlib
import io
import logging
import socket
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from workbench.progress import ProgressCallback, RunProgress, report
from workbench.scene.model import PointScene, Scene
from workbench.server import backend, live_tree
from workbench.server.scene_view import RAW_PATH, SHORTCUT_PATH, SMOOTHED_PATH, SceneView

log = logging.getLogger(__name__)

FRAME_S = 1 / 30


@dataclass(frozen=True)
class Recording:
    """What was recorded: the run's status, the servo's status (None if not servoed), the
    file's size in bytes."""

    status: str
    servo_status: str | None
    nbytes: int


@contextlib.contextmanager
def _quiet():
    """Swallow what viser prints to stdout (its "viser" URL banner and "Server stopped") for
    the private recording server: the user never connects to it, so its URL only misleads."""
    with contextlib.redirect_stdout(io.StringIO()):
        yield


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def record_bytes(
    scene: Scene | PointScene,
    *,
    planner: str = "irrt",
    seed: int = 1,
    world: str = "true",
    params: dict[str, Any] | None = None,
    servo: bool = True,
    progress: ProgressCallback | None = None,
) -> tuple[bytes, Recording]:
    """Plan (and servo, for arm scenes) while recording; the .viser bytes and a summary.
    `progress` (workbench.progress) hears the phases (plan, execute, servo with its frames,
    done); returning False stops the recording with `Cancelled`."""
    import viser

    params = dict(params or {})
    backend.validate_params(planner, {k: v for k, v in params.items() if k != "orientation"})
    with _quiet():  # viser prints a banner for every server, even with verbose=False
        server = viser.ViserServer(host="127.0.0.1", port=_free_port(), verbose=False)
    try:
        view = SceneView(server)
        view.show_scene(scene)
        ser = server.get_scene_serializer()
        ser.insert_sleep(1.0)

        report(progress, RunProgress("plan", 0.0))

        def planned(p) -> bool:
            live_tree.stream(view, p, force=True)
            ser.insert_sleep(0.1)
            report(progress, RunProgress("plan", 0.05))
            return True

        out = backend.run_plan(
            scene,
            planner=planner,
            seed=seed,
            world=world,
            params=params,
            callback=planned,
            callback_every=100,
        )
        tries = int(out.stats.get("endpoint_tries", 1))
        live_tree.finish(view, out.tree, planner=out.planner, tries=tries)
        if out.goal is not None:
            view.draw_ellipsoid(out.start, out.goal, float(params.get("gamma", 0.5)))
        if out.shell is not None:
            view.draw_endpoint(out.oMcam_end, *out.shell)
        ser.insert_sleep(0.5)
        for key, path, color in (
            ("raw", out.path, RAW_PATH),
            ("shortcut", out.shortcut_path, SHORTCUT_PATH),
            ("smoothed", out.smoothed_path, SMOOTHED_PATH),
        ):
            view.draw_path(key, path, color)
            ser.insert_sleep(0.7)
        servo_status = None
        if out.success and isinstance(scene, Scene):
            report(progress, RunProgress("execute", 0.25))
            for q in out.smoothed_path:
                view.set_robot(q)
                ser.insert_sleep(FRAME_S)
            if servo:
                report(progress, RunProgress("servo", 0.3))
                servo_status = _record_servo(view, ser, scene, out, seed, progress)
        ser.insert_sleep(2.0)
        data = ser.serialize()
        report(progress, RunProgress("done", 1.0, 0.0))
    finally:
        with _quiet():
            server.stop()
    return data, Recording(out.status, servo_status, len(data))


def _record_servo(view: SceneView, ser, scene: Scene, out, seed: int, progress=None) -> str:
    from workbench.servo.loop import servo
    from workbench.world import ArmWorld

    world = ArmWorld.from_scene(scene, include_target=False)
    assert view.robot is not None

    def frame(event: RunProgress) -> bool:  # servo frames fill 0.3-0.95 of the recording
        report(progress, RunProgress("servo", 0.3 + 0.65 * event.fraction, event.eta_s))
        return True

    res = servo(
        view.robot.copy(),
        scene,
        np.asarray(out.goal, float),
        is_valid=world.is_state_valid,
        rng=np.random.default_rng(seed),
        progress=None if progress is None else frame,
    )
    qs = np.asarray(res.history.q, float)
    t = np.asarray(res.history.t, float)
    for k, q in enumerate(qs):
        view.set_robot(q)
        ser.insert_sleep(float(t[k + 1] - t[k]) if k + 1 < len(t) else FRAME_S)
    view.draw_camera_path(qs)
    return res.status.value


def record_file(scene: Scene | PointScene, path: str | Path, **kw: Any) -> Recording:
    from workbench.fileio import write_bytes

    data, summary = record_bytes(scene, **kw)
    write_bytes(path, data, "--out")
    return summary


def start(session, file_name: str):
    """The `Record` button: record the session's scene with its current options, write the
    .viser file `file_name` to the output directory and send it to the browser as a download.
    The session is passed in (this module imports nothing of `workbench.server.app`)."""
    scene = session.scene
    planner, seed, world, params = session.current_request()

    def work(token) -> None:
        session.controls.set_status("recording", "planning and servoing into a .viser replay")
        try:
            data, rec = record_bytes(scene, planner=planner, seed=seed, world=world, params=params)
        except ValueError as exc:
            session.controls.show_message(f"not recorded: {exc}")
            session.controls.set_status("invalid_input")
            return
        if token.cancelled:
            return
        written = session._write_out([(file_name, data)])
        if not written:
            return  # _write_out said why
        (path,) = written
        session.controls.show_message(
            f"recorded {path} ({rec.nbytes / 1e6:.1f} MB, also sent as a download); play it "
            f"with: workbench replay {path}"
        )
        session.controls.set_status(rec.status)

    return session.jobs.submit(work, label="record")
