"""The CLI under hostile input (issue 12): special files, huge numbers, absurd scales and
options; every command's exit code (0 success, 1 no success, 2 invalid input) and one line
on stderr naming the field, never a traceback."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from workbench.cli import main

ROOT = Path(__file__).resolve().parents[1]
POINTS = ROOT / "scenes" / "points" / "table1-2d.json"
DEMO = ROOT / "scenes" / "demo.json"


def _run(capsys, *argv) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def _write(path: Path, doc) -> Path:
    path.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return path


def _points_doc(**change) -> dict:
    doc = json.loads(POINTS.read_text())
    doc.update(change)
    return doc


def _demo_doc() -> dict:
    return json.loads(DEMO.read_text())


@pytest.fixture
def device(tmp_path) -> Path:
    """A character device of our own (a copy of /dev/null's node in tmp_path), so that a write
    test can never replace the system's /dev/null, even on code that would (the base did)."""
    node = tmp_path / "null"
    try:
        os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    except PermissionError:
        pytest.skip("creating a device node needs privileges")
    return node


# -- item 2: writes ------------------------------------------------------------------------------


def test_json_onto_a_fifo_is_refused_before_planning_and_the_fifo_stays(tmp_path, capsys):
    fifo = tmp_path / "out.json"
    os.mkfifo(fifo)
    code, out, err = _run(capsys, "plan", POINTS, "--json", fifo)
    assert code == 2
    assert out == ""  # refused before the work: no summary printed
    assert "--json" in err and "FIFO" in err
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_json_through_a_symlink_writes_the_target_and_keeps_the_link(tmp_path, capsys):
    target = tmp_path / "result.json"
    target.write_text("old")
    os.chmod(target, 0o640)
    link = tmp_path / "link.json"
    link.symlink_to(target)
    code, _, _ = _run(capsys, "plan", POINTS, "--json", link)
    assert code == 0
    assert link.is_symlink()
    assert json.loads(target.read_text())["status"] == "success"
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o640


def test_json_into_a_missing_directory_is_refused_before_planning(tmp_path, capsys):
    code, out, err = _run(capsys, "plan", POINTS, "--json", tmp_path / "nope" / "r.json")
    assert code == 2 and out == "" and "does not exist" in err


def test_scene_random_out_onto_a_device_is_refused(device, capsys):
    code, _, err = _run(capsys, "scene", "random", "--seed", "1", "--out", device)
    assert code == 2 and "--out" in err and "device" in err
    assert stat.S_ISCHR(os.lstat(device).st_mode)


def test_bench_out_holding_a_fifo_result_is_refused_before_the_runs(tmp_path, capsys):
    out = tmp_path / "bench"
    out.mkdir()
    os.mkfifo(out / "results.json")
    code, stdout, err = _run(capsys, "bench", "table1", "--runs", "1", "--out", out)
    assert code == 2 and "results.json" in err and "FIFO" in err
    assert stat.S_ISFIFO(os.lstat(out / "results.json").st_mode)


def test_servo_sim_out_onto_a_file_is_refused(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("keep")
    code, _, err = _run(capsys, "servo-sim", "--out", f, "--duration", "0.1")
    assert code == 2 and "not a directory" in err and f.read_text() == "keep"


# -- item 3: bounded reads -----------------------------------------------------------------------


def test_validate_dev_zero_is_refused_at_once(capsys):
    code, _, err = _run(capsys, "scene", "validate", "/dev/zero")
    assert code == 2 and "is a device" in err


def test_validate_a_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "scene.json"
    os.mkfifo(fifo)
    proc = subprocess.run(
        [sys.executable, "-m", "workbench", "scene", "validate", str(fifo)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2 and "FIFO" in proc.stderr and "Traceback" not in proc.stderr


def test_a_scene_over_64_mb_is_refused_before_it_is_read(tmp_path, capsys):
    big = tmp_path / "big.json"
    with open(big, "wb") as f:
        f.truncate(64 * 1024 * 1024 + 1)  # sparse
    code, _, err = _run(capsys, "scene", "validate", big)
    assert code == 2 and "64 MB limit" in err


# -- item 4: options that crashed or hung --------------------------------------------------------


def test_plan_with_a_tiny_time_limit_ends_with_timeout_exit_1(capsys):
    code, out, _ = _run(capsys, "plan", DEMO, "--param", "time_limit_s=1e-9")
    assert code == 1 and "status: timeout" in out


@pytest.mark.parametrize("scene", [DEMO, POINTS])
def test_plan_with_a_tiny_resolution_is_refused_naming_it(scene, capsys):
    code, _, err = _run(capsys, "plan", scene, "--param", "resolution=1e-9")
    assert code == 2 and "option resolution=1e-09 is out of range" in err


def test_a_huge_camera_is_refused_at_validation(tmp_path, capsys):
    doc = _demo_doc()
    doc["camera"] = {"width": 100000, "height": 100000}
    code, _, err = _run(capsys, "scene", "validate", _write(tmp_path / "s.json", doc))
    assert code == 2 and "camera.width: must be <= 4096 px, got 100000" in err


# -- item 5: messages that name the right thing --------------------------------------------------


def test_a_1e308_radius_names_the_radius_and_the_limit(tmp_path, capsys):
    doc = _demo_doc()
    doc["fruits"][0]["radius"] = 1e308
    code, _, err = _run(capsys, "scene", "validate", _write(tmp_path / "s.json", doc))
    assert code == 2
    assert "fruits[0].radius: must be <= 1000 m in magnitude, got 1e+308" in err
    assert "inf" not in err


def test_a_5000_digit_integer_names_its_field(tmp_path, capsys):
    text = json.dumps(_points_doc()).replace('"start": [', '"start": [' + "7" * 5000 + ", ", 1)
    doc = json.loads(text.replace("7" * 5000 + ", ", "0, ", 1))  # sanity: the rest is valid
    assert doc["format"] == "vsirrt-points/1"
    code, _, err = _run(capsys, "scene", "validate", _write(tmp_path / "s.json", text))
    assert code == 2
    assert "start[0]: a 5000-digit integer is out of range" in err
    assert "4300" not in err and "sys.set_int_max_str_digits" not in err


@pytest.mark.parametrize("command", ["plan", "pick", "record"])
def test_a_negative_seed_names_seed(command, tmp_path, capsys):
    scene = POINTS if command == "plan" else DEMO
    extra = ["--out", tmp_path / "r.viser"] if command == "record" else []
    with pytest.raises(SystemExit) as exc:
        main([command, str(scene), "--seed", "-5", *map(str, extra)])
    assert exc.value.code == 2
    assert "argument --seed: must be an integer >= 0, got -5" in capsys.readouterr().err


def test_point_scene_messages_print_plain_numbers(tmp_path, capsys):
    doc = _points_doc(goal=[150.0, 50.0])
    code, _, err = _run(capsys, "scene", "validate", _write(tmp_path / "p.json", doc))
    assert code == 2 and "goal[0]: 150.0 is outside the bounds [0.0, 100.0]" in err
    assert "np.float64" not in err


def test_an_unknown_point_format_is_told_the_supported_ones(tmp_path, capsys):
    doc = _points_doc(format="vsirrt-points/2")
    code, _, err = _run(capsys, "plan", _write(tmp_path / "p.json", doc))
    assert code == 2
    assert "'vsirrt-points/2' is not supported" in err and "'vsirrt-points/1'" in err


def test_bounds_of_1e308_are_refused_as_bounds(tmp_path, capsys):
    doc = _points_doc(bounds=[[-1e308, 1e308], [0.0, 100.0]])
    code, _, err = _run(capsys, "plan", _write(tmp_path / "p.json", doc))
    assert code == 2 and "bounds[0]" in err and "step" not in err


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"bounds": [[0.0, 1e-12], [0.0, 100.0]]}, "bounds[0]"),  # narrower than float resolves
        ({"bounds": [[1e15, 1e15 + 1.0], [0.0, 1.0]]}, "bounds[0]"),
        ({"obstacles": [{"center": [50.0, 50.0], "radius": 1e-10}]}, "obstacles[0].radius"),
        ({"boxes": [{"min": [50.0, 0.0], "max": [50.0 + 1e-10, 100.0]}]}, "boxes[0].max[0]"),
    ],
)
def test_degenerate_point_obstacles_and_bounds_are_refused(change, field, tmp_path, capsys):
    doc = _points_doc(**change)
    doc["start"], doc["goal"] = [0.0, 0.5], [1e-12 if "bounds" in change else 10.0, 0.5]
    if change.get("bounds", [[0, 1]])[0][0] == 1e15:
        doc["start"], doc["goal"] = [1e15, 0.5], [1e15 + 1.0, 0.5]
    code, _, err = _run(capsys, "scene", "validate", _write(tmp_path / "p.json", doc))
    assert code == 2 and field in err


