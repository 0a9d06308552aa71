"""Parameter files: a JSON object of option values, the `--param KEY=VALUE` pairs as a file.

    {"gamma": 0.6, "p_goal": 0.9, "max_iterations": 3000, "bspline": false}

`workbench sweep` writes its best setting in this form (best-params.json); `workbench plan
--params FILE` and the page's "Load parameters" read it. Values come back as the strings a
`--param` would give, so they are typed and validated by the same code
(`workbench.api.typed_plan_params`), naming the option on a bad value.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path


def params_from_json(text: str, source: str = "<params>") -> dict[str, str]:
    """The option values of a parameter file's text, as `--param` strings; ValueError naming
    the file and the option on anything else."""
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{source}: not JSON (line {exc.lineno}: {exc.msg})") from None
    if not isinstance(doc, dict):
        raise ValueError(
            f'{source}: expected a JSON object of option values, e.g. {{"gamma": 0.5}}'
        )
    out: dict[str, str] = {}
    for key, value in doc.items():
        if isinstance(value, bool):
            out[key] = "true" if value else "false"
        elif isinstance(value, int | float):
            if not math.isfinite(value):
                raise ValueError(f"{source}: option {key}={value!r}: not a finite number")
            out[key] = repr(value)
        elif value is None:
            out[key] = "none"
        elif isinstance(value, str):
            out[key] = value
        else:
            raise ValueError(f"{source}: option {key}: expected a number, true/false or a string")
    return out


def read_params_file(path: str | os.PathLike) -> dict[str, str]:
    """`params_from_json` of a file (ValueError naming it when it cannot be read)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"--params {path}: cannot read it ({exc})") from None
    return params_from_json(text, f"--params {path}")
