"""The live tree across X_end tries (issue 12, item 11): a later try's node indices continue
the earlier tries' node counts, of which the last few were never reported; the view places
nodes at their own index instead of appending, and the plan survives."""

from __future__ import annotations

import socket

import numpy as np
import pytest

from workbench.scene import Disc, PointScene
from workbench.server.scene_view import SceneView

SCENE = PointScene(
    name="empty square",
    units="mm",
    bounds=((0.0, 100.0), (0.0, 100.0)),
    start=(10.0, 10.0),
    goal=(90.0, 90.0),
    obstacles=(Disc(center=(50.0, 50.0), radius=5.0),),
)


@pytest.fixture(scope="module")
def server():
    import viser

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    srv = viser.ViserServer(host="127.0.0.1", port=port, verbose=False)
    yield srv
    srv.stop()


def _segments(view: SceneView) -> np.ndarray:
    chunks = [h.points for h in view.tree._edge_chunks]
    return np.concatenate(chunks) if chunks else np.zeros((0, 2, 3))


def test_a_later_try_with_unreported_nodes_is_drawn_at_its_own_indices(server):
    view = SceneView(server)
    view.show_scene(SCENE)  # the 100 mm square fills 2 m: a point (x, y) is at (x, y) / 50
    # Try 1 reports nodes 0-2 (a chain); its nodes 3 and 4 end before the next report.
    first = np.array([[0.0, 0.0], [50.0, 0.0], [50.0, 50.0]])
    view.add_tree_nodes(first, np.array([-1, 0, 1]), np.zeros(3, int), np.zeros((0, 2)), force=True)
    # Try 2's nodes are 5 and 6 (root 5, then 6 from 5): indices count try 1's five nodes.
    second = np.array([[100.0, 100.0], [100.0, 50.0]])
    sent = view.add_tree_nodes(
        second,
        np.array([-1, 5]),
        np.zeros(2, int),
        np.zeros((0, 2)),
        first_index=5,
        force=True,
    )
    assert sent
    seg = _segments(view)
    expected = np.array(
        [
            [[0, 0, 0], [1, 0, 0]],  # 0 -> 1
            [[1, 0, 0], [1, 1, 0]],  # 1 -> 2
            [[2, 2, 0], [2, 1, 0]],  # 5 -> 6
        ],
        float,
    )
    assert seg.shape == expected.shape
    assert np.allclose(seg, expected, atol=1e-6)
    assert view.reported_nodes == 7
    view.clear()


def test_an_edge_from_a_never_reported_node_is_not_drawn(server):
    view = SceneView(server)
    view.show_scene(SCENE)
    view.add_tree_nodes(
        np.array([[0.0, 0.0]]), np.array([-1]), np.zeros(1, int), np.zeros((0, 2)), force=True
    )
    # Node 3 hangs from node 2, which was never reported (a hole): no segment, no error.
    view.add_tree_nodes(
        np.array([[50.0, 50.0]]),
        np.array([2]),
        np.zeros(1, int),
        np.zeros((0, 2)),
        first_index=3,
        force=True,
    )
    assert len(_segments(view)) == 0
    assert view.tree.sample_count == 2
    view.clear()


def test_a_plan_that_moves_to_a_second_x_end_keeps_its_result(tmp_path):
    """scripts/latency.py --scenes 20 --first-seed 1, scene 7: the target moved 3 cm up, the
    plan exhausts its budget on three X_end candidates (it raised IndexError in the live tree
    and lost the plan)."""
    from workbench.scene import random_scene
    from workbench.server import Workbench
    from workbench.server.jobs import JobState

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    app = Workbench(host="127.0.0.1", port=port, out_dir=tmp_path)
    try:
        from test_server_session import StubClient, wait_until

        client = StubClient(port)
        assert wait_until(lambda: len(app.sessions) == 1)
        (session,) = app.sessions.values()
        scene = random_scene(7)
        session.set_scene(scene, announce=False)
        moved = tuple(np.asarray(scene.target.center) + (0, 0, 0.03))
        job = session.move_target(moved, final=True)
        assert job is not None and job.wait(300)
        assert job.state is JobState.DONE, job.error
        out = session.outcome
        assert out is not None and out.stats["endpoint_tries"] > 1
        # The drawn tree is the returned one (the last try's), as the stats say.
        assert session.view.tree.sample_count == len(out.tree.nodes)
        client.close()
    finally:
        app.stop()
