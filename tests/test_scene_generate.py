"""The seeded orchard generator: deterministic, valid, and for seeds 0..19 a collision-free
start from which the camera sees the whole target (visibility recomputed here independently:
the sphere's silhouette projected with the intrinsics, and rays to it sampled for occluders)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from workbench.robot import CAMERA, UR3
from workbench.scene import Box, Capsule, Leaf, Sphere, dumps_scene, random_scene, validate_scene
from workbench.world import ArmWorld

SEEDS = range(20)


@pytest.fixture(scope="module")
def scenes():
    return {seed: random_scene(seed) for seed in SEEDS}


@pytest.fixture(scope="module")
def robot():
    return UR3()


def test_same_seed_same_scene_and_bytes():
    a, b = random_scene(7), random_scene(7)
    assert a == b
    assert dumps_scene(a) == dumps_scene(b)


def test_different_seeds_differ(scenes):
    assert len({dumps_scene(s) for s in scenes.values()}) == len(scenes)


def test_seed_must_be_a_non_negative_integer():
    with pytest.raises(ValueError, match="seed"):
        random_scene(-1)


@pytest.mark.parametrize("seed", SEEDS)
def test_scene_passes_validation(scenes, seed):
    assert validate_scene(scenes[seed]) is scenes[seed]


def test_orchard_shape(scenes):
    shoulder = np.array([0.0, 0.0, 0.1519])
    for scene in scenes.values():
        c = np.asarray(scene.target.center)
        assert 0.25 <= np.linalg.norm(c - shoulder) <= 0.42
        assert 0.15 <= c[2] <= 0.55
        assert c[0] > 0.0  # in front of the arm (azimuth within +-60 deg of +x)
        assert 2 <= len(scene.fruits) <= 5
        assert len(scene.branches) >= 3
        assert all(0.008 <= b.radius <= 0.020 for b in scene.branches)
        ground = scene.boxes[0]
        assert ground.center[2] + ground.size[2] / 2 == pytest.approx(0.0)  # top face at z = 0


def _segment_distance(p, a, b):
    ab = b - a
    t = np.clip(((p - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


def test_some_branch_passes_near_the_target_without_touching(scenes):
    for scene in scenes.values():
        c = np.asarray(scene.target.center)
        gaps = [
            float(_segment_distance(c[None], np.asarray(b.p0), np.asarray(b.p1))[0])
            - b.radius
            - scene.target.radius
            for b in scene.branches
        ]
        assert min(gaps) > 0.0
        assert min(gaps) < 0.05


@pytest.mark.parametrize("seed", SEEDS)
def test_start_is_collision_free(scenes, robot, seed):
    scene = scenes[seed]
    world = ArmWorld.from_scene(scene, robot)
    assert world.is_state_valid(np.asarray(scene.robot.start)), world.colliding_pairs(
        np.asarray(scene.robot.start)
    )


def _silhouette_points(c: np.ndarray, r: float, n: int = 256) -> np.ndarray:
    """(n,3) points of the sphere's contour seen from the origin: the circle where the tangent
    cone touches it, centre c (1 - r^2/|c|^2), radius r sqrt(|c|^2 - r^2) / |c|."""
    d = float(np.linalg.norm(c))
    centre = c * (1.0 - r**2 / d**2)
    rho = r * math.sqrt(d**2 - r**2) / d
    e1 = np.cross(c, [1.0, 0.0, 0.0] if abs(c[0]) < 0.9 * d else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(c / d, e1)
    t = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    return centre + rho * (np.cos(t)[:, None] * e1 + np.sin(t)[:, None] * e2)


def _inside(shape, p: np.ndarray) -> np.ndarray:
    """(n,) whether points p (n,3) are inside the shape (leaves: within 1 mm of the disc)."""
    if isinstance(shape, Sphere):
        return np.linalg.norm(p - np.asarray(shape.center), axis=1) < shape.radius
    if isinstance(shape, Capsule):
        return _segment_distance(p, np.asarray(shape.p0), np.asarray(shape.p1)) < shape.radius
    if isinstance(shape, Box):
        import pinocchio as pin

        R = pin.rpy.rpyToMatrix(*shape.rpy)
        local = (p - np.asarray(shape.center)) @ R
        return np.all(np.abs(local) < np.asarray(shape.size) / 2, axis=1)
    if isinstance(shape, Leaf):
        n = np.asarray(shape.normal) / np.linalg.norm(shape.normal)
        d = p - np.asarray(shape.center)
        h = d @ n
        radial = np.linalg.norm(d - h[:, None] * n, axis=1)
        return (np.abs(h) < 0.001) & (radial < shape.radius)
    raise TypeError(shape)


@pytest.mark.parametrize("seed", SEEDS)
def test_target_fully_visible_from_the_start(scenes, robot, seed):
    scene = scenes[seed]
    cam = scene.intrinsics
    oMcam = robot.frame_pose(np.asarray(scene.robot.start), CAMERA)
    c_world = np.asarray(scene.target.center)
    c = oMcam[:3, :3].T @ (c_world - oMcam[:3, 3])
    r = scene.target.radius
    # Depth of the centre within the camera's range, the whole sphere in front.
    assert cam.d_min <= c[2] - r and c[2] + r <= cam.d_max
    # The projected silhouette inside the image.
    sil = _silhouette_points(c, r)
    u = cam.fx * sil[:, 0] / sil[:, 2] + cam.cx
    v = cam.fy * sil[:, 1] / sil[:, 2] + cam.cy
    assert u.min() > 0 and u.max() < cam.width and v.min() > 0 and v.max() < cam.height
    # No obstacle or leaf on the rays from the lens to the contour and to the nearest point.
    targets_cam = np.vstack([sil[::8], c * (1.0 - r / np.linalg.norm(c))])
    targets_world = targets_cam @ oMcam[:3, :3].T + oMcam[:3, 3]
    origin = oMcam[:3, 3]
    s = np.linspace(0.0, 0.999, 600)
    shapes = [*scene.fruits, *scene.branches, *scene.boxes, *scene.leaves]
    for end in targets_world:
        ray = origin + s[:, None] * (end - origin)
        for shape in shapes:
            assert not np.any(_inside(shape, ray)), (seed, shape)


def test_generated_start_leaves_the_target_pickable(scenes, robot):
    # The fruit is not enclosed: the tcp reaches its centre along the start view's optical
    # axis with a collision-free configuration (the target itself removed: the gripper holds it).
    from workbench.robot import TCP

    for scene in scenes.values():
        world = ArmWorld.from_scene(scene, robot, include_target=False)
        oMtcp = robot.frame_pose(np.asarray(scene.robot.start), CAMERA) @ robot.camera_M_tcp
        oMtcp[:3, 3] = scene.target.center
        assert any(world.is_state_valid(q) for q in robot.ik(oMtcp, TCP)), scene.name
