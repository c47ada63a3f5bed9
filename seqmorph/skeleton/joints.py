"""Skeletons from rig markers (DESIGN.md step 1, paper Sec. 3.2).

Every joint is located on the rest mesh in a way that can be replayed on any
frame with the rest mesh's connectivity, which turns a whole mesh sequence
into a skeleton sequence at once:

- a *section* joint (one parent, one child) is the length-weighted centroid
  of the cross-section through its marker, the plane's normal being the limb
  direction (parent to child), refined over a few rounds; the section is
  stored as (edge, t) pairs;
- an *end* joint (no children) is the centroid of its tip region: the part
  of the mesh beyond its parent's cross-section that holds its marker;
- a *branch* joint (three or more neighbours) is the mean of its
  neighbouring section and end joints, the centre of the loops around it;
- a *virtual* joint sits at its given position, carried by its parent's bone
  from frame to frame, or without one at the mean of its neighbours.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .._arrays import as_float64, as_int32, check_shape
from ..errors import RigError
from ..geometry.cross_section import CrossSection, nearest_section, plane_sections
from ..geometry.kernels import winding_numbers
from .frames import joint_axes, minimal_rotation
from .rig import Rig

__all__ = ["Skeleton", "locate_joints", "neighbours", "skeleton_size", "SECTION", "END", "BRANCH",
           "VIRTUAL"]

SECTION, END, BRANCH, VIRTUAL = "section", "end", "branch", "virtual"
ROUNDS = 4  # refinements of the cross-section normals
BONE_SAMPLES = 9   # points along a bone tested for lying inside the mesh
BONE_OUTSIDE = 0.5  # a bone with more of them outside has a joint on another limb


@dataclasses.dataclass
class Skeleton:
    """How each joint of `rig` is found on a mesh with the rest mesh's
    connectivity.

    kinds : per joint, SECTION, END, BRANCH or VIRTUAL; sections : section
    joint -> its CrossSection; planes : section joint -> (origin, normal) of
    its rest cutting plane; regions : end joint -> vertex indices of its tip
    region; rest : (J, 3) joint positions on the rest mesh.
    """

    rig: Rig
    kinds: list[str]
    sections: dict[int, CrossSection]
    planes: dict[int, tuple[np.ndarray, np.ndarray]]
    regions: dict[int, np.ndarray]
    rest: np.ndarray

    def positions(self, vertices) -> np.ndarray:
        """Joint positions for one pose (n, 3) -> (J, 3), or for a sequence
        (F, n, 3) -> (F, J, 3)."""
        v = np.asarray(vertices, dtype=np.float64)
        x = np.empty(v.shape[:-2] + (len(self.rig), 3))
        for j, section in self.sections.items():
            x[..., j, :] = section.centroid(v)
        for j, region in self.regions.items():
            x[..., j, :] = v[..., region, :].mean(axis=-2)
        _place_derived(x, self.kinds, self.rig, self.rest)
        return x

    def markers(self, vertices) -> np.ndarray:
        """Marker positions (..., J, 3); a virtual joint without a marker
        gives its own position."""
        v = np.asarray(vertices, dtype=np.float64)
        m = v[..., np.maximum(self.rig.markers, 0), :]
        none = self.rig.markers < 0
        if none.any():
            m[..., none, :] = self.positions(v)[..., none, :]
        return m


def neighbours(rig: Rig, j: int) -> list[int]:
    """Joint j's parent (if any) followed by its children."""
    parent = int(rig.parents[j])
    return ([parent] if parent >= 0 else []) + rig.children(j)


def skeleton_size(joints, rig: Rig) -> float:
    """The size of a skeleton (J, 3) of `rig`: the largest distance between
    two joints that have children (end joints sit at tip-region centroids,
    which depend on the mesh, not on the skeleton), whatever the pose's
    orientation. Root motion scales with it between characters."""
    x = np.asarray(joints, dtype=np.float64)[[j for j in range(len(rig)) if rig.children(j)]]
    return float(np.linalg.norm(x[:, None] - x[None], axis=2).max())


def _kinds(rig: Rig) -> list[str]:
    kinds = []
    for j in range(len(rig)):
        valence = len(neighbours(rig, j))
        kinds.append(VIRTUAL if rig.virtual[j] else
                     END if valence == 1 else SECTION if valence == 2 else BRANCH)
    return kinds


