"""The whole picking run (paper Fig. 9), judged against the true scene.

perceive at the start -> estimate the fruit centre -> X_end -> plan (IRRT or a baseline) in the
perceived (default) or true world -> shorten, smooth, time -> execute with the joint error ->
approach the fruit: by visual servoing on live images (`vs-irrt`), or open loop to the picking
pose computed from the estimated centre (the baselines, and `irrt` without servo).

The open-loop approach is a straight camera line from X_end to the picking pose (TCP at the
estimated centre), solved by IK every 5 mm, at `approach_speed`. Every executed configuration
is judged with the true joint angles against the true scene, the target fruit included: a
touched target is a collision (the fruit was knocked), not a pick.
"""

from __future__ import annotations

import enum
import json
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from workbench import planners
from workbench.api import (
    RESULT_FORMAT,
    PlanResult,
    Problem,
    check_pipeline_params,
    echo_params,
    make_robot,
    solve,
    split_params,
)
from workbench.endpoint import (
    Endpoint,
    EndpointOptions,
    EndpointSequence,
    aim,
    endpoint_sequence,
    line_of_sight_endpoint,
)
from workbench.perceive import Perception, perceive
from workbench.perception.cloud import CloudOptions
from workbench.picking.errors import ErrorModel, ErrorSample, TrueArm
from workbench.progress import ProgressCallback, RunProgress, report
from workbench.robot.ur3 import CAMERA, TCP, UR3
from workbench.scene.model import Scene
from workbench.servo.loop import LoopOptions, ServoResult, ServoStatus, servo
from workbench.smoothing import SmoothingOptions, TimingOptions
from workbench.world import DEFAULT_CHECKER, arm_space, checker_class
from workbench.world.arm import DEFAULT_RESOLUTION, ArmWorld
from workbench.world.shapes import scene_obstacles

METHODS = (
    "vs-irrt",
    "irrt",
    "rrt",
    "rrt-connect",
    "rrt-star",
    "rrt-star-connect",
    "informed-rrt-star",
)
APPROACH_STEP_M = 0.005
# Around the start (where the arm stands, known free) no clearance is asked: 0.1 rad of every
# joint, so that a start nearer an obstacle than the margins can still leave.
EXEMPT_RADIUS = 0.1


class PickFailure(enum.Enum):
    PLANNING_FAILED = "planning_failed"
    COLLISION = "collision"
    MISSED_FRUIT = "missed_fruit"
    FRUIT_LOST = "fruit_lost_from_view"
    SERVO_TIMEOUT = "servo_timeout"
    # [decision] issue-13: the approach after the servo (the final slide, with its turns)
    # found no motion free in the known scene, so it was not committed: the pick stopped
    # without contact. Added in round 4 (the interface adds values, never renames them);
    # before, this case was reported as planning_failed.
    APPROACH_BLOCKED = "approach_blocked"


@dataclass(frozen=True, kw_only=True)
class PickOptions:
    """world: the planner's world ("true": the scene's obstacles, known as a robot cell knows
    its geometry, with the target where vision puts it; "perceived": the octree of the start
    image, which cannot see what the fruit and leaves hide). margin / self_margin (m):
    clearance the planner keeps from obstacles / between the arm's own links, absorbing the
    joint error (not asked within 0.1 rad of the start). endpoint_tries: X_end candidates
    sharing the planner's budget (`--param endpoint_tries=N` overrides it). slide_margin (m):
    clearance the final slide of `vs-irrt` must keep from the known obstacles (the target
    aside) to be committed; smaller than `margin`, since a neighbour 3 mm from the fruit is
    normal in a dense cluster and the slide is short (issue-13). success_tol_m:
    final TCP error for a successful pick. approach_speed: open-loop approach speed (m/s).
    servo: the loop's options (d_bar is set where the fruit still fits the image); by default
    it renders only the fruit's neighbourhood after the first frame, which gives the same
    trajectory several times faster. replans: how many times `vs-irrt` plans again, from
    where the servo left the arm to another X_end chosen around the centre the servo saw,
    when every final slide is blocked (then servos and slides again).
    """

    world: str = "true"
    margin: float = 0.005
    self_margin: float = 0.003
    endpoint_tries: int = EndpointOptions.endpoint_tries
    slide_margin: float = 0.002
    success_tol_m: float = 0.01
    approach_speed: float = 0.05
    voxel: float = 0.02
    resolution: float = DEFAULT_RESOLUTION
    errors: ErrorModel = field(default_factory=ErrorModel)
    servo: LoopOptions = field(default_factory=lambda: LoopOptions(roi_margin=1.0))
    replans: int = 1

    def __post_init__(self) -> None:
        if self.world not in ("perceived", "true"):
            raise ValueError(f"world: {self.world!r} is not one of 'perceived', 'true'")
        if not (isinstance(self.endpoint_tries, int) and self.endpoint_tries >= 1):
            raise ValueError(f"endpoint_tries: {self.endpoint_tries!r} must be an integer >= 1")
        if not (isinstance(self.replans, int) and not isinstance(self.replans, bool)):
            raise ValueError(f"replans: {self.replans!r} must be an integer >= 0")
        if self.replans < 0:
            raise ValueError(f"replans: {self.replans!r} must be an integer >= 0")
        for name in ("margin", "self_margin", "slide_margin"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and value >= 0):
                raise ValueError(f"{name}: {value!r} must be a number >= 0 (m)")
        for name in ("success_tol_m", "approach_speed", "voxel", "resolution"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and np.isfinite(value) and value > 0):
                raise ValueError(f"{name}: {value!r} must be a finite number > 0")


