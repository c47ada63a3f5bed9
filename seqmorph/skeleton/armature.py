"""Rigs from an armature's bones, for front ends that hold skeletons as
bones (the Blender add-on): bones are given as plain arrays, in the mesh's
coordinates.

Joints: the head of every kept bone is a joint named after the bone (a
thigh's head is the hip), and the tail of every kept bone with no kept
bone below it is an end joint, "<name>_end" (the tip of a head, a tail, a
paw). A bone that is not kept (fingers, face, helpers) is left out, and the
bones below it hang from the nearest kept bone above it. A kept bone whose
head sits on its parent joint (zero-length between them) adds no joint.

Markers: the paper's joint-like markers must sit in the same place on every
mesh of a kind, or the joint frames of two characters would differ. The
vertex nearest a joint does not (it may be on the back of one character and
on the side of another), so each joint's marker is the vertex nearest to
where a ray from the joint leaves the mesh: along its bone's Z axis
(Blender's roll axis), made perpendicular to the limb where the joint joins
two bones (the line from the joint before it to the one after it; the
bone's X axis where Z runs along the limb), so the marker stays beside the
joint instead of running down the limb (an ankle's foot bone points
forward, its Z up the leg). An end joint's marker is where the bone,
continued beyond its tail, leaves the mesh (the tip). Where a ray finds no
surface (a joint outside the mesh), the vertex nearest the joint is taken.

With the skinning (`owners`: the bone each vertex belongs to most, as an
armature's vertex-group weights say), a marker is chosen among the
vertices of the bones at its joint only: a joint's among those of its bone
and its parent bone, nearest the ray's line ahead of the joint; an end
joint's the vertex of its bone farthest along it. A ray through a thin
limb can leave through another limb (a fox's upper arm, the neck above
it); the skinning keeps each marker on its own body part. A bone left out
hands its vertices to the nearest kept bone above it.
"""
from __future__ import annotations

import numpy as np

from .._arrays import as_float64, check_shape
from ..errors import RigError
from ..geometry.kernels import ray_hits
from .rig import FORMAT, VERSION, Rig, rig_from_dict

__all__ = ["rig_from_bones"]

MERGE_DISTANCE = 1e-4  # joints closer than this (of the mesh's diagonal) are one


def _bone_array(values, name: str, count: int) -> np.ndarray:
    array = as_float64(values, name)
    check_shape(array, name, (count, 3))
    if not np.isfinite(array).all():
        raise RigError(f"{name}: bone coordinates must be finite")
    return array


def _kept_ancestor(bone: int, parents: list[int], kept: set[int]) -> int:
    """The nearest kept bone above `bone`, -1 for none."""
    current, steps = parents[bone], 0
    while current >= 0 and current not in kept:
        current, steps = parents[current], steps + 1
        if steps > len(parents):
            raise RigError("bones: the parents form a cycle")
    return current


def _depth(bone: int, parents: list[int]) -> int:
    depth = 0
    while parents[bone] >= 0 and depth <= len(parents):
        bone, depth = parents[bone], depth + 1
    return depth


def _across(limb, z_axis, bone) -> np.ndarray:
    """The bone's Z axis, else its X axis, made perpendicular to `limb`."""
    limb = limb / max(float(np.linalg.norm(limb)), 1e-300)
    for axis in (z_axis, np.cross(bone, z_axis)):
        axis = axis / max(float(np.linalg.norm(axis)), 1e-300)
        across = axis - (axis @ limb) * limb
        if np.linalg.norm(across) > 0.5:
            return across
    return across


def _markers(vertices, faces, origins, directions) -> list[int]:
    """The vertex nearest to where each ray leaves the mesh (nearest its
    origin when it finds no surface)."""
    directions = directions / np.maximum(np.linalg.norm(directions, axis=1, keepdims=True), 1e-300)
    hit = ray_hits(vertices, faces, origins, directions).first_t
    points = np.where(np.isfinite(hit)[:, None], origins + np.nan_to_num(hit)[:, None] * directions,
                      origins)
    return [int(np.argmin(np.linalg.norm(vertices - p, axis=1))) for p in points]


def _owned_marker(vertices, owned: np.ndarray, origin, direction, end: bool) -> int | None:
    """The marker among the vertices `owned` (indices; see the module
    docstring), or None when there are none."""
    if not len(owned):
        return None
    d = direction / max(float(np.linalg.norm(direction)), 1e-300)
    offsets = vertices[owned] - origin
    along = offsets @ d
    if end:
        return int(owned[np.argmax(along)])
    ahead = along > 0
    if not ahead.any():
        return int(owned[np.argmin(np.linalg.norm(offsets, axis=1))])
    off_line = np.linalg.norm(offsets - along[:, None] * d, axis=1)
    return int(owned[ahead][np.argmin(off_line[ahead])])