def _place_derived(x: np.ndarray, kinds: list[str], rig: Rig, rest: np.ndarray) -> None:
    """Fill in branch and virtual joints of x (..., J, 3) from the others."""
    for j, kind in enumerate(kinds):
        if kind == BRANCH:
            located = [k for k in neighbours(rig, j) if kinds[k] in (SECTION, END)]
            x[..., j, :] = x[..., located, :].mean(axis=-2)
    for j, kind in enumerate(kinds):
        if kind != VIRTUAL:
            continue
        if np.isfinite(rig.positions[j]).all() and rig.parents[j] >= 0:
            # Carried by the parent's bone: the rest offset turned as that bone turns.
            p = int(rig.parents[j])
            turn = minimal_rotation(joint_axes(rest, rig)[p], joint_axes(x, rig)[..., p, :])
            x[..., j, :] = x[..., p, :] + np.einsum("...ij,j->...i", turn, rest[j] - rest[p])
        elif np.isfinite(rig.positions[j]).all():
            x[..., j, :] = rig.positions[j]  # a virtual root stays put
        else:
            x[..., j, :] = x[..., neighbours(rig, j), :].mean(axis=-2)


def _region(faces: np.ndarray, allowed: np.ndarray, seed: int) -> np.ndarray:
    """Vertices reachable from `seed` through faces whose vertices are all
    `allowed`."""
    inside = np.zeros(len(allowed), dtype=bool)
    inside[seed] = True
    usable = faces[allowed[faces].all(axis=1)]
    while True:
        touching = usable[inside[usable].any(axis=1)]
        grown = inside.copy()
        grown[touching.ravel()] = True
        if grown.sum() == inside.sum():
            return np.flatnonzero(inside)
        inside = grown


def _check_rig_shape(rig: Rig, kinds: list[str]) -> None:
    for j, kind in enumerate(kinds):
        if kind == VIRTUAL and not np.isfinite(rig.positions[j]).all():
            if any(kinds[k] == VIRTUAL for k in neighbours(rig, j)):
                raise RigError(f"joint {rig.names[j]!r}: a virtual joint without a position "
                               "needs neighbours that are not virtual")
        if kind == BRANCH and not any(kinds[k] in (SECTION, END) for k in neighbours(rig, j)):
            raise RigError(f"joint {rig.names[j]!r}: a branch joint needs at least one "
                           "neighbour with one parent and at most one child")


def locate_joints(vertices, faces, rig: Rig) -> Skeleton:
    """Find every joint of `rig` on the rest mesh (see the module docstring).

    Raises RigError naming the joint when a marker is out of range or in
    no face, a cutting plane misses the mesh or a tip region cannot be found.
    """
    v = as_float64(vertices, "vertices")
    f = as_int32(faces, "faces")
    check_shape(v, "vertices", (None, 3))
    check_shape(f, "faces", (None, 3))
    if not np.isfinite(v).all():
        raise ValueError("vertices: contains NaN or infinite coordinates")
    if f.size and (f.min() < 0 or f.max() >= len(v)):
        raise ValueError("faces: index out of range")
    rig.check_markers(len(v))
    used = np.zeros(len(v), dtype=bool)
    used[f.ravel()] = True
    for j in np.flatnonzero((rig.markers >= 0) & ~used[np.maximum(rig.markers, 0)]):
        raise RigError(f"joint {rig.names[j]!r}: its marker, vertex {rig.markers[j]}, is in no "
                       "face of the mesh (a hole there?); mark a vertex of the surface")
    kinds = _kinds(rig)
    _check_rig_shape(rig, kinds)

    x = np.where(rig.markers[:, None] >= 0, v[np.maximum(rig.markers, 0)], 0.0)
    for j in np.flatnonzero(rig.virtual):
        if np.isfinite(rig.positions[j]).all():
            x[j] = rig.positions[j]
    _place_derived(x, kinds, rig, x.copy())

    sections: dict[int, CrossSection] = {}
    planes: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    regions: dict[int, np.ndarray] = {}
    for _ in range(ROUNDS):
        for j, kind in enumerate(kinds):
            if kind != SECTION:
                continue
            a, b = neighbours(rig, j)
            normal = x[b] - x[a]
            if np.linalg.norm(normal) == 0:
                raise RigError(f"joint {rig.names[j]!r}: its neighbours "
                               f"{rig.names[a]!r} and {rig.names[b]!r} coincide")
            origin = v[rig.markers[j]]
            cut = plane_sections(v, f, origin, normal)
            if not cut:
                raise RigError(f"joint {rig.names[j]!r}: the plane through marker "
                               f"{rig.markers[j]} across the limb misses the mesh; move the "
                               "marker onto the limb")
            sections[j] = nearest_section(cut, v, origin)
            planes[j] = (origin, normal / np.linalg.norm(normal))
            x[j] = sections[j].centroid(v)
        for j, kind in enumerate(kinds):
            if kind == END:
                regions[j] = _tip_region(v, f, rig, kinds, planes, x, j)
                x[j] = v[regions[j]].mean(axis=0)
        _place_derived(x, kinds, rig, x.copy())
    _check_bones_inside(v, f, rig, kinds, x)
    return Skeleton(rig, kinds, sections, planes, regions, x)