# -- item 9: exit codes of every command ---------------------------------------------------------


def _fake_pick(status: str):
    from workbench.picking.run import PickResult

    def fake(scene, method, seed, options, **params):
        return PickResult(
            method=method,
            seed=seed,
            success=status == "success",
            failure=None if status == "success" else status,
            final_error_m=0.02 if status == "missed_fruit" else None,
            estimate_error_m=0.001,
            collided=status == "collision",
            time_per_pick_s=1.0,
            planning_time_s=0.5,
            execution_time_s=0.5,
            servo_time_s=0.0,
            trajectory=np.zeros((0, 7)),
            plan=None,
        )

    return fake


@pytest.mark.parametrize(
    ("status", "code"),
    [("success", 0), ("collision", 1), ("missed_fruit", 1), ("fruit_lost_from_view", 1)],
)
@pytest.mark.parametrize("as_json", [False, True])
def test_pick_exit_code_follows_the_pick(status, code, as_json, monkeypatch, capsys):
    import workbench.picking

    monkeypatch.setattr(workbench.picking, "pick", _fake_pick(status))
    argv = ["pick", DEMO] + (["--json", "-"] if as_json else [])
    got, out, _ = _run(capsys, *argv)
    assert got == code
    if as_json:
        assert json.loads(out)["pick"]["failure"] == (None if status == "success" else status)