@dataclass(frozen=True, kw_only=True)
class PickResult:
    """success; failure (a PickFailure value or None); final_error_m: true TCP to true fruit
    centre; estimate_error_m: estimated to true fruit centre; trajectory (k, 7): t, q as
    commanded; plan: the planning run (None if it never started); servo: the loop's result
    (the last servo's, after a re-plan); replans: the plans made after the first (vs-irrt,
    when every final slide was blocked)."""

    method: str
    seed: int
    success: bool
    failure: str | None
    final_error_m: float | None
    estimate_error_m: float | None
    collided: bool
    time_per_pick_s: float
    planning_time_s: float
    execution_time_s: float
    servo_time_s: float
    trajectory: np.ndarray
    plan: PlanResult | None
    servo: ServoResult | None = None
    replans: int = 0
    perception: Perception | None = field(default=None, repr=False)
    errors: ErrorSample | None = field(default=None, repr=False)
    # what the result document says about a plan that never started (plan None)
    planner: str | None = None
    start: np.ndarray | None = field(default=None, repr=False)
    params: dict[str, Any] = field(default_factory=dict)
    world: str | None = None

    @property
    def status(self) -> str:
        return "success" if self.success else str(self.failure)

    def to_json(self) -> dict[str, Any]:
        doc = self.plan.to_json() if self.plan is not None else self._unplanned_json()
        doc["method"] = self.method
        doc["pick"] = {
            "success": self.success,
            "failure": self.failure,
            "final_error_m": self.final_error_m,
            "estimate_error_m": self.estimate_error_m,
            "collided": self.collided,
            "time_per_pick_s": self.time_per_pick_s,
            "planning_time_s": self.planning_time_s,
            "execution_time_s": self.execution_time_s,
            "servo_time_s": self.servo_time_s,
            "servo_status": None if self.servo is None else self.servo.status.value,
            "replans": self.replans,
            "trajectory": np.asarray(self.trajectory).tolist(),
        }
        return doc

    def to_json_text(self) -> str:
        return json.dumps(self.to_json(), indent=1) + "\n"

    def _unplanned_json(self) -> dict[str, Any]:
        """The result document's plan fields when no plan started (the fruit not seen from
        the start): interfaces.md's fields all there, no goal, no path, nothing counted.
        [decision] status `goal_unreachable`: without the fruit there is no X_end to reach;
        `pick.failure` says why."""
        none: list[list[float]] = []
        return {
            "format": RESULT_FORMAT,
            "status": "goal_unreachable",
            "planner": self.planner,
            "seed": self.seed,
            "world": self.world,
            "params": self.params,
            "start": none if self.start is None else np.asarray(self.start, float).tolist(),
            "goal": none,
            "path": none,
            "shortcut_path": none,
            "smoothed_path": none,
            "stats": {
                "planning_time_s": 0.0,
                "smoothing_time_s": 0.0,
                "iterations": 0,
                "samples": 0,
                "tree_nodes": 0,
                "collision_checks": 0,
                "collided_samples": 0,
                "density_rejected": 0,
                "raw_path_cost_rad": None,
                "path_cost_rad": None,
                "smoothing_fell_back": False,
            },
            "endpoint": None,
        }


def pick(
    scene: Scene,
    method: str = "vs-irrt",
    seed: int = 1,
    *,
    options: PickOptions | None = None,
    progress: ProgressCallback | None = None,
    **params: Any,
) -> PickResult:
    """One picking trial of `method` on `scene`; every random choice (errors, noise, X_end,
    planner) from `numpy.random.default_rng(seed)`. params: planner/endpoint/smoothing options
    as for `workbench.plan`. `progress` (workbench.progress) hears each phase as it starts
    (perceive, plan, execute, servo, approach, done) and every servo frame; if it returns
    False the run stops with `Cancelled`."""
    phase = _Phases(progress)
    result = _pick(scene, method, seed, options, phase, params)
    phase("done")
    return result


