"""`workbench bench table1`: the paper's Table 1 in 2-D and 3-D point spaces (benchmarks.md).

Protocol: every planner gets the same step (range) and edge resolution, the same seeds
(run r uses `numpy.random.default_rng(seed + r)` for every planner) and the same checker.
Baselines use OMPL's default goal bias 0.05. The improved RRT's cost is that of its smoothed
path (greedy shortcut + B-spline, as in the paper); every baseline row gives its raw cost and
its cost after the same smoothing. The asymptotically optimal planners run in two modes:
`first` (stop at the first solution) and `budget` (refine up to `--budget-samples` samples,
default 2266: the mean sample count of the paper's RRT*-Connect row, the row its sample and
time claims compare with; in this mode the samples ratio is IRRT's samples over that count).

Point-space defaults (the paper gives none), for the 100 mm environments: step = 8 mm and an
edge resolution of 0.5 mm (a sixteenth of the step, far below the 6-15 mm fruit radii, so no
fruit is clipped between checks). The step was chosen by a sweep over 5, 8 and 10 mm (30 seeded
runs of IRRT and RRT per environment): 5 mm needs ~200-240 IRRT samples, 8 mm ~140, 10 mm
~100-130 with a longer smoothed path in 2-D; 8 mm is the shortest step that keeps IRRT near the
paper's 162 samples. It applies to every planner alike. `--step` and `--resolution` change
both for every planner; `--param key=value` sets IRRT options.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from workbench.bench.common import BenchmarkOutput, progress, summarise
from workbench.resources import scene_path

log = logging.getLogger(__name__)

DEFAULT_STEP_MM = 8.0
DEFAULT_RESOLUTION_MM = 0.5
DEFAULT_RUNS = 200
DEFAULT_BUDGET_SAMPLES = 2266  # the paper's Table 1: RRT*-Connect drew 2 266 samples
DEFAULT_OUT = "out/bench-table1"
SCENE_DIR = scene_path("points")
DEFAULT_ENVS = (SCENE_DIR / "table1-2d.json", SCENE_DIR / "table1-3d.json")

# (planner, mode) rows, in the order of the paper's table plus the extra baselines
CASES: tuple[tuple[str, str | None], ...] = (
    ("rrt", None),
    ("rrt-connect", None),
    ("rrt-star", "first"),
    ("rrt-star", "budget"),
    ("rrt-star-connect", "first"),
    ("rrt-star-connect", "budget"),
    ("informed-rrt-star", "first"),
    ("informed-rrt-star", "budget"),
    ("irrt", None),
)

COLUMNS = [
    ("env", "env", "{}"),
    ("planner", "planner", "{}"),
    ("mode", "mode", "{}"),
    ("runs", "runs", "{}"),
    ("success_rate", "success", "{:.1%}"),
    ("cost_mean", "cost (mm)", "{:.2f}"),
    ("raw_cost_mean", "raw cost", "{:.2f}"),
    ("smoothed_cost_mean", "smoothed cost", "{:.2f}"),
    ("time_mean_s", "time (s)", "{:.4f}"),
    ("time_median_s", "time median", "{:.4f}"),
    ("total_time_mean_s", "time incl. smoothing", "{:.4f}"),
    ("samples_mean", "samples", "{:.1f}"),
    ("nodes_mean", "tree nodes", "{:.1f}"),
    ("collision_checks_mean", "edge checks", "{:.1f}"),
]


@dataclass(frozen=True, kw_only=True)
class Table1Config:
    envs: tuple[Path, ...] = DEFAULT_ENVS
    runs: int = DEFAULT_RUNS
    seed: int = 0
    out: Path = Path(DEFAULT_OUT)
    step: float = DEFAULT_STEP_MM
    resolution: float = DEFAULT_RESOLUTION_MM
    budget_samples: int = DEFAULT_BUDGET_SAMPLES
    max_iterations: int = 50000
    irrt_params: tuple[tuple[str, str], ...] = ()
    cases: tuple[tuple[str, str | None], ...] = CASES
    show_progress: bool = True

    def __post_init__(self) -> None:
        for name in ("runs", "budget_samples", "max_iterations"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 1):
                raise ValueError(f"{name}={v!r} is out of range: allowed integers >= 1")
        for name in ("step", "resolution"):
            v = getattr(self, name)
            if not v > 0:
                raise ValueError(f"{name}={v!r} is out of range: allowed (0, inf)")


def _load_env(path: Path):
    from workbench.scene import load_point_scene

    return load_point_scene(path)


def planner_for(name: str, mode: str | None, cfg: Table1Config):
    from workbench.planners import make_options, options_from_params
    from workbench.planners.registry import PLANNERS

    common: dict[str, Any] = {"step": cfg.step, "max_iterations": cfg.max_iterations}
    if mode is not None:
        common["mode"] = mode
        if mode == "budget":
            common["max_samples"] = cfg.budget_samples
    if name == "irrt" and cfg.irrt_params:
        opts = options_from_params(
            name, {**{k: str(v) for k, v in common.items()}, **dict(cfg.irrt_params)}
        )
    else:
        opts = make_options(name, **common)
    return PLANNERS[name](opts)


def run_case(scene, name: str, mode: str | None, cfg: Table1Config) -> list[dict[str, Any]]:
    """Per-run records of one (environment, planner, mode)."""
    from workbench.smoothing import euclidean_length, smooth_path
    from workbench.world.points import PointWorld

    world = PointWorld.from_scene(scene, resolution=cfg.resolution)
    planner = planner_for(name, mode, cfg)
    start, goal = np.array(scene.start, float), np.array(scene.goal, float)
    records = []
    for r in range(cfg.runs):
        rng = np.random.default_rng(cfg.seed + r)
        res = planner.plan(world.space, world, start, goal, rng)
        rec: dict[str, Any] = {
            "run": r,
            "success": res.success,
            "status": res.status.value,
            "time_s": res.stats.planning_time_s,
            "samples": res.stats.samples,
            "nodes": res.stats.tree_nodes,
            "collision_checks": res.stats.collision_checks,
            "raw_cost": None,
            "smoothed_cost": None,
            "smooth_time_s": None,
            "fell_back": None,
            "result": res,
        }
        if res.success:
            t0 = time.perf_counter()
            sm = smooth_path(res.path, world, resolution=cfg.resolution)
            rec["smooth_time_s"] = time.perf_counter() - t0
            rec["raw_cost"] = euclidean_length(res.path)
            rec["smoothed_cost"] = euclidean_length(sm.smoothed_path)
            rec["fell_back"] = sm.fell_back
            rec["smoothed_path"] = sm.smoothed_path
        records.append(rec)
    return records


def summarise_case(env: str, name: str, mode: str | None, recs: list[dict]) -> dict[str, Any]:
    ok = [r for r in recs if r["success"]]

    def mean(key: str, rows=ok):
        return summarise(r[key] for r in rows)["mean"]

    raw = summarise(r["raw_cost"] for r in ok)
    smooth = summarise(r["smoothed_cost"] for r in ok)
    t = summarise(r["time_s"] for r in recs)
    total = summarise(r["time_s"] + (r["smooth_time_s"] or 0.0) for r in recs)
    cost = smooth if name == "irrt" else raw
    return {
        "env": env,
        "planner": name,
        "mode": mode,
        "runs": len(recs),
        "success_rate": len(ok) / len(recs) if recs else None,
        "cost_mean": cost["mean"],
        "smoothed_cost_mean": smooth["mean"],
        "cost_median": cost["median"],
        "time_mean_s": t["mean"],
        "time_median_s": t["median"],
        "samples_mean": summarise(r["samples"] for r in recs)["mean"],
        "nodes_mean": summarise(r["nodes"] for r in recs)["mean"],
        # additions beyond the interfaces spec's required fields
        "raw_cost_mean": raw["mean"],
        "raw_cost_median": raw["median"],
        "smoothed_cost_median": smooth["median"],
        "cost_p10": cost["p10"],
        "cost_p90": cost["p90"],
        "time_p10_s": t["p10"],
        "time_p90_s": t["p90"],
        "total_time_mean_s": total["mean"],
        "total_time_median_s": total["median"],
        "smooth_time_mean_s": mean("smooth_time_s"),
        "samples_median": summarise(r["samples"] for r in recs)["median"],
        "collision_checks_mean": summarise(r["collision_checks"] for r in recs)["mean"],
        "smoothing_fell_back": sum(1 for r in ok if r["fell_back"]),
    }


def _ratio(a: float | None, b: float | None) -> float | None:
    if a is None or b is None or b == 0:
        return None
    return a / b


def claims(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The paper's three claims (Table 1 text) as measured ratios per environment and mode."""
    out = []
    by = {(r["env"], r["planner"], r["mode"]): r for r in rows}
    envs = list(dict.fromkeys(r["env"] for r in rows))
    for env in envs:
        irrt, rrt = by.get((env, "irrt", None)), by.get((env, "rrt", None))
        for mode in ("first", "budget"):
            rsc = by.get((env, "rrt-star-connect", mode))
            if irrt and rsc:
                out.append(
                    {
                        "env": env,
                        "mode": mode,
                        "claim": "samples IRRT / RRT*-Connect",
                        "paper": 162 / 2266,
                        "target_max": 0.071,
                        "measured": _ratio(irrt["samples_mean"], rsc["samples_mean"]),
                    }
                )
                out.append(
                    {
                        "env": env,
                        "mode": mode,
                        "claim": "time IRRT / RRT*-Connect (planning)",
                        "paper": 0.11 / 0.79,
                        "target_max": 0.139,
                        "measured": _ratio(irrt["time_mean_s"], rsc["time_mean_s"]),
                    }
                )
                out.append(
                    {
                        "env": env,
                        "mode": mode,
                        "claim": "time IRRT incl. smoothing / RRT*-Connect (planning)",
                        "paper": 0.11 / 0.79,
                        "target_max": 0.139,
                        "measured": _ratio(irrt["total_time_mean_s"], rsc["time_mean_s"]),
                    }
                )
        if irrt and rrt:
            out.append(
                {
                    "env": env,
                    "mode": None,
                    "claim": "cost IRRT (smoothed) / RRT (raw)",
                    "paper": 37.35 / 45.10,
                    "target_max": 0.828,
                    "measured": _ratio(irrt["cost_mean"], rrt["raw_cost_mean"]),
                }
            )
            out.append(
                {
                    "env": env,
                    "mode": None,
                    "claim": "cost IRRT (smoothed) / RRT (smoothed alike)",
                    "paper": None,
                    "target_max": None,
                    "measured": _ratio(irrt["cost_mean"], rrt["smoothed_cost_mean"]),
                }
            )
    for c in out:
        m, tmax = c["measured"], c["target_max"]
        c["holds"] = None if (m is None or tmax is None) else bool(m <= tmax)
    return out


