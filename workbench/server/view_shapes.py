"""Geometry helpers of the 3-D view: meshes of spheres, capsules, discs and the sampling
ellipsoid, and line-segment sets of polylines and ellipses (viser takes vertices/segments)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import trimesh

# The path the camera sweeps is drawn through joint-space interpolation no coarser than this
# (rad), so a straight C-space edge shows as the curve the camera really follows.
PATH_DRAW_STEP = 0.05


def wxyz_of(R: np.ndarray) -> np.ndarray:
    """(4,) wxyz unit quaternion of a rotation matrix R (3,3), w >= 0.

    Shepperd's method on Python floats: the largest of 4w^2, 4x^2, 4y^2, 4z^2 is taken as the
    pivot, so the division is by a number >= 1/2. The same rotation as viser's
    `SO3.from_matrix` (its vectorised reference, tests/test_server_view.py), 20x faster for
    one matrix; the arm is posed with one per joint on every frame of an animation."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = np.asarray(R, dtype=float).tolist()
    trace = m00 + m11 + m22
    if trace >= max(m00, m11, m22):
        s = 2.0 * math.sqrt(max(1.0 + trace, 0.0))
        q = (0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s)
    elif m00 >= m11 and m00 >= m22:
        s = 2.0 * math.sqrt(max(1.0 + m00 - m11 - m22, 0.0))
        q = ((m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s)
    elif m11 >= m22:
        s = 2.0 * math.sqrt(max(1.0 - m00 + m11 - m22, 0.0))
        q = ((m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s)
    else:
        s = 2.0 * math.sqrt(max(1.0 - m00 - m11 + m22, 0.0))
        q = ((m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s)
    w = np.array(q)
    w /= math.sqrt(float(w @ w))
    return -w if w[0] < 0.0 else w


def _capsule(p0: np.ndarray, p1: np.ndarray, radius: float) -> trimesh.Trimesh:
    axis = np.asarray(p1, float) - np.asarray(p0, float)
    length = float(np.linalg.norm(axis))
    mesh = trimesh.creation.capsule(height=max(length, 1e-6), radius=radius, count=[10, 10])
    T = np.eye(4)
    if length > 1e-9:
        T[:3, :3] = trimesh.geometry.align_vectors([0, 0, 1], axis / length)[:3, :3]
    T[:3, 3] = (np.asarray(p0, float) + np.asarray(p1, float)) / 2
    mesh.apply_transform(T)
    return mesh


def _sphere(center, radius: float, subdivisions: int = 2) -> trimesh.Trimesh:
    mesh = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    mesh.apply_translation(np.asarray(center, float))
    return mesh


def _disc(center, normal, radius: float, thickness: float = 0.003) -> trimesh.Trimesh:
    n = np.asarray(normal, float)
    n = n / max(np.linalg.norm(n), 1e-12)
    T = np.eye(4)
    T[:3, :3] = trimesh.geometry.align_vectors([0, 0, 1], n)[:3, :3]
    T[:3, 3] = center
    return trimesh.creation.cylinder(radius=radius, height=thickness, sections=16, transform=T)


def _merge(meshes: Sequence[trimesh.Trimesh]) -> trimesh.Trimesh | None:
    return trimesh.util.concatenate(list(meshes)) if meshes else None


def ellipsoid_mesh(f0: np.ndarray, f1: np.ndarray, gamma: float) -> trimesh.Trimesh:
    """The prolate ellipsoid with foci f0, f1 (3,) of algorithm.md eq. 1 [decision]:
    c = |f1 - f0| / 2, semi-major a = c sqrt(1 + gamma^2), semi-minor b = gamma c."""
    f0, f1 = np.asarray(f0, float), np.asarray(f1, float)
    c = float(np.linalg.norm(f1 - f0)) / 2
    a, b = c * math.sqrt(1 + gamma**2), gamma * c
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    mesh.apply_scale([max(a, 1e-6), max(b, 1e-6), max(b, 1e-6)])
    T = np.eye(4)
    if c > 1e-12:
        T[:3, :3] = trimesh.geometry.align_vectors([1, 0, 0], (f1 - f0) / (2 * c))[:3, :3]
    T[:3, 3] = (f0 + f1) / 2
    mesh.apply_transform(T)
    return mesh


def ellipse_loop(f0: np.ndarray, f1: np.ndarray, gamma: float, n: int = 96) -> np.ndarray:
    """(n, 2, 3) segments of the 2-D ellipse (in the z = 0 plane) with foci f0, f1 (3,)."""
    f0, f1 = np.asarray(f0, float), np.asarray(f1, float)
    c = float(np.linalg.norm(f1 - f0)) / 2
    a, b = c * math.sqrt(1 + gamma**2), gamma * c
    u = (f1 - f0) / max(2 * c, 1e-12)
    v = np.array([-u[1], u[0], 0.0])
    t = np.linspace(0, 2 * np.pi, n + 1)
    pts = (f0 + f1) / 2 + np.outer(a * np.cos(t), u) + np.outer(b * np.sin(t), v)
    return np.stack([pts[:-1], pts[1:]], axis=1)


def _polyline(points: np.ndarray) -> np.ndarray:
    """(n, 3) points -> (n-1, 2, 3) consecutive segments."""
    points = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    if len(points) < 2:
        return np.zeros((0, 2, 3), np.float32)
    return np.stack([points[:-1], points[1:]], axis=1)


def ring_segments(center, radius: float, normal, n: int = 72) -> np.ndarray:
    """(n, 2, 3) segments of the circle of `radius` about `center` (3,) in the plane normal to
    `normal` (3,)."""
    w = np.asarray(normal, float)
    w = w / max(float(np.linalg.norm(w)), 1e-12)
    u = np.cross(w, (1.0, 0, 0) if abs(w[0]) < 0.9 else (0, 1.0, 0))
    u /= np.linalg.norm(u)
    v = np.cross(w, u)
    t = np.linspace(0, 2 * np.pi, n + 1)
    pts = np.asarray(center, float) + radius * (np.outer(np.cos(t), u) + np.outer(np.sin(t), v))
    return np.stack([pts[:-1], pts[1:]], axis=1)


def ellipse_section(f0, f1, gamma: float, up=None, n: int = 96) -> np.ndarray:
    """(n, 2, 3) segments of the section of the prolate ellipsoid with foci f0, f1 (3,) (eq. 1)
    through its major axis and the direction `up` (3,) (made perpendicular to the axis); None:
    the section perpendicular to that one."""
    f0, f1 = np.asarray(f0, float), np.asarray(f1, float)
    c = float(np.linalg.norm(f1 - f0)) / 2
    a, b = c * math.sqrt(1 + gamma**2), gamma * c
    u = (f1 - f0) / max(2 * c, 1e-12)
    helper = np.array([0.0, 0.0, 1.0]) if abs(u[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    v = helper - np.dot(helper, u) * u
    v /= np.linalg.norm(v)
    if up is None:
        v = np.cross(u, v)
    t = np.linspace(0, 2 * np.pi, n + 1)
    pts = (f0 + f1) / 2 + np.outer(a * np.cos(t), u) + np.outer(b * np.sin(t), v)
    return np.stack([pts[:-1], pts[1:]], axis=1)
