"""The skeleton-driven cage (DESIGN.md step 3, paper Sec. 3.2 and [CF14]).

Every joint that is not a branch gets a ring of RING_SIZE cage vertices in
the plane of its cross-section, at the directions cos(a) v + sin(a) w of its
partition frame (a = 0, 45, ... degrees; a = 0, 90, 180, 270 are the four
partition points), far enough out that the ring encloses the mesh there.
Consecutive rings of a limb are joined by a tube of quads; an end joint's
ring is closed by a pyramid whose apex lies beyond the tip; a branch joint's
neighbouring rings are joined by their convex hull, the rings themselves
left open.

Connectivity: tubes and caps depend on the joint tree only. A branch region
is triangulated from the hull of a normalized configuration (each opening
ring placed at unit distance along its bone, at a fixed radius, nearly
coplanar facets merged and triangulated by vertex index), which depends on
the tree and on the rough directions of the bones at the branch only: two
characters of one kind (quadrupeds with the standard joints) get identical
faces, and `check_compatible` says which branch differs otherwise.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .errors import MeshError, RigError
from .frames import joint_axes, partition_frames
from .hull import hull_polygons
from .kernels import winding_numbers
from .skeleton import BRANCH, END, Skeleton, neighbours
from .standard import CANONICAL_UP, canonical_positions

__all__ = ["Cage", "build_cage", "check_compatible", "RING_SIZE"]

RING_SIZE = 8
RING_ANGLES = np.arange(RING_SIZE) * 2 * np.pi / RING_SIZE  # in the (v, w) plane
MARGIN = 1.12          # rings sit this much outside the mesh
OPENING_RADIUS = 0.3   # ring radius in the normalized branch configuration
INFLATE_ROUNDS = 30
INFLATE_STEP = 1.08


@dataclasses.dataclass
class Cage:
    """vertices (c, 3), faces (m, 3) int32 outward; joint (c,) int32: the
    joint each vertex is attached to; rings: joint -> its ring's vertex
    indices (partition points at 0, 2, 4, 6); apex: end joint -> vertex;
    branch_faces: branch joint -> the faces of its region."""

    vertices: np.ndarray
    faces: np.ndarray
    joint: np.ndarray
    rings: dict[int, np.ndarray]
    apex: dict[int, int]
    branch_faces: dict[int, np.ndarray]


def _ring_axes(skeleton: Skeleton) -> np.ndarray:
    """The normal of each joint's ring: its cutting plane's normal for a
    section joint (parent to child), the bone direction otherwise."""
    axes = joint_axes(skeleton.rest, skeleton.rig)
    for j, (_, normal) in skeleton.planes.items():
        axes[j] = normal
    return axes


def _ring_radii(points: np.ndarray, centre: np.ndarray, frame: np.ndarray) -> np.ndarray:
    """Radii (RING_SIZE,) of a ring around `centre` in the (v, w) plane of
    `frame` whose polygon contains the points' projections, with MARGIN."""
    p = (points - centre) @ frame[1:].T  # (k, 2) in (v, w)
    directions = np.stack([np.cos(RING_ANGLES), np.sin(RING_ANGLES)], axis=1)
    support = np.maximum((p @ directions.T).max(axis=0), 0.0)
    radii = np.maximum(support, 0.35 * support.max())
    # Scale until every point is inside the polygon: in the sector between
    # directions k and k+1, p = a d_k + b d_k+1 is inside when a/r_k + b/r_k+1 <= 1.
    sector = np.floor(np.mod(np.arctan2(p[:, 1], p[:, 0]), 2 * np.pi) /
                      (2 * np.pi / RING_SIZE)).astype(int) % RING_SIZE
    d0, d1 = directions[sector], directions[(sector + 1) % RING_SIZE]
    det = d0[:, 0] * d1[:, 1] - d0[:, 1] * d1[:, 0]
    a = (p[:, 0] * d1[:, 1] - p[:, 1] * d1[:, 0]) / det
    b = (d0[:, 0] * p[:, 1] - d0[:, 1] * p[:, 0]) / det
    scale = max(1.0, float((a / radii[sector] + b / radii[(sector + 1) % RING_SIZE]).max()))
    return radii * scale * MARGIN