def claims_markdown(cl: list[dict[str, Any]]) -> str:
    lines = [
        "## The paper's claims, measured",
        "",
        "| env | mode | ratio | measured | paper | target | holds |",
        "|---|---|---|---|---|---|---|",
    ]
    for c in cl:
        f = lambda v: "-" if v is None else f"{v:.3f}"  # noqa: E731
        holds = {None: "-", True: "yes", False: "no"}[c["holds"]]
        lines.append(
            f"| {c['env']} | {c['mode'] or '-'} | {c['claim']} | {f(c['measured'])} | "
            f"{f(c['paper'])} | {f(c['target_max'])} | {holds} |"
        )
    lines += [
        "",
        "`first`: RRT*-Connect stopped at its first solution; `budget`: it refined up to "
        "the sample budget. The improved RRT stops at its first path in both cases; its cost "
        "is its smoothed path's, the baselines' raw cost is what the paper compares against.",
    ]
    return "\n".join(lines)


def _plots(rows: list[dict], examples: dict[str, tuple[Any, dict]]):
    def bars(key: str, ylabel: str):
        def draw(fig) -> None:
            envs = list(dict.fromkeys(r["env"] for r in rows))
            labels = list(
                dict.fromkeys(r["planner"] + (f" ({r['mode']})" if r["mode"] else "") for r in rows)
            )
            axs = fig.subplots(1, len(envs), squeeze=False)[0]
            for ax, env in zip(axs, envs, strict=True):
                vals = [
                    next(
                        (
                            r[key]
                            for r in rows
                            if r["env"] == env
                            and r["planner"] + (f" ({r['mode']})" if r["mode"] else "") == lab
                        ),
                        None,
                    )
                    for lab in labels
                ]
                ax.bar(
                    range(len(labels)),
                    [v if v is not None else 0 for v in vals],
                    color=["tab:red" if lab == "irrt" else "tab:blue" for lab in labels],
                )
                ax.set_xticks(range(len(labels)), labels, rotation=60, ha="right", fontsize=7)
                ax.set_title(env)
                ax.set_ylabel(ylabel)

        return draw

    plots = {
        "cost": bars("cost_mean", "cost (mm)"),
        "time": bars("time_mean_s", "time (s)"),
        "samples": bars("samples_mean", "samples"),
    }

    def tree_plot(scene, rec):
        def draw(fig) -> None:
            res = rec["result"]
            three = scene.dim == 3
            ax = fig.add_subplot(projection="3d" if three else None)
            edges = res.tree.edges()
            for seg in edges:
                ax.plot(*seg.T, color="tab:blue", lw=0.5)
            ax.plot(*res.path.T, color="tab:orange", lw=1, label="raw")
            if "smoothed_path" in rec:
                ax.plot(*rec["smoothed_path"].T, color="tab:red", lw=2, label="smoothed")
            if not three:
                from matplotlib.patches import Circle

                for o in scene.obstacles:
                    ax.add_patch(Circle(o.center, o.radius, color="tab:green", alpha=0.5))
                ax.set_aspect("equal")
            else:
                u, v = np.mgrid[0 : 2 * np.pi : 16j, 0 : np.pi : 8j]
                for o in scene.obstacles:
                    c, r = o.center, o.radius
                    ax.plot_wireframe(
                        c[0] + r * np.cos(u) * np.sin(v),
                        c[1] + r * np.sin(u) * np.sin(v),
                        c[2] + r * np.cos(v),
                        color="tab:green",
                        lw=0.3,
                    )
            ax.scatter(*np.array([scene.start, scene.goal]).T, color="red")
            ax.set_title(f"{scene.name}: improved RRT, run 0")
            ax.legend(loc="upper left")

        return draw

    for env, (scene, rec) in examples.items():
        if rec is not None and rec["success"]:
            plots[f"tree-{env}"] = tree_plot(scene, rec)
    return plots


