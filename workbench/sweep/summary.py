"""A sweep's summary: per setting, the success rate with its Wilson 95 % interval, planning +
smoothing time (median, p90), cost; the best setting; results.json, summary.csv, results.md,
plots (a heatmap for two swept parameters, lines for one) and best-params.json.

The objective (`OBJECTIVES`, default `time`) is minimised subject to a success rate of at
least `min_success` (0.99): a constrained objective, not a penalised one. A setting below the
bar is never preferred to one above it, whatever its time; when no setting reaches the bar,
the best is the one with the highest success rate (then the lowest objective), and
results.md says that no setting was feasible.
"""

from __future__ import annotations

import csv
import json
import logging
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from workbench.sweep.table import PARAM_PREFIX

log = logging.getLogger(__name__)

Z95 = 1.959963984540054  # the standard normal's 97.5 % quantile
MIN_SUCCESS = 0.99
# name -> (summary column, what it measures); all are minimised.
OBJECTIVES = {
    "time": ("total_time_median_s", "median planning + smoothing time of the successful runs (s)"),
    "checks": ("collision_checks_median", "median collision checks of the successful runs"),
    "cost": ("cost_median", "median smoothed path cost of the successful runs"),
}


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson's score interval for a binomial proportion (Wilson 1927; Agresti & Coull 1998):
    (centre -/+ half) with centre = (p + z²/2n) / (1 + z²/n),
    half = z / (1 + z²/n) * sqrt(p(1-p)/n + z²/4n²)."""
    if n < 1:
        raise ValueError(f"n: {n} must be >= 1")
    if not 0 <= successes <= n:
        raise ValueError(f"successes: {successes} must be in 0..{n}")
    p = successes / n
    denominator = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denominator
    half = z / denominator * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    # The bounds are exactly 0 at k = 0 and 1 at k = n (centre = half there); say so rather
    # than leave it to rounding.
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == n else min(1.0, centre + half)
    return low, high


def _stat(values: Sequence[float], q: float) -> float | None:
    arr = np.asarray([v for v in values if v is not None], dtype=np.float64)
    return float(np.percentile(arr, q)) if arr.size else None


def summarise_setting(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The summary row of one setting's runs (all rows share the `setting` key)."""
    ok = [r for r in rows if r["success"]]
    n = len(rows)
    low, high = wilson_interval(len(ok), n)
    out: dict[str, Any] = {"setting": rows[0]["setting"]}
    out.update({k: v for k, v in rows[0].items() if k.startswith(PARAM_PREFIX)})
    out.update(
        runs=n,
        successes=len(ok),
        errors=sum(1 for r in rows if r["status"] == "error"),
        success_rate=len(ok) / n,
        success_ci_low=low,
        success_ci_high=high,
        plan_time_median_s=_stat([r["plan_time_s"] for r in ok], 50),
        total_time_median_s=_stat([r["total_time_s"] for r in ok], 50),
        total_time_p90_s=_stat([r["total_time_s"] for r in ok], 90),
        cost_median=_stat([r["cost"] for r in ok], 50),
        collision_checks_median=_stat([r["collision_checks"] for r in ok], 50),
        samples_median=_stat([r["samples"] for r in ok], 50),
    )
    return out


