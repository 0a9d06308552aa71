"""Compiled inner loops (numba, `cache=True`), behind plain Python functions.

Only `workbench.world`, `workbench.perception`, `workbench.robot` (its IK) and
`workbench.smoothing` (its timing) import from here; every compiled function has a numpy or
coal reference that the tests compare it with.
"""