def run_table1(cfg: Table1Config) -> dict[str, Any]:
    from workbench.points_api import MIN_RESOLUTION_FRACTION

    scenes = [_load_env(p) for p in cfg.envs]
    for scene in scenes:  # the smoothing samples at `resolution`: bound it (issue 12)
        smallest = MIN_RESOLUTION_FRACTION * min(hi - lo for lo, hi in scene.bounds)
        if not cfg.resolution >= smallest:
            raise ValueError(
                f"--resolution {cfg.resolution!r}: must be >= {smallest:g} for {scene.name} "
                f"({MIN_RESOLUTION_FRACTION:g} of its smallest side)"
            )
    rows: list[dict[str, Any]] = []
    examples: dict[str, tuple[Any, dict | None]] = {}
    jobs = [(s, name, mode) for s in scenes for name, mode in cfg.cases]
    it = progress(jobs, "table1") if cfg.show_progress else jobs
    for scene, name, mode in it:
        recs = run_case(scene, name, mode, cfg)
        rows.append(summarise_case(scene.name, name, mode, recs))
        if name == "irrt":
            examples[scene.name] = (scene, recs[0] if recs else None)
    cl = claims(rows)
    params = {
        "envs": [str(p) for p in cfg.envs],
        "runs": cfg.runs,
        "seed": cfg.seed,
        "step": cfg.step,
        "resolution": cfg.resolution,
        "budget_samples": cfg.budget_samples,
        "max_iterations": cfg.max_iterations,
        "goal_bias": 0.05,
        "irrt_params": dict(cfg.irrt_params),
        "units": "mm",
    }
    out = BenchmarkOutput("table1", cfg.out, params)
    paths = out.write(
        rows,
        columns=COLUMNS,
        plots=_plots(rows, examples),
        notes=claims_markdown(cl),
        title="Table 1: planners in 2-D and 3-D point spaces",
        extra={"claims": cl},
    )
    return {"rows": rows, "claims": cl, "paths": paths}


