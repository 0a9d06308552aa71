"""Derive the conservative sphere model of the UR3 (camera and gripper included) from the
collision primitives of assets/ur3/ur3.urdf, and write assets/ur3/spheres.json.

    .venv/bin/python scripts/make_spheres.py [--pad 0.003] [--box-pad 0.005]

Every collision shape lies inside the union of its spheres, by construction:
- cylinder (radius a, length h, axis z): n = ceil(h / s_max) spheres on the axis at
  z_i = -h/2 + (i + 1/2) h/n, radius R = sqrt(a^2 + (h/(2n))^2), where s_max is the spacing
  at which R = a + pad. A point of the cylinder (rho <= a, |z| <= h/2) lies in the slab of some
  i with |z - z_i| <= h/(2n), so its distance to that centre is <= sqrt(a^2 + (h/(2n))^2) = R.
- box (full edges e): split into n_k equal sub-boxes per axis, each covered by its circumscribed
  sphere (centre the sub-box centre, radius half its diagonal), which holds every point of the
  sub-box; the sub-boxes tile the box. n_k grows (the longest sub-box edge first) until a
  sphere stands at most `box_pad` off the sub-box's widest face (radius - smallest half edge).
Radii get +1e-7 m so that rounding in the JSON never uncovers a corner.

The padding is how far the union's surface stands off the true surface: points sampled on each
sphere's surface, kept where no other sphere of the link contains them, measured to the link's
shapes (0 inside one). Max and mean per link are printed and stored (a sampled estimate).
"""

from __future__ import annotations

import argparse
import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from workbench.robot.ur3 import ASSETS, URDF_PATH, pose_from_xyz_rpy

OUT = ASSETS / "spheres.json"
FORMAT = "vsirrt-spheres/1"
RADIUS_GUARD = 1e-7  # m added to every radius against rounding
SURFACE_SAMPLES = 400  # per sphere, for the padding estimate


def collision_shapes(urdf_path: Path) -> dict[str, list[dict]]:
    """Per link: its collision primitives as {"type", "pose" (4,4) in the link frame, sizes}."""
    root = ET.parse(urdf_path).getroot()
    shapes: dict[str, list[dict]] = {}
    for link in root.iter("link"):
        found = []
        for col in link.iter("collision"):
            origin = col.find("origin")
            xyz = [float(v) for v in origin.get("xyz", "0 0 0").split()]
            rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()]
            pose = pose_from_xyz_rpy(xyz, rpy)
            geom = col.find("geometry")
            cyl, box = geom.find("cylinder"), geom.find("box")
            if cyl is not None:
                found.append(
                    dict(
                        type="cylinder",
                        pose=pose,
                        radius=float(cyl.get("radius")),
                        length=float(cyl.get("length")),
                    )
                )
            elif box is not None:
                size = [float(v) for v in box.get("size").split()]
                found.append(dict(type="box", pose=pose, size=size))
            else:
                raise ValueError(f"{link.get('name')}: collision geometry not supported")
        if found:
            shapes[link.get("name")] = found
    return shapes


def cylinder_spheres(shape: dict, pad: float) -> np.ndarray:
    """(n, 4) spheres (x, y, z, r) in the link frame covering a cylinder (module docstring)."""
    a, h = shape["radius"], shape["length"]
    s_max = 2.0 * math.sqrt((a + pad) ** 2 - a**2)
    n = max(1, math.ceil(h / s_max))
    half = h / (2 * n)
    radius = math.sqrt(a**2 + half**2) + RADIUS_GUARD
    z = -h / 2 + (np.arange(n) + 0.5) * (h / n)
    local = np.column_stack([np.zeros(n), np.zeros(n), z, np.ones(n)])
    centres = (shape["pose"] @ local.T).T[:, :3]
    return np.column_stack([centres, np.full(n, radius)])


