"""The page's busy state, shown only for jobs that last.

A replan while the fruit is dragged takes a few tens of milliseconds. Disabling the panel's
controls and showing Cancel for it, then enabling them again, made about 30 controls flicker
at the drag's replan rate (a message per control each way, ~60 per replan), and the toggles
ran on the job's thread: a median 1.7 ms before the plan and 3.7 ms after it. So the busy
view appears only once a job has run for `delay_s` (the usual threshold below which a
progress indicator reads as flicker), and is taken down at the end only if it appeared.
Whether a job runs is the job runner's to say (`JobRunner.busy`), not the view's: actions
arriving in the first moments of a job are handled as at any other time (latest wins).

One watcher thread per view waits out the delay. Not a `threading.Timer` per job: starting a
thread blocks the starter until the new thread first holds the GIL, up to a switch interval
(5 ms) while the drag's own thread computes, and that is on the job's path.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable

log = logging.getLogger(__name__)
BUSY_DELAY_S = 0.25


class DelayedBusy:
    """An `on_busy(busy)` handler for `JobRunner` that calls `show(True)` when a busy spell
    has lasted `delay_s` and `show(False)` when a spell that was shown ends; a spell shorter
    than `delay_s` calls neither. `show` runs under the view's lock, so its calls never
    overlap and always alternate (True, False, True, ...), starting with True. `close()` stops
    the watcher thread (a closed view shows nothing more)."""

    def __init__(self, show: Callable[[bool], None], delay_s: float = BUSY_DELAY_S) -> None:
        if not delay_s >= 0:
            raise ValueError(f"delay_s = {delay_s!r}: must be >= 0")
        self._show = show
        self.delay_s = float(delay_s)  # read when a spell begins
        self._cond = threading.Condition()
        self._spell = 0  # counts the busy spells: the watcher shows only the one it waited for
        self._busy = False
        self._shown = False
        self._deadline = 0.0
        self._closed = False
        self._watcher = threading.Thread(target=self._watch, name="busy-view", daemon=True)
        self._watcher.start()

    @property
    def shown(self) -> bool:
        with self._cond:
            return self._shown

    def __call__(self, busy: bool) -> None:
        with self._cond:
            if busy == self._busy or self._closed:
                return
            self._busy = busy
            self._spell += 1
            if busy:
                self._deadline = time.monotonic() + self.delay_s
                self._cond.notify_all()
            elif self._shown:
                self._shown = False
                self._show(False)

    def close(self, timeout: float | None = 2.0) -> None:
        with self._cond:
            self._closed = True
            self._cond.notify_all()
        self._watcher.join(timeout)

    def _watch(self) -> None:
        with self._cond:
            while True:
                self._cond.wait_for(lambda: self._closed or (self._busy and not self._shown))
                if self._closed:
                    return
                spell = self._spell
                while not self._closed and self._spell == spell:
                    left = self._deadline - time.monotonic()
                    if left <= 0:
                        self._shown = True
                        try:
                            self._show(True)
                        except Exception:  # the page's trouble must not end the watcher
                            log.exception("showing the busy state failed")
                        break
                    self._cond.wait(left)
                # the spell ended (or was shown): wait for the next one not yet shown
                self._cond.wait_for(lambda spell=spell: self._closed or self._spell != spell)
