"""The process warmed up in the background when the server starts, so that the first plan a
user triggers (dragging the fruit, pressing Plan) does not pay for what every process pays
once: the loading of numba's cached kernels (about 0.6 s)."""

from __future__ import annotations

import functools
import logging
import threading

WARM_UP_SEED = 2  # an orchard scene whose IRRT path needs a B-spline (so the smoothing runs)

log = logging.getLogger(__name__)


@functools.cache  # once per process, however many servers it starts (the tests start many)
def start_warm_up() -> threading.Thread:
    thread = threading.Thread(target=_warm_up, name="workbench-warm-up", daemon=True)
    thread.start()
    return thread


def _warm_up() -> None:
    try:
        from workbench import api
        from workbench.scene import random_scene

        api.plan(random_scene(WARM_UP_SEED), "irrt", seed=WARM_UP_SEED)
    except Exception:  # a warm-up must never take the server down; the first plan just waits
        log.exception("warm-up plan failed")