def _pick(
    scene: Scene,
    method: str,
    seed: int,
    options: PickOptions | None,
    phase: _Phases,
    params: dict[str, Any],
) -> PickResult:
    if method not in METHODS:
        raise ValueError(f"method: {method!r} is not one of {', '.join(METHODS)}")
    run = _Picking(scene, method, seed, options or PickOptions(), params)

    # 1. Perceive from the start; the estimate places what is seen with the believed pose.
    phase("perceive")
    if not run.perceive():
        return run.trial.failed(PickFailure.FRUIT_LOST, perception=run.seen, errors=run.errors)

    # 2-3. X_end around the estimated centre, then plan, shorten, smooth, time. A planner
    # that exhausts its share of the budget gets a fresh X_end (another sample of the shell),
    # up to `endpoint_tries` candidates (workbench.api.solve); every try counts in the pick.
    phase("plan")
    t0 = time.perf_counter()
    plan = run.plan_to(run.estimated, run.world, run.q0, run.start_endpoints(), t0)
    trial = replace(
        run.trial,
        plan=plan,
        planning_time=_plan_seconds(plan),
        perception=run.seen,
        errors=run.errors,
    )
    if not plan.success:
        return trial.failed(PickFailure.PLANNING_FAILED)

    # 4. Execute the timed path with the true joint angles, judged against the true scene.
    phase("execute")
    if not trial.executes_freely(plan.trajectory[:, 1:]):
        return trial.failed(PickFailure.COLLISION, collided=True, execution=plan.trajectory)
    if method == "vs-irrt":
        return _servo_and_slide(run, trial, plan.trajectory, phase)
    return _open_loop(run, trial, plan.trajectory, phase)


