"""Panel values a page can send that the panel never offers (issue 12, acceptance): a hostile
or broken client may send any number over the websocket (NaN, 1e300, -5 for the seed, 2.5
for an iteration count). Every number and slider is checked as it arrives: a value outside
the control's range, not finite, or not whole where a count is wanted is replaced by the last
good one, with a message naming the control, so no later reader meets it.
"""

from __future__ import annotations

import asyncio
import logging
import math
from typing import Any

log = logging.getLogger(__name__)


def _problem(value: Any, lo: float, hi: float, integer: bool) -> str | None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return f"{value!r} is not a number"
    if not math.isfinite(value):
        return f"{value!r} is not a finite number"
    if integer and value != int(value):
        return f"{value!r} is not a whole number"
    if not lo <= value <= hi:
        return f"{value:g} is outside {lo:g}..{hi:g}"
    return None


def guard(handle: Any, label: str, *, integer: bool, on_refused) -> None:
    """Keep `handle` (a viser number or slider) to finite values in its range (whole numbers
    when `integer`); on_refused(text) shows why a value was replaced."""
    state = {"good": handle.value}

    async def check(_event: Any) -> None:  # async: viser awaits it before the plain callbacks
        value = handle.value
        problem = _problem(value, handle.min, handle.max, integer)
        if problem is None:
            state["good"] = value
            return
        handle.value = state["good"]
        on_refused(f"{label}: {problem}; kept {state['good']:g}")

    handle.on_update(check)


def guard_panel(controls) -> None:
    """Guard every number and slider of a `Controls` panel (its callbacks run first)."""
    refuse = controls.show_message
    guard(controls.seed, "seed", integer=True, on_refused=refuse)
    guard(controls.iterations, "iterations", integer=True, on_refused=refuse)
    for param, slider in controls.sliders.items():
        guard(slider, param, integer=False, on_refused=refuse)
    for k, slider in enumerate(controls.joints):
        guard(slider, f"joint {k + 1}", integer=False, on_refused=refuse)


def _loop_error(loop: asyncio.AbstractEventLoop, context: dict[str, Any]) -> None:
    """A message viser could not apply (e.g. NaN sent for a whole-number field: its own cast
    raises in its handler task): one log line instead of a traceback on the terminal; the
    control keeps its value and the server goes on."""
    exc = context.get("exception")
    what = f"{type(exc).__name__}: {exc}" if exc is not None else context.get("message", "?")
    log.warning("ignored a message the server could not apply (%s)", what)


async def quiet_loop_errors(_client: Any) -> None:
    """viser `on_client_connect` callback (async, so it runs on viser's event loop): install
    `_loop_error` as that loop's exception handler (asyncio's documented hook)."""
    asyncio.get_running_loop().set_exception_handler(_loop_error)
