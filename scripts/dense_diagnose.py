"""Why VS-IRRT picks fail in dense clusters: detection, depth or approach?

For each dense scene (`random_scene(seed, family="dense")`), one `vs-irrt` pick; where the
servo converged, the last servo frame is rendered again from the true camera pose and the
detection compared with the truth: the fitted centre's image error (px) and 3-D error (mm)
against the true centre, the same with the occluders removed (what occlusion costs), the share
of the silhouette's edge points rejected as occluded, and the depth source. A collision after
convergence is the final slide's.

    .venv/bin/python scripts/dense_diagnose.py --scenes 20 --seed 0
"""

from __future__ import annotations

import argparse
from dataclasses import replace

import numpy as np

from workbench.api import make_robot
from workbench.perception.camera import RGBDCamera
from workbench.perception.detect import detect_fruit
from workbench.picking import TrueArm, pick
from workbench.robot.ur3 import CAMERA
from workbench.scene import random_scene


def centre_errors(scene, oMc, camera) -> tuple[float, float, float, str]:
    """(image error px, 3-D error mm, occluded edge share, depth source) of the detection in
    the frame seen from oMc (true pose)."""
    K = scene.intrinsics
    frame = camera.render(scene, oMc)
    det = detect_fruit(frame.color, frame.depth, K)
    c_true = oMc[:3, :3].T @ (np.asarray(scene.target.center) - oMc[:3, 3])
    uv_true = np.array([K.fx * c_true[0] / c_true[2] + K.cx, K.fy * c_true[1] / c_true[2] + K.cy])
    if not det.found:
        return float("nan"), float("nan"), float("nan"), "none"
    uv_err = float(np.linalg.norm(det.uv - uv_true))
    if det.center_cam is not None:
        c_est, source = det.center_cam, "depth"
    else:
        c_est, source = (scene.target.radius / np.sin(det.alpha)) * det.direction, "radius"
    return uv_err, 1e3 * float(np.linalg.norm(c_est - c_true)), det.occluded_edge_fraction, source


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    counts: dict[str, int] = {}
    for seed in range(args.seed, args.seed + args.scenes):
        scene = random_scene(seed, family="dense")
        r = pick(scene, method="vs-irrt", seed=seed)
        kind = r.status
        line = f"seed {seed}: {kind}"
        if r.failure == "planning_failed" and r.plan is not None and r.plan.endpoint is not None:
            e = r.plan.endpoint
            line += (
                f" (X_end {e.status.value} after {e.attempts} shell positions, "
                f"{e.ik_solutions} IK solutions, {e.rejected_in_collision} refused; "
                f"checker {r.plan.stats.get('checker')})"
            )
        if r.final_error_m is not None:
            line += f", final error {1e3 * r.final_error_m:.1f} mm"
        if r.servo is not None and r.servo.success:
            arm = TrueArm(make_robot(scene), r.errors)
            oMc = arm.frame_pose(r.servo.q, CAMERA)
            camera = RGBDCamera(scene.intrinsics)
            uv, mm, occ, src = centre_errors(scene, oMc, camera)
            alone = replace(scene, fruits=(), branches=(), leaves=())
            uv0, mm0, _, _ = centre_errors(alone, oMc, camera)
            line += (
                f"; last frame: centre {uv:.2f} px / {mm:.1f} mm off (alone {uv0:.2f} px / "
                f"{mm0:.1f} mm), {100 * occ:.0f} % edges occluded, depth from {src}"
            )
            if r.collided:
                kind = "slide collision"
        counts[kind] = counts.get(kind, 0) + 1
        print(line, flush=True)
    print("outcomes:", counts)


if __name__ == "__main__":
    main()
