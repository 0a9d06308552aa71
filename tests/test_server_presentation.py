"""How the page presents itself, without a browser: framing, the legend, the exact start, the
stats' units, the replay server, quiet recordings, the true-world contact, the CLI's smaller
messages (issue 14). Expected values are worked out by hand or from geometry."""

from __future__ import annotations

import math
import socket
import urllib.error
import urllib.request
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from workbench.server.framing import VERTICAL_FOV_RAD, frame_points


@pytest.fixture(scope="module")
def server():
    import viser

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    srv = viser.ViserServer(host="127.0.0.1", port=port, verbose=False)
    yield srv
    srv.stop()


# -- framing -----------------------------------------------------------------------------------

coords = st.floats(-1.0, 1.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(coords, coords, coords), min_size=2, max_size=12),
    st.tuples(coords, coords),
)
def test_every_framed_point_is_inside_the_view(points, target_xy):
    # The canvas is wider than tall (1600 x 1000 less the 330 px results panel: aspect 1.27);
    # the look-at is shifted right of the points' centre for the panel over the canvas.
    pts = np.array(points)
    pos, look = frame_points(pts, np.zeros(3), np.array([*target_xy, 0.3]))
    f = (look - pos) / np.linalg.norm(look - pos)
    r = np.cross(f, (0, 0, 1.0))
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    t = math.tan(VERTICAL_FOV_RAD / 2)
    for p in pts:
        x, y, z = (p - pos) @ r, (p - pos) @ u, (p - pos) @ f
        assert z > 0 and abs(y / z) < t and abs(x / z) < 1.25 * t


def test_the_camera_looks_from_the_side_of_the_base_to_target_line():
    # base at the origin, target along +x: the side is +y; 30 degrees up, 30 towards the base.
    pts = np.array([[0.0, 0, 0], [1.0, 0, 0.5]])
    pos, look = frame_points(pts, np.zeros(3), np.array([1.0, 0, 0.5]))
    d = (pos - look) / np.linalg.norm(pos - look)
    assert d[2] == pytest.approx(math.sin(math.radians(30)), abs=1e-9)
    assert d[1] > 0.6 and d[0] < 0  # mostly from the side, a little from the base's end


# -- the view --------------------------------------------------------------------------------


def test_a_scene_change_removes_nodes_without_already_removed_warnings(server):
    from workbench.scene import random_scene
    from workbench.server.scene_view import SceneView

    view = SceneView(server)
    view.show_scene(random_scene(1))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        view.show_scene(random_scene(2))
        view.clear()
    assert [str(w.message) for w in caught if "already removed" in str(w.message)] == []


def test_the_legend_names_every_colour_the_view_draws():
    from workbench.server import palette

    html = palette.legend_html()
    for rgb, text, _shape in palette.LEGEND:
        assert text in html and "rgb({}, {}, {})".format(*rgb) in html
    drawn = {palette.TARGET, palette.FRUIT, palette.BRANCH, palette.LEAF, palette.START_TREE}
    drawn |= {palette.COLLIDED, palette.RAW_PATH, palette.SHORTCUT_PATH, palette.SMOOTHED_PATH}
    drawn |= {palette.ELLIPSOID, palette.SHELL_MIN, palette.GHOST, palette.CAMERA_PATH}
    assert drawn <= {rgb for rgb, _t, _s in palette.LEGEND}


def test_target_and_fruit_match_the_camera_images_colours():
    from workbench.perception.camera import RenderOptions
    from workbench.server import palette

    opt = RenderOptions()
    assert palette.TARGET == tuple(reversed(opt.target_bgr))  # BGR -> RGB
    assert palette.FRUIT == tuple(reversed(opt.fruit_bgr))