def _sizing_points(skeleton: Skeleton, vertices: np.ndarray, j: int) -> np.ndarray:
    """Mesh points a joint's ring must enclose: its cross-section, for an
    end joint its tip region, for a virtual joint the mesh vertices nearer
    than half its shortest bone (at least its 32 nearest)."""
    if j in skeleton.sections:
        return skeleton.sections[j].points(vertices)
    if j in skeleton.regions:
        return vertices[skeleton.regions[j]]
    x = skeleton.rest
    reach = 0.5 * min(np.linalg.norm(x[k] - x[j]) for k in neighbours(skeleton.rig, j))
    distance = np.linalg.norm(vertices - x[j], axis=1)
    near = distance < reach
    return vertices[near] if near.sum() >= 32 else vertices[np.argsort(distance)[:32]]


def _tube(a: np.ndarray, b: np.ndarray) -> list[list[int]]:
    """Outward triangles joining ring a to ring b (both counter-clockwise
    about the direction from a to b)."""
    faces = []
    for k in range(RING_SIZE):
        k1 = (k + 1) % RING_SIZE
        faces += [[a[k], a[k1], b[k1]], [a[k], b[k1], b[k]]]
    return faces


def _ring_directions(frame: np.ndarray) -> np.ndarray:
    """Unit directions (RING_SIZE, 3) of a ring's vertices in its frame."""
    return np.cos(RING_ANGLES)[:, None] * frame[1] + np.sin(RING_ANGLES)[:, None] * frame[2]


