"""Sessions driven through viser's own websocket protocol, without a browser: a stub client
makes the handshake (one camera message, as the page sends) and presses buttons with the same
`GuiUpdateMessage` the page sends. What is checked is the server-side state (files written,
scene nodes, the playback position), computed independently where it can be."""

from __future__ import annotations

import json
import socket
import threading
import time

import msgspec
import numpy as np
import pytest
import viser
import zstandard
from websockets.sync.client import connect

from workbench.scene import load_scene, random_scene
from workbench.server import Workbench

WAIT_S = 120.0


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class StubClient:
    """A viser client that speaks the protocol and keeps the messages it received (each frame:
    8-byte sizes, zstd-compressed msgpack `{"messages": [...]}`, raw buffers)."""

    def __init__(self, port: int) -> None:
        self.ws = connect(
            f"ws://127.0.0.1:{port}",
            subprotocols=[f"viser-v{viser.__version__}"],
            max_size=None,
        )
        self.messages: list[dict] = []
        self.ws.send(
            msgspec.msgpack.encode(
                {
                    "type": "ViewerCameraMessage",
                    "wxyz": (1.0, 0.0, 0.0, 0.0),
                    "position": (1.0, -1.0, 1.0),
                    "fov": 1.0,
                    "near": 0.01,
                    "far": 100.0,
                    "image_height": 600,
                    "image_width": 800,
                    "look_at": (0.0, 0.0, 0.0),
                    "up_direction": (0.0, 0.0, 1.0),
                }
            )
        )
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        unzip = zstandard.ZstdDecompressor()
        try:
            while True:
                frame = self.ws.recv()
                size = int.from_bytes(frame[:8], "little")
                packed = int.from_bytes(frame[8:16], "little")
                inner = unzip.decompress(frame[16 : 16 + packed], max_output_size=size)
                self.messages += msgspec.msgpack.decode(inner)["messages"]
        except Exception:  # the connection closed
            return

    def set(self, handle, value) -> None:
        """What the page sends when the user changes a control (or presses a button)."""
        self.ws.send(
            msgspec.msgpack.encode(
                {"type": "GuiUpdateMessage", "uuid": handle._impl.uuid, "updates": {"value": value}}
            )
        )

    def click(self, button) -> None:
        self.set(button, True)

    def downloads(self) -> list[str]:
        """File names the server sent for download."""
        return [
            m["filename"] for m in list(self.messages) if m["type"] == "FileTransferStartDownload"
        ]

    def close(self) -> None:
        self.ws.close()


def wait_until(predicate, timeout: float = WAIT_S) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.05)
    return bool(predicate())


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    wb = Workbench(host="127.0.0.1", port=_free_port(), out_dir=tmp_path_factory.mktemp("out"))
    yield wb
    wb.stop()


@pytest.fixture
def tab(app):
    """(stub client, its session) on the demo scene."""
    before = set(app.sessions)
    client = StubClient(app.server.get_port())
    assert wait_until(lambda: set(app.sessions) - before)
    (cid,) = set(app.sessions) - before
    session = app.sessions[cid]
    yield client, session
    client.close()


def _press(client, session, button, label: str):
    """Press a button through the protocol and wait for the job it starts (by its label)."""
    n = len(session.jobs.history)
    client.click(button)
    assert wait_until(lambda: any(j.label == label for j in session.jobs.history[n:]))
    job = next(j for j in session.jobs.history[n:] if j.label == label)
    assert job.wait(WAIT_S)
    return job


def _planned(session, **panel):
    for key, value in panel.items():
        getattr(session.controls, key).value = value
    job = session.request_plan("test")
    assert job is not None and job.wait(WAIT_S)
    assert session.jobs.wait_idle(WAIT_S)
    return session.outcome


def test_a_page_connecting_gets_its_camera_panel_built_and_hidden(tab):
    # built at connection so the first Servo's frame need not wait for its charts; it shows
    # with the first frame
    _, session = tab
    assert wait_until(lambda: session.servo is not None)
    assert session.servo.panel.visible is False
    assert session.servo.image_frames == 0


def test_animate_plays_the_timed_trajectory_to_its_last_configuration(tab):
    client, session = tab
    out = _planned(session)
    assert out.status == "success"
    session.playback.speed.value = "4x"
    _press(client, session, session.controls.buttons["Animate"], "play")
    tl = session.playback.timeline
    assert np.allclose(tl.q, out.trajectory[:, 1:])
    assert session.playback.index == len(tl) - 1
    assert np.allclose(session.view.q, out.smoothed_path[-1])
    assert session.controls.status.content.startswith("status: played")