def test_the_shell_rings_lie_at_r_min_and_r_max_around_the_fruit(server):
    from workbench.scene import random_scene
    from workbench.server.scene_view import SceneView

    view = SceneView(server)
    view.show_scene(random_scene(1))
    c = np.array([0.3, 0.1, 0.4])
    view.draw_endpoint(None, c, 0.2, 0.31)
    r = np.linalg.norm(np.asarray(view.handles["shell"].points, float) - c, axis=2)
    assert set(np.round(r.ravel(), 6)) == {0.2, 0.31}
    assert "R_min 0.20 m, R_max 0.31 m" in view.handles["shell_label"].text
    view.set_overlay_visible("shell", False)
    assert not view.handles["shell"].visible and not view.handles["shell_label"].visible
    view.draw_endpoint(None, c, 0.2, 0.31)  # hidden stays hidden for the next run
    assert not view.handles["shell"].visible
    view.clear()


def test_the_ellipsoid_outline_has_the_focal_sum_of_eq_1():
    from workbench.server.view_shapes import ellipse_section

    f0, f1, gamma = np.array([0.0, 0, 0]), np.array([0.4, 0.2, 0.1]), 0.5
    a = np.linalg.norm(f1 - f0) / 2 * math.sqrt(1 + gamma**2)
    for up in ((0, 0, 1), None):
        p = ellipse_section(f0, f1, gamma, up)[:, 0]
        s = np.linalg.norm(p - f0, axis=1) + np.linalg.norm(p - f1, axis=1)
        assert np.allclose(s, 2 * a)


# -- controls ------------------------------------------------------------------------------


def test_the_start_is_kept_exactly_until_a_slider_moves(server):
    from workbench.server.controls import Controls

    c = Controls(server.gui)
    q = np.array([0.7429, -1.234567, 2.0000001, -0.3, 1.5707963, 0.1])
    c.set_start_configuration(q)
    assert [s.value for s in c.joints] == [round(math.degrees(v), 1) for v in q]
    assert np.array_equal(c.start_configuration(), q)
    c.joints[1].value = -60.0
    got = c.start_configuration()
    assert got[1] == math.radians(-60.0)
    assert np.array_equal(np.delete(got, 1), np.delete(q, 1))


def test_changed_options_names_only_what_differs_from_the_defaults():
    from workbench.server.controls import changed_options

    params = {"gamma": 0.2, "lambda": 1.25, "shortcut": False, "max_iterations": 20000}
    assert changed_options(params) == "gamma 0.2, shortcut False"


def test_every_time_and_cost_in_the_stats_has_its_unit():
    from workbench.server.backend import Outcome

    out = Outcome(
        status="success",
        planner="irrt",
        seed=1,
        params={},
        start=np.zeros(6),
        goal=np.ones(6),
        path=np.zeros((5, 6)),
        shortcut_path=np.zeros((3, 6)),
        smoothed_path=np.zeros((40, 6)),
        stats={
            "planning_time_s": 0.0123,
            "smoothing_time_s": 0.002,
            "raw_path_cost_rad": 11.5,
            "shortcut_path_cost_rad": 9.5,
            "path_cost_rad": 9.4,
            "true_world_valid": False,
            "true_world_contact": {"link": "forearm_link", "obstacle": "branch 2", "t": 1.5},
        },
        tree=None,
    )
    groups = dict(out.stats_groups())
    assert groups["time"] == {"planning (ms)": pytest.approx(12.3), "smoothing (ms)": 2.0}
    assert groups["path"]["raw cost (rad)"] == 11.5 and groups["path"]["raw nodes"] == 5
    assert groups["path"]["shortcut nodes"] == 3
    assert groups["checks"]["valid in the true scene"] is False
    assert "forearm_link / branch 2" in groups["checks"]["first true contact"]


def test_the_contact_configuration_is_the_reports_q_or_its_path_length_fraction():
    from types import SimpleNamespace

    from workbench.server.scene_view import contact_configuration

    # t is the fraction of the summed |dq| length (workbench.true_world): the path below has
    # segments of L1 length 6 and 18, so t = 0.5 (12 of 24) lies a third into the second one.
    path = np.array([[0.0] * 6, [1.0] * 6, [4.0] * 6])
    out = SimpleNamespace(smoothed_path=path)
    assert np.allclose(contact_configuration(out, {"t": 0.5}), 2.0)
    assert np.allclose(contact_configuration(out, {"t": 0.25}), 1.0)
    q = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    assert np.allclose(contact_configuration(out, {"t": 0.5, "q": q}), q)  # its own q first
    assert contact_configuration(out, {"t": "soon"}) is None
    assert contact_configuration(out, {"t": 7.0}) is None