def _layout_pose(skeleton: Skeleton, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Joint positions and partition frames that branch layouts are built
    from: the canonical pose of a standard skeleton when the rig is one
    (so every mesh with that tree gets the same cage faces), else the rest
    pose of this mesh."""
    rig = skeleton.rig
    canonical = canonical_positions(rig.names, rig.parents)
    if canonical is None:
        return skeleton.rest, frames
    axes = joint_axes(canonical, rig)
    for j in skeleton.planes:
        a, b = neighbours(rig, j)
        axes[j] = canonical[b] - canonical[a]
    return canonical, partition_frames(axes, rig, up=CANONICAL_UP)


def _branch(rig, j: int, rings: dict, positions: np.ndarray,
            frames: np.ndarray) -> list[list[int]]:
    """Triangles of branch j's region: the convex hull of its neighbours'
    rings in a normalized configuration of the layout pose (`positions`,
    `frames`), the rings themselves left open."""
    around = neighbours(rig, j)
    for k in around:
        if k not in rings:
            raise RigError(f"joint {rig.names[j]!r}: branch joints {rig.names[j]!r} and "
                           f"{rig.names[k]!r} are neighbours; insert a joint between them")
    ids = np.concatenate([rings[k] for k in around])
    normalized = []
    for k in around:
        towards = positions[k] - positions[j]
        normalized.append(towards / np.linalg.norm(towards)
                          + OPENING_RADIUS * _ring_directions(frames[k]))
    try:
        polygons = hull_polygons(np.vstack(normalized))
    except ValueError:
        raise MeshError(f"joint {rig.names[j]!r}: the bones at this branch are too close "
                        "to one plane to build a cage around it") from None
    openings = [set(range(i * RING_SIZE, (i + 1) * RING_SIZE)) for i in range(len(around))]
    faces = []
    for polygon in polygons:
        if set(polygon) in openings:
            continue
        if any(set(polygon) < opening for opening in openings):
            raise MeshError(f"joint {rig.names[j]!r}: the cage rings at this branch overlap; "
                            "move the markers of its neighbours further from it")
        start = polygon.index(min(polygon))  # fan from the lowest index: deterministic
        polygon = polygon[start:] + polygon[:start]
        faces += [[ids[polygon[0]], ids[polygon[i]], ids[polygon[i + 1]]]
                  for i in range(1, len(polygon) - 1)]
    return faces


def build_cage(skeleton: Skeleton, vertices, faces) -> Cage:
    """The skeleton-driven cage of the rest mesh (vertices, faces) located
    by `skeleton`; rings are pushed outwards until (nearly) every mesh
    vertex is inside."""
    rig = skeleton.rig
    root = int(np.flatnonzero(rig.parents < 0)[0])
    if skeleton.kinds[root] != BRANCH:
        raise RigError(f"joint {rig.names[root]!r}: the root of a rig needs three or more "
                       "neighbours (pelvis: spine, hips, tail); re-root the rig there")
    v = np.asarray(vertices, dtype=np.float64)
    axes = _ring_axes(skeleton)
    frames = partition_frames(axes, rig)

    cage_vertices, joint, rings, apex = [], [], {}, {}
    for j, kind in enumerate(skeleton.kinds):
        if kind == BRANCH:
            continue
        centre = skeleton.rest[j]
        radii = _ring_radii(_sizing_points(skeleton, v, j), centre, frames[j])
        directions = _ring_directions(frames[j])
        rings[j] = np.arange(len(cage_vertices), len(cage_vertices) + RING_SIZE)
        cage_vertices += list(centre + radii[:, None] * directions)
        joint += [j] * RING_SIZE
        if kind == END:
            reach = (v[skeleton.regions[j]] - centre) @ axes[j]
            apex[j] = len(cage_vertices)
            cage_vertices.append(centre + axes[j] * max(reach.max(), 0.0) * MARGIN
                                 + axes[j] * 0.1 * radii.max())
            joint.append(j)

    cage_faces = []
    for j, parent in enumerate(rig.parents):
        if parent >= 0 and j in rings and int(parent) in rings:
            cage_faces += _tube(rings[int(parent)], rings[j])
        if j in apex:
            ring = rings[j]
            cage_faces += [[ring[k], ring[(k + 1) % RING_SIZE], apex[j]] for k in range(RING_SIZE)]
    branch_faces = {}
    layout_positions, layout_frames = _layout_pose(skeleton, frames)
    for j, kind in enumerate(skeleton.kinds):
        if kind == BRANCH:
            branch = _branch(rig, j, rings, layout_positions, layout_frames)
            branch_faces[j] = np.array(branch, dtype=np.int32)
            cage_faces += branch
    cage = Cage(np.array(cage_vertices), np.array(cage_faces, dtype=np.int32),
                np.array(joint, dtype=np.int32), rings, apex, branch_faces)
    _inflate(cage, skeleton.rest[cage.joint], v)
    return cage


def _inflate(cage: Cage, centres: np.ndarray, vertices: np.ndarray) -> None:
    """Push out the cage vertices nearest to mesh vertices left outside.
    Pushing cage vertices away from their joints grows the cage where it is
    too tight, so after the first pass only the mesh vertices still outside
    are tested again (the tests check the whole mesh)."""
    outside = vertices[winding_numbers(cage.vertices, cage.faces, vertices) < 0.5]
    for _ in range(INFLATE_ROUNDS):
        if len(outside) <= 0.0005 * len(vertices):
            return
        gaps = np.linalg.norm(outside[:, None] - cage.vertices[None], axis=2)
        nearest = np.unique(np.argsort(gaps, axis=1)[:, :3])
        cage.vertices[nearest] = (centres[nearest] +
                                  INFLATE_STEP * (cage.vertices[nearest] - centres[nearest]))
        outside = outside[winding_numbers(cage.vertices, cage.faces, outside) < 0.5]


def check_compatible(a: Cage, b: Cage, rig) -> None:
    """Raise MeshError when two cages built for rigs with the same joint
    tree differ in connectivity, naming the branch joint whose faces differ."""
    if a.faces.shape == b.faces.shape and np.array_equal(a.faces, b.faces):
        return
    for j in a.branch_faces:
        if not np.array_equal(a.branch_faces[j], b.branch_faces.get(j)):
            raise MeshError(f"joint {rig.names[j]!r}: the cages differ around this branch (the "
                            "bones leave it in different directions in the two rest meshes)")
    raise MeshError("the cages differ in connectivity")
