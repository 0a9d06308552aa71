"""The workbench's one colour scheme (RGB 0-255) and the on-page legend that names it.

The camera image (`workbench.perception.camera.RenderOptions`) shows the target red and the other
fruit orange, so the 3-D view does the same; every colour the view draws is listed in `LEGEND`.
"""

from __future__ import annotations

# Colours (RGB 0-255). The fruit match the camera image (target red, other fruit orange); the
# three path stages use distinct hues so they are told apart at a glance.
TARGET = (210, 40, 40)  # = RenderOptions.target_bgr (40, 40, 210)
FRUIT = (240, 170, 20)  # = RenderOptions.fruit_bgr (20, 170, 240)
BRANCH = (115, 80, 45)
LEAF = (70, 160, 70)
GROUND = (170, 170, 160)
START_TREE = (70, 90, 210)
GOAL_TREE = (170, 70, 200)
SAMPLE = (90, 90, 90)
COLLIDED = (20, 20, 20)  # colliding samples: black diamonds (red is the target's)
GOAL_MARK = (0, 200, 90)
RAW_PATH = (230, 0, 230)
SHORTCUT_PATH = (0, 150, 255)
SMOOTHED_PATH = (20, 190, 60)
ELLIPSOID = (255, 200, 0)
SHELL_MIN = (0, 150, 160)  # the X_end shell: two teal rings, thin, so the ellipsoid reads first
SHELL_MAX = (110, 200, 205)
CAMERA_PATH = (255, 110, 190)
GHOST = (90, 220, 120)
GHOST_BAD = (230, 40, 40)
COLLIDING_LINK = (230, 20, 20)
TRUE_CONTACT = (255, 0, 120)  # where the path first touches the true scene (perceived world)
AB_A = (140, 50, 230)  # A/B comparison: planner A violet, planner B cyan (not fruit orange)
AB_B = (0, 190, 210)

# (colour, what it is, how it is drawn) in the order the legend lists them.
LEGEND = (
    (TARGET, "target fruit", "sphere"),
    (FRUIT, "other fruit", "sphere"),
    (BRANCH, "branches", "capsule"),
    (LEAF, "leaves", "disc"),
    (START_TREE, "tree (from start)", "line"),
    (GOAL_TREE, "tree (from X_end)", "line"),
    (COLLIDED, "collided samples", "diamond"),
    (GOAL_MARK, "X_end (goal)", "sphere"),
    (RAW_PATH, "raw path", "line"),
    (SHORTCUT_PATH, "shortcut path", "line"),
    (SMOOTHED_PATH, "smoothed path", "line"),
    (CAMERA_PATH, "camera path", "line"),
    (ELLIPSOID, "sampling ellipsoid", "solid"),
    (SHELL_MIN, "X_end shell rings", "ring"),
    (GHOST, "ghost arm at X_end", "solid"),
    (GHOST_BAD, "ghost: out of reach", "solid"),
    (AB_A, "A/B: planner A", "line"),
    (AB_B, "A/B: planner B", "line"),
)


def _css(rgb: tuple[int, int, int]) -> str:
    return "rgb({}, {}, {})".format(*rgb)


def legend_html() -> str:
    """The legend as compact HTML (one row per entry: a swatch shaped like the drawing)."""
    rows = []
    for rgb, text, shape in LEGEND:
        c = _css(rgb)
        if shape == "line":
            sw = f"width:18px;height:0;border-top:3px solid {c};margin-top:6px"
        elif shape == "ring":
            sw = f"width:10px;height:10px;border:2px solid {c};border-radius:50%"
        elif shape in ("sphere", "diamond"):
            turn = "transform:rotate(45deg);" if shape == "diamond" else "border-radius:50%;"
            sw = f"width:10px;height:10px;background:{c};{turn}"
        else:
            sw = f"width:14px;height:10px;background:{c};opacity:0.8"
        rows.append(
            '<div style="display:flex;align-items:center;gap:5px;line-height:1.3">'
            f'<span style="display:inline-block;flex:none;width:18px">'
            f'<span style="display:block;{sw}"></span></span>'
            f"<span>{text}</span></div>"
        )
    return (
        '<div class="vsirrt-legend" style="font-size:0.78em;display:grid;'
        'grid-template-columns:1fr 1fr;column-gap:8px">' + "".join(rows) + "</div>"
    )
