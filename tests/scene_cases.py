"""Shared tables for the scene tests: a valid base document for each format and one mutation
per validation rule, with the JSON path the error must name."""

from __future__ import annotations

import copy
import json
import math

BASE_SCENE = {
    "format": "vsirrt-scene/1",
    "name": "base",
    "robot": {
        "model": "ur3",
        "base": {"position": [0, 0, 0], "rpy": [0, 0, 0]},
        "start": [0.0, -1.57, 1.2, -1.2, -1.57, 0.0],
    },
    "target": {"center": [0.32, 0.10, 0.35], "radius": 0.043},
    "fruits": [{"center": [0.28, 0.02, 0.30], "radius": 0.04}],
    "branches": [{"p0": [0.30, -0.20, 0.10], "p1": [0.18, 0.25, 0.55], "radius": 0.012}],
    "boxes": [{"center": [0, 0, -0.01], "size": [1.2, 1.2, 0.02], "rpy": [0, 0, 0]}],
    "leaves": [{"center": [0.30, 0.05, 0.40], "normal": [0, 0, 1], "radius": 0.03}],
    "camera": {
        "width": 640,
        "height": 480,
        "fx": 609,
        "fy": 609,
        "cx": 320,
        "cy": 240,
        "d_min": 0.16,
        "d_max": 2.0,
    },
}

BASE_POINTS = {
    "format": "vsirrt-points/1",
    "name": "two-gaps-2d",
    "units": "mm",
    "bounds": [[0, 100], [0, 100]],
    "start": [5, 5],
    "goal": [95, 95],
    "obstacles": [{"center": [50, 50], "radius": 18}, {"center": [25, 70], "radius": 10}],
    "boxes": [{"min": [60, 0], "max": [70, 40]}],
}

_MISSING = object()


def _set(doc: dict, path: tuple, value) -> dict:
    out = copy.deepcopy(doc)
    node = out
    for key in path[:-1]:
        node = node[key]
    if value is _MISSING:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return out


# (id, path to change, new value or _MISSING, expected SceneError.field)
SCENE_RULES = [
    # unknown keys, at every level
    ("unknown-top", ("colour",), "red", "colour"),
    ("unknown-robot", ("robot", "arm"), 1, "robot.arm"),
    ("unknown-base", ("robot", "base", "scale"), 1, "robot.base.scale"),
    ("unknown-target", ("target", "colour"), "red", "target.colour"),
    ("unknown-branch", ("branches", 0, "stiffness"), 1.0, "branches[0].stiffness"),
    ("unknown-box", ("boxes", 0, "mass"), 1.0, "boxes[0].mass"),
    ("unknown-leaf", ("leaves", 0, "colour"), "green", "leaves[0].colour"),
    ("unknown-camera", ("camera", "k1"), 0.1, "camera.k1"),
    # format
    ("format-missing", ("format",), _MISSING, "format"),
    ("format-wrong", ("format",), "vsirrt-scene/2", "format"),
    ("format-points", ("format",), "vsirrt-points/1", "format"),
    # missing required keys
    ("name-missing", ("name",), _MISSING, "name"),
    ("robot-missing", ("robot",), _MISSING, "robot"),
    ("start-missing", ("robot", "start"), _MISSING, "robot.start"),
    ("model-missing", ("robot", "model"), _MISSING, "robot.model"),
    ("base-rpy-missing", ("robot", "base", "rpy"), _MISSING, "robot.base.rpy"),
    ("target-missing", ("target",), _MISSING, "target"),
    ("target-radius-missing", ("target", "radius"), _MISSING, "target.radius"),
    ("branch-p1-missing", ("branches", 0, "p1"), _MISSING, "branches[0].p1"),
    ("box-size-missing", ("boxes", 0, "size"), _MISSING, "boxes[0].size"),
    # wrong types and lengths
    ("name-type", ("name",), 5, "name"),
    ("name-empty", ("name",), "", "name"),
    ("model-unknown", ("robot", "model"), "ur5", "robot.model"),
    ("radius-string", ("target", "radius"), "big", "target.radius"),
    ("radius-bool", ("target", "radius"), True, "target.radius"),
    ("center-string", ("target", "center"), "0.3,0.1,0.3", "target.center"),
    ("center-short", ("target", "center"), [0.3, 0.1], "target.center"),
    ("center-null", ("fruits", 0, "center", 1), None, "fruits[0].center[1]"),
    ("fruits-object", ("fruits",), {"center": [0, 0, 0]}, "fruits"),
    ("fruit-list", ("fruits", 0), [0.28, 0.02, 0.30, 0.04], "fruits[0]"),
    ("start-null", ("robot", "start", 2), None, "robot.start[2]"),
    ("width-fraction", ("camera", "width"), 640.5, "camera.width"),
    ("camera-list", ("camera",), [640, 480], "camera"),
    # non-finite numbers (JSON's NaN/Infinity literals, written by json.dumps below)
    ("nan-radius", ("target", "radius"), math.nan, "target.radius"),
    ("inf-branch", ("branches", 0, "p0", 1), math.inf, "branches[0].p0[1]"),
    ("-inf-start", ("robot", "start", 4), -math.inf, "robot.start[4]"),
    ("nan-base", ("robot", "base", "position", 0), math.nan, "robot.base.position[0]"),
    ("nan-cx", ("camera", "cx"), math.nan, "camera.cx"),
    # zero or negative radii and sizes
    ("target-radius-zero", ("target", "radius"), 0.0, "target.radius"),
    ("target-radius-negative", ("target", "radius"), -0.04, "target.radius"),
    ("fruit-radius-negative", ("fruits", 0, "radius"), -0.01, "fruits[0].radius"),
    ("branch-radius-zero", ("branches", 0, "radius"), 0, "branches[0].radius"),
    ("leaf-radius-zero", ("leaves", 0, "radius"), 0.0, "leaves[0].radius"),
    ("box-size-zero", ("boxes", 0, "size", 1), 0.0, "boxes[0].size[1]"),
    ("box-size-negative", ("boxes", 0, "size", 2), -0.02, "boxes[0].size[2]"),
    ("leaf-normal-zero", ("leaves", 0, "normal"), [0, 0, 0], "leaves[0].normal"),
    # start: length and joint limits (+-2 pi, elbow +-pi)
    ("start-short", ("robot", "start"), [0.0, -1.57, 1.2, -1.2, -1.57], "robot.start"),
    ("start-long", ("robot", "start"), [0.0] * 7, "robot.start"),
    ("start-elbow", ("robot", "start", 2), 3.2, "robot.start[2]"),
    ("start-pan", ("robot", "start", 0), 6.3, "robot.start[0]"),
    ("start-wrist", ("robot", "start", 5), -6.3, "robot.start[5]"),
    # reach: more than 0.5 m from the shoulder point, or in the base column
    ("reach-far", ("target", "center"), [0.55, 0.10, 0.35], "target.center"),
    ("reach-column", ("target", "center"), [0.05, 0.0, 0.12], "target.center"),
    ("reach-moved-base", ("robot", "base", "position"), [-0.3, 0.0, 0.0], "target.center"),
    # the target overlapping an obstacle
    ("overlap-fruit", ("fruits", 0, "center"), [0.32, 0.10, 0.27], "target"),
    (
        "overlap-branch",
        ("branches", 0),
        {"p0": [0.32, 0.0, 0.35], "p1": [0.32, 0.3, 0.35], "radius": 0.01},
        "target",
    ),
    (
        "overlap-box",
        ("boxes", 0),
        {"center": [0.32, 0.10, 0.2], "size": [0.1, 0.1, 0.25]},
        "target",
    ),
    (
        "overlap-tilted-box",
        ("boxes", 0),
        {"center": [0.32, 0.22, 0.35], "size": [0.2, 0.02, 0.2], "rpy": [0, 0, 1.5707963]},
        "target",
    ),
    # camera intrinsics
    ("camera-fx-zero", ("camera", "fx"), 0, "camera.fx"),
    ("camera-fy-negative", ("camera", "fy"), -609, "camera.fy"),
    ("camera-width-zero", ("camera", "width"), 0, "camera.width"),
    ("camera-height-negative", ("camera", "height"), -480, "camera.height"),
    ("camera-dmin-zero", ("camera", "d_min"), 0.0, "camera.d_min"),
    ("camera-dmax-below-dmin", ("camera", "d_max"), 0.1, "camera.d_max"),
]

