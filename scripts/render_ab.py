"""Same-process A/B of a frame's cost, frame by frame alternating over the servo frames of
seeded picks (whole 640x480 frames, depth noise), the images checked equal. On a machine whose
speed drifts within minutes the ratio is the measurement.

    .venv/bin/python scripts/render_ab.py --scenes 10                     # round 6's route
    .venv/bin/python scripts/render_ab.py --scenes 10 --against /tmp/old  # a checkout's kernel

Without `--against`: `RGBDCamera.render` against round 6's route (the numpy packer
`_pack_reference`, the noise drawn in the serial depth loop). With it: this checkout's
`workbench/perception/camera.py` with its `kernel/raster.py` and `normal.py` against the other
checkout's, all loaded as separate modules from copies of their files (`private_copy`), so
that both sides are loaded alike (the same files on both sides measure 1.00x) and neither
checkout's own numba cache is touched.
"""

from __future__ import annotations

import argparse
import hashlib
import importlib.util
import shutil
import sys
import tempfile
import time
from pathlib import Path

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


def module_from(path: Path, name: str):
    """The module of the file `path`, loaded under `name` (registered, so that numba can
    rebuild the environment of a function it loads from its cache)."""
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def raster_from(kernel_dir: Path, tag: str):
    """The raster kernel module of the checkout's `kernel_dir`, drawing its depth noise with
    that checkout's normal module (both loaded from their files, under names ending in
    `tag`): `depth_image` reaches the normals through its module's `normal`."""
    raster_module = module_from(kernel_dir / "raster.py", f"raster_{tag}")
    raster_module.normal = module_from(kernel_dir / "normal.py", f"normal_{tag}")
    return raster_module


LOADED_FILES = (
    "workbench/kernel/raster.py",
    "workbench/kernel/normal.py",
    "workbench/perception/camera.py",
)


def private_copy(root: Path) -> Path:
    """A copy of the checkout's files that this script loads, in a directory of their own under
    the temp directory (kept between runs, mtimes kept, so numba's cache of them stays valid).
    numba caches a function beside its source under the module name it was loaded with: loaded
    from the checkout itself, a later `workbench pick` there failed to load its own kernels
    (ModuleNotFoundError: 'raster_other')."""
    digest = hashlib.sha1(str(root.resolve()).encode()).hexdigest()[:12]
    dest = Path(tempfile.gettempdir()) / "render_ab" / digest
    for rel in LOADED_FILES:
        target = dest / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(root / rel, target)
    return dest


def camera_from(root: Path, tag: str):
    """The camera class of the checkout at `root`: its perception/camera.py's `RGBDCamera`,
    rendering with its own raster and normal kernels (all loaded from copies of its files,
    `private_copy`)."""
    root = private_copy(root)
    kernel = raster_from(root / "workbench" / "kernel", tag)
    camera_module = module_from(root / "workbench" / "perception" / "camera.py", f"camera_{tag}")

    class KernelCamera(camera_module.RGBDCamera):
        def _kernel(self):
            return kernel

    return KernelCamera


def cameras(against: Path) -> tuple[type, type]:
    """(this checkout's camera class, the other checkout's), each loaded from its files."""
    return camera_from(Path(__file__).resolve().parents[1], "this"), camera_from(against, "other")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0, help="first scene seed")
    parser.add_argument(
        "--against", type=Path, help="another checkout: its camera, raster and normal modules"
    )
    args = parser.parse_args()
    classes = None if args.against is None else cameras(args.against)
    new_t, old_t = [], []
    for seed in range(args.seed, args.seed + args.scenes):
        scene, poses = servo_poses(seed)
        if classes is None:
            new, old = RGBDCamera(scene.intrinsics), Round6Camera(scene.intrinsics)
        else:
            new, old = (camera_class(scene.intrinsics) for camera_class in classes)
        new.render(scene, poses[0] if poses else np.eye(4), np.random.default_rng(0))
        old.render(scene, poses[0] if poses else np.eye(4), np.random.default_rng(0))
        for k, oMc in enumerate(poses):
            order = [(new, new_t), (old, old_t)]
            frames = []
            for camera, times in order if k % 2 == 0 else order[::-1]:
                t0 = time.perf_counter()
                frames.append(camera.render(scene, oMc, np.random.default_rng(k)))
                times.append(time.perf_counter() - t0)
            a, b = frames
            same = (
                np.array_equal(a.depth, b.depth)
                and np.array_equal(a.color, b.color)
                and np.array_equal(a.labels, b.labels)
            )
            if not same:
                raise SystemExit(f"scene {seed}, frame {k}: the two routes' images differ")
    n, o = 1e3 * np.array(new_t), 1e3 * np.array(old_t)
    other = "round 6's route" if args.against is None else f"{args.against}'s kernel"
    print(
        f"{len(n)} frames, the same images: this checkout median {np.median(n):.2f} ms "
        f"(p90 {np.percentile(n, 90):.2f}), {other} {np.median(o):.2f} ms "
        f"(p90 {np.percentile(o, 90):.2f}); ratio of medians {np.median(n) / np.median(o):.3f}, "
        f"median of per-frame ratios {np.median(n / o):.3f}"
    )


if __name__ == "__main__":
    main()
