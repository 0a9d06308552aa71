"""The server warms its process up in the background (workbench.server.warm)."""

from __future__ import annotations

import subprocess
import sys
import textwrap


def test_starting_the_server_imports_what_the_first_plan_needs_in_the_background():
    # A fresh interpreter: in this one earlier tests have imported everything already.
    script = textwrap.dedent(
        """
        from workbench.server import Workbench
        from workbench.kernel import spline
        from workbench.server.warm import start_warm_up
        assert not spline.evaluate.signatures  # the B-spline's compiled code: not loaded yet
        app = Workbench(port=0)
        thread = start_warm_up()
        thread.join(timeout=120)
        app.server.stop()
        assert not thread.is_alive()
        assert spline.evaluate.signatures
        Workbench(port=0).server.stop()
        assert start_warm_up() is thread  # once per process
        print("ok")
        """
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().endswith("ok")
