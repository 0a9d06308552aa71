"""The headless API: one call from a scene to a smoothed joint path (paper Fig. 9, steps 1-3).

    scene = workbench.load_scene("scenes/demo.json")
    result = workbench.plan(scene, planner="irrt", seed=1, gamma=0.4)
    result.status, result.smoothed_path, result.to_json()

The browser server and the CLI are thin layers over these functions.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from workbench import planners
from workbench.endpoint import Endpoint, EndpointOptions, EndpointSequence, endpoint_sequence
from workbench.planners.options import check_seed
from workbench.robot.ur3 import UR3, pose_from_xyz_rpy
from workbench.scene.model import Scene
from workbench.smoothing import (
    SmoothingOptions,
    TimingOptions,
    densify_polyline,
    joint_path_cost,
    smooth_path,
    time_parameterise,
)
from workbench.world import DEFAULT_CHECKER, arm_space, checker_class, coal_recheck
from workbench.world.arm import DEFAULT_RESOLUTION, ArmWorld

RESULT_FORMAT = "vsirrt-result/1"
WORLDS = ("true", "perceived")
# --param keys that belong to the pipeline rather than to the planner's options.
ENDPOINT_KEYS = (
    "orientation",
    "fov",
    "shell_ratio",
    "max_attempts",
    "endpoint_tries",
    "try_growth",
)
SMOOTHING_KEYS = ("shortcut", "shortcut_direct", "bspline", "max_repairs")
TIMING_KEYS = ("speed_factor", "acceleration_limit")
PIPELINE_KEYS = ("resolution", "voxel", "checker")
# [decision, issue 12] Ranges of the pipeline options, so that no value asks for an unbounded
# amount of work: `resolution` (rad between edge checks; 1e-3 rad is 50x finer than the
# default and keeps a 0.2 rad edge at 200 checks) and `voxel` (m, octree leaf edge).
PIPELINE_RANGES = {"resolution": (1e-3, 1.0, "rad"), "voxel": (2e-3, 0.5, "m")}


@dataclass(frozen=True, kw_only=True)
class PlanResult:
    """A whole planning run: endpoint, raw planner result, shortened and smoothed paths.

    status: the interfaces spec's status string; paths are (n, 6) joint arrays (empty (0, 6)
    unless success); `raw` is the planner's own result (tree, statistics, P_out trace);
    `endpoint` the chosen X_end; `world` the checker the paths were validated against.
    """

    status: str
    planner: str
    seed: int
    params: dict[str, Any]
    start: np.ndarray
    goal: np.ndarray | None
    path: np.ndarray
    shortcut_path: np.ndarray
    smoothed_path: np.ndarray
    stats: dict[str, Any]
    endpoint: Endpoint | None
    raw: planners.PlanResult | None
    world_kind: str = "true"
    world: ArmWorld | None = field(default=None, repr=False, compare=False)
    trajectory: np.ndarray | None = None  # (k, 7): t, q (6,) after time parameterisation
    velocities: np.ndarray | None = None  # (k, 6): joint velocities (rad/s) at those rows

    @property
    def success(self) -> bool:
        return self.status == "success"

    def to_json(self) -> dict[str, Any]:
        """The `vsirrt-result/1` document of the interfaces spec."""

        def rows(a: np.ndarray | None) -> list[list[float]]:
            return [] if a is None else np.asarray(a, dtype=float).tolist()

        return {
            "format": RESULT_FORMAT,
            "status": self.status,
            "planner": self.planner,
            "seed": self.seed,
            "world": self.world_kind,
            "params": self.params,
            "start": rows(self.start),
            "goal": rows(self.goal),
            "path": rows(self.path),
            "shortcut_path": rows(self.shortcut_path),
            "smoothed_path": rows(self.smoothed_path),
            "stats": self.stats,
            "endpoint": None
            if self.endpoint is None
            else {
                "status": self.endpoint.status.value,
                "camera_pose": rows(self.endpoint.oMcam),
                "r_min": self.endpoint.r_min,
                "r_max": self.endpoint.r_max,
                "attempts": self.endpoint.attempts,
            },
        }

    def to_json_text(self) -> str:
        return json.dumps(self.to_json(), indent=1) + "\n"


@dataclass(frozen=True, kw_only=True)
class OptimisedPath:
    """The shortcut and smoothed paths (m, 6), (k, 6) and the timed trajectory (k, 7): t, q."""

    shortcut_path: np.ndarray
    smoothed_path: np.ndarray
    fell_back: bool
    trajectory: np.ndarray
    duration_s: float
    max_joint_speed: float
    velocities: np.ndarray  # (k, 6) rad/s at the trajectory's rows


def optimise(
    path: np.ndarray,
    world: ArmWorld,
    smoothing: SmoothingOptions,
    timing: TimingOptions,
) -> OptimisedPath:
    """Greedy shortcut, B-spline densely validated against `world`, then timing (section 3)."""
    smoothed = smooth_path(path, world, resolution=world.resolution, options=smoothing)
    smoothed_path, fell_back = smoothed.smoothed_path, smoothed.fell_back
    # A path on the shortcut's polyline (one segment, no B-spline, or its fallback) lies on
    # edges already certified, so is certified itself; so is a curve the B-spline stage had
    # `world.is_path_valid` accept whole (the same call; asking again gives the same answer).
    on_shortcut = fell_back or not smoothing.bspline or len(smoothed.shortcut_path) <= 2
    checked = on_shortcut or smoothed.path_checked
    certified = getattr(world, "certified", False)
    if certified and not checked and not world.is_path_valid(smoothed_path):
        # The B-spline's samples are checked as states; a certifying checker also needs the
        # motions between them. If one is not certified, keep the shortcut (certified edges).
        smoothed_path = densify_polyline(smoothed.shortcut_path, world.resolution, "max")
        fell_back = True
    trajectory = time_parameterise(smoothed_path, timing)
    return OptimisedPath(
        shortcut_path=smoothed.shortcut_path,
        smoothed_path=smoothed_path,
        fell_back=fell_back,
        trajectory=np.column_stack([trajectory.times, trajectory.positions]),
        duration_s=trajectory.duration,
        max_joint_speed=trajectory.max_joint_speed,
        velocities=trajectory.waypoint_velocities(),
    )


def split_params(params: Mapping[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
    """(planner, endpoint, smoothing, timing, pipeline) options from one flat mapping."""
    groups: tuple[dict, ...] = ({}, {}, {}, {}, {})
    keys = (ENDPOINT_KEYS, SMOOTHING_KEYS, TIMING_KEYS, PIPELINE_KEYS)
    for key, value in params.items():
        index = next((i + 1 for i, group in enumerate(keys) if key in group), 0)
        groups[index][key] = value
    return groups


def typed_plan_params(planner: str, raw: Mapping[str, str]) -> dict[str, Any]:
    """`key=value` strings -> typed options: the planner's by its options dataclass, the
    pipeline's (endpoint, smoothing, timing) by theirs; resolution and voxel as floats."""
    from workbench.planners.registry import field_types, parse_value, typed_params

    planner_raw, endpoint_raw, smoothing_raw, timing_raw, pipeline_raw = split_params(raw)
    typed = typed_params(planner, planner_raw)
    for options_type, group in (
        (EndpointOptions, endpoint_raw),
        (SmoothingOptions, smoothing_raw),
        (TimingOptions, timing_raw),
    ):
        fields = field_types(options_type)
        typed.update({k: parse_value(k, v, fields[k]) for k, v in group.items()})
    typed.update(  # metres, rad; the checker by name
        {k: v if k == "checker" else parse_value(k, v, float) for k, v in pipeline_raw.items()}
    )
    return typed