def test_pause_stops_playback_part_way_and_step_moves_one_frame(tab):
    client, session = tab
    _planned(session)
    session.playback.speed.value = "0.25x"
    session.animate()
    assert wait_until(lambda: session.playback.index > 0)
    client.click(session.playback.pause_button)
    assert session.jobs.wait_idle(WAIT_S)
    k = session.playback.index
    assert 0 < k < len(session.playback.timeline) - 1
    client.click(session.playback.step_button)
    assert wait_until(lambda: session.playback.index == k + 1)
    assert np.allclose(session.view.q, session.playback.timeline.q[k + 1])


def test_scrubbing_the_timeline_poses_the_arm_at_that_frame(tab):
    client, session = tab
    _planned(session)
    session.animate()
    session.playback.pause()
    assert session.jobs.wait_idle(WAIT_S)
    client.set(session.playback.slider, 3)
    assert wait_until(lambda: session.playback.index == 3)
    assert np.allclose(session.view.q, session.playback.timeline.q[3])


def test_save_scene_writes_a_file_that_loads_back_and_sends_it(tab, app):
    client, session = tab
    client.click(session.controls.buttons["Save scene"])
    assert wait_until(lambda: session.exported)
    (path,) = session.exported
    assert path.parent == app.out_dir
    assert load_scene(path) == session.scene
    assert str(path) in session.controls.message.content
    assert wait_until(lambda: path.name in client.downloads())


def test_export_writes_the_result_json_and_the_paths_csv(tab):
    client, session = tab
    out = _planned(session)
    client.click(session.controls.buttons["Export"])
    assert wait_until(lambda: len(session.exported) == 4)
    result, csv_path = session.exported[:2]
    doc = json.loads(result.read_text())
    assert doc["format"] == "vsirrt-result/1" and doc["status"] == "success"
    assert np.allclose(doc["smoothed_path"], out.smoothed_path)
    rows = csv_path.read_text().splitlines()
    assert rows[0].startswith("stage,index,x0")
    n = len(out.path) + len(out.shortcut_path) + len(out.smoothed_path)
    assert len(rows) == 1 + n


def test_export_includes_the_tree_and_the_timed_trajectory(tab):
    client, session = tab
    out = _planned(session)
    client.click(session.controls.buttons["Export"])
    assert wait_until(lambda: len(session.exported) == 4)
    result, _, traj_csv, traj_json = session.exported
    tree = json.loads(result.read_text())["tree"]
    assert np.allclose(tree["nodes"], out.tree.nodes)
    assert tree["parent"] == out.tree.parents.tolist()
    assert tree["tree_id"] == out.tree.tree_ids.tolist()
    assert len(tree["collided"]) == len(out.tree.collided)
    assert traj_csv.name.endswith("-trajectory.csv") and traj_json.name.endswith("-trajectory.json")
    points = json.loads(traj_json.read_text())["points"]
    assert np.allclose([p["positions"] for p in points][-1], out.trajectory[-1, 1:])
    assert len(traj_csv.read_text().splitlines()) == 1 + len(points)
    for path in session.exported:
        assert path.name in session.controls.message.content


def test_random_scene_button_loads_the_scene_seeds_scene_and_advances_it(tab):
    client, session = tab
    session.controls.seed.value = 7  # the planner's seed plays no part
    session.controls.scene_seed.value = 3
    _press(client, session, session.controls.buttons["Random scene"], "random scene")
    assert session.scene == random_scene(3)
    assert session.controls.scene_seed.value == 4
    _press(client, session, session.controls.buttons["Random scene"], "random scene")
    assert session.scene == random_scene(4)


def test_compare_ab_overlays_both_paths_and_tabulates_both_runs(tab):
    client, session = tab
    session.controls.planner_a.value = "rrt-connect"
    session.controls.planner_b.value = "irrt"
    _press(client, session, session.controls.buttons["Compare A/B"], "compare")
    a, b = session.ab
    assert (a.planner, b.planner, a.seed) == ("rrt-connect", "irrt", b.seed)
    for key in ("ab_a", "ab_b"):
        assert len(session.view.handles[key].points) > 0
    colors = {tuple(session.view.handles[k].colors.reshape(-1, 3)[0]) for k in ("ab_a", "ab_b")}
    assert len(colors) == 2
    table = session.controls.ab_table.content
    assert "| planner | rrt-connect | irrt |" in table


def _octomap_cells(points: np.ndarray, voxel: float) -> int:
    """Occupied leaves of an octree over points: distinct floor(p / voxel) cells (octomap's
    keys are cells of the resolution grid)."""
    return len(np.unique(np.floor(points / voxel).astype(np.int64), axis=0))