class _Picking:
    """One trial's set-up (options, the seeded generator, the robot with its sampled errors)
    and, once it has perceived, the worlds its plans and approaches are checked in, with the
    steps that use them: X_end candidates, plans, re-plans."""

    def __init__(
        self, scene: Scene, method: str, seed: int, opt: PickOptions, params: dict[str, Any]
    ) -> None:
        planner_kw, endpoint_kw, smoothing_kw, timing_kw, pipeline_kw = split_params(params)
        check_pipeline_params(pipeline_kw)
        # `--param resolution=` / `voxel=` as `workbench plan` takes them: the pick's options
        opt = replace(opt, **{k: v for k, v in pipeline_kw.items() if k in ("resolution", "voxel")})
        self.scene, self.opt, self.params, self.seed = scene, opt, params, seed
        self.planner = "irrt" if method == "vs-irrt" else method
        self.world_type = checker_class(pipeline_kw.get("checker", DEFAULT_CHECKER))
        self.planner_options = planners.make_options(self.planner, **planner_kw)
        self.endpoint_options = EndpointOptions(**endpoint_kw)
        self.smoothing, self.timing = SmoothingOptions(**smoothing_kw), TimingOptions(**timing_kw)
        self.tries = endpoint_kw.get("endpoint_tries", opt.endpoint_tries)

        self.rng = np.random.default_rng(seed)
        self.errors = opt.errors.sample(self.rng)
        self.robot = make_robot(scene)
        self.arm = TrueArm(self.robot, self.errors)
        self.judge = ArmWorld.from_scene(scene, self.robot.copy(), resolution=opt.resolution / 2)
        self.q0 = np.asarray(scene.robot.start, dtype=float)
        self.noise_rng = self.rng if opt.errors.depth_noise else None
        self.d_bar = float(self.robot.camera_M_tcp[2, 3])  # the TCP at the fruit centre
        self.trial = _Trial(
            method=method,
            seed=seed,
            arm=self.arm,
            judge=self.judge,
            true_center=np.asarray(scene.target.center, dtype=float),
            tolerance=opt.success_tol_m,
            planner=self.planner,
            start=self.q0,
            params=echo_params(params),
            world=opt.world,
        )

    def perceive(self) -> bool:
        """Look from the start; False when the fruit is not seen. Then the estimate and its
        worlds: the planner's, the approach corridor's (X_end is accepted only if the straight
        camera line from it to the picking pose is free there, the target to be grasped
        removed) and the final slide's (the same at `slide_margin`)."""
        opt, scene = self.opt, self.scene
        self.seen = perceive(
            scene,
            self.arm.frame_pose(self.q0, CAMERA),
            self.arm.believed_pose(self.q0, CAMERA),
            self.noise_rng,
            cloud=CloudOptions(voxel=opt.voxel),
        )
        if self.seen.fruit_center is None:
            return False
        self.estimated = scene.with_target(tuple(self.seen.fruit_center))
        self.world = self.planner_world(self.estimated, self.q0)
        # the start image's points off the fruit (to be grasped), for the worlds without it
        off_fruit = np.linalg.norm(self.seen.points_world - self.seen.fruit_center, axis=1) > (
            scene.target.radius + opt.voxel
        )
        self.points_off_fruit = self.seen.points_world[off_fruit]
        self.corridor = self._without_target(opt.margin)
        self.slide_world = self._without_target(opt.slide_margin)
        return True

    def _without_target(self, margin: float | None = None):
        """The estimated scene's world without the target (and, perceived, the octree of the
        start image without the points on the fruit)."""
        kw = {} if margin is None else {"margin": margin}
        world = self.world_type.from_scene(
            self.estimated,
            self.robot.copy(),
            resolution=self.opt.resolution,
            include_target=False,
            **kw,
        )
        if self.opt.world != "perceived":
            return world
        return world.with_octree(self.points_off_fruit, voxel=self.opt.voxel)

    def planner_world(self, estimate: Scene, near: np.ndarray):
        """The planner's world: the known scene with the target where it is believed (or the
        start image's octree), its margins not asked near `near`, where the arm starts."""
        opt = self.opt
        world = self.world_type(
            self.robot,
            scene_obstacles(estimate),
            resolution=opt.resolution,
            margin=opt.margin,
            self_margin=opt.self_margin,
            exempt=near,
            exempt_radius=EXEMPT_RADIUS,
        )
        if opt.world == "perceived":
            world = world.with_octree(self.seen.points_world, voxel=opt.voxel)
        return world

    def approachable_in(self, free_world, center: np.ndarray | None = None):
        """X_end q is accepted when its straight camera line to the picking pose at `center`
        (the estimate's by default) is free in `free_world`."""
        center = self.seen.fruit_center if center is None else center

        def approachable(q: np.ndarray) -> bool:
            line = cartesian_approach(self.robot, q, center, self.d_bar)
            return line is not None and all(
                free_world.is_motion_valid(a, b)
                for a, b in zip(np.vstack([q, line])[:-1], line, strict=True)
            )

        return approachable

    def slide_from(self, center: np.ndarray):
        """X_end q is accepted when some final slide (turns included: free_slide) is free."""

        def slides(q: np.ndarray) -> bool:
            return (
                free_slide(self.robot, q, center, self.d_bar, self.slide_world.is_motion_valid)
                is not None
            )

        return slides

    def endpoints_by(self, estimate: Scene, world, q_from: np.ndarray, accepts):
        """X_end candidates from the first of `accepts` (tried in turn) that gives one."""
        for accept in accepts:
            endpoints = endpoint_sequence(
                estimate,
                self.robot,
                world.is_state_valid,
                q_from,
                self.rng,
                self.endpoint_options,
                accept=accept,
            )
            if endpoints[0].success:
                break
        return endpoints

    def start_endpoints(self):
        """The first plan's X_end candidates.

        [decision] issue-13: in a dense cluster no approach corridor may keep the planner's
        margin from every neighbour; X_end is then sought again with the corridor at the
        slide's clearance (`slide_margin`), the one the final slide is held to anyway. When
        the shell gives none, the line-of-sight X_end is the first; when it gives one, the
        line-of-sight one is the last candidate, which the planner gets if the shell's tries
        exhaust their shares (in a dense cluster a shell X_end can sit in a pocket the planner
        cannot reach, and the shell, which needed many positions for one, seldom gives
        another: the shares of candidates it cannot give go to the last)."""
        endpoints = self.endpoints_by(
            self.estimated,
            self.world,
            self.q0,
            (self.approachable_in(self.corridor), self.approachable_in(self.slide_world)),
        )
        if not endpoints[0].success:
            first = self.line_of_sight()
            return endpoints.with_first(first) if first.success else endpoints
        if self.tries > 1:
            return _LastResort(endpoints, self.tries - 1, self.line_of_sight)
        return endpoints

    def line_of_sight(self) -> Endpoint:
        """X_end along the line the fruit was seen along from the start
        (line_of_sight_endpoint), its corridor only required to be free of contact: the
        start's centre estimate is off by 3-10 mm in a dense cluster, enough to close a
        corridor with clearance that is open. The servo refines the estimate and the final
        slide is checked against it, at `slide_margin`, before it is committed (free_slide)."""
        touch_world = self._without_target()
        return line_of_sight_endpoint(
            self.estimated,
            self.robot,
            self.world.is_state_valid,
            self.q0,
            self.arm.believed_pose(self.q0, CAMERA),
            self.endpoint_options,
            accept=self.approachable_in(touch_world),
            pick_distance=self.d_bar,
            pick_valid=touch_world.is_state_valid,
        )

    def plan_to(self, estimate: Scene, world, start: np.ndarray, endpoints, t0: float):
        problem = Problem(
            scene=estimate,
            world=world,
            world_kind=self.opt.world,
            space=arm_space(self.robot),
            start=np.asarray(start, dtype=float),
            endpoint=endpoints[0],
            endpoint_time_s=time.perf_counter() - t0,
            endpoints=endpoints,
            endpoint_tries=self.tries,
            try_growth=self.endpoint_options.try_growth,
        )
        return solve(
            problem,
            self.planner,
            self.planner_options,
            self.smoothing,
            self.rng,
            timing=self.timing,
            seed=self.seed,
            params=self.params,
        )

    def replan(self, estimate: Scene, q_from: np.ndarray, accepts) -> PlanResult:
        """From q_from to an X_end around the target of `estimate`, accepted by the first of
        `accepts` that gives one."""
        world = self.planner_world(estimate, q_from)
        t0 = time.perf_counter()
        endpoints = self.endpoints_by(estimate, world, q_from, accepts)
        return self.plan_to(estimate, world, q_from, endpoints, t0)


