"""Server-side drawing and loading without a browser: the chunked tree, the ellipsoid's
geometry, uploads that fail validation, point-scene runs."""

from __future__ import annotations

import math
import socket

import numpy as np
import pytest

from workbench.server.app import parse_scene_bytes
from workbench.server.scene_view import TreeStream, ellipse_loop, ellipsoid_mesh


@pytest.fixture(scope="module")
def server():
    import viser

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    srv = viser.ViserServer(host="127.0.0.1", port=port, verbose=False)
    yield srv
    srv.stop()


def _edges(n: int, offset: float = 0.0) -> np.ndarray:
    a = np.zeros((n, 3)) + offset
    b = a + np.array([1.0, 0, 0])
    return np.stack([a, b], axis=1)


def test_tree_grows_in_fixed_chunks_and_only_the_newest_changes(server):
    tree = TreeStream(server.scene, "/t1")
    n = 2 * TreeStream.CHUNK + 100
    tree.add(_edges(n), np.zeros((n, 3), np.uint8), np.zeros((n, 3)), np.zeros((0, 3)))
    edge_chunks = tree._edge_chunks
    assert [len(h.points) for h in edge_chunks] == [TreeStream.CHUNK, TreeStream.CHUNK, 100]
    frozen = [h.points.copy() for h in edge_chunks[:2]]
    tree.add(_edges(50, 5.0), np.zeros((50, 3), np.uint8), np.zeros((50, 3)), np.zeros((0, 3)))
    assert len(tree._edge_chunks) == 3 and len(edge_chunks[2].points) == 150
    for before, h in zip(frozen, edge_chunks[:2], strict=True):
        assert np.array_equal(before, h.points)
    assert tree.edge_count == n + 50 and tree.sample_count == n + 50


def test_tree_clear_removes_every_chunk(server):
    tree = TreeStream(server.scene, "/t2")
    tree.add(_edges(10), np.zeros((10, 3), np.uint8), np.zeros((10, 3)), np.ones((2, 3)))
    assert tree.collided_count == 2
    tree.clear()
    assert tree.edge_count == 0 and tree.handles == []


def test_ellipsoid_mesh_has_the_semi_axes_of_eq_1():
    gamma, f0, f1 = 0.5, np.array([0.0, 0, 0]), np.array([2.0, 0, 0])
    v = np.asarray(ellipsoid_mesh(f0, f1, gamma).vertices)
    c = 1.0  # half the focal distance
    assert v[:, 0].max() - 1.0 == pytest.approx(c * math.sqrt(1 + gamma**2), rel=1e-6)
    assert v[:, 1].max() == pytest.approx(gamma * c, rel=1e-6)


def test_ellipse_points_have_constant_focal_distance_sum():
    gamma, f0, f1 = 0.4, np.array([1.0, 1, 0]), np.array([3.0, 2, 0])
    pts = ellipse_loop(f0, f1, gamma)[:, 0]
    a = np.linalg.norm(f1 - f0) / 2 * math.sqrt(1 + gamma**2)
    sums = np.linalg.norm(pts - f0, axis=1) + np.linalg.norm(pts - f1, axis=1)
    assert np.allclose(sums, 2 * a)


def test_bad_upload_raises_a_value_error_naming_the_file():
    with pytest.raises(ValueError, match="broken.json"):
        parse_scene_bytes("broken.json", b'{"format": "vsirrt-scene/1", "name": 3}')


def test_non_text_upload_is_rejected():
    with pytest.raises(ValueError, match="UTF-8"):
        parse_scene_bytes("x.json", b"\xff\xfe\x00")


def test_point_scene_upload_round_trips():
    from workbench.scene import Disc, PointScene, dumps_point_scene

    ps = PointScene(
        name="p",
        units="mm",
        bounds=((0.0, 10.0), (0.0, 10.0)),
        start=(1.0, 1.0),
        goal=(9.0, 9.0),
        obstacles=(Disc(center=(5.0, 5.0), radius=1.0),),
    )
    assert parse_scene_bytes("p.json", dumps_point_scene(ps).encode()) == ps


def test_point_scene_run_succeeds_and_shortcut_is_not_longer():
    from workbench.scene import Disc, PointScene
    from workbench.server.backend import run_plan

    ps = PointScene(
        name="p",
        units="mm",
        bounds=((0.0, 100.0), (0.0, 100.0)),
        start=(10.0, 50.0),
        goal=(90.0, 50.0),
        obstacles=(Disc(center=(50.0, 50.0), radius=20.0),),
    )
    out = run_plan(ps, planner="irrt", seed=3, world="true", params={"step": 2.5})
    assert out.status == "success"
    assert np.allclose(out.path[0], ps.start) and np.allclose(out.path[-1], ps.goal)
    assert out.stats["shortcut_path_cost_rad"] <= out.stats["raw_path_cost_rad"] + 1e-9
    assert out.to_csv().splitlines()[0] == "stage,index,x0,x1"


def test_wxyz_of_is_the_rotation_viser_converts_to():
    import viser.transforms as vtf

    from workbench.server.view_shapes import wxyz_of

    rng = np.random.default_rng(3)
    cases = [np.eye(3), np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0])]
    cases += [np.diag([-1.0, -1.0, 1.0])]  # half turns: each pivot of the method
    cases += [vtf.SO3.exp(rng.normal(size=3) * s).as_matrix() for s in (0.01, 1.0, 3.1) * 30]
    for R in cases:
        w = wxyz_of(R)
        ref = vtf.SO3.from_matrix(R).wxyz
        assert abs(np.linalg.norm(w) - 1.0) < 1e-12 and w[0] >= 0.0
        assert np.allclose(w, ref, atol=1e-9) or np.allclose(w, -ref, atol=1e-9)
        assert np.allclose(vtf.SO3(w).as_matrix(), R, atol=1e-9)


def test_posed_urdf_puts_every_joint_frame_where_viser_puts_it(server):
    import viser.extras
    import yourdfpy

    from workbench.robot import URDF_PATH
    from workbench.server.robot_view import PosedUrdf

    urdf = yourdfpy.URDF.load(
        str(URDF_PATH), load_collision_meshes=True, build_collision_scene_graph=True
    )
    ours = PosedUrdf(server, urdf, root_node_name="/posed_ours", load_collision_meshes=True)
    ref = viser.extras.ViserUrdf(
        server, urdf, root_node_name="/posed_ref", load_collision_meshes=True
    )
    rng = np.random.default_rng(4)
    for _ in range(5):  # the first call poses every frame, the later ones the moving joints
        q = rng.uniform(-3.0, 3.0, 6)
        ours.update_cfg(q)
        ref.update_cfg(q)
        assert len(ours._joint_frames) == len(ref._joint_frames) == 2 * len(urdf.joint_map)
        for a, b in zip(ours._joint_frames, ref._joint_frames, strict=True):
            assert np.allclose(a.position, b.position, atol=1e-9)
            qa, qb = np.asarray(a.wxyz), np.asarray(b.wxyz)
            assert np.allclose(qa, qb, atol=1e-6) or np.allclose(qa, -qb, atol=1e-6)
