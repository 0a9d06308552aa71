"""The kernel package loads SciPy's BLAS module by itself, so that numba's BLAS check does not
import all of scipy.linalg at start-up (workbench.kernel.load_blas_module). Each test runs a
fresh interpreter: the module state is per process."""

from __future__ import annotations

import subprocess
import sys
import textwrap


def _run(code: str) -> str:
    out = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, check=True
    )
    return out.stdout.strip()


def test_compiled_code_runs_without_importing_scipy_linalg():
    out = _run(
        """
        import sys
        import numpy as np
        import workbench.kernel
        from workbench.smoothing.timing import time_parameterise
        path = np.cumsum(np.full((5, 6), 0.1), axis=0)
        print(time_parameterise(path).duration > 0, "scipy.linalg" in sys.modules,
              "scipy.linalg.cython_blas" in sys.modules)
        """
    )
    assert out == "True False True"


def test_numba_still_has_blas_and_scipy_linalg_still_imports():
    out = _run(
        """
        import numba
        import numpy as np
        import workbench.kernel

        @numba.njit
        def product(a, b):
            return a @ b  # numba calls BLAS for this

        print(product(np.eye(3) * 2.0, np.ones(3)).tolist())
        import scipy.linalg
        import scipy.linalg.cython_blas as blas
        print(scipy.linalg.blas.ddot(np.ones(3), np.arange(3.0)), len(blas.__pyx_capi__) > 0)
        """
    )
    assert out.splitlines() == ["[2.0, 2.0, 2.0]", "3.0 True"]


def test_nothing_is_loaded_when_scipy_linalg_came_first():
    out = _run(
        """
        import scipy.linalg
        from workbench.kernel import load_blas_module
        print(load_blas_module())
        """
    )
    assert out == "False"