def _servo_and_slide(
    run: _Picking, trial: _Trial, trajectory: np.ndarray, phase: _Phases
) -> PickResult:
    """VS-IRRT's approach: servo until the fruit is centred at the nearest depth at which it
    still fits in the image, then slide the last stretch along the (now aligned) optical axis;
    when no slide is free, plan again from there (up to `replans` times)."""
    opt, robot, scene, arm = run.opt, run.robot, run.scene, run.arm
    d_servo = servo_depth(scene.intrinsics, scene.target.radius)
    loop = replace(
        opt.servo,
        controller=replace(opt.servo.controller, d_bar=d_servo),
        fruit_radius_m=opt.servo.fruit_radius_m or scene.target.radius,
    )
    # [decision] issue-13: the servo's steps are guarded by the known scene (without the
    # target, at the planner's margin, as the planned path was): in a dense cluster the
    # servo's unplanned path can pass nearer a neighbour than the joint error allows. A step
    # the guard refuses is not taken; the servo stops there (BLOCKED) and the final slide,
    # checked as below, starts from where it stopped.
    status_failure = {
        ServoStatus.TIMEOUT: PickFailure.SERVO_TIMEOUT,
        ServoStatus.COLLISION: PickFailure.COLLISION,
        ServoStatus.FRUIT_LOST: PickFailure.FRUIT_LOST,
    }
    executed, x_end_q, servo_time = trajectory, trajectory[-1, 1:], 0.0

    def stopped(failure: PickFailure) -> PickResult:
        # the pick ends after a servo: what was executed so far (`full`), that servo's
        # result and the servo time so far, as they stand when it is called
        return trial.failed(
            failure,
            collided=failure is PickFailure.COLLISION,
            execution=full,
            servo=result,
            servo_time=servo_time,
        )

    for attempt in range(opt.replans + 1):
        phase("servo")
        result = servo(
            arm,
            scene,
            executed[-1, 1:],
            loop,
            is_valid=lambda q: run.judge.is_state_valid(arm.true_q(q)),
            guard=run.corridor.is_state_valid,
            rng=run.noise_rng,
            progress=None if phase.callback is None else phase.servo_frame,
        )
        servo_time += result.time_s
        servo_rows = _timed(result.history.q, result.history.t, executed[-1, 0])
        full = np.vstack([executed, servo_rows]) if len(servo_rows) else executed
        believed_center = _seen_center(robot, scene.intrinsics, result.history)
        if result.status is ServoStatus.BLOCKED and believed_center is None:
            return stopped(PickFailure.FRUIT_LOST)
        if result.status not in (ServoStatus.CONVERGED, ServoStatus.BLOCKED):
            return stopped(status_failure[result.status])
        phase("approach")
        # [decision] issue-13: in a dense cluster the straight slide from where the servo
        # converged (or stopped) can brush a neighbour. It is checked against the known scene
        # (the scene's obstacles without the target, at `slide_margin`) before it is
        # committed; if blocked, the camera first orbits the fruit (kept centred) to another
        # line of approach with a free slide.
        final = free_slide(
            robot,
            result.q,
            believed_center,
            run.d_bar,
            run.slide_world.is_motion_valid,
            lines=(robot.frame_position(x_end_q, CAMERA),),
        )
        if final is not None:
            break
        if attempt == opt.replans:
            return stopped(PickFailure.APPROACH_BLOCKED)
        # [decision] round 6: no slide is free from here, so plan again, from where the servo
        # left the arm to another X_end around the centre it saw (its corridor free at that
        # centre), execute that path and servo again.
        phase("plan")
        again = run.replan(
            run.estimated.with_target(tuple(believed_center)),
            result.q,
            (
                run.approachable_in(run.corridor, believed_center),
                run.approachable_in(run.slide_world, believed_center),
                run.slide_from(believed_center),
            ),
        )
        trial = replace(
            trial,
            planning_time=trial.planning_time + _plan_seconds(again),
            replans=trial.replans + 1,
        )
        if not again.success:
            return stopped(PickFailure.APPROACH_BLOCKED)
        phase("execute")
        leg = again.trajectory.copy()
        leg[:, 0] += full[-1, 0]
        full = np.vstack([full, leg[1:]])
        if not trial.executes_freely(leg[:, 1:]):
            return stopped(PickFailure.COLLISION)
        executed, x_end_q = full, leg[-1, 1:]
    steps = _camera_step_times(robot, np.vstack([result.q, final]), opt.approach_speed)
    duration = float(steps.sum())
    times = full[-1, 0] + np.cumsum(steps)
    full = np.vstack([full, np.column_stack([times, final])])
    servo_time += duration
    if not trial.executes_freely(np.vstack([result.q, final])):
        return stopped(PickFailure.COLLISION)
    return trial.judged(final[-1], full, servo=result, servo_time=servo_time)


def _open_loop(run: _Picking, trial: _Trial, trajectory: np.ndarray, phase: _Phases) -> PickResult:
    """The baselines' approach: straight to the picking pose computed from the estimated
    centre."""
    phase("approach")
    robot, q_end = run.robot, trajectory[-1, 1:]
    approach = cartesian_approach(robot, q_end, run.seen.fruit_center, run.d_bar)
    if approach is None:
        return trial.failed(PickFailure.PLANNING_FAILED, execution=trajectory)
    distance = float(
        np.linalg.norm(
            robot.frame_position(q_end, CAMERA) - robot.frame_position(approach[-1], CAMERA)
        )
    )
    duration = distance / run.opt.approach_speed
    times = trajectory[-1, 0] + np.linspace(0.0, duration, len(approach))
    full = np.vstack([trajectory, np.column_stack([times, approach])])
    if not trial.executes_freely(np.vstack([q_end, approach])):
        return trial.failed(
            PickFailure.COLLISION, collided=True, execution=full, servo_time=duration
        )
    return trial.judged(approach[-1], full, servo_time=duration)