def check_pipeline_params(params: Mapping[str, Any]) -> None:
    """Each numeric pipeline option (`resolution`, `voxel`) a number in its PIPELINE_RANGES
    range (`checker` is checked by name in `workbench.world.checker_class`)."""
    for key, value in params.items():
        if key not in PIPELINE_RANGES:
            continue
        lo, hi, unit = PIPELINE_RANGES[key]
        ok = isinstance(value, int | float) and not isinstance(value, bool) and lo <= value <= hi
        if not ok:
            raise ValueError(
                f"option {key}={value!r} is out of range: allowed [{lo:g}, {hi:g}] {unit}"
            )


def make_robot(scene: Scene) -> UR3:
    return UR3(pose_from_xyz_rpy(scene.robot.base_position, scene.robot.base_rpy))


def make_world(
    scene: Scene,
    kind: str = "true",
    *,
    robot: UR3 | None = None,
    resolution: float = DEFAULT_RESOLUTION,
    voxel: float = 0.02,
    rng: np.random.Generator | None = None,
    checker: str = DEFAULT_CHECKER,
) -> ArmWorld:
    """The world the planner checks against: the scene's true geometry, or the octree the
    eye-in-hand camera builds from one depth image at the start configuration (section 1).
    checker: `kernel` (the certified sphere kernel, default) or `coal` (discretised coal)."""
    if kind not in WORLDS:
        raise ValueError(f"world: {kind!r} is not one of {', '.join(WORLDS)}")
    world_type = checker_class(checker)
    robot = robot or make_robot(scene)
    true_world = world_type.from_scene(scene, robot, resolution=resolution)
    if kind == "true":
        return true_world
    from workbench.perceive import perceive_points

    points = perceive_points(scene, robot, np.asarray(scene.robot.start, dtype=float), rng)
    return true_world.with_octree(points, voxel=voxel)


