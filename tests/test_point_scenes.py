"""Point-space scenes as files (issue 7): plan through a known passage; bench on user files."""

import json

import numpy as np
import pytest

from workbench.cli import main

WALL_2D = {
    "format": "vsirrt-points/1",
    "name": "one-gap-2d",
    "units": "mm",
    "bounds": [[0, 100], [0, 100]],
    "start": [10, 50],
    "goal": [90, 50],
    "obstacles": [{"center": [50, 20], "radius": 5}],
    # A wall at 45 <= x <= 55 whose only gap is 70 < y < 80.
    "boxes": [{"min": [45, 0], "max": [55, 70]}, {"min": [45, 80], "max": [55, 100]}],
}
WALL_3D = {
    "format": "vsirrt-points/1",
    "name": "one-hole-3d",
    "units": "mm",
    "bounds": [[0, 100], [0, 100], [0, 100]],
    "start": [10, 50, 50],
    "goal": [90, 50, 50],
    # A wall at 45 <= x <= 55 whose only hole is 60 < y < 75, 60 < z < 75.
    "boxes": [
        {"min": [45, 0, 0], "max": [55, 60, 100]},
        {"min": [45, 75, 0], "max": [55, 100, 100]},
        {"min": [45, 60, 0], "max": [55, 75, 60]},
        {"min": [45, 60, 75], "max": [55, 75, 100]},
    ],
}


def write(tmp_path, doc) -> str:
    path = tmp_path / f"{doc['name']}.json"
    path.write_text(json.dumps(doc))
    return str(path)


def crossing(path: np.ndarray, x: float = 50.0) -> np.ndarray:
    """The point where the polyline crosses the plane x = const (first crossing)."""
    for a, b in zip(path[:-1], path[1:], strict=True):
        if (a[0] - x) * (b[0] - x) <= 0 and a[0] != b[0]:
            return a + (x - a[0]) / (b[0] - a[0]) * (b - a)
    raise AssertionError("the path never crosses the wall")


@pytest.mark.parametrize("planner", ["irrt", "rrt-connect"])
def test_2d_path_goes_through_the_only_gap(tmp_path, capsys, planner):
    out = tmp_path / "r.json"
    assert main(["plan", write(tmp_path, WALL_2D), "--planner", planner, "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    for key in ("path", "shortcut_path", "smoothed_path"):
        path = np.array(doc[key])
        np.testing.assert_allclose(path[0], WALL_2D["start"])
        np.testing.assert_allclose(path[-1], WALL_2D["goal"])
        y = crossing(path)[1]
        assert 70 < y < 80, (key, y)
    # Point spaces report Euclidean length in the file's units: at least the detour's.
    detour = np.hypot(40, 25) * 2  # start -> gap centre (50, 75) -> goal, lower bound ~94
    assert doc["stats"]["path_cost"] >= detour - 10


def test_3d_path_goes_through_the_only_hole(tmp_path):
    out = tmp_path / "r.json"
    assert main(["plan", write(tmp_path, WALL_3D), "--planner", "irrt", "--json", str(out)]) == 0
    path = np.array(json.loads(out.read_text())["smoothed_path"])
    assert path.shape[1] == 3
    _, y, z = crossing(path)
    assert 60 < y < 75 and 60 < z < 75


def test_bench_table1_on_two_user_files_has_rows_for_exactly_those(tmp_path, capsys):
    files = [write(tmp_path, WALL_2D), write(tmp_path, WALL_3D)]
    out = tmp_path / "bench"
    argv = ["bench", "table1", "--runs", "2", "--out", str(out)]
    for f in files:
        argv += ["--env", f]
    assert main(argv) == 0
    rows = json.loads((out / "results.json").read_text())["rows"]
    assert {r["env"] for r in rows} == {"one-gap-2d", "one-hole-3d"}