def _plan_seconds(plan: PlanResult) -> float:
    return plan.stats.get("planning_time_s", 0.0) + plan.stats.get("smoothing_time_s", 0.0)


class _LastResort:
    """X_end candidates: those of `sequence`, but candidate `last` is `make()` (computed on
    first use), or the sequence's own if that one fails."""

    def __init__(self, sequence: EndpointSequence, last: int, make) -> None:
        self._sequence = sequence
        self._last = last
        self._make = make
        self._made: Endpoint | None = None

    def __getitem__(self, k: int) -> Endpoint:
        if k != self._last:
            return self._sequence[k]
        if self._made is None:
            self._made = self._make()
        return self._made if self._made.success else self._sequence[k]


# The share of a pick's wall time each phase starts at (servo frames fill 0.25-0.95): rough
# weights from profiles of vs-irrt picks, for a progress bar, not a measurement.
_PHASE_START = {
    "perceive": 0.0,
    "plan": 0.05,
    "execute": 0.2,
    "servo": 0.25,
    "approach": 0.95,
    "done": 1.0,
}


class _Phases:
    """Reports a pick's phases and forwards its servo frames (workbench.progress)."""

    def __init__(self, callback: ProgressCallback | None) -> None:
        self.callback = callback
        self._reported: set[str] = set()

    def __call__(self, name: str) -> None:
        # Phases only move forward: a trial run again (the coal retry) does not report its
        # perceive and plan a second time.
        if name in self._reported:
            return
        self._reported.add(name)
        report(
            self.callback, RunProgress(name, _PHASE_START[name], 0.0 if name == "done" else None)
        )

    def servo_frame(self, event: RunProgress) -> bool:
        start, end = _PHASE_START["servo"], _PHASE_START["approach"]
        fraction = start + (end - start) * event.fraction
        report(self.callback, RunProgress("servo", fraction, event.eta_s, event.frame))
        return True


def servo_depth(camera, radius: float, margin: float = 1.1) -> float:
    """The nearest depth (m) at which a fruit of `radius` still fits in the image with a 10 %
    margin: r / sin(half the narrower field of view) (there the servo hands over)."""
    half_fov = min(
        np.arctan2(camera.cx, camera.fx),
        np.arctan2(camera.width - camera.cx, camera.fx),
        np.arctan2(camera.cy, camera.fy),
        np.arctan2(camera.height - camera.cy, camera.fy),
    )
    return margin * radius / float(np.sin(half_fov))


def cartesian_approach(
    robot: UR3, q_from: np.ndarray, fruit_center: np.ndarray, d_bar: float
) -> np.ndarray | None:
    """Joint configurations (k, 6) moving the camera in a straight line along the line of
    sight to the fruit until the fruit centre is d_bar in front of it (the TCP on the centre),
    orientation held; None if IK fails on the way."""
    oMcam = robot.frame_pose(q_from, CAMERA)
    start = oMcam[:3, 3]
    axis = fruit_center - start
    axis /= np.linalg.norm(axis)
    # Aim the optical axis at the estimated centre, then slide along it.
    goal = fruit_center - d_bar * axis
    n = max(1, int(np.ceil(np.linalg.norm(goal - start) / APPROACH_STEP_M)))
    rotation = aim(oMcam[:3, :3], axis)
    poses = []
    for k in range(1, n + 1):
        pose = np.eye(4)
        pose[:3, :3] = rotation
        pose[:3, 3] = start + (k / n) * (goal - start)
        poses.append(pose)
    return _follow(robot, np.asarray(q_from, dtype=float), poses)


# When the straight slide is blocked: the camera orbits the fruit (kept on the optical axis, at
# the same distance) by these tilts (rad) towards 8 azimuths, then slides from there. A turn
# about the axis alone hardly moves the wrist links (the camera axis nearly is the wrist's).
SLIDE_TILTS = tuple(np.radians(a) for a in (10.0, 20.0, 30.0))
SLIDE_AZIMUTHS = 8
ORBIT_STEP_RAD = np.radians(3.0)
# [decision] issue-13: on each line of approach the camera may also turn about its optical axis
# (in place: the fruit stays centred, the TCP on that axis stays where it is) by these rolls
# (rad), nearest first, before it slides. What brushes a neighbour in a dense cluster is
# mostly a finger, 62 mm off the axis: a roll swings it round the fruit, into a gap, where a
# tilt moves it by millimetres. A roll of 90 degrees and one of -90 end alike (the gripper is
# symmetric) but sweep different sides.
ROLLS_DEG = (0, 15, -15, 30, -30, 45, -45, 60, -60, 75, -75, 90, -90)
SLIDE_ROLLS = tuple(np.radians(a) for a in ROLLS_DEG)
ROLL_STEP_RAD = np.radians(3.0)
# A joint moving more than this between two steps means IK changed branch.
MAX_IK_STEP_RAD = 0.5


