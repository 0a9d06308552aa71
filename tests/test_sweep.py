"""`workbench sweep` without a cluster: grid parsing, run keys and seeds, the run table, the
summary (Wilson intervals), the best setting and the CLI's bad-input handling."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from workbench.cli import main
from workbench.sweep.executor import Executor
from workbench.sweep.grid import parse_axes, parse_axis, settings
from workbench.sweep.run import SweepConfig, sweep
from workbench.sweep.runs import RunSpec, SceneRef, run_one, scenes_from
from workbench.sweep.summary import best_setting, wilson_interval
from workbench.sweep.table import RunTable, read_rows, run_seed, setting_key

POINTS = Path(__file__).resolve().parents[1] / "scenes" / "points"


# -- grid -----------------------------------------------------------------------------------
def test_a_range_includes_both_ends():
    axis = parse_axis("irrt", "gamma=0.2:1.0:5")
    assert axis.values == (0.2, 0.4, 0.6, 0.8, 1.0)


def test_a_list_is_typed_by_the_option():
    assert parse_axis("irrt", "p_goal=0.8,0.9,0.95").values == (0.8, 0.9, 0.95)
    assert parse_axis("irrt", "max_iterations=1000:3000:3").values == (1000, 2000, 3000)
    assert parse_axis("irrt", "adaptive=true,false").values == (True, False)
    assert parse_axis("irrt", "endpoint_tries=1,3").values == (1, 3)


@pytest.mark.parametrize(
    "spec, named",
    [
        ("gamma=a,b", "gamma"),
        ("max_iterations=1000:1500:2", "max_iterations"),  # 1000, 1500 fine; see next
        ("max_iterations=0.5,1", "max_iterations"),
        ("bogus=1,2", "bogus"),
        ("gamma=0.2:1.0:0", "gamma"),
        ("gamma=0.2:1.0", "gamma"),  # a count is needed outside Optuna
        ("gamma", "--grid"),
        ("gamma=0.5,0.5", "gamma"),
    ],
)
def test_bad_axes_are_refused_naming_the_key(spec, named):
    if spec == "max_iterations=1000:1500:2":
        assert parse_axis("irrt", spec).values == (1000, 1500)
        return
    with pytest.raises(ValueError, match=named):
        parse_axis("irrt", spec)


def test_settings_are_the_product_with_the_fixed_options():
    axes = parse_axes("irrt", ["gamma=0.2,0.4", "p_goal=0.8,0.9,0.95"])
    grid = settings(axes, {"max_iterations": 500})
    assert len(grid) == 6
    assert grid[0] == {"max_iterations": 500, "gamma": 0.2, "p_goal": 0.8}
    assert grid[-1] == {"max_iterations": 500, "gamma": 0.4, "p_goal": 0.95}


# -- keys and seeds -------------------------------------------------------------------------
def test_setting_key_ignores_the_order_of_options():
    assert setting_key({"gamma": 0.2, "p_goal": 0.9}) == setting_key({"p_goal": 0.9, "gamma": 0.2})


def test_run_seed_is_the_same_in_another_process_with_another_hash_seed():
    here = run_seed("random-3", 2)
    code = "from workbench.sweep.table import run_seed; print(run_seed('random-3', 2))"
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert int(out.stdout) == here


@given(st.text(min_size=1, max_size=20), st.integers(1, 1000))
def test_run_seeds_differ_between_seeds_and_fit_in_63_bits(scene, seed):
    a, b = run_seed(scene, seed), run_seed(scene, seed + 1)
    assert a != b
    assert 0 <= a < 2**63


# -- the run table --------------------------------------------------------------------------
def _row(setting="{}", scene="s", seed=1, **kw):
    return {"setting": setting, "scene": scene, "seed": seed, "status": "success", **kw}


def test_a_key_is_written_once(tmp_path):
    table = RunTable(tmp_path / "runs.csv")
    assert table.append(_row(cost=1.5))
    assert not table.append(_row(cost=2.5))
    rows = read_rows(tmp_path / "runs.csv")
    assert len(rows) == 1 and rows[0]["cost"] == 1.5


def test_two_writers_of_one_file_do_not_duplicate(tmp_path):
    a, b = RunTable(tmp_path / "runs.csv"), RunTable(tmp_path / "runs.csv")
    assert a.append(_row(seed=1))
    assert not b.append(_row(seed=1))  # b re-reads what a wrote before deciding
    assert b.append(_row(seed=2))
    assert len(read_rows(tmp_path / "runs.csv")) == 2


def test_a_reopened_table_knows_its_keys_and_ignores_a_cut_line(tmp_path):
    path = tmp_path / "runs.csv"
    RunTable(path).append(_row(seed=1))
    with path.open("a") as fh:
        fh.write('"{}",s,2,,,succ')  # a crash in the middle of a row: no newline
    table = RunTable(path)
    assert len(table) == 1
    assert ("{}", "s", 1) in table


def test_values_round_trip_through_the_csv(tmp_path):
    table = RunTable(tmp_path / "runs.csv", ["gamma"])
    table.append(_row(cost=0.1 + 0.2, success=True, error=None, **{"param.gamma": 0.4}))
    (row,) = read_rows(tmp_path / "runs.csv")
    assert row["cost"] == 0.1 + 0.2 and row["success"] is True and row["error"] is None
    assert row["param.gamma"] == 0.4


def test_a_table_of_another_shape_is_refused(tmp_path):
    RunTable(tmp_path / "runs.csv", ["gamma"])
    with pytest.raises(ValueError, match="another --out"):
        RunTable(tmp_path / "runs.csv", ["p_goal"])


# -- a run ----------------------------------------------------------------------------------
def test_a_run_that_raises_is_a_row_with_its_error():
    (scene,) = scenes_from(POINTS / "table1-2d.json")
    spec = RunSpec("irrt", {"orientation": "paper"}, scene, 1)  # not a point-scene option
    row = run_one(spec)
    assert row["status"] == "error" and row["success"] is False
    assert "orientation" in row["error"]


def test_a_run_is_a_function_of_its_key():
    (scene,) = scenes_from(POINTS / "table1-2d.json")
    spec = RunSpec("irrt", {"gamma": 0.5, "max_iterations": 2000}, scene, 3)
    a, b = run_one(spec), run_one(spec)
    timing = ("plan_time_s", "smoothing_time_s", "total_time_s", "wall_time_s")
    assert {k: v for k, v in a.items() if k not in timing} == {
        k: v for k, v in b.items() if k not in timing
    }
    assert a["success"] and a["samples"] > 0


# -- summary --------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "k, n, low, high",
    [
        (0, 10, 0.0, 0.2775),
        (5, 10, 0.2366, 0.7634),
        (10, 10, 0.7225, 1.0),
        (99, 100, 0.9455, 0.9983),
    ],
)
def test_wilson_interval_matches_published_values(k, n, low, high):
    assert wilson_interval(k, n) == pytest.approx((low, high), abs=1e-4)


@given(st.integers(1, 500).flatmap(lambda n: st.tuples(st.integers(0, n), st.just(n))))
def test_wilson_interval_holds_the_observed_rate(kn):
    k, n = kn
    low, high = wilson_interval(k, n)
    assert 0.0 <= low <= k / n <= high <= 1.0


def _summary(setting, rate, time_s):
    return {"setting": setting, "success_rate": rate, "total_time_median_s": time_s}


def test_a_slower_feasible_setting_beats_a_faster_infeasible_one():
    fast = _summary("fast", 0.95, 0.01)
    slow = _summary("slow", 1.0, 0.50)
    best, feasible = best_setting([fast, slow])
    assert best["setting"] == "slow" and feasible


def test_without_a_feasible_setting_the_most_successful_is_best():
    a, b = _summary("a", 0.9, 0.01), _summary("b", 0.95, 0.5)
    best, feasible = best_setting([a, b])
    assert best["setting"] == "b" and not feasible


def test_an_inline_grid_writes_every_output(tmp_path):
    axes = parse_axes("irrt", ["gamma=0.3,0.7", "p_goal=0.8,0.9"])
    config = SweepConfig(
        planner="irrt",
        scenes=scenes_from(POINTS / "table1-2d.json"),
        seeds=(1,),
        axes=axes,
        fixed={"max_iterations": 2000},
        out=tmp_path,
    )
    with Executor(workers=1) as ex:
        outcome = sweep(config, ex, progress=False)
    assert outcome.counts.written == 4
    for name in ("runs.csv", "summary.csv", "results.md", "results.json", "heatmap.png"):
        assert (tmp_path / name).exists(), name
    doc = json.loads((tmp_path / "results.json").read_text())
    best = json.loads((tmp_path / "best-params.json").read_text())
    assert best == doc["best"]["params"] and best["max_iterations"] == 2000
    assert len(doc["rows"]) == 4 and doc["objective"]["kind"] == "constrained"


# -- the command line -----------------------------------------------------------------------
@pytest.mark.parametrize(
    "extra, named",
    [
        (["--grid", "gamma=2,3"], "gamma"),
        (["--grid", "p_min=0.6,0.7", "--param", "p_max=0.5"], "p_min"),
        (["--grid", "gamma=0.2:1:3", "--param", "gamma=0.4"], "gamma"),
        (["--grid", "gamma=0.2:1.0:3", "--trials", "5"], "--trials"),
        (["--grid", "gamma=0.2:1.0", "--search", "optuna"], "--trials"),
        (["--grid", "gamma=0.5:2.0", "--search", "optuna", "--trials", "3"], "gamma"),
        ([], "--grid"),
    ],
)
def test_bad_sweeps_exit_2_naming_the_field_and_write_nothing(extra, named, tmp_path, capsys):
    argv = ["sweep", "--scenes", str(POINTS), "--seeds", "1", "--workers", "1"]
    argv += ["--out", str(tmp_path / "out"), *extra]
    assert main(argv) == 2
    assert named in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_a_missing_scene_directory_exits_2(tmp_path, capsys):
    argv = ["sweep", "--scenes", str(tmp_path / "nope"), "--seeds", "1", "--grid", "gamma=0.5,1"]
    assert main([*argv, "--out", str(tmp_path / "out")]) == 2
    assert "--scenes" in capsys.readouterr().err


def test_an_out_directory_of_another_sweep_is_refused(tmp_path, capsys):
    argv = ["sweep", "--scenes", str(POINTS / "table1-2d.json"), "--seeds", "1", "--workers", "1"]
    argv += ["--grid", "gamma=0.3,0.7", "--param", "max_iterations=1000", "--out", str(tmp_path)]
    assert main(argv) == 0
    argv[argv.index("max_iterations=1000")] = "max_iterations=2000"
    assert main(argv) == 2
    assert "another fixed" in capsys.readouterr().err


def test_scene_refs_name_random_scenes_by_seed():
    from workbench.sweep.runs import random_scenes

    assert [r.name for r in random_scenes(3, first=5)] == ["random-5", "random-6", "random-7"]
    assert SceneRef("x", random_seed=5).random_seed == 5


def test_a_checker_is_a_setting_like_any_other_option():
    from workbench.sweep.grid import validate_setting

    validate_setting("irrt", {"checker": "coal", "resolution": 0.05, "voxel": 0.02})


@pytest.mark.parametrize(
    "params, named",
    [
        ({"checker": "bogus"}, "checker"),
        ({"resolution": 5.0}, "resolution"),
        ({"voxel": 0}, "voxel"),
    ],
)
def test_a_bad_pipeline_option_is_refused_naming_it(params, named):
    from workbench.sweep.grid import validate_setting

    with pytest.raises(ValueError, match=named):
        validate_setting("irrt", params)


def test_a_sweep_over_arm_scenes_with_a_bad_checker_exits_2(tmp_path, capsys):
    argv = ["sweep", "--random", "1", "--seeds", "1", "--workers", "1", "--grid", "gamma=0.5,0.6"]
    argv += ["--param", "checker=bogus", "--out", str(tmp_path / "out")]
    assert main(argv) == 2
    assert "checker" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_a_point_scene_resolution_is_in_the_scenes_units():
    from workbench.sweep.grid import validate_setting

    validate_setting("irrt", {"resolution": 2.0}, points=True)  # 2 mm: beyond the arm's 1 rad
    with pytest.raises(ValueError, match="resolution"):
        validate_setting("irrt", {"resolution": 0.0}, points=True)