def box_spheres(shape: dict, pad: float) -> np.ndarray:
    """(n, 4) spheres covering a box: one per sub-box, its circumscribed sphere."""
    size = np.asarray(shape["size"])
    counts = np.ones(3, dtype=int)
    sub = size / counts
    while 0.5 * float(np.linalg.norm(sub)) - 0.5 * float(sub.min()) > pad:
        counts[int(np.argmax(sub))] += 1
        sub = size / counts
    radius = 0.5 * float(np.linalg.norm(sub)) + RADIUS_GUARD
    axes = [-size[k] / 2 + (np.arange(counts[k]) + 0.5) * sub[k] for k in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    local = np.column_stack([grid, np.ones(len(grid))])
    centres = (shape["pose"] @ local.T).T[:, :3]
    return np.column_stack([centres, np.full(len(grid), radius)])


def distance_to_shape(points: np.ndarray, shape: dict) -> np.ndarray:
    """Distance (m) of points (k, 3), link frame, to the solid shape (0 inside)."""
    inv = np.linalg.inv(shape["pose"])
    p = points @ inv[:3, :3].T + inv[:3, 3]
    if shape["type"] == "cylinder":
        radial = np.maximum(np.hypot(p[:, 0], p[:, 1]) - shape["radius"], 0.0)
        axial = np.maximum(np.abs(p[:, 2]) - shape["length"] / 2, 0.0)
        return np.hypot(radial, axial)
    outside = np.maximum(np.abs(p) - np.asarray(shape["size"]) / 2, 0.0)
    return np.linalg.norm(outside, axis=1)


def padding(spheres: np.ndarray, shapes: list[dict], rng: np.random.Generator) -> np.ndarray:
    """Distances from sampled points of the union's surface to the link's shapes."""
    out = []
    for i, (cx, cy, cz, r) in enumerate(spheres):
        d = rng.normal(size=(SURFACE_SAMPLES, 3))
        pts = np.array([cx, cy, cz]) + r * d / np.linalg.norm(d, axis=1, keepdims=True)
        others = np.delete(spheres, i, axis=0)
        if len(others):
            gap = np.linalg.norm(pts[:, None, :] - others[None, :, :3], axis=2) - others[:, 3]
            pts = pts[(gap >= 0).all(axis=1)]
        if len(pts):
            out.append(np.min([distance_to_shape(pts, s) for s in shapes], axis=0))
    return np.concatenate(out) if out else np.zeros(0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pad", type=float, default=0.003, help="cylinders' radial pad (m)")
    parser.add_argument("--box-pad", type=float, default=0.005, help="boxes' face pad (m)")
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    links = {}
    print(f"{'link':16s} {'spheres':>7s} {'pad max (mm)':>12s} {'pad mean (mm)':>13s}")
    for link, shapes in collision_shapes(URDF_PATH).items():
        parts = [
            cylinder_spheres(s, args.pad)
            if s["type"] == "cylinder"
            else box_spheres(s, args.box_pad)
            for s in shapes
        ]
        spheres = np.vstack(parts)
        pad = padding(spheres, shapes, rng)
        links[link] = {
            "spheres": [[float(v) for v in row] for row in spheres],
            "parts": [len(p) for p in parts],  # spheres per collision shape, in URDF order
            "padding_max_m": float(pad.max()),
            "padding_mean_m": float(pad.mean()),
        }
        print(f"{link:16s} {len(spheres):7d} {1e3 * pad.max():12.1f} {1e3 * pad.mean():13.1f}")
    total = sum(len(v["spheres"]) for v in links.values())
    print(f"{'total':16s} {total:7d}")
    document = {
        "format": FORMAT,
        "source": "assets/ur3/ur3.urdf (collision primitives), by scripts/make_spheres.py",
        "parameters": {"pad_m": args.pad, "box_pad_m": args.box_pad},
        "frame": "each link's own frame (URDF link origin); spheres are [x, y, z, radius] in m",
        "parts": "the spheres of one collision shape follow each other; parts counts them",
        "links": links,
    }
    args.out.write_text(json.dumps(document, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