def free_slide(
    robot: UR3,
    q_from: np.ndarray,
    fruit_center: np.ndarray,
    d_bar: float,
    is_motion_valid,
    lines: tuple[np.ndarray, ...] = (),
) -> np.ndarray | None:
    """The joint path (k, 6) of the final slide from q_from to the picking pose, every segment
    free by `is_motion_valid` (the known world): the straight slide if it is free, else a turn
    and the straight slide from there. Turns, in this order: on the current line of approach,
    a roll about the optical axis (SLIDE_ROLLS, nearest first, in IK steps of 3 degrees); then
    an orbit about the fruit (SLIDE_TILTS x SLIDE_AZIMUTHS, in IK steps of 3 degrees), each
    followed by the same rolls. None if no candidate is free (or IK fails). lines: camera
    positions (3,) whose line to the fruit is tried first after the current one (the pick
    passes X_end's, whose approach corridor was found free), the camera orbiting onto each at
    its own distance."""
    q_from = np.asarray(q_from, dtype=float)
    oMcam = robot.frame_pose(q_from, CAMERA)
    axis = fruit_center - oMcam[:3, 3]
    distance = float(np.linalg.norm(axis))
    axis /= distance
    side = np.cross(axis, [0.0, 0.0, 1.0] if abs(axis[2]) < 0.9 else [1.0, 0.0, 0.0])
    side /= np.linalg.norm(side)
    up = np.cross(axis, side)
    preferred = []
    for position in lines:
        line = fruit_center - np.asarray(position, dtype=float)
        line /= np.linalg.norm(line)
        perpendicular = line - (line @ axis) * axis
        if np.linalg.norm(perpendicular) > 1e-9:
            tilt = float(np.arccos(np.clip(line @ axis, -1.0, 1.0)))
            preferred.append((tilt, perpendicular / np.linalg.norm(perpendicular)))
    candidates = [(0.0, side), *preferred] + [
        (tilt, np.cos(phi) * side + np.sin(phi) * up)
        for tilt in SLIDE_TILTS
        for phi in 2 * np.pi * np.arange(SLIDE_AZIMUTHS) / SLIDE_AZIMUTHS
    ]

    def free(chain: np.ndarray) -> bool:
        if np.abs(np.diff(chain, axis=0)).max() > MAX_IK_STEP_RAD:
            return False  # IK jumped to another branch: not a slide
        return all(is_motion_valid(a, b) for a, b in zip(chain[:-1], chain[1:], strict=True))

    for tilt, towards in candidates:
        orbit = _orbit(robot, q_from, oMcam[:3, :3], fruit_center, distance, axis, towards, tilt)
        if orbit is None or (len(orbit) and not free(np.vstack([q_from, orbit]))):
            continue
        q_there = orbit[-1] if len(orbit) else q_from
        for roll in SLIDE_ROLLS:
            turn = _roll(robot, q_there, roll)
            if turn is None:
                continue
            q_turned = turn[-1] if len(turn) else q_there
            slide = cartesian_approach(robot, q_turned, fruit_center, d_bar)
            if slide is None:
                continue
            if free(np.vstack([q_there, turn, slide])):
                return np.vstack([orbit, turn, slide])
    return None


def _roll(robot: UR3, q_from: np.ndarray, roll: float) -> np.ndarray | None:
    """Joint configurations (k, 6) turning the camera about its own optical axis by `roll`
    (rad), its position held; k = 0 for no roll; None if IK fails."""
    oMcam = robot.frame_pose(q_from, CAMERA)
    n = int(np.ceil(abs(roll) / ROLL_STEP_RAD))
    poses = []
    for k in range(1, n + 1):
        c, s = np.cos(roll * k / n), np.sin(roll * k / n)
        pose = oMcam.copy()
        pose[:3, :3] = oMcam[:3, :3] @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        poses.append(pose)
    return _follow(robot, q_from, poses)


def _orbit(
    robot: UR3,
    q_from: np.ndarray,
    R: np.ndarray,
    center: np.ndarray,
    distance: float,
    axis: np.ndarray,
    towards: np.ndarray,
    tilt: float,
) -> np.ndarray | None:
    """Joint configurations (k, 6) moving the camera on the sphere of `distance` about
    `center`, its optical axis through the centre, from `axis` tilted by `tilt` towards the
    unit vector `towards` (perpendicular to axis); k = 0 for no tilt; None if IK fails."""
    n = int(np.ceil(tilt / ORBIT_STEP_RAD))
    poses = []
    for k in range(1, n + 1):
        a = tilt * k / n
        new_axis = np.cos(a) * axis + np.sin(a) * towards
        pose = np.eye(4)
        pose[:3, :3] = aim(R, new_axis)
        pose[:3, 3] = center - distance * new_axis
        poses.append(pose)
    return _follow(robot, q_from, poses)


