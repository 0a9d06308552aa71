"""Sampling-based planners in any box-bounded space: the paper's improved RRT and baselines.

Planners see a `Space` and a `ValidityChecker` only (nothing of robots, scenes or viewers):

    planner = make_planner("irrt", step=5.0)
    result = planner.plan(space, checker, start, goal, np.random.default_rng(1))
    if result.status is Status.SUCCESS: result.path  # (n, d)
"""

from workbench.planners.base import Planner
from workbench.planners.irrt import IRRT, adaptive_p_out, density_accepts
from workbench.planners.options import (
    InformedRRTStarOptions,
    IRRTOptions,
    PlannerOptions,
    RRTConnectOptions,
    RRTOptions,
    RRTStarConnectOptions,
    RRTStarOptions,
)
from workbench.planners.registry import (
    ASYMPTOTICALLY_OPTIMAL,
    PLANNERS,
    make_options,
    make_planner,
    options_from_params,
    parse_param_strings,
)
from workbench.planners.result import Cancelled, PlanResult, PlanStats, Progress, Status, Tree
from workbench.planners.rrt import RRT, RRTConnect
from workbench.planners.rrt_star import InformedRRTStar, RRTStar, RRTStarConnect
from workbench.planners.sampling import ProlateHyperspheroid, irrt_ellipsoid
from workbench.planners.space import Space, ValidityChecker

__all__ = [
    "ASYMPTOTICALLY_OPTIMAL",
    "IRRT",
    "PLANNERS",
    "RRT",
    "Cancelled",
    "IRRTOptions",
    "InformedRRTStar",
    "InformedRRTStarOptions",
    "PlanResult",
    "PlanStats",
    "Planner",
    "PlannerOptions",
    "Progress",
    "ProlateHyperspheroid",
    "RRTConnect",
    "RRTConnectOptions",
    "RRTOptions",
    "RRTStar",
    "RRTStarConnect",
    "RRTStarConnectOptions",
    "RRTStarOptions",
    "Space",
    "Status",
    "Tree",
    "ValidityChecker",
    "adaptive_p_out",
    "density_accepts",
    "irrt_ellipsoid",
    "make_options",
    "make_planner",
    "options_from_params",
    "parse_param_strings",
]
