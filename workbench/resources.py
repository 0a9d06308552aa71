"""Files shipped with the package: the UR3 model (`assets/`) and the example scenes (`scenes/`).

Both folders stay at the top of the repository; setup.py maps them to the data packages
`workbench._assets` and `workbench._scenes` (their `__init__.py` make the mapping importable in
an editable install too), so the same `importlib.resources` lookup finds them in a checkout
and in an installed wheel.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

ASSETS_PACKAGE = "workbench._assets"
SCENES_PACKAGE = "workbench._scenes"


def asset_path(*parts: str) -> Path:
    """A file or folder under `assets/`, e.g. `asset_path("ur3", "ur3.urdf")`."""
    return _path(ASSETS_PACKAGE, parts)


def scene_path(*parts: str) -> Path:
    """A file or folder under `scenes/`, e.g. `scene_path("demo.json")`."""
    return _path(SCENES_PACKAGE, parts)


def _path(package: str, parts: tuple[str, ...]) -> Path:
    # Wheels install unpacked, so every resource is a real file: pinocchio, coal and yourdfpy
    # read paths, not streams.
    return Path(str(files(package).joinpath(*parts)))