@dataclass(frozen=True, kw_only=True)
class Problem:
    """A joint-space planning problem built from a scene: the world to check against, the
    start, and X_end (`endpoint.q` is the goal when `endpoint.success`).

    endpoints: the X_end candidates (`endpoints[0]` is `endpoint`); `solve` moves on to the
    next one, up to `endpoint_tries` in all, when the planner exhausts its share of the budget.
    try_growth: each try's share is this many times the one before (1: an even split).
    """

    scene: Scene
    world: ArmWorld
    world_kind: str
    space: planners.Space
    start: np.ndarray
    endpoint: Endpoint
    endpoint_time_s: float
    endpoints: EndpointSequence | None = None
    endpoint_tries: int = 1
    try_growth: float = 1.0

    @property
    def goal(self) -> np.ndarray | None:
        return self.endpoint.q


def make_problem(
    scene: Scene,
    rng: np.random.Generator,
    *,
    world: str | ArmWorld = "true",
    endpoint_options: EndpointOptions | None = None,
    resolution: float = DEFAULT_RESOLUTION,
    voxel: float = 0.02,
    checker: str = DEFAULT_CHECKER,
) -> Problem:
    """Build the world (true or perceived) and choose X_end, drawing from `rng`."""
    if not isinstance(world, str):
        checker, world_kind = world, "custom"
    else:
        checker = make_world(
            scene, world, rng=rng, resolution=resolution, voxel=voxel, checker=checker
        )
        world_kind = world
    robot = checker.robot
    start = np.asarray(scene.robot.start, dtype=float)
    endpoint_options = endpoint_options or EndpointOptions()
    t0 = time.perf_counter()
    endpoints = endpoint_sequence(
        scene, robot, checker.is_state_valid, start, rng, endpoint_options
    )
    return Problem(
        scene=scene,
        world=checker,
        world_kind=world_kind,
        space=arm_space(robot),
        start=start,
        endpoint=endpoints[0],
        endpoint_time_s=time.perf_counter() - t0,
        endpoints=endpoints,
        endpoint_tries=endpoint_options.endpoint_tries,
        try_growth=endpoint_options.try_growth,
    )