def test_perceived_checkbox_draws_the_octree_coloured_by_height_and_its_cloud(tab):
    client, session = tab
    n = len(session.jobs.history)
    client.set(session.controls.show_perceived, True)
    assert wait_until(lambda: len(session.jobs.history) > n)
    assert session.jobs.history[n].wait(WAIT_S)
    from workbench.server.backend import perceived_points

    points = perceived_points(session.scene, int(session.controls.seed.value))
    octree, cloud = session.view.handles["octree"], session.view.handles["cloud"]
    assert len(cloud.points) == len(points)
    pos = np.asarray(octree.batched_positions)
    assert len(pos) == _octomap_cells(points, 0.02)
    colors = np.asarray(octree.batched_colors)
    low, high = colors[np.argmin(pos[:, 2])], colors[np.argmax(pos[:, 2])]
    assert low[2] > low[0] and high[0] > high[2]  # blue at the bottom, red at the top
    client.set(session.controls.show_perceived, False)
    assert wait_until(lambda: not octree.visible and not cloud.visible)


def test_a_perceived_world_plan_checks_against_the_drawn_octree(tab):
    _client, session = tab
    out = _planned(session, world="perceived")
    assert out.result.world_kind == "perceived"
    (octree,) = [o for o in out.result.world.obstacles if o.name == "octree"]
    drawn = np.asarray(session.view.handles["octree"].batched_positions)
    assert len(octree.geometry.toBoxes()) == len(drawn)


def _colliding_start(session) -> np.ndarray:
    """A start configuration with the upper arm folded down into the ground, found by
    checking a few shoulder angles with the session's own collision world."""
    from workbench.world import ArmWorld

    world = ArmWorld.from_scene(session.scene)
    q = np.asarray(session.scene.robot.start, float).copy()
    for shoulder in np.radians([60, 75, 90, 105, 120]):
        q[1] = shoulder
        if any(b.startswith("boxes") for _a, b in world.colliding_links(q)):
            return q
    pytest.fail("no shoulder angle puts the arm into the ground")


def test_a_start_in_collision_names_the_pair_and_paints_those_links(tab):
    _client, session = tab
    q = _colliding_start(session)
    session.controls.set_start_configuration(q)
    out = _planned(session)
    assert out.status == "start_in_collision"
    link, obstacle = out.colliding_links[0]
    assert f"{link} / {obstacle}" in session.controls.status.content
    view = session.view
    assert view.handles["collision_label"] is not None
    shown = {m.name.rsplit("/", 1)[-1] for m in view.collide._meshes if m.visible}
    assert any(name.startswith(link) for name in shown)
    assert view.handles["collide_root"].visible
    links = {a for a, _b in out.colliding_links}
    hidden = {
        m.name.rsplit("/", 1)[-1].rsplit("_", 1)[0] for m in view.urdf._meshes if not m.visible
    }
    assert hidden == links & {
        m.name.rsplit("/", 1)[-1].rsplit("_", 1)[0] for m in view.urdf._meshes
    }


def _small_camera(scene):
    """The scene with a 160 x 120 camera of the same field of view (cheap ray-cast frames)."""
    from dataclasses import replace

    from workbench.scene.model import Camera

    c = scene.intrinsics
    k = 160 / c.width
    cam = Camera(
        width=160,
        height=120,
        fx=c.fx * k,
        fy=c.fy * k,
        cx=c.cx * k,
        cy=c.cy * k,
        d_min=c.d_min,
        d_max=c.d_max,
    )
    return replace(scene, camera=cam)


def _read_viser_file(data: bytes) -> dict:
    """Decode a .viser recording: 8-byte size, then zstd of (8-byte msgpack length, msgpack
    `{durationSeconds, messages: [(t, message)], viserVersion, ...}`, raw buffers)."""
    size = int.from_bytes(data[:8], "little")
    inner = zstandard.ZstdDecompressor().decompress(data[8:], max_output_size=size)
    n = int.from_bytes(inner[:8], "little")
    return msgspec.msgpack.decode(inner[8 : 8 + n])


def test_record_writes_a_replay_of_the_plan_and_the_servo(tmp_path):
    from workbench.server.app import default_scene

    wb = Workbench(
        host="127.0.0.1",
        port=_free_port(),
        scene=_small_camera(default_scene()),
        out_dir=tmp_path,
    )
    client = StubClient(wb.server.get_port())
    try:
        (session,) = wb.wait_for_sessions(1)
        _press(client, session, session.controls.buttons["Record"], "record")
        (path,) = session.exported
        assert path.suffix == ".viser" and path.parent == tmp_path
        assert wait_until(lambda: path.name in client.downloads())
        doc = _read_viser_file(path.read_bytes())
        assert doc["viserVersion"] == viser.__version__ and doc["durationSeconds"] > 1.0
        names = {m.get("name") for _t, m in doc["messages"]}
        assert {"/plan/smoothed", "/plan/camera_trail", "/robot"} <= names
    finally:
        client.close()
        wb.stop()


