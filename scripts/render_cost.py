"""What a camera frame costs: the compiled renderer on the servo frames of seeded picks.

For each random orchard scene, one `vs-irrt` pick gives the servo's frames (the true camera
poses it rendered from); every one is rendered again as a whole 640x480 frame, with the depth
noise (the servo's case) and without, and the time per frame is reported (medians over all
frames of all scenes). `--compare` also renders every frame with the numpy reference and
reports how the images and the detections differ (slow: the reference takes ~50 ms a frame).

    .venv/bin/python scripts/render_cost.py --scenes 10 --seed 0 [--compare]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from workbench.api import make_robot
from workbench.perception.camera import RGBDCamera
from workbench.perception.detect import detect_fruit
from workbench.picking import TrueArm, pick
from workbench.robot.ur3 import CAMERA
from workbench.scene import random_scene


def servo_poses(seed: int) -> tuple[object, list[np.ndarray]]:
    """The scene of `seed` and the true camera poses of its pick's servo frames."""
    scene = random_scene(seed)
    result = pick(scene, method="vs-irrt", seed=seed)
    if result.servo is None:
        return scene, []
    arm = TrueArm(make_robot(scene), result.errors)
    return scene, [arm.frame_pose(q, CAMERA) for q in result.servo.history.q]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0, help="first scene seed")
    parser.add_argument("--compare", action="store_true", help="also diff the numpy reference")
    args = parser.parse_args()

    noisy, clean = [], []
    worst = {"depth": 0.0, "color_px": 0, "color_level": 0, "labels": 0, "uv_px": 0.0}
    frames = 0
    for seed in range(args.seed, args.seed + args.scenes):
        scene, poses = servo_poses(seed)
        camera = RGBDCamera(scene.intrinsics)
        camera.render(scene, poses[0] if poses else np.eye(4))  # compile / load the kernel
        for k, oMc in enumerate(poses):
            rng = np.random.default_rng(k)
            t0 = time.perf_counter()
            frame = camera.render(scene, oMc, rng)
            noisy.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            camera.render(scene, oMc)
            clean.append(time.perf_counter() - t0)
            if args.compare:
                ref = camera.render_reference(scene, oMc, np.random.default_rng(k))
                worst["depth"] = max(worst["depth"], float(np.abs(frame.depth - ref.depth).max()))
                diff = np.abs(frame.color.astype(int) - ref.color.astype(int))
                worst["color_px"] = max(worst["color_px"], int((diff.max(axis=2) > 0).sum()))
                worst["color_level"] = max(worst["color_level"], int(diff.max()))
                worst["labels"] = max(worst["labels"], int((frame.labels != ref.labels).sum()))
                a = detect_fruit(frame.color, frame.depth, scene.intrinsics)
                b = detect_fruit(ref.color, ref.depth, scene.intrinsics)
                if a.found != b.found:
                    worst["uv_px"] = float("inf")
                elif a.found:
                    worst["uv_px"] = max(worst["uv_px"], float(np.linalg.norm(a.uv - b.uv)))
        frames += len(poses)
        print(f"scene {seed}: {len(poses)} servo frames")
    noisy_ms, clean_ms = 1e3 * np.array(noisy), 1e3 * np.array(clean)
    print(f"{frames} frames of {args.scenes} scenes, 640x480, whole frames")
    print(
        f"with depth noise: median {np.median(noisy_ms):.2f} ms, "
        f"p90 {np.percentile(noisy_ms, 90):.2f} ms"
    )
    print(
        f"noise-free:       median {np.median(clean_ms):.2f} ms, "
        f"p90 {np.percentile(clean_ms, 90):.2f} ms"
    )
    if args.compare:
        print(
            "against the numpy reference (worst frame): "
            f"depth |diff| {worst['depth']:.3g} m, colour {worst['color_px']} px differ "
            f"(by <= {worst['color_level']} level), labels {worst['labels']} px differ, "
            f"detected centre {worst['uv_px']:.3g} px apart"
        )


if __name__ == "__main__":
    main()
