"""Peer planners run on our problems through their own libraries (benchmarks.md, `peers`).

`ompl_adapter` hands OMPL (the optional `peers` extra: `pip install .[peers]`) our joint limits,
our state-validity checker and our motion validator, so that a comparison with our planners is
about the planning algorithms and not about collision checking. Importing this package does
not import ompl; `ompl_available()` says whether it can be.
"""

from __future__ import annotations

INSTALL_HINT = "install the peers extra: pip install .[peers]"


def ompl_available() -> bool:
    """True when the optional `ompl` package can be imported."""
    try:
        import ompl.base  # noqa: F401, PLC0415
    except ImportError:
        return False
    return True


__all__ = ["INSTALL_HINT", "ompl_available"]
