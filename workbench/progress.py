"""Progress of long runs (a pick, a servo approach, a recording, a benchmark), for any viewer.

The seam between the work and whoever watches it: the servo loop and the picking run call
`report(event)` as they go; the CLI turns the events into a progress bar, the page into a
progress line, streamed camera frames and plots. The work knows nothing of either. A callback
that returns `False` asks the run to stop: the run then raises `Cancelled` at its next report,
so a cancelled run never returns a half-made result that looks whole.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

# The phases of a picking run, in order (the servo alone reports only "servo").
PHASES = ("perceive", "plan", "execute", "servo", "approach", "done")


@dataclass(frozen=True)
class RunProgress:
    """One progress event.

    phase: one of PHASES. fraction: 0..1 of the whole run, best estimate. eta_s: estimated
    wall-clock seconds left (None while unknown). frame: the newest servo step when the event
    comes from the servo loop (None otherwise): whatever the loop has for that step (its
    time, image, detection, errors, velocity), as a mapping so viewers can take what they show.
    """

    phase: str
    fraction: float
    eta_s: float | None = None
    frame: dict[str, Any] | None = None


ProgressCallback = Callable[[RunProgress], "bool | None"]


class Cancelled(Exception):
    """The watcher asked the run to stop (its callback returned False)."""


def report(callback: ProgressCallback | None, event: RunProgress) -> None:
    """Hand `event` to `callback` (if any); raise Cancelled if it returns False."""
    if callback is not None and callback(event) is False:
        raise Cancelled(f"cancelled during {event.phase}")