def summarise(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """One summary row per setting, in the order the settings first appear in `rows`."""
    groups: dict[str, list[Mapping[str, Any]]] = {}
    for r in rows:
        groups.setdefault(r["setting"], []).append(r)
    return [summarise_setting(g) for g in groups.values()]


def objective_value(summary: Mapping[str, Any], objective: str = "time") -> float:
    """The setting's objective (inf when no run succeeded: nothing to measure)."""
    value = summary.get(OBJECTIVES[objective][0])
    return math.inf if value is None else float(value)


def best_setting(
    summaries: Sequence[Mapping[str, Any]],
    objective: str = "time",
    min_success: float = MIN_SUCCESS,
) -> tuple[Mapping[str, Any] | None, bool]:
    """(the best summary row, whether it meets `min_success`); see the module docstring."""
    if not summaries:
        return None, False
    feasible = [s for s in summaries if s["success_rate"] >= min_success]
    if feasible:
        return min(feasible, key=lambda s: objective_value(s, objective)), True
    return min(summaries, key=lambda s: (-s["success_rate"], objective_value(s, objective))), False


COLUMNS = [
    ("runs", "runs", "{}"),
    ("success_rate", "success", "{:.1%}"),
    ("success_ci", "95 % CI", "{}"),
    ("total_time_median_ms", "plan+smooth median (ms)", "{:.1f}"),
    ("total_time_p90_ms", "p90 (ms)", "{:.1f}"),
    ("collision_checks_median", "checks", "{:.0f}"),
    ("cost_median", "cost", "{:.2f}"),
    ("errors", "errors", "{}"),
]


def _display(summary: Mapping[str, Any]) -> dict[str, Any]:
    shown = dict(summary)
    for key, value in summary.items():
        if key.startswith(PARAM_PREFIX) and isinstance(value, float):
            shown[key] = f"{value:.4g}"  # an Optuna proposal's 16 digits tell nothing
    shown["success_ci"] = f"{summary['success_ci_low']:.1%}-{summary['success_ci_high']:.1%}"
    for key in ("total_time_median", "total_time_p90"):
        value = summary.get(f"{key}_s")
        shown[f"{key}_ms"] = None if value is None else 1e3 * value
    return shown


def best_params(setting: str) -> dict[str, Any]:
    """The `--params FILE` object of a setting (its key is the options' canonical JSON)."""
    return json.loads(setting)


def write_outputs(
    out_dir: str | os.PathLike,
    rows: Sequence[Mapping[str, Any]],
    *,
    params: Mapping[str, Any],
    swept: Sequence[str],
    objective: str = "time",
    min_success: float = MIN_SUCCESS,
    trials: Sequence[Mapping[str, Any]] | None = None,
    plot: bool = True,
    execution: Mapping[str, Any] | None = None,
) -> dict[str, Path]:
    """results.json, summary.csv, results.md, the plots and best-params.json from the run
    table's rows; returns the paths written."""
    from workbench.bench.common import BenchmarkOutput, markdown_table

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summaries = summarise(rows)
    best, feasible = best_setting(summaries, objective, min_success)
    paths: dict[str, Path] = {}

    meta = BenchmarkOutput("sweep", out, params)
    doc = meta.document(summaries)
    doc["objective"] = {
        "name": objective,
        "measures": OBJECTIVES[objective][1],
        "constraint": f"success rate >= {min_success:g}",
        "kind": "constrained",
    }
    doc["best"] = None
    if best is not None:
        doc["best"] = {
            "params": best_params(best["setting"]),
            "objective": objective_value(best, objective),
            "success_rate": best["success_rate"],
            "feasible": feasible,
        }
    if trials is not None:
        doc["trials"] = list(trials)
    if execution is not None:
        doc["execution"] = dict(execution)
    doc = _finite(json.loads(json.dumps(doc, default=_json_default)))
    paths["json"] = out / "results.json"
    paths["json"].write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")

    paths["summary"] = out / "summary.csv"
    keys = list(dict.fromkeys(k for s in summaries for k in s))
    with paths["summary"].open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=keys, lineterminator="\n")
        writer.writeheader()
        for s in summaries:
            writer.writerow({k: "" if s.get(k) is None else s[k] for k in keys})

    if best is not None:
        paths["best"] = out / "best-params.json"
        paths["best"].write_text(
            json.dumps(best_params(best["setting"]), indent=2, sort_keys=True) + "\n",
            encoding="utf-8",
        )

    plot = _plot(out, summaries, swept) if plot else None
    if trials:
        plot = _history(out, trials, objective) or plot
    if plot is not None:
        paths["plot"] = plot

    columns = [(f"param.{name}", name, "{}") for name in swept] + COLUMNS
    m = meta.machine
    lines = [
        f"# sweep: {params.get('planner')} on {params.get('scenes')} scene(s) x "
        f"{params.get('seeds')} seed(s), {len(summaries)} setting(s), {len(rows)} runs",
        "",
        f"Machine: {m.get('cpu')}, {m.get('cores')} cores; commit `{meta.commit}`; "
        f"executor: {params.get('executor')}.",
        "",
        *_execution_line(execution),
        f"Objective: minimise the {OBJECTIVES[objective][1]}, subject to a success rate of "
        f"at least {min_success:.0%} (constrained, not penalised). Success intervals are "
        "Wilson 95 % score intervals.",
        "",
        markdown_table([_display(s) for s in summaries], columns),
        "",
    ]
    if best is not None:
        verdict = "meets" if feasible else "**no setting meets**"
        lines += [
            f"Best setting ({verdict} the success bar): `{best['setting']}` "
            f"({best['success_rate']:.1%} success), written to best-params.json "
            "(`workbench plan SCENE --params best-params.json`).",
            "",
        ]
    if plot is not None:
        lines += [f"![{plot.stem}]({plot.name})", ""]
    paths["md"] = out / "results.md"
    paths["md"].write_text("\n".join(lines), encoding="utf-8")
    return paths


