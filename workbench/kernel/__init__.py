"""Compiled inner loops (numba, `cache=True`), behind plain Python functions.

Only `workbench.world`, `workbench.perception`, `workbench.robot` (its IK) and
`workbench.smoothing` (its timing and its B-spline curve) import from here; every compiled
function has a numpy, scipy or coal reference that the tests compare it with.
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import sys
from pathlib import Path

BLAS_MODULE = "scipy.linalg.cython_blas"


def load_blas_module() -> bool:
    """Load SciPy's BLAS extension module (`scipy.linalg.cython_blas`) by itself, unless it or
    `scipy.linalg` is loaded already; True when this call loaded it.

    Why: when numba first compiles or loads a cached function it checks that BLAS is there by
    importing scipy.linalg.cython_blas (numba/np/arraymath.py, `_check_blas`), and importing it
    by name runs the whole `scipy.linalg` package first: 0.13 s of every command's start-up
    (a `workbench pick` takes about 3 s), although no kernel function calls BLAS. The same
    extension module, loaded from its file, takes about 4 ms; numba's import then finds it in
    `sys.modules` (so does `importlib.import_module`, through which numba reads its function
    addresses), and a later `import scipy.linalg` still runs the package as usual. One
    difference remains: the package does not get the attribute `cython_blas` (reach the module
    through `import scipy.linalg.cython_blas as blas`, or `sys.modules`). Where the file is
    not found or does not load alone, nothing is done (numba imports as before)."""
    if BLAS_MODULE in sys.modules or "scipy.linalg" in sys.modules:
        return False
    spec = importlib.util.find_spec("scipy")
    if spec is None or spec.origin is None:
        return False
    folder = Path(spec.origin).parent / "linalg"
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        path = folder / f"cython_blas{suffix}"
        if path.is_file():
            module_spec = importlib.util.spec_from_file_location(BLAS_MODULE, path)
            module = importlib.util.module_from_spec(module_spec)
            try:
                module_spec.loader.exec_module(module)
            except ImportError:  # a SciPy whose module needs its package: import as before
                return False
            sys.modules[BLAS_MODULE] = module
            return True
    return False


load_blas_module()