def rig_from_bones(names, parents, heads, tails, z_axes, vertices, faces, *,
                   joint_names: dict[str, str] | None = None, up=(0.0, 0.0, 1.0),
                   owners=None, source: str = "armature") -> Rig:
    """A rig for the mesh (vertices (n, 3), faces (m, 3)) from bones: names
    (B,), parents (B,) the parent bone's name or None, heads, tails and Z
    axes (B, 3) in the mesh's coordinates. `joint_names` maps each bone to
    keep to its joint name (a target armature's bones to the source's
    names); None keeps every bone under its own name. `up`: the
    character's up axis. `owners`: None, or (n,) the bone (index into
    `names`, -1 for none) each vertex belongs to most. RigError names the
    bone at fault."""
    names = [str(n) for n in names]
    count = len(names)
    if len(set(names)) != count:
        raise RigError(f"{source}: two bones share a name")
    index = {n: i for i, n in enumerate(names)}
    if len(parents) != count:
        raise RigError(f"{source}: {count} bones but {len(parents)} parents")
    parent_of = []
    for name, parent in zip(names, parents):
        if parent is not None and parent not in index:
            raise RigError(f"{source}: bone {name!r}: unknown parent {parent!r}")
        parent_of.append(-1 if parent is None else index[parent])
    heads, tails, z_axes = (_bone_array(a, f"{source}: {what}", count)
                            for a, what in ((heads, "heads"), (tails, "tails"), (z_axes, "z_axes")))
    v = as_float64(vertices, "vertices")
    check_shape(v, "vertices", (None, 3))
    mapping = {n: n for n in names} if joint_names is None else dict(joint_names)
    for bone in mapping:
        if bone not in index:
            raise RigError(f"{source}: the bone map names {bone!r}, which is not a bone")
    if len(set(mapping.values())) != len(mapping):
        raise RigError(f"{source}: the bone map gives two bones one joint name")
    kept = {index[b] for b in mapping}
    if not kept:
        raise RigError(f"{source}: no bone is mapped")

    merge = MERGE_DISTANCE * float(np.linalg.norm(np.ptp(v, axis=0)))
    joint_of: dict[int, str] = {}        # kept bone -> the joint at its head
    joints: dict[str, dict] = {}  # name -> parent, origin, marker ray direction, bone, end
    above = {b: _kept_ancestor(b, parent_of, kept) for b in kept}
    for b in sorted(kept, key=lambda b: _depth(b, parent_of)):  # parents first
        a = above[b]
        if a >= 0 and np.linalg.norm(heads[b] - joints[joint_of[a]]["origin"]) < merge:
            joint_of[b] = joint_of[a]
            continue
        joint_of[b] = mapping[names[b]]
        joints[joint_of[b]] = {"parent": None if a < 0 else joint_of[a], "origin": heads[b],
                               "direction": z_axes[b], "bone": tails[b] - heads[b], "end": False,
                               "bones": {b} | ({a} if a >= 0 else set())}
    roots = [n for n, j in joints.items() if j["parent"] is None]
    if len(roots) > 1:
        raise RigError(f"{source}: bones {roots[0]!r} and {roots[1]!r} both have no kept bone "
                       "above them; keep (map) a bone they both hang from")
    for b in sorted(kept):
        if any(above[c] == b for c in kept):
            continue
        end = f"{joint_of[b]}_end"
        if end in joints:
            raise RigError(f"{source}: bone {names[b]!r}: its tip joint {end!r} would take the "
                           "name of another joint")
        bone = tails[b] - heads[b]
        joints[end] = {"parent": joint_of[b], "origin": tails[b], "direction": bone, "end": True,
                       "bones": {b}}
    for name, j in joints.items():
        below = [k for k in joints.values() if k["parent"] == name]
        if j["parent"] is not None and len(below) == 1 and not j["end"]:
            limb = below[0]["origin"] - joints[j["parent"]]["origin"]
            j["direction"] = _across(limb, j["direction"], j["bone"])
    markers = _markers(v, faces, np.array([j["origin"] for j in joints.values()]),
                       np.array([j["direction"] for j in joints.values()]))
    if owners is not None:
        owner = np.asarray(owners)
        if owner.shape != (len(v),) or owner.dtype.kind not in "iu":
            raise RigError(f"{source}: owners must be one bone index per vertex ({len(v)})")
        if owner.size and (owner.min() < -1 or owner.max() >= count):
            raise RigError(f"{source}: owners name bones outside 0..{count - 1}")
        # a bone left out hands its vertices to the nearest kept bone above it
        responsible = np.array([b if b in kept else _kept_ancestor(b, parent_of, kept)
                                for b in range(count)] + [-1])
        owner = responsible[owner]
        for k, j in enumerate(joints.values()):
            owned = np.flatnonzero(np.isin(owner, list(j["bones"])))
            chosen = _owned_marker(v, owned, j["origin"], j["direction"], j["end"])
            if chosen is not None:
                markers[k] = chosen
    entries = [{"name": name, "parent": j["parent"], "marker": marker}
               for (name, j), marker in zip(joints.items(), markers)]
    return rig_from_dict({"format": FORMAT, "version": VERSION, "up": [float(x) for x in up],
                          "joints": entries}, source=source, vertex_count=len(v))
