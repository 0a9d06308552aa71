"""`workbench sweep` on a real Dask LocalCluster (2 worker processes): the same table as a
serial run, a worker killed mid-sweep loses and duplicates nothing, an interrupted sweep
resumes without rerunning finished runs, an Optuna search resumes from its study file.

Point scenes and small budgets keep these fast; the cluster is started once for the module.
"""

import json
import os
import signal
from pathlib import Path

import pytest

from workbench.sweep.executor import Executor
from workbench.sweep.grid import parse_axes
from workbench.sweep.run import SweepConfig, sweep
from workbench.sweep.runs import scenes_from
from workbench.sweep.table import TIMING_COLUMNS, read_rows

POINTS = Path(__file__).resolve().parents[1] / "scenes" / "points"
GRID = ["gamma=0.3,0.9", "p_goal=0.8,0.9"]
FIXED = {"max_iterations": 3000, "bspline": False}  # B-splines are not under test: skip them


class Stop(Exception):
    """Raised from a callback: the sweep is interrupted as Ctrl-C would."""


def _config(out, **kw):
    defaults = dict(
        planner="irrt",
        scenes=scenes_from(POINTS),
        seeds=(1, 2, 3),
        axes=parse_axes("irrt", GRID),
        fixed=FIXED,
        out=out,
        batch=1,
    )
    return SweepConfig(**{**defaults, **kw})


def _deterministic(rows):
    """The table without its timing columns, ordered by key."""
    kept = [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in rows]
    return sorted(kept, key=lambda r: (r["setting"], r["scene"], r["seed"]))


def _keys(path):
    return [(r["setting"], r["scene"], r["seed"]) for r in read_rows(path)]


@pytest.fixture(scope="module")
def cluster():
    with Executor(workers=2) as ex:
        assert ex.worker_count() == 2
        yield ex


@pytest.fixture(scope="module")
def serial_table(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    with Executor(workers=1) as ex:
        sweep(_config(out), ex, progress=False)
    rows = read_rows(out / "runs.csv")
    assert len(rows) == 4 * 2 * 3
    return _deterministic(rows)


def test_the_workers_keep_the_allocator_s_adaptive_mmap_threshold(cluster):
    # Dask would set MALLOC_TRIM_THRESHOLD_ in every worker (glibc then maps each large
    # array anew); the executor unsets it, so workers see this process's own value.
    mine = os.environ.get("MALLOC_TRIM_THRESHOLD_")
    seen = cluster.client.run(lambda: os.environ.get("MALLOC_TRIM_THRESHOLD_"))
    assert len(seen) == 2
    assert set(seen.values()) == {mine}


def test_each_worker_renders_with_its_share_of_the_cores(cluster):
    # two workers: each renders with half the cores (WORKBENCH_RENDER_THREADS)
    seen = cluster.client.run(
        lambda: __import__("workbench.kernel.raster", fromlist=["raster"]).render_threads()
    )
    assert set(seen.values()) == {max(1, (os.cpu_count() or 1) // 2)}


def test_two_workers_give_the_serial_table(cluster, serial_table, tmp_path):
    outcome = sweep(_config(tmp_path), cluster, progress=False)
    assert outcome.counts.written == len(serial_table)
    assert _deterministic(read_rows(tmp_path / "runs.csv")) == serial_table


def test_a_killed_worker_loses_and_duplicates_nothing(cluster, serial_table, tmp_path):
    killed = {}

    def kill_a_busy_worker(_row) -> None:
        if killed:
            return
        busy = {addr: keys for addr, keys in cluster.client.processing().items() if keys}
        if not busy:
            return  # try again at the next row
        addr = next(iter(busy))
        pid = cluster.worker_pids()[addr]
        killed.update(addr=addr, pid=pid, tasks=len(busy[addr]))
        os.kill(pid, signal.SIGKILL)

    outcome = sweep(_config(tmp_path), cluster, progress=False, on_row=kill_a_busy_worker)
    assert killed and killed["tasks"] >= 1  # the worker died holding runs
    keys = _keys(tmp_path / "runs.csv")
    assert len(keys) == len(set(keys)) == len(serial_table)
    assert _deterministic(read_rows(tmp_path / "runs.csv")) == serial_table
    assert outcome.counts.errors == 0  # the lost runs were retried, not given up


def test_an_interrupted_sweep_resumes_without_rerunning(cluster, serial_table, tmp_path):
    seen = []

    def stop_after_nine(row) -> None:
        seen.append(row)
        if len(seen) == 9:
            raise Stop

    with pytest.raises(Stop):
        sweep(_config(tmp_path), cluster, progress=False, on_row=stop_after_nine)
    before = _keys(tmp_path / "runs.csv")
    assert len(before) == 9

    outcome = sweep(_config(tmp_path), cluster, progress=False)
    assert outcome.counts.skipped == 9
    assert outcome.counts.written == len(serial_table) - 9
    keys = _keys(tmp_path / "runs.csv")
    assert keys[:9] == before and len(set(keys)) == len(keys)
    assert _deterministic(read_rows(tmp_path / "runs.csv")) == serial_table


def test_an_optuna_search_of_20_trials_resumes_from_its_study(cluster, tmp_path):
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study_file = tmp_path / "study.journal"
    config = _config(
        tmp_path / "out",
        scenes=scenes_from(POINTS / "table1-2d.json"),
        seeds=(1,),
        axes=parse_axes("irrt", ["gamma=0.2:1.0", "p_goal=0.6:0.95"], allow_continuous=True),
        fixed={**FIXED, "max_iterations": 2000},
        search="optuna",
        trials=20,
        study=study_file,
        batch=None,
    )
    done = []

    def stop_after_eight(trial) -> None:
        done.append(trial)
        if len(done) == 8:
            raise Stop

    with pytest.raises(Stop):
        sweep(config, cluster, progress=False, on_trial=stop_after_eight)
    storage = optuna.storages.JournalStorage(
        optuna.storages.journal.JournalFileBackend(str(study_file))
    )
    first = optuna.load_study(study_name="workbench-sweep", storage=storage).trials
    assert [t.state.name for t in first] == ["COMPLETE"] * 8
    rows_before = len(read_rows(tmp_path / "out" / "runs.csv"))

    outcome = sweep(config, cluster, progress=False)
    assert outcome.trials_run == 12
    trials = optuna.load_study(study_name="workbench-sweep", storage=storage).trials
    complete = [t for t in trials if t.state.name == "COMPLETE"]
    assert len(complete) == 20
    assert [(t.params, t.value) for t in complete[:8]] == [(t.params, t.value) for t in first]
    keys = _keys(tmp_path / "out" / "runs.csv")
    assert len(keys) == len(set(keys))
    settings = {k[0] for k in keys}
    assert len(settings) == 20 and len(keys) == 20
    assert rows_before == 8 and outcome.counts.skipped == 0


def test_the_cli_runs_on_an_existing_scheduler_by_address(cluster, serial_table, tmp_path):
    from workbench.cli import main

    address = cluster.client.scheduler.address
    argv = ["sweep", "--scenes", str(POINTS), "--seeds", "3", "--scheduler", address]
    argv += [arg for g in GRID for arg in ("--grid", g)]
    argv += [arg for k, v in FIXED.items() for arg in ("--param", f"{k}={str(v).lower()}")]
    assert main([*argv, "--batch", "1", "--out", str(tmp_path)]) == 0
    doc = json.loads((tmp_path / "results.json").read_text())
    assert doc["params"]["executor"] == f"Dask cluster at {address}"
    assert _deterministic(read_rows(tmp_path / "runs.csv")) == serial_table
