"""Compiled inner loops (numba, `cache=True`), behind plain Python functions.

Only `workbench.world` and `workbench.perception` import from here; every compiled function
has a numpy or coal reference that the tests compare it with.
"""
