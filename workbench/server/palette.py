"""The workbench's one colour scheme (RGB 0-255) and the on-page legend that names it.

The camera image (`workbench.perception.camera.RenderOptions`) shows the target red and the other
fruit orange, so the 3-D view does the same; every colour the view draws is listed in `LEGEND`.
"""

from __future__ import annotations

# Colours (RGB 0-255). Paths use distinct hues so the three stages are told apart at a glance.
TARGET = (255, 150, 0)
FRUIT = (190, 30, 40)
BRANCH = (115, 80, 45)
LEAF = (70, 160, 70)
GROUND = (170, 170, 160)
START_TREE = (70, 90, 210)
GOAL_TREE = (170, 70, 200)
SAMPLE = (90, 90, 90)
COLLIDED = (255, 0, 0)
GOAL_MARK = (0, 200, 90)
RAW_PATH = (230, 0, 230)
SHORTCUT_PATH = (0, 150, 255)
SMOOTHED_PATH = (20, 190, 60)
ELLIPSOID = (255, 220, 60)
SHELL_MIN = (255, 120, 0)
SHELL_MAX = (255, 200, 120)
CAMERA_PATH = (255, 60, 0)
AB_A = (255, 140, 0)  # A/B comparison: planner A orange, planner B cyan
AB_B = (0, 200, 220)