def plan(
    scene: Scene,
    planner: str = "irrt",
    seed: int = 1,
    *,
    world: str | ArmWorld = "true",
    callback: Callable[[planners.Progress], Any] | None = None,
    callback_every: int = 50,
    **params: Any,
) -> PlanResult:
    """Plan from the scene's start to X_end, then shorten and smooth (paper Fig. 9 steps 2-3).

    params: any planner option (`gamma`, `lambda`, `p_goal`, `step`, `max_iterations`, ...),
    endpoint options (`orientation`, `fov`, `endpoint_tries`), smoothing switches (`shortcut`,
    `bspline`) and `resolution` (rad between edge checks). Bad options raise ValueError naming
    the option. One seed drives the endpoint, the planner and the perception noise.
    """
    planner_kw, endpoint_kw, smoothing_kw, timing_kw, pipeline_kw = split_params(params)
    check_seed(seed)
    options = planners.make_options(planner, **planner_kw)  # validate before any work
    check_pipeline_params(pipeline_kw)
    endpoint_options = EndpointOptions(**endpoint_kw)
    smoothing = SmoothingOptions(**smoothing_kw)
    timing = TimingOptions(**timing_kw)
    rng = np.random.default_rng(seed)
    problem = make_problem(
        scene, rng, world=world, endpoint_options=endpoint_options, **pipeline_kw
    )
    result = solve(
        problem,
        planner,
        options,
        smoothing,
        rng,
        timing=timing,
        seed=seed,
        params=params,
        callback=callback,
        callback_every=callback_every,
    )
    if problem.world_kind == "perceived":
        result.stats.update(true_world_stats(scene, result))
    return result


def echo_params(params: Mapping[str, Any]) -> dict[str, Any]:
    """The options a result repeats (`params`): JSON values as given, anything else as text."""
    plain = bool | int | float | str
    return {k: (v if isinstance(v, plain) else str(v)) for k, v in params.items()}


def true_world_stats(scene: Scene, result: PlanResult) -> dict[str, Any]:
    """`true_world_valid` / `true_world_contact` of a plan made in the perceived world: its
    smoothed path (what the arm executes) checked against the true scene (workbench.true_world).
    Without a path (the plan failed) both are null."""
    if not result.success or result.world is None:
        return {"true_world_valid": None, "true_world_contact": None}
    from workbench.true_world import check_true_world

    check = check_true_world(
        scene, result.world.robot, result.smoothed_path, resolution=result.world.resolution
    )
    return check.stats()