def _follow(robot: UR3, q_from: np.ndarray, poses: list[np.ndarray]) -> np.ndarray | None:
    """Joint configurations (k, 6) putting the camera at each of the k poses in turn, each IK
    solution the one nearest the previous configuration; None if IK fails at one."""
    rows, q = [], q_from
    for pose in poses:
        solutions = robot.ik_within_limits(pose, q_ref=q, frame=CAMERA)
        if len(solutions) == 0:
            return None
        q = solutions[0]
        rows.append(q)
    return np.array(rows) if rows else np.zeros((0, len(q_from)))


# The camera's turns before the final slide (orbit, roll) are timed at this angular speed.
TURN_SPEED_RAD_S = 1.0


def _camera_step_times(robot: UR3, chain: np.ndarray, speed: float) -> np.ndarray:
    """The time (s) of each step of a joint path (k, 6), k - 1 values: the camera's travel at
    `speed` (m/s) or its turn at TURN_SPEED_RAD_S, whichever takes longer."""
    poses = [robot.frame_pose(q, CAMERA) for q in chain]
    steps = []
    for a, b in zip(poses[:-1], poses[1:], strict=True):
        travel = float(np.linalg.norm(b[:3, 3] - a[:3, 3]))
        cos_turn = (np.trace(a[:3, :3].T @ b[:3, :3]) - 1.0) / 2.0
        turn = float(np.arccos(np.clip(cos_turn, -1.0, 1.0)))
        steps.append(max(travel / speed, turn / TURN_SPEED_RAD_S))
    return np.array(steps)


def _seen_center(robot: UR3, camera, history) -> np.ndarray | None:
    """The fruit centre (3,) in the world where the servo last detected it: its image point
    at its depth, placed with the believed camera pose of that frame; None if never seen."""
    found = np.flatnonzero(np.isfinite(history.depth))
    if len(found) == 0:
        return None
    k = found[-1]
    (u, v), z = history.uv[k], float(history.depth[k])
    point = z * np.array([(u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0])
    oMcam = robot.frame_pose(history.q[k], CAMERA)
    return oMcam[:3, :3] @ point + oMcam[:3, 3]


def _timed(qs: np.ndarray, ts: np.ndarray, t0: float) -> np.ndarray:
    if len(qs) == 0:
        return np.zeros((0, 7))
    return np.column_stack([t0 + ts, qs])


@dataclass(frozen=True, kw_only=True)
class _Trial:
    """What a trial knows so far, and how it ends."""

    method: str
    seed: int
    arm: TrueArm
    judge: ArmWorld
    true_center: np.ndarray
    tolerance: float = 0.01
    plan: PlanResult | None = None
    planning_time: float = 0.0
    perception: Perception | None = None
    errors: ErrorSample | None = None
    replans: int = 0
    planner: str | None = None
    start: np.ndarray | None = None
    params: dict[str, Any] = field(default_factory=dict)
    world: str | None = None

    def executes_freely(self, qs: np.ndarray) -> bool:
        """Every segment of the commanded joint path, with the true joint angles, is free in
        the true scene (checked at half the planning resolution)."""
        true_qs = qs + self.arm.errors.joint_bias
        if not self.judge.is_state_valid(true_qs[0]):
            return False
        return all(
            self.judge.is_motion_valid(a, b) for a, b in zip(true_qs[:-1], true_qs[1:], strict=True)
        )

    def _result(self, **kw: Any) -> PickResult:
        execution = kw.pop("execution", None)
        trajectory = np.zeros((0, 7)) if execution is None else execution
        servo_time = kw.pop("servo_time", 0.0)
        execution_time = float(trajectory[-1, 0]) - servo_time if len(trajectory) else 0.0
        return PickResult(
            method=self.method,
            seed=self.seed,
            estimate_error_m=None
            if self.perception is None or self.perception.fruit_center is None
            else float(np.linalg.norm(self.perception.fruit_center - self.true_center)),
            time_per_pick_s=self.planning_time + max(execution_time, 0.0) + servo_time,
            planning_time_s=self.planning_time,
            execution_time_s=max(execution_time, 0.0),
            servo_time_s=servo_time,
            replans=self.replans,
            trajectory=trajectory,
            plan=self.plan,
            perception=kw.pop("perception", self.perception),
            errors=kw.pop("errors", self.errors),
            planner=self.planner,
            start=self.start,
            params=self.params,
            world=self.world,
            **kw,
        )

    def failed(self, failure: PickFailure, *, collided: bool = False, **kw: Any) -> PickResult:
        return self._result(
            success=False,
            failure=failure.value,
            final_error_m=None,
            collided=collided,
            **kw,
        )

    def judged(self, q_final: np.ndarray, execution: np.ndarray, **kw: Any) -> PickResult:
        tcp = self.arm.frame_pose(q_final, TCP)[:3, 3]
        error = float(np.linalg.norm(tcp - self.true_center))
        ok = error <= self.tolerance
        return self._result(
            success=ok,
            failure=None if ok else PickFailure.MISSED_FRUIT.value,
            final_error_m=error,
            collided=False,
            execution=execution,
            **kw,
        )
