"""Scene files: `vsirrt-scene/1` (arm scenes) and `vsirrt-points/1` (point spaces) as JSON.

Scenes are data: files are parsed with `json` only (YAML with `yaml.safe_load` when PyYAML
happens to be installed), never evaluated. Parsing is strict: unknown keys at any level,
missing required keys, wrong types and non-finite numbers (including the NaN/Infinity literals
that Python's json accepts) raise `SceneError` naming the JSON path; then the semantic rules of
`workbench.scene.validate` run.

Canonical form [decision] (what `scene_to_dict` writes, so load -> save -> load is equal and
saving twice is byte-identical): keys in the spec example's order, every number a float
(integers for the camera's width/height), `robot.base` and each box's `rpy` always written,
the optional `camera` block only when the scene has one, the lists `fruits`, `branches`,
`boxes`, `leaves` (and `obstacles`, `boxes` of point scenes) only when non-empty. Floats are
written by `json` with `repr`, which round-trips exactly. Files end with a newline.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from workbench.scene.model import (
    AlignedBox,
    Box,
    Camera,
    Capsule,
    Disc,
    Leaf,
    PointScene,
    RobotPlacement,
    Scene,
    Sphere,
)
from workbench.scene.validate import (
    POINTS_FORMAT,
    SCENE_FORMAT,
    SceneError,
    validate_point_scene,
    validate_scene,
)

# -- structural readers: each names the JSON path of what it reads --------------------------


def _kind(value: Any) -> str:
    if isinstance(value, _HugeInteger):
        return f"a {value.digits}-digit integer"
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "an object"
    return type(value).__name__


def _key(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _object(
    value: Any, path: str, required: tuple[str, ...], optional: tuple[str, ...] = ()
) -> dict:
    if not isinstance(value, dict):
        raise SceneError(path, f"must be an object, got {_kind(value)}")
    allowed = set(required) | set(optional)
    for key in value:  # document order, so the first unknown key is the one reported
        if not isinstance(key, str) or key not in allowed:
            raise SceneError(
                _key(path, str(key)), f"unknown key (allowed: {', '.join(required + optional)})"
            )
    for key in required:
        if key not in value:
            raise SceneError(_key(path, key), "missing required key")
    return value


# Integers longer than this many digits are kept as _HugeInteger by the JSON parser, so that
# the field they stand in is named (Python refuses to convert more than 4300 digits).
_MAX_INT_DIGITS = 400


class _HugeInteger:
    """An integer literal of more than _MAX_INT_DIGITS digits (only its length is kept)."""

    __slots__ = ("digits",)

    def __init__(self, text: str) -> None:
        self.digits = len(text.lstrip("-"))


def _parse_int(text: str) -> int | _HugeInteger:
    return _HugeInteger(text) if len(text) > _MAX_INT_DIGITS else int(text)


def _huge(value: Any, path: str) -> None:
    if isinstance(value, _HugeInteger):
        raise SceneError(path, f"a {value.digits}-digit integer is out of range")


def _number(value: Any, path: str) -> float:
    _huge(value, path)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SceneError(path, f"must be a number, got {_kind(value)}")
    try:
        number = float(value)  # json gives ints for "0"
    except OverflowError:
        number = math.inf
    if not math.isfinite(number):
        raise SceneError(path, f"must be a finite number, got {value!r}")
    return number


def _integer(value: Any, path: str) -> int:
    _huge(value, path)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SceneError(path, f"must be an integer, got {_kind(value)}")
    if isinstance(value, float) and not (math.isfinite(value) and value.is_integer()):
        raise SceneError(path, f"must be an integer, got {value!r}")
    return int(value)


def _string(value: Any, path: str) -> str:
    if not isinstance(value, str):
        raise SceneError(path, f"must be a string, got {_kind(value)}")
    return value


def _numbers(value: Any, path: str, n: int | None = None) -> tuple[float, ...]:
    if not isinstance(value, list):
        what = f"a list of {n} numbers" if n is not None else "a list of numbers"
        raise SceneError(path, f"must be {what}, got {_kind(value)}")
    if n is not None and len(value) != n:
        raise SceneError(path, f"must have {n} numbers, got {len(value)}")
    return tuple(_number(v, f"{path}[{i}]") for i, v in enumerate(value))


def _list(value: Any, path: str, item: Callable[[Any, str], Any]) -> tuple:
    if value is None:
        return ()
    if not isinstance(value, list):
        raise SceneError(path, f"must be a list, got {_kind(value)}")
    return tuple(item(v, f"{path}[{i}]") for i, v in enumerate(value))


# -- arm scenes ------------------------------------------------------------------------------

_SCENE_KEYS = ("format", "name", "robot", "target")
_SCENE_OPTIONAL = ("fruits", "branches", "boxes", "leaves", "camera")
_CAMERA_KEYS = ("width", "height", "fx", "fy", "cx", "cy", "d_min", "d_max")


def _format(doc: Any, expected: str) -> None:
    if not isinstance(doc, dict):
        raise SceneError("", f"the document must be a JSON object, got {_kind(doc)}")
    if "format" not in doc:
        raise SceneError("format", f"missing required key (expected {expected!r})")
    if doc["format"] != expected:
        raise SceneError("format", f"must be {expected!r}, got {doc['format']!r}")


def _sphere(value: Any, path: str) -> Sphere:
    d = _object(value, path, ("center", "radius"))
    return Sphere(
        center=_numbers(d["center"], f"{path}.center", 3),
        radius=_number(d["radius"], f"{path}.radius"),
    )


def _capsule(value: Any, path: str) -> Capsule:
    d = _object(value, path, ("p0", "p1", "radius"))
    return Capsule(
        p0=_numbers(d["p0"], f"{path}.p0", 3),
        p1=_numbers(d["p1"], f"{path}.p1", 3),
        radius=_number(d["radius"], f"{path}.radius"),
    )


def _box(value: Any, path: str) -> Box:
    d = _object(value, path, ("center", "size"), ("rpy",))
    rpy = _numbers(d["rpy"], f"{path}.rpy", 3) if "rpy" in d else (0.0, 0.0, 0.0)
    return Box(
        center=_numbers(d["center"], f"{path}.center", 3),
        size=_numbers(d["size"], f"{path}.size", 3),
        rpy=rpy,
    )


def _leaf(value: Any, path: str) -> Leaf:
    d = _object(value, path, ("center", "normal", "radius"))
    return Leaf(
        center=_numbers(d["center"], f"{path}.center", 3),
        normal=_numbers(d["normal"], f"{path}.normal", 3),
        radius=_number(d["radius"], f"{path}.radius"),
    )


def _camera(value: Any, path: str) -> Camera:
    # [decision] every camera key is optional: the block overrides the defaults it names.
    d = _object(value, path, (), _CAMERA_KEYS)
    kwargs: dict[str, Any] = {}
    for key in _CAMERA_KEYS:
        if key in d:
            read = _integer if key in ("width", "height") else _number
            kwargs[key] = read(d[key], f"{path}.{key}")
    return Camera(**kwargs)


def _robot(value: Any, path: str) -> RobotPlacement:
    d = _object(value, path, ("model", "start"), ("base",))
    position = rpy = (0.0, 0.0, 0.0)
    if "base" in d:
        base = _object(d["base"], f"{path}.base", ("position", "rpy"))
        position = _numbers(base["position"], f"{path}.base.position", 3)
        rpy = _numbers(base["rpy"], f"{path}.base.rpy", 3)
    return RobotPlacement(
        model=_string(d["model"], f"{path}.model"),
        base_position=position,
        base_rpy=rpy,
        start=_numbers(d["start"], f"{path}.start"),
    )


def scene_from_dict(doc: Any) -> Scene:
    """Parse and validate a `vsirrt-scene/1` document (a dict as json.load gives it)."""
    _format(doc, SCENE_FORMAT)
    d = _object(doc, "", _SCENE_KEYS, _SCENE_OPTIONAL)
    scene = Scene(
        name=_string(d["name"], "name"),
        robot=_robot(d["robot"], "robot"),
        target=_sphere(d["target"], "target"),
        fruits=_list(d.get("fruits"), "fruits", _sphere),
        branches=_list(d.get("branches"), "branches", _capsule),
        boxes=_list(d.get("boxes"), "boxes", _box),
        leaves=_list(d.get("leaves"), "leaves", _leaf),
        camera=_camera(d["camera"], "camera") if "camera" in d else None,
    )
    return validate_scene(scene)


def _floats(values) -> list[float]:
    return [float(v) for v in values]


def scene_to_dict(scene: Scene) -> dict[str, Any]:
    """The canonical `vsirrt-scene/1` document of a scene (see the module docstring)."""
    doc: dict[str, Any] = {
        "format": SCENE_FORMAT,
        "name": scene.name,
        "robot": {
            "model": scene.robot.model,
            "base": {
                "position": _floats(scene.robot.base_position),
                "rpy": _floats(scene.robot.base_rpy),
            },
            "start": _floats(scene.robot.start),
        },
        "target": {"center": _floats(scene.target.center), "radius": float(scene.target.radius)},
    }
    if scene.fruits:
        doc["fruits"] = [
            {"center": _floats(f.center), "radius": float(f.radius)} for f in scene.fruits
        ]
    if scene.branches:
        doc["branches"] = [
            {"p0": _floats(b.p0), "p1": _floats(b.p1), "radius": float(b.radius)}
            for b in scene.branches
        ]
    if scene.boxes:
        doc["boxes"] = [
            {"center": _floats(b.center), "size": _floats(b.size), "rpy": _floats(b.rpy)}
            for b in scene.boxes
        ]
    if scene.leaves:
        doc["leaves"] = [
            {
                "center": _floats(leaf.center),
                "normal": _floats(leaf.normal),
                "radius": float(leaf.radius),
            }
            for leaf in scene.leaves
        ]
    if scene.camera is not None:
        c = scene.camera
        doc["camera"] = {
            "width": int(c.width),
            "height": int(c.height),
            "fx": float(c.fx),
            "fy": float(c.fy),
            "cx": float(c.cx),
            "cy": float(c.cy),
            "d_min": float(c.d_min),
            "d_max": float(c.d_max),
        }
    return doc


# -- point scenes ----------------------------------------------------------------------------

_POINTS_KEYS = ("format", "name", "units", "bounds", "start", "goal")
_POINTS_OPTIONAL = ("obstacles", "boxes")


def _disc(value: Any, path: str) -> Disc:
    d = _object(value, path, ("center", "radius"))
    return Disc(
        center=_numbers(d["center"], f"{path}.center"),
        radius=_number(d["radius"], f"{path}.radius"),
    )


def _aligned_box(value: Any, path: str) -> AlignedBox:
    d = _object(value, path, ("min", "max"))
    return AlignedBox(min=_numbers(d["min"], f"{path}.min"), max=_numbers(d["max"], f"{path}.max"))


def _bound(value: Any, path: str) -> tuple[float, float]:
    lo, hi = _numbers(value, path, 2)
    return (lo, hi)


def point_scene_from_dict(doc: Any) -> PointScene:
    """Parse and validate a `vsirrt-points/1` document."""
    _format(doc, POINTS_FORMAT)
    d = _object(doc, "", _POINTS_KEYS, _POINTS_OPTIONAL)
    ps = PointScene(
        name=_string(d["name"], "name"),
        units=_string(d["units"], "units"),
        bounds=_list(d["bounds"], "bounds", _bound),
        start=_numbers(d["start"], "start"),
        goal=_numbers(d["goal"], "goal"),
        obstacles=_list(d.get("obstacles"), "obstacles", _disc),
        boxes=_list(d.get("boxes"), "boxes", _aligned_box),
    )
    return validate_point_scene(ps)


def point_scene_to_dict(ps: PointScene) -> dict[str, Any]:
    """The canonical `vsirrt-points/1` document of a point scene."""
    doc: dict[str, Any] = {
        "format": POINTS_FORMAT,
        "name": ps.name,
        "units": ps.units,
        "bounds": [_floats(b) for b in ps.bounds],
        "start": _floats(ps.start),
        "goal": _floats(ps.goal),
    }
    if ps.obstacles:
        doc["obstacles"] = [
            {"center": _floats(o.center), "radius": float(o.radius)} for o in ps.obstacles
        ]
    if ps.boxes:
        doc["boxes"] = [{"min": _floats(b.min), "max": _floats(b.max)} for b in ps.boxes]
    return doc


# -- text ------------------------------------------------------------------------------------


def _compact(value: Any) -> str:
    return json.dumps(value, separators=(", ", ": "), ensure_ascii=False, allow_nan=False)


def _pretty(value: Any, indent: int) -> str:
    """The document and its objects that hold objects one entry a line, lists of objects one
    object a line, the rest compact (as in the spec's example): files diff well and read at a
    glance."""
    pad, inner = " " * indent, " " * (indent + 2)
    nested = isinstance(value, dict) and any(isinstance(v, dict) for v in value.values())
    if isinstance(value, dict) and value and (indent == 0 or nested):
        items = [f"{inner}{json.dumps(k)}: {_pretty(v, indent + 2)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
        return "[\n" + ",\n".join(f"{inner}{_compact(v)}" for v in value) + "\n" + pad + "]"
    return _compact(value)


def dumps_document(doc: dict[str, Any]) -> str:
    """A document as canonical JSON text with a trailing newline."""
    return _pretty(doc, 0) + "\n"


def dumps_scene(scene: Scene) -> str:
    """The canonical JSON text of a validated scene."""
    return dumps_document(scene_to_dict(validate_scene(scene)))


def dumps_point_scene(ps: PointScene) -> str:
    return dumps_document(point_scene_to_dict(validate_point_scene(ps)))


# -- files -----------------------------------------------------------------------------------


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise SceneError(key, "duplicate key")
        out[key] = value
    return out


def parse_text(text: str, source: str = "<string>", *, yaml: bool = False) -> Any:
    """The document in `text` (JSON, or YAML through yaml.safe_load when asked and installed)."""
    if yaml:
        try:
            import yaml as pyyaml  # optional: not a dependency
        except ModuleNotFoundError:
            raise SceneError(
                "", "YAML scenes need PyYAML, which is not installed; use JSON", source=source
            ) from None
        try:
            return pyyaml.safe_load(text)
        except pyyaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            where = f"line {mark.line + 1}: " if mark is not None else ""
            raise SceneError("", f"{where}invalid YAML", source=source) from exc
    try:
        return json.loads(text, object_pairs_hook=_no_duplicates, parse_int=_parse_int)
    except json.JSONDecodeError as exc:
        raise SceneError(
            "", f"line {exc.lineno} column {exc.colno}: invalid JSON: {exc.msg}", source=source
        ) from exc
    except SceneError as exc:  # a duplicate key (its path within the object is not known)
        raise SceneError(exc.field, exc.reason, source=source) from exc
    except RecursionError as exc:
        raise SceneError("", "invalid JSON: nested too deeply", source=source) from exc


def read_document(path: str | os.PathLike) -> Any:
    """The parsed document of a scene file, with file-level errors as SceneError. Only
    regular files of at most `workbench.fileio.MAX_READ_BYTES` (64 MB) are read."""
    from workbench.fileio import InputError, read_bytes

    p = Path(path)
    source = str(path)
    try:
        raw = read_bytes(p)
    except InputError as exc:
        reason = str(exc).removeprefix(f"{p}: ")
        raise SceneError("", reason, source=source) from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise SceneError("", f"not UTF-8 text (byte {exc.start})", source=source) from exc
    return parse_text(text, source, yaml=p.suffix.lower() in (".yaml", ".yml"))


def _with_source(parse: Callable[[Any], Any], doc: Any, source: str) -> Any:
    try:
        return parse(doc)
    except SceneError as exc:
        raise exc.with_source(source) from None


def load_scene(path: str | os.PathLike) -> Scene:
    """Read, parse and validate a `vsirrt-scene/1` file."""
    return _with_source(scene_from_dict, read_document(path), str(path))


def load_point_scene(path: str | os.PathLike) -> PointScene:
    """Read, parse and validate a `vsirrt-points/1` file."""
    return _with_source(point_scene_from_dict, read_document(path), str(path))


def load_any(path: str | os.PathLike) -> Scene | PointScene:
    """Load an arm or a point scene, whichever the file's `format` says."""
    doc = read_document(path)
    fmt = doc.get("format") if isinstance(doc, dict) else None
    if fmt == POINTS_FORMAT:
        return _with_source(point_scene_from_dict, doc, str(path))
    if isinstance(fmt, str) and fmt != SCENE_FORMAT:
        raise SceneError(
            "format",
            f"{fmt!r} is not supported (supported: {SCENE_FORMAT!r} for arm scenes, "
            f"{POINTS_FORMAT!r} for point scenes)",
            source=str(path),
        )
    return _with_source(scene_from_dict, doc, str(path))


def write_text_atomic(path: str | os.PathLike, text: str, what: str | None = None) -> None:
    """Write `text` to `path` through a temporary file and a rename, so a failure never leaves
    a half-written or truncated file in place of the old one; only to a regular file or a new
    path, symlinks followed, the file's mode kept (`workbench.fileio.write_text`)."""
    from workbench.fileio import write_text

    write_text(path, text, what)


def save_scene(scene: Scene, path: str | os.PathLike) -> None:
    """Validate, then write the canonical JSON of `scene` (the old file survives a failure)."""
    write_text_atomic(path, dumps_scene(scene))


def save_point_scene(ps: PointScene, path: str | os.PathLike) -> None:
    write_text_atomic(path, dumps_point_scene(ps))
