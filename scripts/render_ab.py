"""Same-process A/B of a frame's cost: `RGBDCamera.render` against round 6's route (the numpy
packer `_pack_reference`, the noise drawn in the serial depth loop), frame by frame alternating
over the servo frames of seeded picks (whole 640x480 frames, depth noise), the images checked
equal. On a machine whose speed drifts within minutes the ratio is the measurement.

    .venv/bin/python scripts/render_ab.py --scenes 10
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from render_cost import servo_poses

from workbench.kernel import raster
from workbench.perception.camera import Frame, RGBDCamera


class Round6Camera(RGBDCamera):
    """The camera as round 6 rendered: numpy packing, noise drawn serially."""

    def render(self, scene, oMc, rng=None, roi=None):
        cam, opt = self.camera, self.options
        oMc = np.asarray(oMc, dtype=np.float64)
        prims, crops = self._pack_reference(scene, oMc, roi)
        out = raster.cast(
            prims, crops, self._xs, self._ys, (cam.fx, cam.fy, cam.cx, cam.cy), opt.ambient,
            opt.background_bgr, inv_len=self._inv_len, depth_range=(cam.d_min, cam.d_max),
        )  # fmt: skip
        depth = raster.depth_image(
            out.zbuf, cam.d_min, cam.d_max, opt.depth_noise_k, rng, n_valid=out.n_valid, threads=1
        )
        return Frame(color=out.color, depth=depth, labels=out.labels, oMc=oMc)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0, help="first scene seed")
    args = parser.parse_args()
    new_t, old_t = [], []
    for seed in range(args.seed, args.seed + args.scenes):
        scene, poses = servo_poses(seed)
        new, old = RGBDCamera(scene.intrinsics), Round6Camera(scene.intrinsics)
        new.render(scene, poses[0] if poses else np.eye(4), np.random.default_rng(0))
        old._inv_len = new._inv_len
        for k, oMc in enumerate(poses):
            order = [(new, new_t), (old, old_t)]
            frames = []
            for camera, times in order if k % 2 == 0 else order[::-1]:
                t0 = time.perf_counter()
                frames.append(camera.render(scene, oMc, np.random.default_rng(k)))
                times.append(time.perf_counter() - t0)
            a, b = frames
            if not (np.array_equal(a.depth, b.depth) and np.array_equal(a.color, b.color)):
                raise SystemExit(f"scene {seed}, frame {k}: the two routes' images differ")
    n, o = 1e3 * np.array(new_t), 1e3 * np.array(old_t)
    print(
        f"{len(n)} frames, the same images: this round median {np.median(n):.2f} ms "
        f"(p90 {np.percentile(n, 90):.2f}), round 6's route {np.median(o):.2f} ms "
        f"(p90 {np.percentile(o, 90):.2f}); ratio of medians {np.median(n) / np.median(o):.3f}"
    )


if __name__ == "__main__":
    main()