def _execution_line(execution: Mapping[str, Any] | None) -> list[str]:
    if not execution or not execution.get("runs_written"):
        return []
    e = execution
    return [
        f"This invocation: {e['runs_written']} runs in {e['elapsed_s']:.1f} s on "
        f"{e['workers']} worker(s) ({e['runs_skipped']} already done); worker time not spent "
        f"in runs: {e['overhead_per_run_ms']:.1f} ms per run (scheduling, transfer, idle "
        "workers; measured on a shared machine unless stated).",
        "",
    ]


def _finite(value: Any) -> Any:
    """JSON has no infinity: an objective with nothing to measure is written as null."""
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def _plot(out: Path, summaries: Sequence[Mapping[str, Any]], swept: Sequence[str]) -> Path | None:
    """heatmap.png (two swept parameters: success rate, median time and checks per cell) or
    lines.png (one); nothing for other shapes (Optuna's settings are not a grid)."""
    if len(swept) not in (1, 2) or not summaries:
        return None
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    try:
        if len(swept) == 2:
            fig = Figure(figsize=(15, 4.5), dpi=110)
            _heatmap(fig, summaries, swept)
            path = out / "heatmap.png"
        else:
            fig = Figure(figsize=(9, 4.5), dpi=110)
            _lines(fig, summaries, swept[0])
            path = out / "lines.png"
        fig.tight_layout()
        fig.savefig(path)
    except Exception:  # noqa: BLE001 - a broken plot must not lose the results
        log.exception("sweep plot failed")
        return None
    return path