def _check_bones_inside(v: np.ndarray, f: np.ndarray, rig: Rig, kinds: list[str],
                        x: np.ndarray) -> None:
    """Raise RigError when bones run outside the mesh for most of their
    length: the joint they share has its marker on another limb (a left
    wrist's marker on the right wrist puts the joint there, and both of its
    bones cross the gap between the legs). Bones at virtual joints, whose
    positions the rig gives, are not judged."""
    bones = [(int(a), b) for b, a in enumerate(rig.parents)
             if a >= 0 and VIRTUAL not in (kinds[a], kinds[b])]
    if not bones:
        return
    t = np.linspace(0.15, 0.85, BONE_SAMPLES)[None, :, None]
    a = x[[a for a, _ in bones]][:, None]
    b = x[[b for _, b in bones]][:, None]
    inside = winding_numbers(v, f, (a + t * (b - a)).reshape(-1, 3)) > 0.5
    outside = (~inside).reshape(len(bones), -1).mean(axis=1) > BONE_OUTSIDE
    if not outside.any():
        return
    blamed = np.zeros(len(rig), dtype=int)
    for (a, b), out in zip(bones, outside):
        if out:
            blamed[[a, b]] += 1
    # The joint with the most stray bones; of equals, the one with a marker, deepest first.
    j = max(range(len(rig)), key=lambda k: (blamed[k], rig.markers[k] >= 0, k))
    stray = [rig.names[a if b == j else b] for (a, b), out in zip(bones, outside)
             if out and j in (a, b)]
    raise RigError(f"joint {rig.names[j]!r}: its bone{'s' if len(stray) > 1 else ''} to "
                   f"{' and '.join(repr(s) for s in stray)} run{'' if len(stray) > 1 else 's'} "
                   f"outside the mesh: its marker (vertex {rig.markers[j]}) seems to be on "
                   "another limb; move it onto the same limb as its neighbours' markers")


def _tip_region(v, f, rig, kinds, planes, x, j) -> np.ndarray:
    """The vertices of end joint j's tip: beyond its neighbour's cutting
    plane (its parent's, or its one child's where the end is the root of a
    chain; where the neighbour has none, the plane halfway from the
    neighbour to the marker), connected to the marker."""
    neighbour = neighbours(rig, j)[0]
    marker = int(rig.markers[j])
    if marker < 0:
        raise RigError(f"joint {rig.names[j]!r}: an end joint needs a marker at its tip")
    if kinds[neighbour] == SECTION:
        origin, normal = planes[neighbour]
        normal = normal if normal @ (v[marker] - origin) >= 0 else -normal
    else:
        origin = 0.5 * (x[neighbour] + v[marker])
        normal = v[marker] - x[neighbour]
    allowed = (v - origin) @ normal > 0
    if not allowed[marker]:
        raise RigError(f"joint {rig.names[j]!r}: its marker (vertex {marker}) is not beyond "
                       f"the cross-section of {rig.names[neighbour]!r}; mark the tip's vertex")
    return _region(f, allowed, marker)