# -- replay and record -----------------------------------------------------------------------


def test_replay_serves_the_client_page_and_the_recording(tmp_path):
    from workbench.server.replay import client_html, make_server

    rec = tmp_path / "my run.viser"
    rec.write_bytes(b"\x00\x01recorded bytes")
    srv = make_server(rec).serve_in_background()
    try:
        assert "?playbackPath=/my%20run.viser" in srv.url
        base = srv.url.split("?")[0]
        with urllib.request.urlopen(base) as r:
            assert r.read() == client_html().read_bytes()
        with urllib.request.urlopen(base + "my%20run.viser") as r:
            assert r.read() == rec.read_bytes()
        with pytest.raises(urllib.error.HTTPError) as err:
            urllib.request.urlopen(base + "etc/passwd")
        assert err.value.code == 404
    finally:
        srv.stop()


def test_replay_command_refuses_a_file_that_is_not_a_replay(tmp_path, capsys):
    from workbench.cli import main

    assert main(["replay", str(tmp_path / "missing.viser")]) == 2
    assert "does not exist" in capsys.readouterr().err
    (tmp_path / "scene.json").write_text("{}")
    assert main(["replay", str(tmp_path / "scene.json")]) == 2


def test_recording_prints_no_server_banner(capfd):
    from workbench.scene import Disc, PointScene
    from workbench.server.recording import record_bytes

    scene = PointScene(
        name="one disc",
        units="mm",
        bounds=((0.0, 100.0), (0.0, 100.0)),
        start=(10.0, 50.0),
        goal=(90.0, 50.0),
        obstacles=(Disc(center=(50.0, 50.0), radius=15.0),),
    )
    data, rec = record_bytes(scene, planner="rrt-connect", seed=1, servo=False)
    assert rec.status == "success" and len(data) == rec.nbytes > 0
    out = capfd.readouterr().out
    assert "viser" not in out and "http://" not in out


# -- the CLI's smaller messages ----------------------------------------------------------------


def test_scene_random_out_says_what_it_wrote(tmp_path, capsys):
    from workbench.cli import main
    from workbench.scene import load_scene

    path = tmp_path / "s.json"
    assert main(["scene", "random", "--seed", "4", "--out", str(path)]) == 0
    scene = load_scene(path)
    out = capsys.readouterr().out
    assert f"wrote {path}" in out and f"{len(scene.fruits)} fruits" in out


def test_plan_summary_gives_costs_with_units_and_node_counts_apart():
    from types import SimpleNamespace

    from workbench.cli.plan_cmd import summary

    stats = dict(
        planning_time_s=0.01,
        smoothing_time_s=0.002,
        iterations=10,
        samples=10,
        tree_nodes=9,
        collision_checks=30,
        collided_samples=1,
        density_rejected=0,
        raw_path_cost_rad=11.469,
        shortcut_path_cost_rad=9.515,
        path_cost_rad=9.468,
    )
    res = SimpleNamespace(
        planner="irrt",
        seed=1,
        status="success",
        success=True,
        stats=stats,
        path=np.zeros((28, 6)),
        shortcut_path=np.zeros((3, 6)),
    )
    line = summary("demo", res).splitlines()[-1]
    assert line.strip() == (
        "path cost: 11.469 rad raw (28 nodes) -> 9.515 rad shortcut (3 nodes) -> 9.468 rad smoothed"
    )


def test_servo_sim_error_plot_labels_every_line():
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from workbench.bench.servo import plot_errors
    from workbench.servo.simulate import SimOptions, simulate

    res = simulate(SimOptions(duration_s=12.0))
    fig = Figure()
    plot_errors(fig, res)
    for ax in fig.axes:
        legend = ax.get_legend()
        assert legend is not None
        texts = [t.get_text() for t in legend.get_texts()]
        assert any(t.startswith("centred") for t in texts)
        assert len(texts) == len(ax.get_lines())
