"""Time parameterisation of a piecewise-linear path under joint velocity and acceleration
limits and a speed factor (algorithm.md 3.3).

Each segment is traversed with a trapezoidal (or triangular) speed profile along the path.
The path speed on segment i is capped so that no joint exceeds its velocity limit, its path
acceleration so that no joint exceeds the acceleration limit; junction speeds come from a
forward/backward pass (the classic "velocity planning" of CNC and Kunz & Stilman-style
time-optimal parameterisation of piecewise-linear paths, without blends): the path stops at
corners sharper than `corner_angle_deg` and flows through the nearly straight junctions of a
densely sampled smoothed curve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from workbench.smoothing.cost import joint_path_cost

# UR3: base, shoulder, elbow 180 deg/s; the three wrist joints 360 deg/s (algorithm.md 3.3).
UR3_VELOCITY_LIMITS = (math.pi, math.pi, math.pi, 2 * math.pi, 2 * math.pi, 2 * math.pi)


@dataclass(frozen=True, kw_only=True)
class TimingOptions:
    """velocity_limits: per joint (rad/s), None = the UR3's; acceleration_limit: rad/s^2 for
    every joint (a moderate value, below the UR3's hardware maximum); speed_factor in (0, 1]
    scales velocities by f and accelerations by f^2, so the trajectory is the same path slowed
    by exactly 1/f; corner_angle_deg: junctions turning more than this are passed at rest."""

    velocity_limits: tuple[float, ...] | None = None
    acceleration_limit: float = 3.0
    speed_factor: float = 1.0
    corner_angle_deg: float = 10.0

    def __post_init__(self) -> None:
        if self.velocity_limits is not None and not all(
            math.isfinite(v) and v > 0 for v in self.velocity_limits
        ):
            raise ValueError(
                f"option velocity_limits={self.velocity_limits!r} is out of range: "
                "allowed values in (0, inf)"
            )
        if not (math.isfinite(self.acceleration_limit) and self.acceleration_limit > 0):
            raise ValueError(
                f"option acceleration_limit={self.acceleration_limit!r} is out of range: "
                "allowed (0, inf)"
            )
        if not (0 < self.speed_factor <= 1):
            raise ValueError(
                f"option speed_factor={self.speed_factor!r} is out of range: allowed (0, 1]"
            )
        if not (0 <= self.corner_angle_deg <= 180):
            raise ValueError(
                f"option corner_angle_deg={self.corner_angle_deg!r} is out of range: "
                "allowed [0, 180]"
            )


@dataclass(frozen=True, kw_only=True)
class Trajectory:
    """positions (n, d) at times (n,) (s, times[0] = 0); per segment the entry/peak/exit path
    speeds and path acceleration; duration (s); cost = joint-path cost (rad);
    max_joint_speed (rad/s) over joints and time."""

    times: np.ndarray
    positions: np.ndarray
    v_entry: np.ndarray
    v_peak: np.ndarray
    v_exit: np.ndarray
    accel: np.ndarray
    duration: float
    cost: float
    max_joint_speed: float

    def sample(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """(m,) times every dt (plus the end) and (m, d) positions along the trajectory."""
        t = np.append(np.arange(0.0, self.duration, dt), self.duration)
        return t, np.array([self.position_at(x) for x in t])

    def waypoint_velocities(self) -> np.ndarray:
        """(n, d) joint velocities (rad/s) at the waypoints `positions`, for replaying the
        trajectory on a controller that interpolates positions and velocities.

        The speed along the path at waypoint k is its junction speed (`v_entry[k]`, and 0 at the
        end); the direction is the mean of the incoming and outgoing segments' unit directions
        (the polyline turns there by at most `corner_angle_deg`, or the speed is 0). Each of the
        two directions keeps every joint within its velocity limit at that speed (the junction
        speed is capped by both segments), so their mean does too.

        Compiled (workbench.kernel.timing): `waypoint_velocities_reference`'s operations, so
        the same velocities bit for bit.
        """
        from workbench.kernel import timing as compiled

        q = np.ascontiguousarray(self.positions, dtype=np.float64)
        velocities = np.empty(q.shape)
        compiled.waypoint_velocities(q, np.ascontiguousarray(self.v_entry), velocities)
        return velocities

    def waypoint_velocities_reference(self) -> np.ndarray:
        """`waypoint_velocities` in numpy (the compiled one's reference)."""
        q = self.positions
        velocities = np.zeros_like(q, dtype=np.float64)
        if q.shape[0] < 2:
            return velocities
        delta = np.diff(q, axis=0)
        length = np.linalg.norm(delta, axis=1, keepdims=True)
        unit = np.divide(delta, length, out=np.zeros_like(delta), where=length > 0)
        speed = np.append(self.v_entry, 0.0)
        direction = 0.5 * (np.vstack([unit[:1], unit]) + np.vstack([unit, unit[-1:]]))
        return speed[:, None] * direction + 0.0  # + 0.0: no -0.0 where the arm is at rest

    def position_at(self, t: float) -> np.ndarray:
        """(d,) position at time t (clamped to [0, duration])."""
        if t <= 0.0 or self.positions.shape[0] == 1:
            return self.positions[0].copy()
        if t >= self.duration:
            return self.positions[-1].copy()
        i = int(np.searchsorted(self.times, t, side="right")) - 1
        i = min(i, self.positions.shape[0] - 2)
        a, b = self.positions[i], self.positions[i + 1]
        length = float(np.linalg.norm(b - a))
        if length == 0.0:
            return a.copy()
        s = _distance_at(
            t - self.times[i],
            self.v_entry[i],
            self.v_peak[i],
            self.v_exit[i],
            self.accel[i],
            length,
        )
        return a + (min(s, length) / length) * (b - a)


def _distance_at(tau: float, va: float, vp: float, vb: float, acc: float, length: float) -> float:
    t1 = (vp - va) / acc
    d1 = (vp * vp - va * va) / (2 * acc)
    d3 = (vp * vp - vb * vb) / (2 * acc)
    t2 = (length - d1 - d3) / vp if vp > 0 else 0.0
    if tau <= t1:
        return va * tau + 0.5 * acc * tau * tau
    if tau <= t1 + t2:
        return d1 + vp * (tau - t1)
    r = tau - t1 - t2
    return d1 + vp * t2 + vp * r - 0.5 * acc * r * r


def time_parameterise(path: np.ndarray, options: TimingOptions | None = None) -> Trajectory:
    """path (n, d) in joint space -> a Trajectory starting and ending at rest.

    Compiled (workbench.kernel.timing): `time_parameterise_reference`'s operations in its
    order, so the same trajectory bit for bit."""
    from workbench.kernel import timing as compiled

    o = TimingOptions() if options is None else options
    q, vmax, at_rest = _prepared(path, o)
    if at_rest is not None:
        return at_rest
    n, d = q.shape
    m = n - 1
    length, v_cap, a_cap = np.empty(m), np.empty(m), np.empty(m)
    unit, absu, dots = np.empty((m, d)), np.empty((m, d)), np.empty(max(m - 1, 0))
    q = np.ascontiguousarray(q)
    cos_corner = math.cos(math.radians(o.corner_angle_deg))
    near_corner = compiled.segments(
        q, vmax, float(o.acceleration_limit), float(o.speed_factor), cos_corner, length, unit,
        absu, v_cap, a_cap, dots,
    )  # fmt: skip
    if near_corner:  # rare; the reference settles every junction this way
        _settle_near_corner(dots, unit, length, cos_corner)
    vj, v_peak, times = np.empty(n), np.empty(m), np.empty(n)
    max_speed = compiled.profile(
        length, absu, v_cap, a_cap, dots, cos_corner, 2.0, vj, v_peak, times
    )
    return _trajectory(q, times, vj, v_peak, a_cap, float(max_speed))


def _settle_near_corner(dots, unit, length, cos_corner: float) -> None:
    """The junction dot products (m - 1,) within rounding of the corner threshold, replaced by
    the pair's own dot product (numpy's, as the reference has always decided them)."""
    both = (length[:-1] > 0) & (length[1:] > 0)
    for i in np.flatnonzero(both & (np.abs(dots - cos_corner) <= 1e-12)):
        dots[i] = float(unit[i] @ unit[i + 1])


def _trajectory(q, times, vj, v_peak, a_cap, max_speed: float) -> Trajectory:
    """The Trajectory of path q (n, d) from its times (n,), junction speeds vj (n,), peak
    speeds and accelerations (m,)."""
    return Trajectory(
        times=times,
        positions=q.copy(),
        v_entry=vj[:-1].copy(),
        v_peak=v_peak,
        v_exit=vj[1:].copy(),
        accel=a_cap,
        duration=float(times[-1]),
        cost=joint_path_cost(q),
        max_joint_speed=max_speed,
    )


def _prepared(
    path: np.ndarray, o: TimingOptions
) -> tuple[np.ndarray, np.ndarray, Trajectory | None]:
    """The path as float64 (n, d), the velocity limits (d,), and the trajectory itself when
    there is nothing to time (fewer than two points), else None."""
    q = np.asarray(path, dtype=np.float64)
    n, d = q.shape
    vmax = np.asarray(
        UR3_VELOCITY_LIMITS if o.velocity_limits is None else o.velocity_limits, dtype=np.float64
    )
    if vmax.size == 1:
        vmax = np.full(d, float(vmax.reshape(-1)[0]))
    if vmax.size != d:
        raise ValueError(f"velocity_limits: {vmax.size} values for a {d}-D path")
    if n >= 2:
        return q, vmax, None
    z = np.zeros(0)
    return (
        q,
        vmax,
        Trajectory(
            times=np.zeros(n),
            positions=q.copy(),
            v_entry=z,
            v_peak=z,
            v_exit=z,
            accel=z,
            duration=0.0,
            cost=0.0,
            max_joint_speed=0.0,
        ),
    )


def time_parameterise_reference(
    path: np.ndarray, options: TimingOptions | None = None
) -> Trajectory:
    """`time_parameterise` in numpy (the compiled one's reference)."""
    o = TimingOptions() if options is None else options
    q, vmax, at_rest = _prepared(path, o)
    if at_rest is not None:
        return at_rest
    n, d = q.shape
    f = o.speed_factor
    delta = np.diff(q, axis=0)
    length = np.linalg.norm(delta, axis=1)
    unit = np.divide(delta, length[:, None], out=np.zeros_like(delta), where=length[:, None] > 0)
    absu = np.abs(unit)
    with np.errstate(divide="ignore", over="ignore"):
        # path speed / acceleration caps: |u_j| v <= f vmax_j, |u_j| a <= f^2 amax
        v_cap = f * np.min(np.where(absu > 0, vmax / absu, np.inf), axis=1)
        a_cap = f * f * np.min(np.where(absu > 0, o.acceleration_limit / absu, np.inf), axis=1)
    v_cap[length == 0] = 0.0
    a_cap[length == 0] = 1.0
    m = n - 1
    # junction speed limits: consecutive unit directions whose dot product allows a corner
    # (the few within rounding of the threshold are settled by the pair's own dot product)
    cos_corner = math.cos(math.radians(o.corner_angle_deg))
    vj = np.zeros(n)
    if n > 2:
        both = (length[:-1] > 0) & (length[1:] > 0)
        dots = np.einsum("ij,ij->i", unit[:-1], unit[1:])
        _settle_near_corner(dots, unit, length, cos_corner)
        vj[1:-1] = np.where(both & (dots >= cos_corner), np.minimum(v_cap[:-1], v_cap[1:]), 0.0)
    # The two passes are recurrences: over Python floats (the same IEEE operations as on
    # numpy scalars, without their per-element overhead)
    vj_l, length_l, a_cap_l = vj.tolist(), length.tolist(), a_cap.tolist()
    for k in range(m):  # forward: reachable from the entry speed (the min of the two)
        reach = math.sqrt(vj_l[k] ** 2 + 2 * a_cap_l[k] * length_l[k])
        if reach < vj_l[k + 1]:
            vj_l[k + 1] = reach
    for k in range(m - 1, -1, -1):  # backward: able to slow down in time
        reach = math.sqrt(vj_l[k + 1] ** 2 + 2 * a_cap_l[k] * length_l[k])
        if reach < vj_l[k]:
            vj_l[k] = reach
    vj = np.array(vj_l)
    # each segment's trapezoid (or triangle), elementwise: entry va, exit vb, peak vp
    va, vb, acc = vj[:-1], vj[1:], a_cap
    vp = np.minimum(v_cap, np.sqrt(acc * length + 0.5 * (va * va + vb * vb)))
    vp = np.maximum(np.maximum(vp, va), vb)
    d1 = (vp * vp - va * va) / (2 * acc)
    d3 = (vp * vp - vb * vb) / (2 * acc)
    cruise = np.maximum(length - d1 - d3, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        cruise_time = np.where(vp > 0, cruise / vp, 0.0)
    dt = (vp - va) / acc + (vp - vb) / acc + cruise_time
    moving = length != 0.0
    dt, v_peak = np.where(moving, dt, 0.0), np.where(moving, vp, 0.0)
    times = np.concatenate([[0.0], np.cumsum(dt)])  # in order, as t_k + dt_k
    max_speed = float(np.max(v_peak[:, None] * absu)) if m else 0.0
    return _trajectory(q, times, vj, v_peak, a_cap, max_speed)
