"""Characters as the smooth union of tapered capsules round their bones (and
of flat ellipsoids for parts no bone runs through, such as ear flaps),
meshed with surface nets, with skinning weights and a rig whose markers
sit where DESIGN.md puts them.

Coordinates: y is up, a character faces +x, its left is -z.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..geometry.surface_nets import surface_nets
from ..skeleton.rig import Rig, bound_rig, rig_from_dict

__all__ = ["Character", "Flap", "build_character"]

BLEND = 0.05  # smooth-union width, before scaling


@dataclasses.dataclass
class Character:
    """A rest mesh with its rig and its true skeleton.

    joints : (J, 3) true joint positions in the rig's order; radii : (J,)
    the capsule radius at each joint; weights : (n, J) skinning weights;
    kind : "quadruped", "biped" or "chain", which gaits it walks.
    """

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    rig: Rig
    joints: np.ndarray
    radii: np.ndarray
    weights: np.ndarray
    kind: str


@dataclasses.dataclass(frozen=True)
class Flap:
    """A flat elliptical plate of even thickness fixed to joint `joint`
    (an ear flap): centre, half-axes in its plane along the first two rows
    of `axes` (3, 3; the third is its normal) of lengths `sizes[:2]`, and
    half its thickness `sizes[2]`, its rim rounded."""

    joint: str
    centre: tuple
    axes: tuple
    sizes: tuple


def _segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray):
    """Distance of each point to segment a-b and the parameter of its
    closest point."""
    ab = b - a
    t = np.clip((points - a) @ ab / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1), t


def _bones(parents: np.ndarray) -> list[tuple[int, int]]:
    return [(int(p), j) for j, p in enumerate(parents) if p >= 0]


def _smooth_union(field: np.ndarray, shape: np.ndarray, blend: float) -> np.ndarray:
    """Polynomial smooth minimum of two distance fields."""
    h = np.clip(blend - np.abs(field - shape), 0.0, None) / blend
    return np.minimum(field, shape) - h * h * blend / 4


def _plate(points: np.ndarray, flap: Flap) -> np.ndarray:
    """An approximate distance to a flap's plate (exact on its flat sides,
    negative inside): the distance to the flat ellipse it is swept round,
    less its half thickness."""
    local = (points - np.asarray(flap.centre)) @ np.asarray(flap.axes).T
    a, b, h = flap.sizes
    beyond = (np.hypot(local[:, 0] / a, local[:, 1] / b) - 1.0) * min(a, b)
    return np.hypot(local[:, 2], np.maximum(beyond, 0.0)) - h


def _signed_distance(points, joints, radii, parents, flaps, names, blend: float) -> np.ndarray:
    """Smooth union of tapered capsules round the bones and of the flaps."""
    field = np.full(len(points), np.inf)
    for p, c in _bones(parents):
        d, t = _segment_distance(points, joints[p], joints[c])
        field = _smooth_union(field, d - (radii[p] + t * (radii[c] - radii[p])), blend)
    for flap in flaps:
        field = _smooth_union(field, _plate(points, flap), blend)
    return field


def _skinning_weights(vertices, joints, parents, radii, flaps, names) -> np.ndarray:
    """Weights (n, J): each bone moves with its parent joint's transform, by
    the inverse fourth power of the distance to the bone relative to its
    radius; a flap moves with its joint."""
    weights = np.zeros((len(vertices), len(joints)))
    for p, c in _bones(parents):
        d, _ = _segment_distance(vertices, joints[p], joints[c])
        weights[:, p] += 1.0 / (d / max(radii[p], radii[c]) + 0.05) ** 4
    for flap in flaps:
        inside = _plate(vertices, flap) < flap.sizes[2]
        j = names.index(flap.joint)
        weights[inside] = 0.0
        weights[inside, j] = 1.0
    return weights / weights.sum(axis=1, keepdims=True)


def build_character(name: str, kind: str, joint_tree: list[tuple[str, str | None]],
                    positions: dict, radii: dict, marker_direction, spacing: float,
                    scale: float, margin: float, flaps: tuple[Flap, ...] = (),
                    root: str | None = None) -> Character:
    """Mesh the capsules round the bones of `joint_tree` ((name, parent)
    pairs) at `positions` with `radii` (by joint name, unscaled) and the
    flaps, on a grid of `spacing` reaching `margin` beyond the joints, then
    scale everything by `scale`. A
    joint's marker is the vertex nearest the point one radius out from it
    along `marker_direction(name)` (a function); an end joint's, the vertex
    farthest along its bone near it (the tip). The rig is written rooted at
    `root` (by default the tree's own) and comes back in the order seqmorph
    binds it, so its joints line up with a binding's."""
    names = [n for n, _ in joint_tree]
    parents = np.array([-1 if q is None else names.index(q) for _, q in joint_tree])
    joints = np.array([positions[n] for n in names], dtype=np.float64)
    r = np.array([radii[n] for n in names], dtype=np.float64)

    margin += max((max(f.sizes) for f in flaps), default=0.0)
    lo, hi = joints.min(axis=0) - margin, joints.max(axis=0) + margin
    axes = [np.arange(lo[k], hi[k] + spacing, spacing) for k in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    field = _signed_distance(grid.reshape(-1, 3), joints, r, parents, flaps, names, BLEND)
    vertices, faces = surface_nets(field.reshape(grid.shape[:3]), lo, spacing)
    weights = _skinning_weights(vertices, joints, parents, r, flaps, names)
    vertices, joints, r = vertices * scale, joints * scale, r * scale

    entries = []
    for j, joint_name in enumerate(names):
        neighbour = ([c for c in range(len(names)) if parents[c] == j] +
                     ([int(parents[j])] if parents[j] >= 0 else []))
        if len(neighbour) == 1:  # an end joint: its marker is the tip
            bone = joints[j] - joints[neighbour[0]]
            near = np.linalg.norm(vertices - joints[j], axis=1) < 2 * r[j] + 2 * spacing * scale
            marker = int(np.flatnonzero(near)[np.argmax(vertices[near] @ bone)])
        else:  # beside the joint, across the limb through it (DESIGN.md)
            side = _across(np.asarray(marker_direction(joint_name), dtype=float),
                           joints[neighbour[-1]] - joints[neighbour[0]])
            target = joints[j] + r[j] * side
            marker = int(np.argmin(np.linalg.norm(vertices - target, axis=1)))
        entries.append({"name": joint_name, "marker": marker})
    _reroot(entries, names, parents, root or names[0])
    rig = bound_rig(rig_from_dict({"format": "seqmorph-rig", "version": 1, "up": [0, 1, 0],
                                   "joints": entries}, source=name, vertex_count=len(vertices)))
    order = [names.index(n) for n in rig.names]
    return Character(name, vertices, faces, rig, joints[order], r[order], weights[:, order], kind)


def _across(direction: np.ndarray, limb: np.ndarray) -> np.ndarray:
    """`direction` made perpendicular to `limb` (a unit vector); where it
    runs along the limb, the axis most across it."""
    limb = limb / np.linalg.norm(limb)
    for d in (direction, *np.eye(3)[np.argsort(np.abs(limb))]):
        across = d - (d @ limb) * limb
        if np.linalg.norm(across) > 0.5 * np.linalg.norm(d):
            return across / np.linalg.norm(across)
    return across / np.linalg.norm(across)


def _reroot(entries: list[dict], names: list[str], parents: np.ndarray, root: str) -> None:
    """Set each entry's "parent" for the tree rooted at `root`."""
    around = {n: set() for n in names}
    for j, p in enumerate(parents):
        if p >= 0:
            around[names[j]].add(names[p])
            around[names[p]].add(names[j])
    parent_of, frontier = {root: None}, [root]
    while frontier:
        following = []
        for name in frontier:
            for n in sorted(around[name] - set(parent_of)):
                parent_of[n] = name
                following.append(n)
        frontier = following
    for entry in entries:
        entry["parent"] = parent_of[entry["name"]]
