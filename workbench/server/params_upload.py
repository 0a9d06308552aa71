"""The page's "Load parameters": a parameter file (a sweep's best-params.json) onto the panel.

The file is parsed, typed and validated whole (`workbench.params_file`, the API's typing and
the options' constructors) before any widget changes, so a bad file shows a message naming
the option and leaves the panel as it was. Options with a widget set the widget; the others
(`endpoint_tries`, `resolution`, ...) are kept as the session's `loaded_params` and go with
every plan request until the next file is loaded.
"""

from __future__ import annotations

from typing import Any

from workbench.server.controls import COMPONENTS, SLIDERS, Controls

ORIENTATIONS = ("look-at", "paper")


def load(controls: Controls, name: str, content: bytes) -> dict[str, Any]:
    """Apply the file to the panel; returns the options without a widget. ValueError (naming
    the file and the option) leaves every widget unchanged."""
    from workbench.api import typed_plan_params
    from workbench.params_file import params_from_json
    from workbench.server import backend

    try:
        text = content.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{name}: not a UTF-8 text file ({exc.reason})") from None
    planner = controls.planner.value
    try:
        typed = typed_plan_params(planner, params_from_json(text, name))
        orientation = typed.pop("orientation", None)
        if orientation is not None and orientation not in ORIENTATIONS:
            raise ValueError(f"option orientation={orientation!r}: expected look-at or paper")
        backend.validate_params(planner, typed)
    except ValueError as exc:
        message = str(exc)
        raise ValueError(message if message.startswith(name) else f"{name}: {message}") from None

    sliders = {s.param for s in SLIDERS}
    components = {param for _label, param in COMPONENTS}
    extras: dict[str, Any] = {}
    for key, value in typed.items():
        if key in sliders:
            controls.sliders[key].value = float(value)
        elif key in components:
            controls.components[key].value = bool(value)
        elif key == "max_iterations":
            controls.iterations.value = int(value)
        elif key == "try_direct":
            controls.try_direct.value = bool(value)
        else:
            extras[key] = value
    if orientation is not None:
        controls.endpoint_mode.value = orientation
    return extras
