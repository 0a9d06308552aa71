"""Sweep throughput: the same runs in one process and on a 2-worker Dask LocalCluster.

    .venv/bin/python scripts/sweep_throughput.py                 # 400 orchard runs
    .venv/bin/python scripts/sweep_throughput.py --points        # 400 point-scene runs
    .venv/bin/python scripts/sweep_throughput.py --json out/sweep-throughput.json

The runs: 8 IRRT settings (gamma 0.3..1.0 x p_goal 0.8, 0.9) x 10 random orchard scenes x
5 seeds = 400 (with --points: the two Table 1 point scenes x 25 seeds). Reported: runs per
second in one process (inline, no Dask) and on the cluster (after it is up and its workers
have imported the package: start-up is reported apart), their ratio (target >= 1.7 on two
cores), and the scheduler's overhead per task (400 empty tasks) and per run at the batch
size used. Both tables must agree on every column but the timing ones; the script checks.
Timings are only meaningful on an otherwise idle machine.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

from workbench.sweep.engine import run_specs
from workbench.sweep.executor import Executor, auto_batch
from workbench.sweep.grid import parse_axes, settings
from workbench.sweep.runs import RunSpec, random_scenes, scenes_from
from workbench.sweep.table import TIMING_COLUMNS, RunTable

POINTS = Path(__file__).resolve().parents[1] / "scenes" / "points"


def _noop(x: int) -> int:
    return x


def _warm() -> bool:
    import workbench.api  # noqa: F401 - the import a worker pays on its first run
    from workbench.scene import random_scene

    random_scene(10_000)
    return True


def specs(points: bool) -> list[RunSpec]:
    axes = parse_axes("irrt", ["gamma=0.3:1.0:4", "p_goal=0.8,0.9"])
    names = [a.name for a in axes]
    if points:
        scenes, seeds = scenes_from(POINTS), range(1, 26)
    else:
        scenes, seeds = random_scenes(10), range(1, 6)
    return [
        RunSpec("irrt", s, scene, k, swept=names)
        for s in settings(axes)
        for scene in scenes
        for k in seeds
    ]


def _table_rows(path: Path) -> list[dict]:
    from workbench.sweep.table import read_rows

    rows = [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in read_rows(path)]
    return sorted(rows, key=lambda r: (r["setting"], r["scene"], r["seed"]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", action="store_true", help="point scenes instead of orchards")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--batch", type=int, default=None, help="runs per task (default auto)")
    parser.add_argument("--json", default=None, help="also write the numbers here")
    args = parser.parse_args()
    todo = specs(args.points)
    names = list(todo[0].swept)
    work = Path(tempfile.mkdtemp(prefix="sweep-throughput-"))
    batch = args.batch or auto_batch(len(todo), args.workers)

    with Executor(workers=1) as inline:
        t0 = time.perf_counter()
        run_specs(todo, RunTable(work / "serial.csv", names), inline, progress=False)
        serial_s = time.perf_counter() - t0

    t0 = time.perf_counter()
    with Executor(workers=args.workers) as cluster:
        cluster.client.run(_warm)
        startup_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        list(cluster.as_completed(_noop, list(range(400)), batch=1))
        per_task_s = (time.perf_counter() - t0) / 400
        t0 = time.perf_counter()
        table = RunTable(work / "cluster.csv", names)
        run_specs(todo, table, cluster, batch=batch, progress=False)
        cluster_s = time.perf_counter() - t0

    same = _table_rows(work / "serial.csv") == _table_rows(work / "cluster.csv")
    result = {
        "runs": len(todo),
        "scenes": "points" if args.points else "orchard",
        "workers": args.workers,
        "batch": batch,
        "cores": os.cpu_count(),
        "serial_s": serial_s,
        "cluster_s": cluster_s,
        "cluster_startup_s": startup_s,
        "serial_runs_per_s": len(todo) / serial_s,
        "cluster_runs_per_s": len(todo) / cluster_s,
        "speedup": serial_s / cluster_s,
        "overhead_per_task_ms": 1e3 * per_task_s,
        "overhead_per_run_ms": 1e3 * per_task_s / batch,
        "mean_run_ms": 1e3 * serial_s / len(todo),
        "tables_equal": same,
        "load_average": os.getloadavg(),
    }
    print(
        f"{len(todo)} {result['scenes']} runs: one process {serial_s:.1f} s "
        f"({result['serial_runs_per_s']:.1f} runs/s); {args.workers} workers {cluster_s:.1f} s "
        f"({result['cluster_runs_per_s']:.1f} runs/s, batch {batch}; start-up {startup_s:.1f} s "
        f"apart) -> {result['speedup']:.2f}x\n"
        f"scheduler overhead {result['overhead_per_task_ms']:.2f} ms per task, "
        f"{result['overhead_per_run_ms']:.2f} ms per run (mean run {result['mean_run_ms']:.1f} ms)"
        f"; tables equal (timing aside): {same}; load average {result['load_average']}"
    )
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
