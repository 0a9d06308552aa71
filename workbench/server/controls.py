"""The workbench's GUI panel: the planner's options, the actions, the status line and stats.

Labels are part of the interface (users and the browser tests find controls by their visible
text): sliders `gamma`, `lambda`, `P_goal`, `P_min`, `P_max`, `step`, numbers `iterations`,
`seed`; buttons `Plan`, `Animate`, `Servo`, `Pick`, `Random scene`, `Save scene`, `Export`,
`Record`, `Demo`, `Compare A/B` (with dropdowns `planner A`, `planner B`); the upload buttons
`Load scene` and `Load parameters`; the checkbox `show perceived world`. The status line is
markdown reading `status: <status>`. The `Playback` folder (`Play`, `Pause`, `Step`, `speed`,
`loop`, `timeline`) belongs to `workbench.server.playback`.

`Controls` only builds widgets and reads them back (`params()`); what the buttons do is wired by
the session (`workbench.server.app`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import viser

from workbench.server.palette import legend_html

PLANNER_NAMES = ("irrt", "rrt", "rrt-connect", "rrt-star", "rrt-star-connect", "informed-rrt-star")
JOINT_LABELS = ("q1 base", "q2 shoulder", "q3 elbow", "q4 wrist 1", "q5 wrist 2", "q6 wrist 3")


@dataclass(frozen=True)
class Slider:
    label: str  # visible label
    param: str  # planner option name (interfaces spec)
    lo: float
    hi: float
    step: float
    initial: float


# Ranges are those the options accept (IRRTOptions.__post_init__): a slider at its edge is still
# valid; cross-field rules (P_min <= P_max < P_goal) are checked when a plan is requested.
SLIDERS = (
    Slider("gamma", "gamma", 0.05, 1.0, 0.05, 0.5),
    Slider("lambda", "lambda", 0.05, 5.0, 0.05, 1.25),
    Slider("P_goal", "p_goal", 0.0, 1.0, 0.01, 0.9),
    Slider("P_min", "p_min", 0.0, 1.0, 0.01, 0.05),
    Slider("P_max", "p_max", 0.0, 1.0, 0.01, 0.5),
    Slider("step", "step", 0.02, 1.0, 0.01, 0.2),
)
# (visible label, option) of the IRRT components; the last two are post-processing switches.
COMPONENTS = (
    ("ellipsoid bias", "ellipsoid"),
    ("adaptive P_out", "adaptive"),
    ("density reduction", "density_reduction"),
    ("greedy shortcut", "shortcut"),
    ("B-spline", "bspline"),
)
IRRT_ONLY = {
    "gamma",
    "lambda",
    "p_goal",
    "p_min",
    "p_max",
    "ellipsoid",
    "adaptive",
    "density_reduction",
}
ACTIONS = (
    "Plan",
    "Animate",
    "Servo",
    "Pick",
    "Random scene",
    "Save scene",
    "Export",
    "Record",
    "Demo",
)
TOUR_BUTTONS = ("Back", "Pause tour", "Next")
RESULTS_WIDTH_PX = 330


class Controls:
    """Widgets of one client's panel (built on `client.gui`)."""

    def __init__(self, gui: viser.GuiApi, *, dof: int = 6) -> None:
        self.gui = gui
        self.status = gui.add_markdown("status: idle")
        self.message = gui.add_markdown("")  # bad input and hints, kept beside the status
        self.progress = gui.add_progress_bar(0.0, visible=False, animated=True)
        with gui.add_folder("Planner"):
            self.planner = gui.add_dropdown("planner", PLANNER_NAMES, initial_value="irrt")
            self.world = gui.add_dropdown("world", ("true", "perceived"), initial_value="true")
            self.endpoint_mode = gui.add_dropdown(
                "endpoint", ("look-at", "paper"), initial_value="look-at"
            )
            self.sliders: dict[str, viser.GuiSliderHandle] = {
                s.param: gui.add_slider(s.label, s.lo, s.hi, s.step, s.initial) for s in SLIDERS
            }
            self.iterations = gui.add_number("iterations", 20000, min=100, max=500000, step=100)
            self.seed = gui.add_number("seed", 1, min=0, max=2**31 - 1, step=1)
            # not in the paper: return the straight start -> X_end motion when it is free
            self.try_direct = gui.add_checkbox(
                "try direct",
                False,
                hint="first try the straight start -> X_end motion; return it when it is free "
                "(as OMPL's BIT* does; not in the paper)",
            )
        with gui.add_folder("IRRT components"):
            self.components = {param: gui.add_checkbox(label, True) for label, param in COMPONENTS}
        with gui.add_folder("Actions"):
            self.buttons: dict[str, viser.GuiButtonHandle] = {
                name: gui.add_button(name) for name in ACTIONS
            }
            # Random scene draws from its own seed (advanced on each press), not the planner's.
            self.scene_seed = gui.add_number("scene seed", 1, min=0, max=2**31 - 1, step=1)
            self.upload = gui.add_upload_button("Load scene", mime_type="*/*")
            # a parameter file, e.g. a sweep's best-params.json (workbench.server.params_upload)
            self.params_upload = gui.add_upload_button("Load parameters", mime_type="*/*")
        # The tour's own controls, shown while it runs (workbench.server.tour).
        self.tour_folder = gui.add_folder("Tour", visible=False)
        with self.tour_folder:
            self.tour_buttons: dict[str, viser.GuiButtonHandle] = {
                name: gui.add_button(name) for name in TOUR_BUTTONS
            }
        with gui.add_folder("A/B comparison", expand_by_default=False):
            self.planner_a = gui.add_dropdown("planner A", PLANNER_NAMES, initial_value="rrt")
            self.planner_b = gui.add_dropdown("planner B", PLANNER_NAMES, initial_value="irrt")
            self.buttons["Compare A/B"] = gui.add_button("Compare A/B")
        with gui.add_folder("Show"):  # short labels: a long one wraps in the label column
            self.show_tree = gui.add_checkbox("tree", True)
            self.show_ellipsoid = gui.add_checkbox("ellipsoid", True)
            self.show_shell = gui.add_checkbox("X_end shell", True)
            self.show_perceived = gui.add_checkbox("perceived world", False)
            self.collision_geometry = gui.add_checkbox("collision shapes", False)
            self.live_replan = gui.add_checkbox("replan on drag", True)
            self.buttons["Reset view"] = gui.add_button("Reset view")
        with gui.add_folder("Start configuration", expand_by_default=False):
            self.joints = [
                gui.add_slider(f"{label} (deg)", -360.0, 360.0, 0.1, 0.0)
                for label in JOINT_LABELS[:dof]
            ]
            self.camera_readout = gui.add_markdown("")
        # The exact start (rad) the sliders were last set to, and the slider values that show
        # it: a joint whose slider still reads its shown value keeps the exact value (the
        # sliders round to 0.1 degree; Save scene must not move the start).
        self._start_exact = np.zeros(dof)
        self._start_shown: list[float] = [0.0] * dof
        # Results where the eye is: a panel docked on the left of the 3-D view with the
        # legend, the run's statistics and the comparison tables.
        self.results_panel = gui.add_panel()
        with self.results_panel.add_tab("Results"):
            with gui.add_folder("Legend"):
                self.legend = gui.add_html(legend_html())
            with gui.add_folder("Stats"):
                self.stats = gui.add_markdown("no run yet")
                self.ab_table = gui.add_markdown("")  # A/B: both runs side by side
            with gui.add_folder("Runs on this scene"):
                self.compare = gui.add_markdown("")
        self.results_panel.dock_left()
        self.results_panel.set_width(RESULTS_WIDTH_PX)
        self._busy_widgets: list[Any] = [
            *self.buttons.values(),
            self.upload,
            self.params_upload,
            self.planner,
            self.world,
            self.endpoint_mode,
            self.planner_a,
            self.planner_b,
            self.scene_seed,
            *self.joints,
        ]
        self._never_busy = [self.buttons["Plan"], self.buttons["Reset view"]]

    # -- reading ----------------------------------------------------------------------------
    def params(self, planner: str | None = None) -> dict[str, Any]:
        """The planner options the panel sets, for `workbench.api.plan(**params)`; options the
        planner (default: the chosen one) does not have are left out (IRRT's knobs mean
        nothing to RRT)."""
        planner = planner or self.planner.value
        out: dict[str, Any] = {s.param: float(self.sliders[s.param].value) for s in SLIDERS}
        out["max_iterations"] = int(self.iterations.value)
        out["try_direct"] = bool(self.try_direct.value)
        for param, box in self.components.items():
            out[param] = bool(box.value)
        if planner != "irrt":
            out = {k: v for k, v in out.items() if k not in IRRT_ONLY}
        return out

    def start_configuration(self) -> np.ndarray:
        """(6,) rad: the exact start for joints whose slider was not moved since it was set,
        the slider's value (degrees) for the others."""
        q = np.array(self._start_exact, float)
        for i, (s, shown) in enumerate(zip(self.joints, self._start_shown, strict=True)):
            if float(s.value) != shown:
                q[i] = math.radians(float(s.value))
        return q

    def set_start_configuration(self, q: np.ndarray) -> None:
        """Show the start q (rad) on the sliders (rounded to 0.1 degree) and keep it exactly."""
        self._start_exact = np.array(q, float)
        self._start_shown = [float(round(v, 1)) for v in np.degrees(self._start_exact)]
        for s, v in zip(self.joints, self._start_shown, strict=False):
            s.value = v

    # -- writing ----------------------------------------------------------------------------
    def set_busy(self, busy: bool) -> None:
        """Disable the actions while a job runs (one job per client); `Plan` stays enabled so
        that a new request can supersede the running one (latest wins)."""
        for w in self._busy_widgets:
            w.disabled = busy and not any(w is k for k in self._never_busy)
        self.progress.visible = busy
        if not busy:
            self.progress.value = 0.0

    def set_status(self, status: str, detail: str = "") -> None:
        self.status.content = f"status: {status}" + (f" — {detail}" if detail else "")

    def show_message(self, text: str) -> None:
        """A visible message for bad input (kept until the next one or a clear)."""
        self.message.content = f"**{text}**" if text else ""

    def set_stats(
        self, rows: dict[str, Any] | list[tuple[str, dict[str, Any]]], caption: str = ""
    ) -> None:
        """The Stats table: flat rows, or groups of rows (a bold header row per group), and a
        caption line above it (e.g. the run's cause)."""
        groups = [("", rows)] if isinstance(rows, dict) else rows
        lines = ([caption, ""] if caption else []) + ["| | |", "|---|---|"]
        for name, group in groups:
            if name:
                lines.append(f"| **{name}** | |")
            for key, value in group.items():
                lines.append(f"| {key} | {_fmt(value)} |")
        self.stats.content = "\n".join(lines)
        self.ab_table.content = ""

    def set_ab_table(self, a: dict[str, Any], b: dict[str, Any]) -> None:
        """Planner A's and B's statistics side by side (rows: every key either run has)."""
        keys = list(dict.fromkeys([*a, *b]))
        fmt = _fmt
        lines = ["| | A | B |", "|---|---|---|"]
        lines += [f"| {k} | {fmt(a.get(k))} | {fmt(b.get(k))} |" for k in keys]
        self.stats.content = "**A/B comparison**, same scene, seed and options"
        self.ab_table.content = "\n".join(lines)

    def set_comparison(self, runs: list[dict[str, Any]]) -> None:
        """The runs made on the current scene, newest last, each labelled with its cause (the
        Plan button, a drag, the tour, ...) and the options it changed from the defaults."""
        if not runs:
            self.compare.content = ""
            return
        lines = [
            "each run: what started it, planner, seed, options changed from the defaults",
            "",
            "| # | run | status | ms | cost |",
            "|---|---|---|---|---|",
        ]
        for r in runs[-8:]:
            label = f"{r['cause']}: {r['planner']}, seed {r['seed']}"
            if r.get("changed"):
                label += ", " + r["changed"]
            lines.append(
                f"| {r['n']} | {label} | {r['status']} | {1e3 * r['time_s']:.0f} "
                f"| {_fmt(r['cost'])} {r.get('unit', 'rad')} |"
            )
        self.compare.content = "\n".join(lines)


def changed_options(params: dict[str, Any]) -> str:
    """The options in params that differ from the panel's defaults, e.g. "gamma 0.2"."""
    defaults: dict[str, Any] = {s.param: s.initial for s in SLIDERS}
    defaults.update({param: True for _label, param in COMPONENTS})
    defaults.update(max_iterations=20000, try_direct=False, orientation="look-at")
    out = []
    for key, value in params.items():
        if key in defaults and value != defaults[key]:
            out.append(f"{key} {_fmt(value) if isinstance(value, float) else value}")
    return ", ".join(out)


def _fmt(v: Any) -> str:
    """A table cell: floats to 4 significant digits, None blank, booleans yes / no."""
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.4g}"
    return "" if v is None else str(v)