def solve(
    problem: Problem,
    planner: str,
    options: planners.PlannerOptions,
    smoothing: SmoothingOptions,
    rng: np.random.Generator,
    *,
    timing: TimingOptions | None = None,
    seed: int = 0,
    params: Mapping[str, Any] | None = None,
    callback: Callable[[planners.Progress], Any] | None = None,
    callback_every: int = 50,
) -> PlanResult:
    """Plan, shorten and smooth on a built problem (the benchmark reuses problems).

    [decision] X_end is a random sample (algorithm.md 4), and a few samples land where no path
    reaches them within the budget (a pocket of branches around the camera, or a component
    the start cannot reach at all). The planner's budget is therefore shared among up to
    `problem.endpoint_tries` candidates: when a try ends with its share exhausted, the next
    candidate gets the next share. Each try is the planner's own unmodified run; the whole
    run never spends more than the planner's budget. `endpoint_tries=1` gives one X_end the
    whole budget.

    [decision] round 6: the shares grow geometrically (`problem.try_growth`; by default 16
    candidates and growth 1.25, so 145, 182, 227, ... 4113 of IRRT's 20 000 iterations)
    instead of an even split over 3. Sampling planners' times to a first solution are
    heavy-tailed, and giving up on a candidate early cuts the tail (Wedge & Branicky 2008,
    "On heavy-tailed runtimes and restarts in rapidly-exploring random trees"); the growing
    shares keep most of the budget for a goal that needs it. On the orchard problems of seeds
    0-199 IRRT's samples fell from 164 k to 27 k in all (p90 1993 -> 315, worst 13 926 ->
    979), every problem still solved; on 60 dense ones 84 k -> 7.6 k (README "Decisions").
    """
    checker, start = problem.world, problem.start
    echo = echo_params(params or {})
    failed = dict(planner=planner, seed=seed, params=echo, problem=problem)
    if not problem.endpoint.success:
        return _failed(problem.endpoint.status.value, endpoint=problem.endpoint, **failed)
    checker.reset_counters()
    tries = _Tries(problem, options, callback)
    raw, endpoint = tries.run(planner, rng, callback_every)
    if raw is None:  # the time limit was spent before the first try could start
        return _failed(planners.Status.TIMEOUT.value, endpoint=problem.endpoint, **failed)
    planning_checks = checker.state_checks
    if not raw.success:
        return _failed(raw.status.value, endpoint=endpoint, raw=raw, tries=tries, **failed)

    t1 = time.perf_counter()
    optimised = optimise(raw.path, checker, smoothing, timing or TimingOptions())
    smoothing_time = time.perf_counter() - t1
    stats = {
        **tries.stats(raw),
        "smoothing_time_s": smoothing_time,
        "collision_checks": planning_checks,
        "smoothing_collision_checks": checker.state_checks - planning_checks,
        "raw_path_cost_rad": joint_path_cost(raw.path),
        "shortcut_path_cost_rad": joint_path_cost(optimised.shortcut_path),
        "path_cost_rad": joint_path_cost(optimised.smoothed_path),
        "smoothing_fell_back": optimised.fell_back,
        "duration_s": optimised.duration_s,
        "max_joint_speed_rad_s": optimised.max_joint_speed,
        **checker_stats(checker),
        "coal_recheck_valid": coal_recheck(checker, optimised.smoothed_path),
    }
    return PlanResult(
        status="success",
        planner=planner,
        seed=seed,
        params=echo,
        start=start,
        goal=endpoint.q,
        path=raw.path,
        shortcut_path=optimised.shortcut_path,
        smoothed_path=optimised.smoothed_path,
        stats=stats,
        endpoint=endpoint,
        raw=raw,
        world_kind=problem.world_kind,
        world=checker,
        trajectory=optimised.trajectory,
        velocities=optimised.velocities,
    )


def checker_stats(world) -> dict[str, Any]:
    """Which checker ran (`kernel`, `spheres` or `coal`) and whether its edges are certified."""
    return {
        "checker": getattr(world, "checker", "coal"),
        "certified_edges": bool(getattr(world, "certified", False)),
    }


