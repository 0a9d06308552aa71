"""Progress bars on the command line (tqdm), on stderr, only for a person at a terminal.

A bar is drawn when both stdout and stderr are terminals and `--quiet` was not given: piped
or redirected output (scripts, CI, `--json -`) stays free of carriage returns, and results
keep to stdout. `run_bar` turns workbench.progress events into one bar in percent with the
phase as its label.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any


def wanted(quiet: bool = False) -> bool:
    """Draw bars? Not under --quiet, and only when stdout and stderr are both terminals."""
    return not quiet and _isatty(sys.stdout) and _isatty(sys.stderr)


def _isatty(stream: Any) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # no isatty, or a closed stream
        return False


def add_quiet(parser) -> None:
    """The `--quiet` flag of a command that draws bars."""
    parser.add_argument(
        "--quiet", action="store_true", help="no progress bar on stderr (results only)"
    )


@contextmanager
def run_bar(label: str, enabled: bool) -> Iterator[Any]:
    """Yield a workbench.progress callback drawing `label: phase` with the fraction done and
    the estimated time left (None when bars are off: then the run is not watched at all)."""
    if not enabled:
        yield None
        return
    from tqdm import tqdm

    bar = tqdm(
        total=100,
        desc=label,
        file=sys.stderr,
        bar_format="{desc} |{bar}| {n:.0f}% {elapsed} {postfix}",
        leave=False,
    )

    def update(event) -> bool:
        bar.set_description_str(f"{label}: {event.phase}", refresh=False)
        if event.eta_s is not None:
            bar.set_postfix_str(f"~{event.eta_s:.0f} s left", refresh=False)
        bar.n = round(100 * event.fraction, 1)
        bar.refresh()
        return True

    try:
        yield update
    finally:
        bar.close()
