"""A B-spline curve evaluated by compiled code, in place of scipy's `BSpline`.

Importing scipy.interpolate costs about 0.3 s (it pulls in scipy.special, scipy.optimize,
scipy.linalg and numpy.f2py): a tenth of a `workbench pick` from the shell, for twenty lines
of arithmetic. `BSplineCurve(t, c, k)(x)` gives what `scipy.interpolate.BSpline(t, c, k,
extrapolate=False)(x)` gives, bit for bit (`workbench.kernel.spline`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BSplineCurve:
    """sum_i c_i B_{i,k}(x) on the knots `t` (n + k + 1, non-decreasing) with coefficients `c`
    (n, d) and degree `k`; NaN outside [t_k, t_n] (scipy's extrapolate=False)."""

    t: np.ndarray
    c: np.ndarray
    k: int

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """Parameters of any shape S -> points (*S, d), as scipy shapes them."""
        # imported here, as the timing's kernel is: importing workbench.smoothing stays free of
        # numba for the commands that never smooth
        from workbench.kernel import spline

        x = np.asarray(x, dtype=np.float64)
        out = np.empty((x.size, self.c.shape[1]))
        spline.evaluate(self.t, self.c, self.k, np.ascontiguousarray(x).ravel(), out)
        return out.reshape(x.shape + (self.c.shape[1],))

    def to_scipy(self):
        """The same curve as a `scipy.interpolate.BSpline` (derivatives, integrals, roots), for
        the caller who needs more than its values (imports scipy.interpolate)."""
        from scipy.interpolate import BSpline

        return BSpline(self.t, self.c, self.k, extrapolate=False)
