"""`workbench bench servo`: the paper's Fig. 11/12 point-feature servo and sweeps around it.

Cases (benchmarks.md "servo"): the paper's initial conditions with each control law, then a
sweep over the initial lateral offset and depth of the fruit in the camera frame, then image
and depth measurement noise (seeded, `runs` runs per noisy case; rows give medians). Times are
settling times: the first time after which ||e_v1|| <= 1 px (centred) or |e_v2| <= 2 mm (at
depth) to the end of the 15 s run, None if never.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from workbench.servo.controller import ControllerOptions
from workbench.servo.simulate import (
    PAPER_D_BAR,
    PAPER_FRUIT,
    PAPER_T_INIT,
    SimOptions,
    SimResult,
    simulate,
)

COLUMNS = [
    ("case", "case", "{}"),
    ("runs", "runs", "{}"),
    ("centred_time_s", "centred (s)", "{:.2f}"),
    ("depth_time_s", "at depth (s)", "{:.2f}"),
    ("overshoot_m", "overshoot (m)", "{:.4f}"),
    ("peak_speed_m_s", "peak speed (m/s)", "{:.3f}"),
    ("final_error_px", "final error (px)", "{:.3f}"),
    ("final_depth_error_m", "final depth error (m)", "{:.5f}"),
]


def cases() -> list[tuple[str, SimOptions]]:
    """(name, options) of the deterministic cases; the noisy ones are added in `run`."""
    paper = SimOptions()
    out = [
        ("paper eq19", paper),
        (
            "paper eq16 (K=1, kp1=0.1)",
            replace(paper, controller=ControllerOptions(law="eq16", kp1=0.1, d_bar=PAPER_D_BAR)),
        ),
        (
            "paper eq19 + gate 50 px",
            replace(paper, controller=ControllerOptions(gate_sigma_px=50.0, d_bar=PAPER_D_BAR)),
        ),
    ]
    fruit = np.asarray(PAPER_FRUIT)
    for depth in (0.3, 0.5, 1.0):
        for dx, dy in ((0.0, 0.0), (0.1, -0.1), (0.2, 0.25), (-0.3, 0.15)):
            # lateral offset given at the paper's 0.5 m; scaled so the pixel offset is the same
            s = depth / 0.5
            t_init = (fruit[0] - dx * s, fruit[1] - dy * s, fruit[2] - depth)
            out.append(
                (
                    f"d0={depth:.1f} m offset=({dx:+.2f},{dy:+.2f})@0.5m",
                    replace(paper, t_init=tuple(float(v) for v in t_init)),
                )
            )
    return out


NOISE = ((0.5, 0.0), (1.0, 0.001), (2.0, 0.005))  # (pixel sigma px, depth sigma m)


def _row(name: str, results: list[SimResult]) -> dict[str, Any]:
    def med(values: Iterable[float | None]) -> float | None:
        vals = [v for v in values if v is not None]
        # a case that failed to settle in any run reports None, not a flattering median
        if len(vals) < len(results):
            return None
        return float(np.median(vals))

    return {
        "case": name,
        "runs": len(results),
        "centred_time_s": med(r.centred_time_s for r in results),
        "depth_time_s": med(r.depth_time_s for r in results),
        "overshoot_m": float(np.median([r.overshoot_m for r in results])),
        "peak_speed_m_s": float(np.median([r.peak_speed_m_s for r in results])),
        "final_error_px": float(np.median([r.final_error_px for r in results])),
        "final_depth_error_m": float(np.median([r.final_depth_error_m for r in results])),
    }


# -- plots (shared with `workbench servo-sim`) ----------------------------------------------
def plot_pixel_trajectory(fig, results: dict[str, SimResult], width=640, height=480) -> None:
    ax = fig.add_subplot(1, 1, 1)
    for name, r in results.items():
        ax.plot(r.column("u"), r.column("v"), label=name, lw=1.2)
        ax.plot(r.column("u")[0], r.column("v")[0], "o", ms=3, color=ax.lines[-1].get_color())
    ax.add_patch(
        __import__("matplotlib.patches").patches.Rectangle(
            (0, 0), width, height, fill=False, ls="--", color="grey"
        )
    )
    ax.plot([320], [240], "k+", ms=10)
    ax.set_xlabel("u (px)")
    ax.set_ylabel("v (px)")
    ax.invert_yaxis()
    ax.set_aspect("equal")
    ax.set_title("Fruit centre in the image (Fig. 11b); dashed: the 640x480 image")
    if len(results) <= 8:
        ax.legend(fontsize=7)


def plot_camera_path(fig, results: dict[str, SimResult], fruit=PAPER_FRUIT) -> None:
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    for name, r in results.items():
        p = r.camera_path * 1e3
        ax.plot(p[:, 0], p[:, 1], p[:, 2], label=name)
    ax.scatter(*[[c * 1e3] for c in fruit], color="red", label="fruit O")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    ax.set_title("Camera path (Fig. 11a)")
    if len(results) <= 8:
        ax.legend(fontsize=7)


def plot_errors(fig, r: SimResult) -> None:
    t = r.column("t")
    ax1 = fig.add_subplot(2, 1, 1)
    ax1.plot(t, r.column("e_px"), label="pixel error")
    ax1.axhline(1.0, ls=":", color="grey", label="1 px (centred)")
    ax1.set_yscale("log")
    ax1.set_ylabel("||e_v1|| (px)")
    ax1.set_title("Feature errors (Fig. 12)")
    ax2 = fig.add_subplot(2, 1, 2)
    ax2.plot(t, r.column("e_depth") * 1e3, label="depth error")
    ax2.set_ylabel("e_v2 (mm)")
    ax2.set_xlabel("t (s)")
    for ax in (ax1, ax2):
        for ts, c, what in (
            (r.centred_time_s, "C1", "centred (<= 1 px)"),
            (r.depth_time_s, "C2", "at depth (<= 2 mm)"),
        ):
            if ts is not None:
                ax.axvline(ts, color=c, ls="--", lw=0.8, label=f"{what} at {ts:.2f} s")
        ax.legend(fontsize="small", loc="upper right")


def plot_velocities(fig, r: SimResult) -> None:
    ax = fig.add_subplot(1, 1, 1)
    t = r.column("t")
    for name in ("vx", "vy", "vz"):
        ax.plot(t, r.column(name), label=name)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("camera velocity (m/s)")
    ax.set_title("Camera velocity in the camera frame (Fig. 12)")
    ax.legend()


def run(args: Any) -> int:
    """Entry point for `workbench bench servo` (an argparse Namespace with runs, seed, out)."""
    if getattr(args, "param", None):
        raise ValueError("--param is not supported by bench servo")
    runs = 20 if getattr(args, "runs", None) is None else int(args.runs)
    seed = 0 if getattr(args, "seed", None) is None else int(args.seed)
    out = getattr(args, "out", None) or "out/bench-servo"
    return run_benchmark(runs, seed, out, quiet=getattr(args, "quiet", False))


def run_benchmark(
    runs: int = 20, seed: int = 0, out_dir: str | Path = "out/bench-servo", *, quiet: bool = False
) -> int:
    """Run the servo benchmark; write results.{json,csv,md} and plots. Returns an exit code
    (0 when the paper case meets section 6: centred, at depth, no overshoot, centring first)."""
    from workbench.bench.common import BenchmarkOutput, progress

    if runs < 1:
        raise ValueError(f"runs = {runs}: must be >= 1")
    rng = np.random.default_rng(seed)
    rows: list[dict[str, Any]] = []
    shown: dict[str, SimResult] = {}
    det = cases()
    for name, opts in progress(det, "servo", quiet=quiet):
        res = simulate(opts)
        rows.append(_row(name, [res]))
        if name.startswith("paper") or "offset=(+0.00" not in name:
            shown[name] = res
    paper = simulate(SimOptions())
    for px, dm in progress(NOISE, "servo noise", quiet=quiet):
        opts = SimOptions(pixel_noise_px=px, depth_noise_m=dm)
        results = [simulate(opts, np.random.default_rng(rng.integers(2**63))) for _ in range(runs)]
        rows.append(_row(f"paper + noise {px} px / {dm * 1e3:.0f} mm", results))
    ok = (
        paper.centred_time_s is not None
        and paper.depth_time_s is not None
        and paper.centred_time_s < paper.depth_time_s
        and paper.overshoot_m == 0.0
        and bool(np.all(np.diff(paper.column("e_px")) <= 0))
    )
    out = BenchmarkOutput(
        "servo",
        out_dir,
        params={
            "runs": runs,
            "seed": seed,
            "rate_hz": 30.0,
            "duration_s": 15.0,
            "d_bar_m": PAPER_D_BAR,
            "t_init_m": PAPER_T_INIT,
            "fruit_m": PAPER_FRUIT,
            "noise": [list(n) for n in NOISE],
        },
    )
    few = {k: v for k, v in shown.items() if k.startswith("paper")}
    notes = (
        f"Paper (Fig. 12): centred by about 6 s, at depth by about 10 s. Measured (eq. 19): "
        f"centred {paper.centred_time_s:.2f} s, at depth {paper.depth_time_s:.2f} s. "
        f"Noisy rows: medians over {runs} seeded runs; a time is '-' if any run never settled."
    )
    out.write(
        rows,
        columns=COLUMNS,
        notes=notes,
        title="Benchmark servo: the paper's Fig. 11/12 translation controller",
        plots={
            "pixel_trajectory": lambda fig: plot_pixel_trajectory(fig, shown),
            "camera_path": lambda fig: plot_camera_path(fig, few),
            "errors": lambda fig: plot_errors(fig, paper),
            "velocities": lambda fig: plot_velocities(fig, paper),
        },
    )
    return 0 if ok else 1