def test_pick_planning_failure_exits_1(capsys):
    code, out, _ = _run(capsys, "pick", DEMO, "--method", "rrt", "--param", "max_iterations=1")
    assert code == 1 and "planning_failed" in out


@pytest.mark.parametrize(
    ("argv", "code"),
    [
        (["plan", POINTS], 0),
        (["plan", POINTS, "--param", "max_iterations=1"], 1),
        (["plan", POINTS, "--param", "gamma=7"], 2),
        (["scene", "validate", POINTS], 0),
        (["scene", "validate", ROOT / "README.md"], 2),
        (["scene", "show", POINTS], 0),
        (["bench", "table1", "--runs", "0"], 2),
        (["serve", "--port", "70000"], 2),  # 0 is any free port (issue 12, item 8)
        (["record", DEMO, "--out", "x.json"], 2),
        (["servo-sim", "--duration", "0.2"], 1),  # not converged in 0.2 s
    ],
)
def test_exit_codes_of_every_command(argv, code, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    if argv[0] == "servo-sim":
        argv = [*argv, "--out", tmp_path / "servo"]
    assert _run(capsys, *argv)[0] == code


@pytest.mark.parametrize(
    "argv",
    [
        ["scene", "validate", "/dev/zero"],
        ["plan", str(POINTS), "--json", "DEVICE"],
        ["plan", str(POINTS), "--param", "resolution=1e-9"],
        ["plan", str(POINTS), "--param", "max_iterations=" + "9" * 5000],
        ["pick", str(DEMO), "--json", "/"],
    ],
)
def test_no_traceback_reaches_the_user(argv, device):
    argv = [str(device) if a == "DEVICE" else a for a in argv]
    proc = subprocess.run(
        [sys.executable, "-m", "workbench", *argv], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert len(proc.stderr) < 400  # the 5000 digits are not echoed back


def test_bench_table1_with_a_tiny_resolution_is_refused(tmp_path, capsys):
    code, _, err = _run(
        capsys, "bench", "table1", "--runs", "1", "--resolution", "1e-9", "--out", tmp_path
    )
    assert code == 2 and "--resolution 1e-09: must be >= 0.01" in err
