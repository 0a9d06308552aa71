"""Uniform sampling inside a prolate hyperspheroid (the ellipsoid of eq. 1).

Construction of Gammell et al. 2014 (Informed RRT*, eqs. 8-12 there): a uniform sample x_ball
of the unit d-ball is scaled by L = diag(a, b, ..., b), rotated by C (which maps the first axis
onto X_end - X_start) and translated to the centre (X_start + X_end) / 2.
"""

from __future__ import annotations

import math

import numpy as np


def unit_ball_sample(rng: np.random.Generator, dim: int) -> np.ndarray:
    """(d,) uniform in the unit d-ball: isotropic direction times radius u^(1/d).

    P(||x|| <= r) = r^d for a uniform ball, so the radius is the inverse CDF u^(1/d).
    """
    v = rng.standard_normal(dim)
    n = math.sqrt(float(v @ v))
    while n == 0.0:  # probability zero; keeps the direction well defined
        v = rng.standard_normal(dim)
        n = math.sqrt(float(v @ v))
    return v * (rng.random() ** (1.0 / dim) / n)


def rotation_to_world(direction: np.ndarray) -> np.ndarray:
    """(d, d) rotation C with C e1 = direction / ||direction|| (Gammell 2014, eq. 11).

    C = U diag(1, ..., 1, det U det V) V^T from the SVD of M = a1 e1^T.
    """
    d = direction.size
    a1 = direction / np.linalg.norm(direction)
    m = np.outer(a1, np.eye(d)[0])
    u, _, vt = np.linalg.svd(m)
    diag = np.ones(d)
    diag[-1] = np.linalg.det(u) * np.linalg.det(vt)
    return u @ np.diag(diag) @ vt


class ProlateHyperspheroid:
    """The set ||x - f1|| + ||x - f2|| <= 2a with foci f1, f2 (d,), in weighted coordinates.

    weights (d,): the space's metric weights; the set is defined in y = w * x so that it is an
    ellipsoid in the planner's metric (identity for the default Euclidean metric).
    semi_major a >= c = ||w (f2 - f1)|| / 2; every semi-minor b = sqrt(a^2 - c^2).
    """

    def __init__(
        self, f1: np.ndarray, f2: np.ndarray, semi_major: float, weights: np.ndarray | None = None
    ) -> None:
        self.weights = np.ones_like(f1) if weights is None else np.asarray(weights, np.float64)
        y1, y2 = f1 * self.weights, f2 * self.weights
        self.dim = f1.size
        self.f1, self.f2 = y1, y2
        self.c = float(np.linalg.norm(y2 - y1)) / 2.0
        self.a = float(semi_major)
        if self.a < self.c:
            raise ValueError(f"semi_major={self.a} must be >= half the focal distance {self.c}")
        self.b = math.sqrt(max(self.a**2 - self.c**2, 0.0))
        self.centre = (y1 + y2) / 2.0
        if self.c > 0:
            self.rotation = rotation_to_world(y2 - y1)
        else:
            self.rotation = np.eye(self.dim)
        self.scale = np.full(self.dim, self.b)
        self.scale[0] = self.a
        # x = centre + C L x_ball, pre-multiplied (then divided by the weights).
        self._cl = self.rotation * self.scale[None, :]

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """(d,) uniform inside the ellipsoid."""
        y = self.centre + self._cl @ unit_ball_sample(rng, self.dim)
        return y / self.weights

    def contains(self, x: np.ndarray) -> bool:
        """Eq. 1: ||x - X_start|| + ||x - X_end|| <= 2a."""
        y = x * self.weights
        return bool(np.linalg.norm(y - self.f1) + np.linalg.norm(y - self.f2) <= 2.0 * self.a)

    def to_unit_ball(self, x: np.ndarray) -> np.ndarray:
        """(n, d) -> (n, d): the inverse map, L^-1 C^T (w x - centre); inside iff norm <= 1."""
        y = np.atleast_2d(x) * self.weights - self.centre
        return (y @ self.rotation) / self.scale

    def volume(self) -> float:
        zeta = math.pi ** (self.dim / 2) / math.gamma(self.dim / 2 + 1)
        return zeta * self.a * self.b ** (self.dim - 1)


def irrt_ellipsoid(
    start: np.ndarray, goal: np.ndarray, gamma: float, weights: np.ndarray | None = None
) -> ProlateHyperspheroid:
    """The IRRT sampling ellipsoid, eq. 1 with the [decision] of algorithm.md 2.1:
    c = ||X_end - X_start|| / 2, a = c sqrt(1 + gamma^2), so every semi-minor is b = gamma c."""
    w = np.ones_like(start) if weights is None else weights
    c = float(np.linalg.norm((goal - start) * w)) / 2.0
    return ProlateHyperspheroid(start, goal, c * math.sqrt(1.0 + gamma**2), w)
