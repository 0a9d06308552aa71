"""Same seed, same result, bit for bit (timing fields left out): the whole result document,
the timed trajectory and the planner's own statistics, also across the per-process caches of
the robot model."""

from __future__ import annotations

import numpy as np
import pytest

import workbench
from workbench.robot import ur3
from workbench.scene import random_scene
from workbench.world import arm, kernel_world


def without_timing(doc: dict) -> dict:
    doc = dict(doc)
    doc["stats"] = {k: v for k, v in doc["stats"].items() if not k.endswith("_time_s")}
    return doc


def assert_bit_identical(a, b) -> None:
    assert without_timing(a.to_json()) == without_timing(b.to_json())
    for name in ("path", "shortcut_path", "smoothed_path", "trajectory"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    ra, rb = a.raw.stats.to_dict(), b.raw.stats.to_dict()
    ra.pop("planning_time_s")
    rb.pop("planning_time_s")
    assert ra == rb
    assert np.array_equal(a.raw.tree.nodes, b.raw.tree.nodes)
    assert np.array_equal(a.raw.tree.parents, b.raw.tree.parents)
    assert np.array_equal(a.raw.tree.collided, b.raw.tree.collided)


@pytest.mark.parametrize("planner", ["irrt", "rrt-connect"])
@pytest.mark.parametrize("scene_seed", [1, 4])
def test_same_seed_gives_a_bit_identical_plan(planner, scene_seed):
    scene = random_scene(scene_seed)
    a = workbench.plan(scene, planner=planner, seed=7, max_iterations=4000)
    b = workbench.plan(scene, planner=planner, seed=7, max_iterations=4000)
    assert a.success
    assert_bit_identical(a, b)


def test_the_cached_robot_model_plans_as_a_freshly_parsed_one():
    scene = random_scene(2)
    cached = workbench.plan(scene, planner="irrt", seed=5, max_iterations=4000)
    ur3._parsed_model.cache_clear()
    ur3._parsed_collision_geometry.cache_clear()
    arm._disabled_link_pairs.cache_clear()
    arm._self_pairs.cache_clear()
    kernel_world._ARM_MODELS.clear()
    fresh = workbench.plan(scene, planner="irrt", seed=5, max_iterations=4000)
    assert fresh.success
    assert_bit_identical(cached, fresh)