POINT_RULES = [
    ("unknown-top", ("colour",), "red", "colour"),
    ("unknown-obstacle", ("obstacles", 1, "height"), 3, "obstacles[1].height"),
    ("unknown-box", ("boxes", 0, "center"), [1, 2], "boxes[0].center"),
    ("format-missing", ("format",), _MISSING, "format"),
    ("format-scene", ("format",), "vsirrt-scene/1", "format"),
    ("units-missing", ("units",), _MISSING, "units"),
    ("goal-missing", ("goal",), _MISSING, "goal"),
    ("nan-start", ("start", 1), math.nan, "start[1]"),
    ("inf-radius", ("obstacles", 0, "radius"), math.inf, "obstacles[0].radius"),
    ("dimension-1", ("start",), [5], "start"),
    ("dimension-4", ("start",), [5, 5, 5, 5], "start"),
    ("goal-dimension", ("goal",), [95, 95, 1], "goal"),
    ("bounds-dimension", ("bounds",), [[0, 100], [0, 100], [0, 100]], "bounds"),
    ("bound-pair", ("bounds", 1), [0, 50, 100], "bounds[1]"),
    ("bounds-order", ("bounds", 1), [100, 0], "bounds[1]"),
    ("bounds-equal", ("bounds", 0), [10, 10], "bounds[0]"),
    ("obstacle-dimension", ("obstacles", 0, "center"), [50, 50, 50], "obstacles[0].center"),
    ("box-dimension", ("boxes", 0, "min"), [60], "boxes[0].min"),
    ("box-order", ("boxes", 0, "max"), [50, 40], "boxes[0].max[0]"),
    ("radius-zero", ("obstacles", 1, "radius"), 0, "obstacles[1].radius"),
    ("radius-negative", ("obstacles", 0, "radius"), -3, "obstacles[0].radius"),
    ("start-outside", ("start",), [-1, 5], "start[0]"),
    ("goal-outside", ("goal",), [95, 100.5], "goal[1]"),
    ("start-in-disc", ("start",), [50, 60], "start"),
    ("goal-in-box", ("goal",), [65, 20], "goal"),
    ("goal-on-disc-edge", ("goal",), [68, 50], "goal"),
]


def mutated(base: dict, path: tuple, value) -> dict:
    return _set(base, path, value)


def scene_text(doc: dict) -> str:
    """JSON text as a user might write it; NaN/Infinity become JSON's non-standard literals."""
    return json.dumps(doc, indent=2) + "\n"


SCENE_CASES = [(cid, mutated(BASE_SCENE, p, v), f) for cid, p, v, f in SCENE_RULES]
POINT_CASES = [(cid, mutated(BASE_POINTS, p, v), f) for cid, p, v, f in POINT_RULES]