def try_share(left: int, tries_left: int, growth: float) -> int:
    """The next try's share of `left`, rounded up, when the shares of the `tries_left` tries
    still to come grow by `growth` from one to the next: left / (1 + g + ... + g^(n-1)).
    growth 1 is the even split, in integers: ceil(left / n)."""
    if growth == 1.0:
        return -(-left // tries_left)
    fraction = (growth - 1.0) / (growth**tries_left - 1.0)  # exactly 1 for the last try
    return min(left, math.ceil(left * fraction))


class _Tries:
    """The planner's runs on successive X_end candidates (see `solve`), with their totals."""

    def __init__(
        self,
        problem: Problem,
        options: planners.PlannerOptions,
        callback: Callable[[planners.Progress], Any] | None,
    ) -> None:
        self.problem = problem
        self.options = options
        self.callback = callback
        self.count = 0  # tries run
        self.iterations = 0
        self.samples = 0
        self.nodes = 0  # nodes logged by the earlier tries (progress snapshots are shifted)
        self.colliding = 0
        self.density_rejected = 0
        self.planning_time = 0.0
        self.endpoint_time = problem.endpoint_time_s
        self.endpoint_attempts = 0
        self.growth = problem.try_growth

    def run(self, planner: str, rng: np.random.Generator, callback_every: int):
        problem = self.problem
        n = problem.endpoint_tries if problem.endpoints is not None else 1
        t_start = time.perf_counter()
        raw = endpoint = None
        for k in range(n):
            t0 = time.perf_counter()
            candidate = problem.endpoints[k] if k else problem.endpoint
            if k:
                self.endpoint_time += time.perf_counter() - t0
            self.endpoint_attempts += candidate.attempts
            if not candidate.success:
                continue  # its share goes to the later candidates
            share = self._share(n - k, time.perf_counter() - t_start)
            if share is None:
                break
            endpoint = candidate
            raw = planners.PLANNERS[planner](share).plan(
                problem.space,
                problem.world,
                problem.start,
                candidate.q,
                rng,
                callback=self._shifted(),
                callback_every=callback_every,
            )
            self._add(raw)
            if raw.status is not planners.Status.BUDGET_EXHAUSTED:
                break
        return raw, endpoint

    def _share(self, tries_left: int, elapsed_s: float) -> planners.PlannerOptions | None:
        """The next try's options: its share (rounded up) of what is left of each budget."""
        o = self.options
        iterations = try_share(o.max_iterations - self.iterations, tries_left, self.growth)
        if iterations < 1:
            return None
        change: dict[str, Any] = {"max_iterations": iterations}
        if o.max_samples is not None:
            samples = try_share(o.max_samples - self.samples, tries_left, self.growth)
            if samples < 1:
                return None
            change["max_samples"] = samples
        if o.time_limit_s is not None:
            if elapsed_s >= o.time_limit_s:
                return None
            change["time_limit_s"] = o.time_limit_s - elapsed_s
        return dataclasses.replace(o, **change)

    def _shifted(self) -> Callable[[planners.Progress], Any] | None:
        """The callback, with this try's counts and node indices following the earlier ones'
        (a drawing keeps the earlier trees; each try's root has parent -1)."""
        if self.callback is None:
            return None
        callback, it0, s0, n0 = self.callback, self.iterations, self.samples, self.nodes
        if self.count == 0:
            return callback

        def shifted(p: planners.Progress):
            parents = np.where(p.new_parents >= 0, p.new_parents + n0, -1)
            return callback(
                dataclasses.replace(
                    p,
                    iteration=p.iteration + it0,
                    samples=p.samples + s0,
                    tree_nodes=p.tree_nodes + n0,
                    new_parents=parents,
                )
            )

        return shifted

    def _add(self, raw: planners.PlanResult) -> None:
        s = raw.stats
        self.count += 1
        self.iterations += s.iterations
        self.samples += s.samples
        self.nodes += s.tree_nodes
        self.colliding += s.colliding_samples
        self.density_rejected += s.density_rejected
        self.planning_time += s.planning_time_s

    def stats(self, raw: planners.PlanResult) -> dict[str, Any]:
        """Totals over the tries; `tree_nodes` is the last try's tree (the one returned)."""
        return {
            "planning_time_s": self.planning_time,
            "endpoint_time_s": self.endpoint_time,
            "iterations": self.iterations,
            "samples": self.samples,
            "tree_nodes": raw.stats.tree_nodes,
            "collided_samples": self.colliding,
            "density_rejected": self.density_rejected,
            "endpoint_attempts": self.endpoint_attempts,
            "endpoint_tries": self.count,
        }


def _failed(
    status, *, planner, seed, params, problem, endpoint, raw=None, tries=None
) -> PlanResult:
    empty = np.zeros((0, len(problem.start)))
    stats = {
        "endpoint_attempts": endpoint.attempts,
        "collision_checks": problem.world.state_checks,
        **checker_stats(problem.world),
    }
    if raw is not None:
        stats.update(tries.stats(raw))
    return PlanResult(
        status=status,
        planner=planner,
        seed=seed,
        params=params,
        start=problem.start,
        goal=endpoint.q,
        path=empty,
        shortcut_path=empty,
        smoothed_path=empty,
        stats=stats,
        endpoint=endpoint,
        raw=raw,
        world_kind=problem.world_kind,
        world=problem.world,
    )
