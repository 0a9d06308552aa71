"""The UR3's sphere model (assets/ur3/spheres.json, derived by scripts/make_spheres.py) as the
arrays of the compiled kernel: joint placements and axes from the pinocchio model, spheres in
their joint's frame, the self-collision link pairs (the same as the coal world's) and the
per-joint motion bounds of certified edges (workbench.kernel.arm)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import pinocchio as pin

from workbench.robot.ur3 import ASSETS, UR3
from workbench.world.arm import _STATIC_LINKS, disabled_link_pairs

SPHERES_PATH = ASSETS / "spheres.json"
N_JOINTS = 6


@dataclass(frozen=True)
class SphereModel:
    """The kernel's robot arrays (see workbench.kernel.arm); `frames0[0]` is the base pose."""

    frames0: np.ndarray
    axes: np.ndarray
    sph: np.ndarray
    link_i: np.ndarray  # per part (one collision shape's spheres): spheres, joint, world
    link_bound: np.ndarray
    self_pairs: np.ndarray
    rho_world: np.ndarray
    rho_self: np.ndarray
    link_names: tuple[str, ...]  # the link of each part

    @property
    def max_radius(self) -> float:
        return float(self.sph[:, 3].max())


@lru_cache(maxsize=1)
def _spheres_document() -> dict:
    return json.loads(SPHERES_PATH.read_text(encoding="utf-8"))


def link_paddings() -> dict[str, float]:
    """Per link, the most the surface of its spheres stands off its true shapes (m)."""
    return {name: float(e["padding_max_m"]) for name, e in _spheres_document()["links"].items()}


def _joint_axes(model: pin.Model) -> np.ndarray:
    """(7, 3) unit axis of each revolute joint in its own frame, read off the model: the
    rotation the joint adds to its placement at q_j = 1 rad is exp(axis)."""
    data = model.createData()
    axes = np.zeros((N_JOINTS + 1, 3))
    for j in range(1, N_JOINTS + 1):
        q = np.zeros(model.nq)
        q[j - 1] = 1.0
        pin.forwardKinematics(model, data, q)
        added = model.jointPlacements[j].rotation.T @ data.liMi[j].rotation
        axes[j] = pin.log3(added)
    return axes


def _check_chain(model: pin.Model) -> None:
    if model.nq != N_JOINTS or model.njoints != N_JOINTS + 1:
        raise ValueError(f"robot: the kernel needs a 6-joint chain, got nq={model.nq}")
    for j in range(1, N_JOINTS + 1):
        if model.parents[j] != j - 1 or model.joints[j].nq != 1:
            raise ValueError(f"robot: joint {model.names[j]} is not a serial revolute joint")


def sphere_model(robot: UR3, self_collision: bool = True) -> SphereModel:
    """The kernel arrays for `robot` (its base pose included)."""
    model = robot.model
    _check_chain(model)
    frames0 = np.zeros((N_JOINTS + 1, 4, 4))
    frames0[0] = robot.base
    for j in range(1, N_JOINTS + 1):
        frames0[j] = model.jointPlacements[j].homogeneous
    axes = _joint_axes(model)
    translations = frames0[1:, :3, 3]  # t_j: joint j's origin in joint j-1's frame

    # The kernel's unit is a part: the spheres of one collision shape, with a bounding sphere
    # of its own (a tighter broad phase than one per link).
    links = _spheres_document()["links"]
    names, joint_of, spheres = [], [], []
    for name, entry in links.items():
        frame = model.frames[model.getFrameId(name)]
        local = np.asarray(entry["spheres"], dtype=float)
        centres = local[:, :3] @ frame.placement.rotation.T + frame.placement.translation
        placed = np.column_stack([centres, local[:, 3]])
        start = 0
        for count in entry.get("parts", [len(local)]):
            names.append(name)
            joint_of.append(int(frame.parentJoint))
            spheres.append(placed[start : start + count])
            start += count
    L = len(names)
    link_i = np.zeros((L, 4), dtype=np.int64)
    link_bound = np.zeros((L, 4))
    rho_world = np.zeros((L, N_JOINTS))
    start = 0
    for k, (name, J, s) in enumerate(zip(names, joint_of, spheres, strict=True)):
        link_i[k] = (start, start + len(s), J, 0 if name in _STATIC_LINKS else 1)
        start += len(s)
        centre = s[:, :3].mean(axis=0)
        link_bound[k, :3] = centre
        link_bound[k, 3] = float(np.max(np.linalg.norm(s[:, :3] - centre, axis=1) + s[:, 3]))
        link_bound[k, 3] += 1e-9
        reach = np.linalg.norm(s[:, :3], axis=1)  # from joint J's origin
        for j in range(1, J + 1):
            a = axes[j]
            if j == J:  # the exact distance of each centre from the axis
                off = s[:, :3] - np.outer(s[:, :3] @ a, a)
                rho_world[k, j - 1] = float(np.max(np.linalg.norm(off, axis=1)))
                continue
            # Triangle inequality along the chain: joint j+1's origin stays at a fixed
            # distance from axis j; each later origin at a fixed distance from the previous.
            t = translations[j]  # joint j+1's origin in joint j's frame
            off_axis = float(np.linalg.norm(t - (t @ a) * a))
            chain = float(np.sum(np.linalg.norm(translations[j + 1 : J], axis=1)))
            rho_world[k, j - 1] = off_axis + chain + float(reach.max())

    pairs = []
    if self_collision:
        disabled = disabled_link_pairs()
        for a in range(L):
            for b in range(a + 1, L):
                if joint_of[a] == joint_of[b] or frozenset((names[a], names[b])) in disabled:
                    continue
                lo, hi = (a, b) if joint_of[a] < joint_of[b] else (b, a)
                pairs.append((lo, hi))
    self_pairs = np.array(pairs, dtype=np.int64).reshape(-1, 2)
    rho_self = np.zeros((len(pairs), N_JOINTS))
    for p, (lo, hi) in enumerate(pairs):
        for j in range(joint_of[lo] + 1, joint_of[hi] + 1):
            rho_self[p, j - 1] = rho_world[hi, j - 1]
    return SphereModel(
        frames0=np.ascontiguousarray(frames0),
        axes=axes,
        sph=np.ascontiguousarray(np.vstack(spheres)),
        link_i=link_i,
        link_bound=link_bound,
        self_pairs=self_pairs,
        rho_world=rho_world,
        rho_self=rho_self,
        link_names=tuple(names),
    )
