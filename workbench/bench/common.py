"""Shared benchmark output: results.json / results.csv / results.md / PNG plots, summaries,
machine and version records, and a progress bar on stderr for a terminal (benchmarks.md).

    out = BenchmarkOutput("planning", "out/bench-planning", params={"runs": 50})
    for case in progress(cases, "planning"):
        ...
    out.write(rows, columns=[("planner", "planner", "{}"), ...], plots={"cost": plot_fn})

`results.json` is `{"benchmark", "machine", "versions", "commit", "params", "rows"}`
(interfaces spec); `results.csv` has one line per row; `results.md` a table (and notes).
"""

from __future__ import annotations

import csv
import importlib
import io
import json
import logging
import math
import os
import platform
import subprocess
import sys
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from workbench.fileio import check_output_dir, write_bytes, write_text

log = logging.getLogger(__name__)
T = TypeVar("T")

# (key in the row, column header, format string applied to non-null values)
Column = tuple[str, str, str]


def summarise(values: Iterable[float]) -> dict[str, float | int | None]:
    """mean, median, p10, p90, min, max and n of the finite values (None when there are none)."""
    arr = np.asarray([float(v) for v in values if v is not None], dtype=np.float64)
    arr = arr[np.isfinite(arr)]
    if arr.size == 0:
        return {
            "n": 0,
            "mean": None,
            "median": None,
            "p10": None,
            "p90": None,
            "min": None,
            "max": None,
        }
    return {
        "n": int(arr.size),
        "mean": float(arr.mean()),
        "median": float(np.median(arr)),
        "p10": float(np.percentile(arr, 10)),
        "p90": float(np.percentile(arr, 90)),
        "min": float(arr.min()),
        "max": float(arr.max()),
    }


def progress(
    iterable: Iterable[T],
    label: str,
    *,
    total: int | None = None,
    stream: Any = None,
    quiet: bool = False,
) -> Iterator[T]:
    """Yield from `iterable` with a tqdm bar `label |#####     | i/n elapsed<eta` on stderr
    (or `stream`); no bar under `quiet`, nor when stdout or stderr is not a terminal."""
    from tqdm import tqdm

    out = sys.stderr if stream is None else stream
    on = not quiet and all(getattr(s, "isatty", lambda: False)() for s in (sys.stdout, out))
    yield from tqdm(iterable, desc=label, total=total, file=out, disable=not on, leave=False)


def machine_info() -> dict[str, Any]:
    """CPU model (from /proc/cpuinfo where available), core count, OS and Python."""
    cpu = platform.processor() or None
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
    }


_PACKAGES = {
    "workbench": "workbench",  # this package (distribution vsirrt-workbench)
    "numpy": "numpy",
    "scipy": "scipy",
    "pinocchio": "pinocchio",
    "coal": "coal",
    "viser": "viser",
    "ompl": "ompl",
    "matplotlib": "matplotlib",
}


def package_versions(names: Mapping[str, str] | None = None) -> dict[str, str | None]:
    """Version of each package that imports (None when not installed)."""
    from importlib import metadata

    out: dict[str, str | None] = {}
    for key, module in (names or _PACKAGES).items():
        version = None
        try:
            mod = importlib.import_module(module)
            version = getattr(mod, "__version__", None)
        except Exception:  # noqa: BLE001 - a broken optional package is reported as absent
            mod = None
        if mod is not None and version is None:
            for dist in (key, "pin" if key == "pinocchio" else key):
                try:
                    version = metadata.version(dist)
                    break
                except metadata.PackageNotFoundError:
                    continue
        out[key] = None if version is None else str(version)
    return out


def git_commit(repo: str | os.PathLike | None = None) -> str | None:
    """`git rev-parse HEAD` of the repository (with `-dirty` if the tree has changes)."""
    cwd = Path(repo) if repo is not None else Path(__file__).resolve().parents[2]
    try:
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=cwd,
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=cwd,
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return head + ("-dirty" if dirty else "")


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating | float):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, Path):
        return str(value)
    return value


def _fmt(value: Any, fmt: str) -> str:
    if value is None:
        return "-"
    if isinstance(value, float) and not math.isfinite(value):
        return "-"
    try:
        return fmt.format(value)
    except (ValueError, TypeError):
        return str(value)


