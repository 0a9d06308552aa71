"""Which compiled functions one `workbench` command loads from numba's cache, when, and how long
each load takes (the first one also pays numba's start-up: its registries, and scipy.linalg for
its BLAS check). Start-up is a large share of a short command such as `workbench pick`.

    .venv/bin/python scripts/numba_loads.py pick scenes/demo.json --method vs-irrt
    .venv/bin/python scripts/numba_loads.py plan scenes/demo.json --planner irrt

Everything after the script's name is the command line of `workbench`; the command's own
output goes to stdout, the report to stderr.
"""

from __future__ import annotations

import sys
import time

T0 = time.perf_counter()

import numba.core.dispatcher as dispatcher  # noqa: E402  (timed from T0 on purpose)

NUMBA_IMPORTED = time.perf_counter()


def main() -> int:
    loads: list[tuple[float, float, str]] = []
    compile_for_args = dispatcher.Dispatcher._compile_for_args

    def timed(self, *args, **kwargs):
        t = time.perf_counter()
        try:
            return compile_for_args(self, *args, **kwargs)
        finally:
            name = f"{self.py_func.__module__}.{self.py_func.__name__}"
            loads.append((t - T0, time.perf_counter() - t, name))

    dispatcher.Dispatcher._compile_for_args = timed
    from workbench.cli import main as workbench

    sys.argv = ["workbench", *sys.argv[1:]]
    try:
        code = workbench()
    except SystemExit as stop:
        code = stop.code
    end = time.perf_counter() - T0
    report = [f"numba imported after {NUMBA_IMPORTED - T0:.3f} s"]
    report += [f"  at {at:6.3f} s  {1e3 * dt:7.1f} ms  {name}" for at, dt, name in loads]
    report.append(f"{len(loads)} loads, {sum(dt for _, dt, _ in loads):.3f} s; command {end:.3f} s")
    print("\n".join(report), file=sys.stderr)
    return int(code or 0)


if __name__ == "__main__":
    raise SystemExit(main())
