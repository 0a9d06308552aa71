"""`ompl.log`: OMPL's own `ompl_benchmark_statistics.py` reads our benchmark logs into its
SQLite database, with our planner names, run counts and values."""

from __future__ import annotations

import importlib.util
import sqlite3
import subprocess
import sys
from datetime import UTC, datetime
from pathlib import Path

import pytest

from workbench.bench import ompl_log
from workbench.peers import ompl_available

pytestmark = [
    pytest.mark.peers,
    pytest.mark.skipif(not ompl_available(), reason="ompl is not importable: pip install .[peers]"),
]

STARTED = datetime(2026, 1, 2, 3, 4, 5, tzinfo=UTC)
# Two planners' run records as the benchmarks collect them; a failed run has no measurements.
RECORDS = {
    "irrt": [
        {
            "success": True,
            "status": "success",
            "plan_time_s": 0.25,
            "total_time_s": 0.75,
            "collision_checks": 120,
            "samples": 40,
            "tree_nodes": 33,
            "raw_cost": 3.5,
            "cost": 2.5,
            "recheck_ok": True,
        },
        {"success": False, "status": "budget_exhausted"},
        {
            "success": True,
            "status": "success",
            "plan_time_s": 0.125,
            "total_time_s": 0.5,
            "collision_checks": 7,
            "samples": 3,
            "tree_nodes": 4,
            "raw_cost": 1.0,
            "cost": 1.0,
            "recheck_ok": False,
        },
    ],
    "ompl:RRTConnect": [
        {
            "success": True,
            "status": "success",
            "plan_time_s": 0.5,
            "total_time_s": 1.5,
            "collision_checks": 300,
            "samples": None,
            "tree_nodes": 90,
            "raw_cost": 4.0,
            "cost": 3.0,
            "recheck_ok": True,
        },
        {"success": False, "status": "goal_unreachable"},
    ],
}


def ompl_statistics_script() -> Path:
    """OMPL's script, as the ompl wheel installs it inside its package."""
    package = Path(importlib.util.find_spec("ompl").origin).parent
    return package / "ompl_benchmark_statistics.py"


def to_database(log: Path, tmp_path: Path) -> sqlite3.Connection:
    db = tmp_path / "benchmark.db"
    subprocess.run(
        [sys.executable, str(ompl_statistics_script()), "-d", str(db), str(log)],
        check=True,
        capture_output=True,
        cwd=tmp_path,
        timeout=120,
    )
    return sqlite3.connect(db)


def runs_by_planner(con: sqlite3.Connection, columns: str) -> dict[str, list[tuple]]:
    rows = con.execute(
        f"SELECT plannerConfigs.name, {columns} FROM runs "
        "JOIN plannerConfigs ON plannerConfigs.id = runs.plannerid ORDER BY runs.id"
    ).fetchall()
    out: dict[str, list[tuple]] = {}
    for name, *values in rows:
        out.setdefault(name, []).append(tuple(values))
    return out


@pytest.fixture
def database(tmp_path):
    log = ompl_log.write(
        tmp_path,
        "unit test",
        RECORDS,
        seed=7,
        started=STARTED,
        params={"runs": 3},
        settings={"irrt": {"gamma": 0.4}},
        time_limit_s=2.0,
        host="testhost",
    )
    assert log == tmp_path / "ompl.log"
    return to_database(log, tmp_path)


def test_database_has_our_planners_and_their_run_counts(database):
    counts = dict(
        database.execute(
            "SELECT plannerConfigs.name, COUNT(*) FROM runs "
            "JOIN plannerConfigs ON plannerConfigs.id = runs.plannerid GROUP BY plannerid"
        ).fetchall()
    )
    assert counts == {"irrt": 3, "ompl:RRTConnect": 2}


def test_run_values_read_back_as_written(database):
    runs = runs_by_planner(
        database,
        "time, solved, status, solution_length, simplified_solution_length, "
        "simplification_time, graph_states, collision_checks, correct_solution, samples",
    )
    assert runs["irrt"][0] == (0.25, 1, 6, 3.5, 2.5, 0.5, 33, 120, 1, 40)
    assert runs["irrt"][2] == (0.125, 1, 6, 1.0, 1.0, 0.375, 4, 7, 0, 3)
    assert runs["ompl:RRTConnect"][0] == (0.5, 1, 6, 4.0, 3.0, 1.0, 90, 300, 1, None)