def markdown_table(rows: Sequence[Mapping[str, Any]], columns: Sequence[Column]) -> str:
    """A GitHub-flavoured Markdown table of `rows` with the given columns."""
    head = "| " + " | ".join(h for _, h, _ in columns) + " |"
    rule = "|" + "|".join("---" for _ in columns) + "|"
    body = ["| " + " | ".join(_fmt(r.get(k), f) for k, _, f in columns) + " |" for r in rows]
    return "\n".join([head, rule, *body])


PlotFn = Callable[[Any], None]  # receives a matplotlib Figure and draws on it


class BenchmarkOutput:
    """Writes one benchmark's outputs into `out_dir`.

    name: the benchmark (`table1`, `planning`, ...); params: what the run was asked to do
    (runs, seed, budgets, ...), recorded verbatim in results.json.
    """

    def __init__(self, name: str, out_dir: str | os.PathLike, params: Mapping[str, Any]) -> None:
        self.name = name
        self.out_dir = Path(out_dir)
        self.params = dict(params)
        self.machine = machine_info()
        self.versions = package_versions()
        self.commit = git_commit()

    def document(self, rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
        return _jsonable(
            {
                "benchmark": self.name,
                "machine": self.machine,
                "versions": self.versions,
                "commit": self.commit,
                "params": self.params,
                "rows": [dict(r) for r in rows],
            }
        )

    def write(
        self,
        rows: Sequence[Mapping[str, Any]],
        *,
        columns: Sequence[Column] | None = None,
        plots: Mapping[str, PlotFn] | None = None,
        notes: str = "",
        title: str | None = None,
        extra: Mapping[str, Any] | None = None,
    ) -> dict[str, Path]:
        """Write results.json (plus `extra` top-level keys), results.csv, results.md and one
        `<name>.png` per plot; returns the paths written."""
        check_output_dir(self.out_dir, "--out")
        paths: dict[str, Path] = {}
        doc = self.document(rows)
        if extra:
            doc.update(_jsonable(dict(extra)))
        p = self.out_dir / "results.json"
        write_text(p, json.dumps(doc, indent=2) + "\n", "--out")
        paths["json"] = p

        keys: list[str] = []
        for r in rows:
            keys.extend(k for k in r if k not in keys)
        p = self.out_dir / "results.csv"
        buffer = io.StringIO(newline="")
        w = csv.DictWriter(buffer, fieldnames=keys)
        w.writeheader()
        for r in doc["rows"]:
            w.writerow({k: _csv_cell(r.get(k)) for k in keys})
        write_text(p, buffer.getvalue(), "--out")
        paths["csv"] = p

        cols = list(columns) if columns else [(k, k, "{}") for k in keys]
        md = [f"# {title or 'Benchmark ' + self.name}", ""]
        m = self.machine
        md.append(
            f"Machine: {m.get('cpu')}, {m.get('cores')} cores; commit `{self.commit}`; "
            + ", ".join(f"{k} {v}" for k, v in self.versions.items() if v)
        )
        md += ["", markdown_table(doc["rows"], cols), ""]
        if notes:
            md += [notes.rstrip(), ""]
        p = self.out_dir / "results.md"
        write_text(p, "\n".join(md), "--out")
        paths["md"] = p

        if plots:
            import matplotlib

            matplotlib.use("Agg")
            from matplotlib.figure import Figure

            for plot_name, fn in plots.items():
                fig = Figure(figsize=(8, 5), dpi=110)
                try:
                    fn(fig)
                    fig.tight_layout()
                    p = self.out_dir / f"{plot_name}.png"
                    write_bytes(p, figure_png(fig), "--out")
                    paths[plot_name] = p
                except Exception:  # noqa: BLE001 - a broken plot must not lose the results
                    log.exception("plot %s failed", plot_name)
        return paths


def _csv_cell(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, dict | list):
        return json.dumps(value)
    return value


def figure_png(fig) -> bytes:
    """A matplotlib figure as PNG bytes (written through `workbench.fileio`, not by savefig)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    return buffer.getvalue()
