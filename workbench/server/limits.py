"""How much one browser tab may hold (issue 12, item 10).

Every tab draws its scene in the same browser and plans on the same two cores as every other
tab: a 4000-fruit scene (1.3 M triangles, 30 s per plan) made a fresh tab take 44 s to open.
So the page takes scenes up to a stated size; bigger ones are refused with the count and the
limit (the command line still plans them). Each tab's work runs on its own job queue, one job
at a time (`workbench.server.jobs`), so a tab never holds more than one worker.
"""

from __future__ import annotations

from workbench.scene.model import PointScene, Scene

MAX_UPLOAD_BYTES = 2_000_000  # a 500-object scene file is about 60 kB
MAX_ARM_OBJECTS = 500  # fruits + branches + leaves + boxes: at most ~160 k triangles drawn
MAX_POINT_OBSTACLES = 2000  # discs or balls + boxes of a point scene
MAX_CAMERA_PIXELS = 1920 * 1080  # Servo and Pick render a frame per step at this size


def check_upload_size(name: str, size: int) -> None:
    """ValueError when an uploaded file is larger than the page reads."""
    if size > MAX_UPLOAD_BYTES:
        raise ValueError(
            f"{name}: {size / 1e6:.1f} MB is more than the page reads "
            f"({MAX_UPLOAD_BYTES / 1e6:.0f} MB at most)"
        )


def check_page_scene(scene: Scene | PointScene) -> None:
    """ValueError naming the objects counted and the limit, for a scene too big for a tab."""
    if isinstance(scene, PointScene):
        n = len(scene.obstacles) + len(scene.boxes)
        field, limit = "obstacles + boxes", MAX_POINT_OBSTACLES
    else:
        n = len(scene.fruits) + len(scene.branches) + len(scene.leaves) + len(scene.boxes)
        field, limit = "fruits + branches + leaves + boxes", MAX_ARM_OBJECTS
    if isinstance(scene, Scene):
        cam = scene.intrinsics
        if cam.width * cam.height > MAX_CAMERA_PIXELS:
            raise ValueError(
                f"camera: {cam.width} x {cam.height} pixels, more than a browser tab renders "
                f"per servo step (at most {MAX_CAMERA_PIXELS} pixels, e.g. 1920 x 1080)"
            )
    if n > limit:
        raise ValueError(
            f"{field}: {n} objects, more than a browser tab takes (at most {limit}, so that one "
            "tab cannot slow the others); plan it with `workbench plan` instead"
        )
