"""The timed, smoothed trajectory as files a robot stack reads (`workbench plan --trajectory`,
the page's Export; interfaces.md "Added in round 2").

- `.json`: shaped like ROS `trajectory_msgs/JointTrajectory`: `joint_names` (the URDF's joint
  names, in the order of our joint vectors) and `points`, each with `positions` (rad),
  `velocities` (rad/s) and `time_from_start`. [decision] `time_from_start` is in seconds as one
  float (the spec's unit), not ROS's `{sec, nanosec}` Duration: a replay script converts with
  `sec = floor(t)`, `nanosec = round((t - sec) * 1e9)`.
- `.csv`: a header `t, <joint>_position x 6, <joint>_velocity x 6`, then one row per point
  (seconds, rad, rad/s).

Points are the rows of the time parameterisation (`workbench.smoothing.timing`): the smoothed
path's waypoints with their times and joint velocities. Times strictly increase (ROS's
JointTrajectoryController refuses equal times), so a zero-length segment's repeated waypoint,
which has the same time and position as the one before it, is written once.
"""

from __future__ import annotations

import csv
import io
import json
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from workbench.robot.ur3 import JOINT_NAMES

SUFFIXES = (".csv", ".json")


@dataclass(frozen=True)
class TimedPoints:
    """times (n,) strictly increasing from 0 (s); positions, velocities (n, d) (rad, rad/s)."""

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray

    @classmethod
    def from_rows(cls, trajectory: np.ndarray, velocities: np.ndarray) -> TimedPoints:
        """From a plan's `trajectory` (k, 1 + d): t, q and its `velocities` (k, d)."""
        rows = np.asarray(trajectory, dtype=float)
        v = np.asarray(velocities, dtype=float)
        if rows.ndim != 2 or v.shape != (rows.shape[0], rows.shape[1] - 1):
            raise ValueError(
                f"trajectory: {rows.shape} rows of t, q and {v.shape} velocities do not match"
            )
        t = rows[:, 0]
        keep = np.ones(len(t), dtype=bool)
        keep[1:] = np.diff(t) > 0
        return cls(times=t[keep], positions=rows[keep, 1:], velocities=v[keep])


def check_suffix(path: str | os.PathLike, option: str = "--trajectory") -> str:
    """The file's format by its extension (`.csv` or `.json`); ValueError naming the option."""
    suffix = Path(path).suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(
            f"{option} {os.fspath(path)}: unknown extension {suffix or '(none)'!r} "
            f"(allowed: {', '.join(SUFFIXES)})"
        )
    return suffix


def joint_trajectory(
    points: TimedPoints, joint_names: Sequence[str] = JOINT_NAMES
) -> dict[str, Any]:
    """The `trajectory_msgs/JointTrajectory`-shaped document (time_from_start in seconds)."""
    _check_names(points, joint_names)
    return {
        "joint_names": list(joint_names),
        "points": [
            {
                "positions": q.tolist(),
                "velocities": v.tolist(),
                "time_from_start": float(t),
            }
            for t, q, v in zip(points.times, points.positions, points.velocities, strict=True)
        ],
    }


def csv_text(points: TimedPoints, joint_names: Sequence[str] = JOINT_NAMES) -> str:
    """`t`, the positions and the velocities, one row per point (full float precision)."""
    _check_names(points, joint_names)
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(
        ["t", *(f"{j}_position" for j in joint_names), *(f"{j}_velocity" for j in joint_names)]
    )
    for t, q, v in zip(points.times, points.positions, points.velocities, strict=True):
        w.writerow([repr(float(t)), *(repr(float(x)) for x in (*q, *v))])
    return out.getvalue()


def file_text(path: str | os.PathLike, points: TimedPoints) -> str:
    """The text of the trajectory file `path`, in the format its extension names."""
    if check_suffix(path) == ".csv":
        return csv_text(points)
    return json.dumps(joint_trajectory(points), indent=1) + "\n"


def write(path: str | os.PathLike, points: TimedPoints) -> None:
    """Write the trajectory file (atomically, through the project's file writer)."""
    from workbench.scene.io import write_text_atomic

    write_text_atomic(path, file_text(path, points))


def _check_names(points: TimedPoints, joint_names: Sequence[str]) -> None:
    if points.positions.shape[1:] != (len(joint_names),):
        raise ValueError(
            f"trajectory: {points.positions.shape[1:]} joints for {len(joint_names)} names"
        )
