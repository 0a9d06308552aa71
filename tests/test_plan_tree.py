"""`workbench plan --tree`: the planner's tree(s) in the result JSON (interfaces.md, round 2)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from workbench.cli import main
from workbench.scene import random_scene, save_scene

POINTS_2D = Path(__file__).resolve().parents[1] / "scenes" / "points" / "table1-2d.json"


@pytest.fixture(scope="module")
def scene_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("tree") / "scene.json"
    save_scene(random_scene(3), path)
    return str(path)


def plan_json(capsys, *argv: str) -> dict:
    code = main(["plan", *argv, "--json", "-"])
    assert code == 0
    return json.loads(capsys.readouterr().out)


def test_tree_arrays_have_one_entry_per_node(scene_file, capsys):
    doc = plan_json(capsys, scene_file, "--tree")
    tree = doc["tree"]
    assert set(tree) == {"nodes", "parent", "tree_id", "collided"}
    n = doc["stats"]["tree_nodes"]
    assert len(tree["nodes"]) == len(tree["parent"]) == len(tree["tree_id"]) == n
    assert all(len(q) == 6 for q in tree["nodes"] + tree["collided"])


def test_a_unidirectional_tree_is_rooted_at_the_start_and_holds_the_raw_path(scene_file, capsys):
    doc = plan_json(capsys, scene_file, "--planner", "irrt", "--tree")
    tree = doc["tree"]
    parent = np.array(tree["parent"])
    assert np.flatnonzero(parent < 0).tolist() == [0]
    assert set(tree["tree_id"]) == {0}
    assert np.array_equal(tree["nodes"][0], doc["start"])
    assert np.all(parent[1:] < np.arange(1, len(parent)))  # parents come first
    nodes = np.array(tree["nodes"])
    for q in doc["path"]:
        assert np.min(np.abs(nodes - q).max(axis=1)) == 0.0


def test_a_bidirectional_planner_has_a_start_tree_and_a_goal_tree(scene_file, capsys):
    doc = plan_json(capsys, scene_file, "--planner", "rrt-connect", "--tree")
    tree = doc["tree"]
    parent, tree_id = np.array(tree["parent"]), np.array(tree["tree_id"])
    roots = np.flatnonzero(parent < 0)
    assert sorted(tree_id[roots].tolist()) == [0, 1]
    nodes = np.array(tree["nodes"])
    assert np.array_equal(nodes[roots[tree_id[roots] == 0][0]], doc["start"])
    assert np.array_equal(nodes[roots[tree_id[roots] == 1][0]], doc["goal"])
    # every edge stays inside one tree
    child = np.flatnonzero(parent >= 0)
    assert np.array_equal(tree_id[parent[child]], tree_id[child])


def test_collided_samples_are_the_runs_colliding_samples(scene_file, capsys):
    doc = plan_json(capsys, scene_file, "--tree", "--param", "endpoint_tries=1")
    assert doc["stats"]["endpoint_tries"] == 1  # one try: the tree is the whole run's
    assert len(doc["tree"]["collided"]) == doc["stats"]["collided_samples"]


def test_without_tree_the_result_has_no_tree_field(scene_file, capsys):
    assert "tree" not in plan_json(capsys, scene_file)


def test_a_point_scene_tree_has_the_scenes_dimension(capsys):
    tree = plan_json(capsys, str(POINTS_2D), "--tree")["tree"]
    assert tree["nodes"] and all(len(q) == 2 for q in tree["nodes"])


def test_tree_without_json_exits_2(scene_file, capsys):
    assert main(["plan", scene_file, "--tree"]) == 2
    assert "--json" in capsys.readouterr().err
