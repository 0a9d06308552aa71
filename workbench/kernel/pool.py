"""numba's default thread pool (workqueue) takes one parallel call at a time per process, and
aborts the process on a second: every parallel kernel is entered holding `THREAD_POOL`, and a
caller that finds it held (another thread of the process is in a parallel call) runs its
serial version instead."""

from __future__ import annotations

import threading

THREAD_POOL = threading.Lock()