def run(args: Any) -> int:
    """Entry point of `workbench bench table1` (args from workbench.cli.bench_cmd)."""
    from workbench.planners import parse_param_strings

    envs = tuple(Path(p) for p in (getattr(args, "env", None) or DEFAULT_ENVS))
    for p in envs:
        if not p.is_file():
            raise ValueError(f"--env {p}: no such file")
    params = parse_param_strings(getattr(args, "param", None) or [])
    cfg = Table1Config(
        envs=envs,
        runs=args.runs if getattr(args, "runs", None) is not None else DEFAULT_RUNS,
        seed=getattr(args, "seed", None) or 0,
        out=Path(getattr(args, "out", None) or DEFAULT_OUT),
        step=getattr(args, "step", None) or DEFAULT_STEP_MM,
        resolution=getattr(args, "resolution", None) or DEFAULT_RESOLUTION_MM,
        budget_samples=getattr(args, "budget_samples", None) or DEFAULT_BUDGET_SAMPLES,
        irrt_params=tuple(params.items()),
    )
    if params:  # fail fast on unknown/invalid IRRT params
        planner_for("irrt", None, cfg)
    result = run_table1(cfg)
    report = result["paths"]["md"].read_text(encoding="utf-8")
    report += f"\nwrote {', '.join(str(p) for p in result['paths'].values())}"
    return (0 if all(r["success_rate"] for r in result["rows"]) else 1), report