def _history(out: Path, trials: Sequence[Mapping[str, Any]], objective: str) -> Path | None:
    """history.png: each Optuna trial's objective, feasible and infeasible apart, with the
    best feasible value so far."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    done = [t for t in trials if t["value"] is not None]
    if not done:
        return None
    fig = Figure(figsize=(8, 4.5), dpi=110)
    ax = fig.add_subplot(111)
    for feasible, style, label in ((True, "o", "success bar met"), (False, "x", "below the bar")):
        pts = [(t["number"], t["value"]) for t in done if bool(t["feasible"]) is feasible]
        if pts:
            ax.plot(*zip(*pts, strict=True), style, ls="none", label=label)
    best, line = math.inf, []
    for t in sorted(done, key=lambda t: t["number"]):
        if t["feasible"]:
            best = min(best, t["value"])
        line.append((t["number"], best if math.isfinite(best) else np.nan))
    ax.step(*zip(*line, strict=True), where="post", label="best so far")
    ax.set_xlabel("trial")
    ax.set_ylabel(OBJECTIVES[objective][1])
    ax.legend()
    fig.tight_layout()
    path = out / "history.png"
    fig.savefig(path)
    return path


def _axis_values(summaries: Sequence[Mapping[str, Any]], name: str) -> list[Any]:
    return sorted({s[f"param.{name}"] for s in summaries})


def _heatmap(fig: Any, summaries: Sequence[Mapping[str, Any]], swept: Sequence[str]) -> None:
    xs, ys = _axis_values(summaries, swept[0]), _axis_values(summaries, swept[1])
    success = np.full((len(ys), len(xs)), np.nan)
    time_ms = np.full((len(ys), len(xs)), np.nan)
    checks = np.full((len(ys), len(xs)), np.nan)
    for s in summaries:
        i, j = ys.index(s[f"param.{swept[1]}"]), xs.index(s[f"param.{swept[0]}"])
        success[i, j] = 100 * s["success_rate"]
        if s["total_time_median_s"] is not None:
            time_ms[i, j] = 1e3 * s["total_time_median_s"]
        if s["collision_checks_median"] is not None:
            checks[i, j] = s["collision_checks_median"]
    low = np.nanmin(success) if np.isfinite(success).any() else 0.0
    # Checks beside time: they do not depend on the machine or its load.
    panels = (
        (success, "success rate (%)", "{:.0f}", "viridis", (min(low, 90.0), 100.0)),
        (time_ms, "plan + smooth median (ms)", "{:.0f}", "magma_r", (None, None)),
        (checks, "collision checks, median", "{:.0f}", "magma_r", (None, None)),
    )
    for k, (grid, title, fmt, cmap, (vmin, vmax)) in enumerate(panels):
        ax = fig.add_subplot(1, 3, k + 1)
        image = ax.imshow(grid, origin="lower", aspect="auto", cmap=cmap, vmin=vmin, vmax=vmax)
        fig.colorbar(image, ax=ax)
        ax.set_xticks(range(len(xs)), [f"{v:g}" if isinstance(v, float) else v for v in xs])
        ax.set_yticks(range(len(ys)), [f"{v:g}" if isinstance(v, float) else v for v in ys])
        ax.set_xlabel(swept[0])
        ax.set_ylabel(swept[1])
        ax.set_title(title)
        finite = grid[np.isfinite(grid)]
        mid = (finite.min() + finite.max()) / 2 if finite.size else 0.0
        for i in range(len(ys)):
            for j in range(len(xs)):
                if np.isfinite(grid[i, j]):
                    dark = (grid[i, j] < mid) == (cmap == "viridis")
                    ax.text(
                        j,
                        i,
                        fmt.format(grid[i, j]),
                        ha="center",
                        va="center",
                        color="white" if dark else "black",
                        fontsize=8,
                    )


def _lines(fig: Any, summaries: Sequence[Mapping[str, Any]], name: str) -> None:
    ordered = sorted(summaries, key=lambda s: s[f"param.{name}"])
    x = [s[f"param.{name}"] for s in ordered]
    ax = fig.add_subplot(1, 2, 1)
    rate = np.array([100 * s["success_rate"] for s in ordered])
    low = np.array([100 * s["success_ci_low"] for s in ordered])
    high = np.array([100 * s["success_ci_high"] for s in ordered])
    ax.errorbar(x, rate, yerr=[rate - low, high - rate], marker="o", capsize=3)
    ax.set_xlabel(name)
    ax.set_ylabel("success rate (%), Wilson 95 %")
    ax = fig.add_subplot(1, 2, 2)
    for key, label in (("total_time_median_s", "median"), ("total_time_p90_s", "p90")):
        y = [np.nan if s[key] is None else 1e3 * s[key] for s in ordered]
        ax.plot(x, y, marker="o", label=label)
    ax.set_xlabel(name)
    ax.set_ylabel("plan + smooth (ms)")
    ax.legend()