def test_colliding_pairs_are_named_once_each(tab):
    _client, session = tab
    session.controls.set_start_configuration(_colliding_start(session))
    out = _planned(session)
    assert len(out.colliding_links) == len(set(out.colliding_links)) > 0


@pytest.mark.parametrize(
    "params, named",
    [
        ({"gamma": 0.0}, "gamma"),
        ({"endpoint_tries": 0}, "endpoint_tries"),
        ({"fov": "wide"}, "fov"),
    ],
)
def test_every_option_group_is_validated_before_planning(params, named):
    from workbench.server.backend import validate_params

    with pytest.raises(ValueError, match=named):
        validate_params("irrt", params)


def test_try_straight_motion_first_returns_the_free_straight_motion(tab):
    _client, session = tab
    # on the demo scene, seed 4's X_end is reachable in a straight line (checked here; seed 2's
    # was under coal, but the kernel's spheres do not certify that motion)
    out = _planned(session, seed=4, try_direct=True)
    assert out.status == "success"
    assert out.result.world.is_motion_valid(out.start, out.goal)
    np.testing.assert_array_equal(out.path, np.stack([out.start, out.goal]))
    assert out.stats["samples"] == 0
    session.controls.try_direct.value = False


def test_save_scene_with_a_300_character_name_writes_a_short_file_name(tab, app):
    # issue 12: the name became the file name and raised OSError (name too long), unseen
    from dataclasses import replace

    client, session = tab
    long_name = "orchard " * 37 + "end"  # 299 characters
    session.set_scene(replace(session.scene, name=long_name))
    assert session.jobs.wait_idle(WAIT_S)
    client.click(session.controls.buttons["Save scene"])
    assert wait_until(lambda: session.exported)
    (path,) = session.exported
    assert len(path.name) <= 105 and path.name.endswith(".json")
    assert load_scene(path).name == long_name


def test_save_scene_onto_a_fifo_shows_the_error_and_keeps_the_fifo(tab, app):
    import os
    import stat
    from dataclasses import replace

    client, session = tab
    session.set_scene(replace(session.scene, name="fifo-target"))
    assert session.jobs.wait_idle(WAIT_S)
    fifo = app.out_dir / "fifo-target.json"
    os.mkfifo(fifo)
    session.exported = []
    client.click(session.controls.buttons["Save scene"])
    assert wait_until(lambda: "could not save" in session.controls.message.content)
    assert "FIFO" in session.controls.message.content
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and session.exported == []


def test_a_perceived_world_plan_shows_its_voxels_and_the_true_scene_faint(tab):
    _client, session = tab
    out = _planned(session, world="perceived")
    assert out.world == "perceived"
    view = session.view
    assert view.handles["octree"].visible and session.controls.show_perceived.value
    assert view.handles["branches"].opacity < 1.0
    _planned(session, world="true")
    assert view.handles["branches"].opacity is None  # opaque again


def test_a_true_world_contact_paints_that_link_on_the_path(tab):
    _client, session = tab
    out = _planned(session)
    assert out.success
    # a report as issue 12's `stats` carry it (the page codes against the field names)
    out.stats["true_world_valid"] = False
    out.stats["true_world_contact"] = {"link": "forearm_link", "obstacle": "branch 0", "t": 0.5}
    links = session.view.highlight_true_contact(out)
    assert links == ["forearm_link"]
    label = session.view.handles["collision_label"].text
    assert label == "first true-scene contact: forearm_link / branch 0"
    out.stats["true_world_contact"] = None  # unknown: nothing drawn
    assert session.view.highlight_true_contact(out) == []


def test_a_refused_drag_end_clears_the_red_ghost_and_says_the_fruit_went_back(tab):
    _client, session = tab
    out = _planned(session)
    assert out.success
    other = session.scene.fruits[0]
    before = session.scene.target.center
    assert session.move_target(tuple(other.center), final=True) is None  # inside a fruit
    view = session.view
    assert not view.handles["ghost_bad_root"].visible
    assert view.handles["ghost_root"].visible  # the last plan's X_end again
    assert "back where it was" in session.controls.message.content
    assert session.scene.target.center == before


def test_runs_are_labelled_with_their_cause_and_changed_options(tab):
    _client, session = tab
    _planned(session, seed=1)
    session.controls.sliders["gamma"].value = 0.3
    _planned(session)
    session.controls.sliders["gamma"].value = 0.5
    rows = session.controls.compare.content.splitlines()[-2:]
    assert "test: irrt, seed 1 |" in rows[0]
    assert "test: irrt, seed 1, gamma 0.3 |" in rows[1]
