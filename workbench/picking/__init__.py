"""The whole picking run: perceive, X_end, plan, smooth, execute, servo or open-loop approach,
judged against the true scene (paper Fig. 9 and Table 2)."""

from workbench.picking.errors import NO_ERRORS, ErrorModel, ErrorSample, TrueArm
from workbench.picking.run import (
    METHODS,
    PickFailure,
    PickOptions,
    PickResult,
    cartesian_approach,
    pick,
)

__all__ = [
    "METHODS",
    "NO_ERRORS",
    "ErrorModel",
    "ErrorSample",
    "PickFailure",
    "PickOptions",
    "PickResult",
    "TrueArm",
    "cartesian_approach",
    "pick",
]
