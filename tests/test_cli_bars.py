"""Progress bars on the command line: drawn for a terminal, never into pipes or under --quiet."""

from __future__ import annotations

import fcntl
import io
import os
import pty
import struct
import subprocess
import sys
import termios
from pathlib import Path

import pytest

from workbench.cli import bars
from workbench.progress import RunProgress

ROOT = Path(__file__).resolve().parents[1]


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_bars_are_wanted_only_when_stdout_and_stderr_are_terminals(monkeypatch):
    monkeypatch.setattr(sys, "stdout", _Terminal())
    monkeypatch.setattr(sys, "stderr", _Terminal())
    assert bars.wanted()
    assert not bars.wanted(quiet=True)
    monkeypatch.setattr(sys, "stdout", io.StringIO())  # stdout piped
    assert not bars.wanted()


def test_run_bar_shows_the_phase_and_the_percentage(monkeypatch):
    err = _Terminal()
    monkeypatch.setattr(sys, "stderr", err)
    with bars.run_bar("pick", True) as update:
        update(RunProgress("plan", 0.05))
        update(RunProgress("servo", 0.5, 3.0))
    text = err.getvalue()
    assert "pick: plan" in text and "pick: servo" in text
    assert "50%" in text and "~3 s left" in text


def test_run_bar_off_gives_no_callback():
    with bars.run_bar("pick", False) as update:
        assert update is None


def _in_terminal(args: list[str]) -> str:
    """Run `workbench ARGS` with stdout and stderr on a pseudo-terminal; its output."""
    leader, follower = pty.openpty()
    # a terminal 100 columns wide (a fresh pty has none, and tqdm draws nothing in zero width)
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 30, 100, 0, 0))
    proc = subprocess.Popen(
        [sys.executable, "-m", "workbench", *args],
        stdout=follower,
        stderr=follower,
        stdin=subprocess.DEVNULL,
        cwd=ROOT,
    )
    os.close(follower)
    chunks = []
    while True:
        try:
            data = os.read(leader, 4096)
        except OSError:  # the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    proc.wait(timeout=300)
    os.close(leader)
    return b"".join(chunks).decode(errors="replace")


@pytest.fixture(scope="module")
def bench_servo_runs(tmp_path_factory):
    out = tmp_path_factory.mktemp("servo")
    args = ["bench", "servo", "--runs", "1", "--out", str(out)]
    return _in_terminal(args), _in_terminal([*args, "--quiet"])


def test_bench_servo_draws_a_bar_in_a_terminal(bench_servo_runs):
    shown, _ = bench_servo_runs
    assert "servo" in shown and "%|" in shown


def test_bench_servo_quiet_draws_none(bench_servo_runs):
    _, quiet = bench_servo_runs
    assert "%|" not in quiet


def test_bench_servo_draws_no_bar_into_a_pipe(tmp_path):
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "workbench",
            "bench",
            "servo",
            "--runs",
            "1",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert "%|" not in done.stderr and "\r" not in done.stderr
