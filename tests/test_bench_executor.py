"""`bench planning` through the shared executor: on a 2-process Dask LocalCluster it gives the
records the serial loop over `orchard_problems` gives (timing aside)."""

from workbench.bench.planning import benchmark, orchard_problems, run_planner

TIMING = ("plan_time_s", "total_time_s")


def _untimed(records):
    return [{k: v for k, v in r.items() if k not in TIMING} for r in records]


def test_planning_on_two_workers_gives_the_serial_records():
    serial = [run_planner(case, "irrt", {}) for case in orchard_problems(2, 7)]
    _rows, records = benchmark(2, 7, ("irrt",), workers=2)
    assert _untimed(records["irrt"]) == _untimed(serial)
    assert all(r["success"] for r in serial)  # a comparison of two failures would say little