def test_failed_runs_have_no_measurements_and_ompls_status(database):
    runs = runs_by_planner(database, "solved, status, workbench_status, time, collision_checks")
    # OMPL's PlannerStatus: 4 = Timeout (our budget), 2 = Invalid goal (no reachable X_end)
    assert runs["irrt"][1] == (0, 4, "budget_exhausted", None, None)
    assert runs["ompl:RRTConnect"][1] == (0, 2, "goal_unreachable", None, None)
    enum = dict(database.execute("SELECT value, description FROM enums WHERE name='status'"))
    assert enum[4] == "Timeout" and enum[6] == "Exact solution"


def test_experiment_header_fields(database):
    name, runcount, timelimit, hostname, date, seed, setup, version = database.execute(
        "SELECT name, runcount, timelimit, hostname, date, seed, setup, version FROM experiments"
    ).fetchone()
    assert (name, runcount, timelimit, hostname) == ("unit-test", -1, 2.0, "testhost")
    assert date == "2026-01-02T03:04:05+00:00"
    assert seed == "7" and setup == "runs = 3\n"
    assert version.startswith("vsirrt-workbench ")
    settings = dict(database.execute("SELECT name, settings FROM plannerConfigs").fetchall())
    assert settings == {"irrt": "gamma = 0.4\n;", "ompl:RRTConnect": ""}


def test_planner_arena_views_rank_by_success_then_total_time(database):
    # computeViews: total = time + simplification time; irrt solved 2/3, RRTConnect 1/2
    best = database.execute(
        "SELECT plannerConfigs.name, avg_solved FROM bestPlannerConfigs "
        "JOIN plannerConfigs ON plannerConfigs.id = plannerid"
    ).fetchall()
    assert [n for n, _ in best] == ["irrt", "ompl:RRTConnect"]
    assert best[0][1] == pytest.approx(2 / 3)


def test_values_that_would_break_the_format_are_refused(tmp_path):
    records = {"irrt": [{"success": False, "status": "a; b"}]}
    with pytest.raises(ValueError, match="; "):
        ompl_log.write(tmp_path, "x", records, seed=0, started=STARTED)
    assert not (tmp_path / "ompl.log").exists()


def test_bench_planning_log_round_trips_with_every_planner(tmp_path):
    from workbench.bench.planning import PLANNERS
    from workbench.cli import main

    assert main(["bench", "planning", "--runs", "2", "--out", str(tmp_path / "b")]) == 0
    con = to_database(tmp_path / "b" / "ompl.log", tmp_path)
    counts = dict(
        con.execute(
            "SELECT plannerConfigs.name, COUNT(*) FROM runs "
            "JOIN plannerConfigs ON plannerConfigs.id = runs.plannerid GROUP BY plannerid"
        ).fetchall()
    )
    assert counts == {p: 2 for p in PLANNERS}
    assert con.execute("SELECT name, runcount FROM experiments").fetchone() == (
        "bench-planning",
        2,
    )


def test_bench_peers_log_round_trips_with_ours_and_ompls_planners(tmp_path):
    from workbench.cli import main

    out = tmp_path / "p"
    assert main(["bench", "peers", "--runs", "1", "--out", str(out), "--time-limit", "1"]) == 0
    con = to_database(out / "ompl.log", tmp_path)
    counts = dict(
        con.execute(
            "SELECT plannerConfigs.name, COUNT(*) FROM runs "
            "JOIN plannerConfigs ON plannerConfigs.id = runs.plannerid GROUP BY plannerid"
        ).fetchall()
    )
    import json

    rows = json.loads((out / "results.json").read_text())["rows"]
    assert counts == {row["planner"]: 1 for row in rows}
    assert {"ompl:RRTConnect", "ompl:BITstar", "irrt"} <= set(counts)
    assert con.execute("SELECT timelimit FROM experiments").fetchone() == (1.0,)


def test_numpy_scalars_are_written_as_plain_values(tmp_path):
    import numpy as np

    record = {
        "success": np.bool_(True),
        "status": "success",
        "plan_time_s": np.float64(0.5),
        "total_time_s": 1.0,
        "collision_checks": np.int64(12),
        "recheck_ok": np.bool_(False),
    }
    con = to_database(
        ompl_log.write(tmp_path, "x", {"irrt": [record]}, seed=0, started=STARTED), tmp_path
    )
    row = con.execute("SELECT solved, time, collision_checks, correct_solution FROM runs")
    assert row.fetchone() == (1, 0.5, 12, 0)
