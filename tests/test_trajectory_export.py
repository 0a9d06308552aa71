"""`workbench plan --trajectory`: the timed trajectory as ROS-JointTrajectory-shaped JSON and
as CSV, checked against the URDF (parsed here on its own) and the timing's guarantees."""

from __future__ import annotations

import csv
import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from workbench.cli import main
from workbench.scene import random_scene, save_scene
from workbench.smoothing.timing import TimingOptions, time_parameterise
from workbench.trajectory_export import TimedPoints

URDF = Path(__file__).resolve().parents[1] / "assets" / "ur3" / "ur3.urdf"


def urdf_joints() -> list[tuple[str, float, float, float]]:
    """(name, lower, upper, velocity) of the URDF's movable joints, in document order."""
    root = ET.parse(URDF).getroot()
    out = []
    for joint in root.iter("joint"):
        if joint.get("type") in ("revolute", "continuous", "prismatic"):
            limit = joint.find("limit")
            out.append(
                (
                    joint.get("name"),
                    float(limit.get("lower")),
                    float(limit.get("upper")),
                    float(limit.get("velocity")),
                )
            )
    return out


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """One plan in random scene 3 with its result JSON, JointTrajectory JSON and CSV."""
    d = tmp_path_factory.mktemp("traj")
    save_scene(random_scene(3), d / "scene.json")
    scene = str(d / "scene.json")
    assert (
        main(["plan", scene, "--json", str(d / "r.json"), "--trajectory", str(d / "t.json")]) == 0
    )
    assert main(["plan", scene, "--trajectory", str(d / "t.csv")]) == 0
    return (
        json.loads((d / "r.json").read_text()),
        json.loads((d / "t.json").read_text()),
        list(csv.reader((d / "t.csv").open())),
    )


def test_joint_names_are_the_urdfs_movable_joints_in_order(exported):
    _, traj, _ = exported
    assert traj["joint_names"] == [name for name, *_ in urdf_joints()]
    assert len(traj["joint_names"]) == 6


def test_every_point_has_six_positions_six_velocities_and_a_time(exported):
    _, traj, _ = exported
    for p in traj["points"]:
        assert set(p) == {"positions", "velocities", "time_from_start"}
        assert len(p["positions"]) == len(p["velocities"]) == 6
        assert isinstance(p["time_from_start"], float)


def test_times_start_at_zero_strictly_increase_and_end_at_the_duration(exported):
    result, traj, _ = exported
    t = np.array([p["time_from_start"] for p in traj["points"]])
    assert t[0] == 0.0
    assert np.all(np.diff(t) > 0)
    assert t[-1] == pytest.approx(result["stats"]["duration_s"], rel=1e-12)


def test_velocities_are_within_the_urdfs_limits(exported):
    _, traj, _ = exported
    limits = np.array([v for *_, v in urdf_joints()])
    v = np.array([p["velocities"] for p in traj["points"]])
    assert np.all(np.abs(v) <= limits * (1 + 1e-9))
    assert np.abs(v).max() > 0.1  # the arm moves: a test of an all-zero export would pass too


def test_positions_are_the_smoothed_path_within_the_urdfs_limits(exported):
    result, traj, _ = exported
    q = np.array([p["positions"] for p in traj["points"]])
    lower = np.array([lo for _, lo, _, _ in urdf_joints()])
    upper = np.array([hi for _, _, hi, _ in urdf_joints()])
    assert np.all((q >= lower) & (q <= upper))
    assert np.allclose(q[0], result["start"]) and np.allclose(q[-1], result["goal"])
    smoothed = np.array(result["smoothed_path"])
    assert all(np.min(np.abs(smoothed - row).max(axis=1)) < 1e-12 for row in q)


def test_the_arm_starts_and_ends_at_rest_and_moves_forward_along_the_path(exported):
    _, traj, _ = exported
    q = np.array([p["positions"] for p in traj["points"]])
    v = np.array([p["velocities"] for p in traj["points"]])
    assert np.all(v[0] == 0.0) and np.all(v[-1] == 0.0)
    assert np.all(np.einsum("ij,ij->i", v[:-1], np.diff(q, axis=0)) >= 0.0)


def test_csv_has_t_positions_and_velocities_named_by_joint_and_matches_the_json(exported):
    _, traj, rows = exported
    names = traj["joint_names"]
    assert rows[0] == ["t", *(f"{n}_position" for n in names), *(f"{n}_velocity" for n in names)]
    body = np.array(rows[1:], dtype=float)
    expected = np.array(
        [[p["time_from_start"], *p["positions"], *p["velocities"]] for p in traj["points"]]
    )
    assert body.shape == expected.shape and np.array_equal(body, expected)


def test_a_repeated_waypoint_is_written_once():
    # a zero-length segment: its end has the same time as its start
    path = np.array([[0.0] * 6, [0.5] * 6, [0.5] * 6, [1.0] * 6])
    timed = time_parameterise(path)
    assert timed.times[1] == timed.times[2]
    rows = np.column_stack([timed.times, timed.positions])
    points = TimedPoints.from_rows(rows, timed.waypoint_velocities())
    assert len(points.times) == 3 and np.all(np.diff(points.times) > 0)
    assert np.array_equal(points.positions, path[[0, 1, 3]])


@settings(max_examples=40, deadline=None)
@given(
    steps=st.lists(st.lists(st.floats(-0.6, 0.6), min_size=6, max_size=6), min_size=1, max_size=12),
    speed_factor=st.floats(0.1, 1.0),
)
def test_waypoint_velocities_respect_every_joints_limit(steps, speed_factor):
    path = np.vstack([np.zeros(6), np.cumsum(np.array(steps), axis=0)])
    timed = time_parameterise(path, TimingOptions(speed_factor=speed_factor))
    v = timed.waypoint_velocities()
    limits = speed_factor * np.array([math.pi] * 3 + [2 * math.pi] * 3)
    assert np.all(np.abs(v) <= limits * (1 + 1e-9))
    assert np.all(v[0] == 0.0) and np.all(v[-1] == 0.0)


def test_an_unknown_extension_exits_2_before_planning_and_keeps_the_old_files(tmp_path, capsys):
    save_scene(random_scene(3), tmp_path / "scene.json")
    (tmp_path / "r.json").write_text("old")
    argv = ["plan", str(tmp_path / "scene.json"), "--json", str(tmp_path / "r.json")]
    assert main([*argv, "--trajectory", str(tmp_path / "t.yaml")]) == 2
    assert "--trajectory" in capsys.readouterr().err
    assert (tmp_path / "r.json").read_text() == "old"
    assert not (tmp_path / "t.yaml").exists()


def test_a_point_scene_has_no_trajectory_to_write(tmp_path, capsys):
    points = Path(__file__).resolve().parents[1] / "scenes" / "points" / "table1-2d.json"
    assert main(["plan", str(points), "--trajectory", str(tmp_path / "t.json")]) == 2
    assert "point scenes" in capsys.readouterr().err
    assert not (tmp_path / "t.json").exists()


def test_a_failed_run_writes_no_trajectory(tmp_path, capsys):
    save_scene(random_scene(3), tmp_path / "scene.json")
    argv = ["plan", str(tmp_path / "scene.json"), "--param", "max_iterations=1"]
    assert main([*argv, "--trajectory", str(tmp_path / "t.csv")]) == 1
    assert "no trajectory written" in capsys.readouterr().err
    assert not (tmp_path / "t.csv").exists()
