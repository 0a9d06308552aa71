"""Scene files: round trips, byte-identical saves, canonical text, file-level errors, and
that a failed save never touches the old file."""

from __future__ import annotations

import json
import os
from dataclasses import replace
from pathlib import Path

import pytest
from scene_cases import BASE_POINTS, BASE_SCENE

from workbench.scene import (
    Camera,
    SceneError,
    Sphere,
    dumps_scene,
    load_point_scene,
    load_scene,
    point_scene_from_dict,
    point_scene_to_dict,
    save_point_scene,
    save_scene,
    scene_from_dict,
    scene_to_dict,
)

DEMO = Path(__file__).resolve().parents[1] / "scenes" / "demo.json"


def test_load_save_load_gives_an_equal_scene(tmp_path):
    scene = load_scene(DEMO)
    save_scene(scene, tmp_path / "a.json")
    assert load_scene(tmp_path / "a.json") == scene


def test_saving_twice_gives_identical_bytes(tmp_path):
    scene = scene_from_dict(BASE_SCENE)
    save_scene(scene, tmp_path / "a.json")
    save_scene(load_scene(tmp_path / "a.json"), tmp_path / "b.json")
    assert (tmp_path / "a.json").read_bytes() == (tmp_path / "b.json").read_bytes()


def test_demo_file_is_in_canonical_form():
    assert DEMO.read_text(encoding="utf-8") == dumps_scene(load_scene(DEMO))


def test_saved_text_ends_with_a_newline_and_keeps_the_spec_key_order(tmp_path):
    save_scene(scene_from_dict(BASE_SCENE), tmp_path / "a.json")
    text = (tmp_path / "a.json").read_text()
    assert text.endswith("}\n") and not text.endswith("\n\n")
    assert list(json.loads(text)) == [
        "format", "name", "robot", "target", "fruits", "branches", "boxes", "leaves", "camera",
    ]  # fmt: skip


def test_floats_round_trip_exactly(tmp_path):
    center = (0.1 + 0.2, 1 / 3, 2.0**-30)  # reprs that short formats would change
    scene = scene_from_dict(BASE_SCENE)
    scene = replace(
        scene, fruits=(), branches=(), target=Sphere(center=(0.3, 0.1, 0.35), radius=0.04)
    )
    scene = replace(scene, leaves=(replace(scene.leaves[0], center=center),))
    save_scene(scene, tmp_path / "a.json")
    assert load_scene(tmp_path / "a.json").leaves[0].center == center


def test_absent_camera_stays_absent():
    doc = {k: v for k, v in BASE_SCENE.items() if k != "camera"}
    scene = scene_from_dict(doc)
    assert scene.camera is None
    assert "camera" not in scene_to_dict(scene)


def test_present_camera_is_kept_and_a_partial_block_overrides_the_defaults():
    doc = dict(BASE_SCENE, camera={"fx": 500})
    scene = scene_from_dict(doc)
    assert scene.camera == Camera(fx=500.0)
    assert scene_to_dict(scene)["camera"]["fx"] == 500.0


def test_absent_lists_stay_absent_and_missing_box_rpy_defaults_to_zero():
    doc = {k: v for k, v in BASE_SCENE.items() if k not in ("fruits", "branches", "leaves")}
    doc["boxes"] = [{"center": [0, 0, -0.01], "size": [1, 1, 0.02]}]
    out = scene_to_dict(scene_from_dict(doc))
    assert "fruits" not in out and "branches" not in out and "leaves" not in out
    assert out["boxes"][0]["rpy"] == [0.0, 0.0, 0.0]


def test_point_scene_round_trip(tmp_path):
    ps = point_scene_from_dict(BASE_POINTS)
    save_point_scene(ps, tmp_path / "p.json")
    again = load_point_scene(tmp_path / "p.json")
    assert again == ps
    save_point_scene(again, tmp_path / "q.json")
    assert (tmp_path / "p.json").read_bytes() == (tmp_path / "q.json").read_bytes()
    assert point_scene_to_dict(ps)["bounds"] == [[0.0, 100.0], [0.0, 100.0]]


def test_malformed_json_names_the_file_and_line(tmp_path):
    path = tmp_path / "broken.json"
    path.write_text('{\n  "format": "vsirrt-scene/1",\n  "name": "x",,\n}\n')
    with pytest.raises(SceneError) as err:
        load_scene(path)
    assert str(path) in str(err.value) and "line 3" in str(err.value)
    assert err.value.field == ""


def test_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(SceneError, match="no such file"):
        load_scene(tmp_path / "nope.json")


def test_directory_and_binary_files_are_clear_errors(tmp_path):
    with pytest.raises(SceneError, match="directory"):
        load_scene(tmp_path)
    (tmp_path / "bin.json").write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(SceneError, match="UTF-8"):
        load_scene(tmp_path / "bin.json")


def test_duplicate_keys_are_rejected(tmp_path):
    path = tmp_path / "dup.json"
    path.write_text('{"format": "vsirrt-scene/1", "name": "a", "name": "b"}')
    with pytest.raises(SceneError) as err:
        load_scene(path)
    assert err.value.field == "name" and "duplicate" in str(err.value)


def test_a_document_that_is_not_an_object_is_rejected(tmp_path):
    path = tmp_path / "list.json"
    path.write_text("[1, 2, 3]\n")
    with pytest.raises(SceneError, match="object"):
        load_scene(path)


def test_loading_never_evaluates(tmp_path):
    # A string that Python would execute is just an invalid name-less robot model here.
    doc = dict(BASE_SCENE, robot=dict(BASE_SCENE["robot"], model="__import__('os').system('x')"))
    path = tmp_path / "evil.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(SceneError) as err:
        load_scene(path)
    assert err.value.field == "robot.model"


def test_failed_save_leaves_the_old_file_untouched(tmp_path):
    path = tmp_path / "scene.json"
    save_scene(scene_from_dict(BASE_SCENE), path)
    before = path.read_bytes()
    bad = replace(scene_from_dict(BASE_SCENE), fruits=(Sphere(center=(0, 0.4, 0.3), radius=-1.0),))
    with pytest.raises(SceneError) as err:
        save_scene(bad, path)
    assert err.value.field == "fruits[0].radius"
    assert path.read_bytes() == before
    assert sorted(os.listdir(tmp_path)) == ["scene.json"]  # no temporary file left behind


def test_failed_load_leaves_the_file_untouched(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(dict(BASE_SCENE, name=5)))
    before = path.read_bytes()
    with pytest.raises(SceneError):
        load_scene(path)
    assert path.read_bytes() == before
