"""`workbench scene {random, validate, show}`: exit 2 with one line naming the field for every
bad input, `ok: <name>` for a good file."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from scene_cases import BASE_POINTS, BASE_SCENE, POINT_CASES, SCENE_CASES, scene_text

from workbench.cli import main
from workbench.scene import dumps_scene, load_scene, random_scene

DEMO = Path(__file__).resolve().parents[1] / "scenes" / "demo.json"
# `validate` reads a file as whatever its `format` says: a scene document labelled as a point
# scene is judged as one (and fails on its first foreign key), and the other way round.
CLI_FIELD = {"format-points": "robot", "format-scene": "units"}


def _one_line(err: str) -> str:
    lines = err.strip("\n").split("\n")
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize(("cid", "doc", "field"), SCENE_CASES, ids=[c[0] for c in SCENE_CASES])
def test_validate_scene_rule_exits_2(tmp_path, capsys, cid, doc, field):
    path = tmp_path / "bad.json"
    path.write_text(scene_text(doc))
    before = path.read_bytes()
    assert main(["scene", "validate", str(path)]) == 2
    out = capsys.readouterr()
    assert out.out == ""
    assert f"{path}: {CLI_FIELD.get(cid, field)}:" in _one_line(out.err)
    assert path.read_bytes() == before


@pytest.mark.parametrize(("cid", "doc", "field"), POINT_CASES, ids=[c[0] for c in POINT_CASES])
def test_validate_point_rule_exits_2(tmp_path, capsys, cid, doc, field):
    path = tmp_path / "bad.json"
    path.write_text(scene_text(doc))
    assert main(["scene", "validate", str(path)]) == 2
    assert f": {CLI_FIELD.get(cid, field)}:" in _one_line(capsys.readouterr().err)


@pytest.mark.parametrize("command", ["validate", "show"])
def test_malformed_and_missing_files_exit_2(tmp_path, capsys, command):
    broken = tmp_path / "broken.json"
    broken.write_text('{"format": "vsirrt-scene/1",\n "name": }\n')
    assert main(["scene", command, str(broken)]) == 2
    assert "line 2" in _one_line(capsys.readouterr().err)
    assert main(["scene", command, str(tmp_path / "missing.json")]) == 2
    assert "no such file" in _one_line(capsys.readouterr().err)


def test_validate_prints_ok_and_the_name(tmp_path, capsys):
    assert main(["scene", "validate", str(DEMO)]) == 0
    assert capsys.readouterr().out == "ok: orchard-demo\n"
    points = tmp_path / "p.json"
    points.write_text(json.dumps(BASE_POINTS))
    assert main(["scene", "validate", str(points)]) == 0
    assert capsys.readouterr().out == "ok: two-gaps-2d\n"


def test_random_writes_the_seeded_scene_to_stdout(capsys):
    assert main(["scene", "random", "--seed", "3"]) == 0
    assert capsys.readouterr().out == dumps_scene(random_scene(3))


def test_random_out_writes_a_loadable_file(tmp_path, capsys):
    path = tmp_path / "s.json"
    assert main(["scene", "random", "--seed", "4", "--out", str(path)]) == 0
    assert capsys.readouterr().out.startswith(f"wrote {path}: ")  # says what it wrote (issue 14)
    assert load_scene(path) == random_scene(4)


def test_random_with_a_bad_seed_exits_2_and_leaves_the_out_file(tmp_path, capsys):
    path = tmp_path / "s.json"
    path.write_text("keep me\n")
    assert main(["scene", "random", "--seed", "-1", "--out", str(path)]) == 2
    assert "--seed" in _one_line(capsys.readouterr().err)
    assert path.read_text() == "keep me\n"
    with pytest.raises(SystemExit) as exc:
        main(["scene", "random", "--seed", "x"])
    assert exc.value.code == 2


def test_random_to_an_unwritable_place_exits_2(tmp_path, capsys):
    assert main(["scene", "random", "--seed", "1", "--out", str(tmp_path / "no" / "s.json")]) == 2
    assert "--out" in _one_line(capsys.readouterr().err)


def test_show_summarises_an_arm_scene(capsys):
    assert main(["scene", "show", str(DEMO)]) == 0
    out = capsys.readouterr().out
    assert "orchard-demo" in out
    assert "fruits    5" in out
    assert "collision-free" in out and "fully in view" in out
    assert len(out.splitlines()) <= 24  # one screen


def test_show_summarises_a_point_scene(tmp_path, capsys):
    path = tmp_path / "p.json"
    path.write_text(json.dumps(BASE_POINTS))
    assert main(["scene", "show", str(path)]) == 0
    out = capsys.readouterr().out
    assert "2-D" in out and "2 discs/balls, 1 boxes" in out


def test_subprocess_validate_bad_file_exits_2_with_one_line(tmp_path):
    path = tmp_path / "bad.json"
    doc = json.loads(json.dumps(BASE_SCENE))
    doc["branches"][0]["radius"] = -0.01
    path.write_text(json.dumps(doc))
    proc = subprocess.run(
        [sys.executable, "-m", "workbench", "scene", "validate", str(path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert "branches[0].radius" in _one_line(proc.stderr)
