"""Folds of the compatible mesh undone region by region in the target's
parameter disks (the paper's S1 tool, Sec. 3.3, used here as a repair).

Fitting leaves triangles folded over where two shapes differ most (a cat's
chin on a lion's mane, toes on paws). Each region of the target (an end
cap, a tube between two cross-sections, a branch region), its smaller
boundary loops closed by fans, is laid in the unit disk by mean value
parameterization: a plane where a fold is a triangle of negative area. The
compatible vertices that landed in the region are carried into the disk
through their target triangles; the corners of folded triangles and two
rings around them are placed afresh, the rest held, the set growing while
folds remain; then they are carried back onto the target. Two placements
are tried: the mean of the neighbours (Tutte's embedding, which cannot fold
inside a convex ring) and the mean value combination weighted by the
source's own shape (which keeps folded detail of the source, such as a
lion's mane strands, from being crushed); the one that removes more folds
is kept, and only when no more of the region's target vertices are left
uncovered. Vertices of triangles that leave the region, and the rig's
markers, are held. Measured (bench/bench_xparam.py), flipped triangles
went 5.4 -> 2.2 % for cat -> lion, 7.3 -> 4.6 % for horse -> lion and
9.7 -> 6.0 % for lion -> cat, for 230-290 ms.
"""
from __future__ import annotations

import dataclasses
import functools

import numpy as np

from .errors import MeshError
from .kernels import ClosestPoints, TriangleTree, connected_components
from .parameterization import (boundary_edges, disk_parameterization, mean_value_weights,
                               place_by_weights)
from .segmentation import segment
from .triangles import barycentric, face_normals

__all__ = ["unfold", "flipped_against"]

ROUNDS = 4           # times the set of placed vertices may grow
RINGS_PER_ROUND = 2  # by this many rings around the folds (as good as 1 x 8, 25 % faster)


def _signed_areas(uv: np.ndarray, faces: np.ndarray) -> np.ndarray:
    a, b, c = uv[faces[:, 0]], uv[faces[:, 1]], uv[faces[:, 2]]
    return (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]


@dataclasses.dataclass
class _Lifted:
    """The compatible vertices that landed in one target region, carried
    into its parameter disk: uv (n, 2) (0 outside), `fixed` (n,) bool, the
    compatible triangles wholly inside (k, 3), their edges both ways, and
    the disk itself (plane positions, 3-D vertices and faces of the region
    with its holes closed, and a tree over it)."""

    uv: np.ndarray
    fixed: np.ndarray
    faces: np.ndarray
    both: np.ndarray
    disk: np.ndarray
    disk_vertices: np.ndarray
    disk_faces: np.ndarray
    disk_tree: TriangleTree  # the disk in the plane z = 0, to find where a uv lies


def _lift(landed: ClosestPoints, faces: np.ndarray, edges: np.ndarray, held: np.ndarray,
          target_vertices: np.ndarray, region_faces: np.ndarray,
          region_face_ids: np.ndarray) -> _Lifted | None:
    """None when the region cannot be laid in a disk (a handle, a torn
    boundary): it is left as fitted."""
    corners, local = np.unique(region_faces, return_inverse=True)
    local = local.reshape(-1, 3).astype(np.int32)
    try:
        disk, closed_vertices, closed_faces = disk_parameterization(target_vertices[corners],
                                                                    local)
    except MeshError:
        return None
    in_region = np.full(max(int(region_face_ids.max()), int(landed.face.max())) + 1, -1)
    in_region[region_face_ids] = np.arange(len(region_face_ids))
    region_face = in_region[landed.face]
    inside = region_face >= 0
    whole = inside[faces].all(axis=1)
    fixed = held | ~inside
    fixed[faces[~whole].ravel()] = True
    both = np.concatenate([edges, edges[:, ::-1]])
    uv = np.zeros((len(landed.points), 2))
    ids = np.flatnonzero(inside)
    weights = barycentric(landed.points[ids], target_vertices[corners][local[region_face[ids]]])
    uv[ids] = np.einsum("ij,ijk->ik", weights, disk[local[region_face[ids]]])
    plane = TriangleTree(np.column_stack([disk, np.zeros(len(disk))]), closed_faces)
    return _Lifted(uv, fixed, faces[whole], both[inside[both].all(axis=1)], disk, closed_vertices,
                   closed_faces, plane)


def _untangle(lifted: _Lifted, place) -> tuple[np.ndarray, np.ndarray] | None:
    """Vertex ids and their new 3-D positions (off the target where they fell
    into a closed hole), or None when nothing folded could move. `place(uv,
    placed)` re-places the `placed` vertices with the others held."""
    uv = lifted.uv
    placed = np.zeros(len(uv), dtype=bool)
    for _ in range(ROUNDS):
        folded = _signed_areas(uv, lifted.faces) <= 0
        if not folded.any():
            break
        placed[lifted.faces[folded].ravel()] = True
        for _ in range(RINGS_PER_ROUND):
            ring = placed.copy()
            ring[lifted.both[placed[lifted.both[:, 0]], 1]] = True
            placed = ring
        placed &= ~lifted.fixed
        if not placed.any():
            break
        uv = place(uv, placed)
    if not placed.any():
        return None
    moved = np.flatnonzero(placed)
    found = lifted.disk_tree.closest_points(np.column_stack([uv[moved], np.zeros(len(moved))]))
    weights = barycentric(found.points[:, :2], lifted.disk[lifted.disk_faces[found.face]])
    corners = lifted.disk_vertices[lifted.disk_faces[found.face]]
    return moved, np.einsum("ij,ijk->ik", weights, corners)


def _disk_like(faces: np.ndarray, rounds: int = 10) -> np.ndarray:
    """Which of a region's faces (m, 3) to parameterize: the region without
    the faces at pinch vertices (where it touches itself, so its boundary
    would pass a vertex twice), then its largest connected piece."""
    keep = np.ones(len(faces), dtype=bool)
    for _ in range(rounds):
        starts, count = np.unique(boundary_edges(faces[keep])[:, 0], return_counts=True)
        pinch = starts[count > 1]
        if pinch.size == 0:
            break
        keep &= ~np.isin(faces, pinch).any(axis=1)
    if not keep.any():
        return keep
    kept = np.flatnonzero(keep)
    piece = connected_components(int(faces.max()) + 1,
                                 np.concatenate([faces[kept][:, [0, 1]], faces[kept][:, [1, 2]]]))
    label = piece[faces[kept, 0]]
    keep[:] = False
    keep[kept[label == np.bincount(label).argmax()]] = True
    return keep


def flipped_against(vertices: np.ndarray, faces: np.ndarray, target_tree: TriangleTree,
                    target_normals: np.ndarray) -> np.ndarray:
    """Which triangles (m,) face against the target's normal at the point
    of the target nearest their centre."""
    under = target_tree.closest_points(vertices[faces].mean(axis=1))
    return np.einsum("ij,ij->i", face_normals(vertices, faces), target_normals[under.face]) < 0


def _uncovered(vertices: np.ndarray, faces: np.ndarray, points: np.ndarray,
               reach: float) -> int:
    """How many `points` lie farther than `reach` from the triangles."""
    return int((TriangleTree(vertices, faces).closest_points(points).distance > reach).sum())


def _judge(out: ClosestPoints, faces: np.ndarray, moved: np.ndarray, positions: np.ndarray,
           flipped: np.ndarray, in_region: np.ndarray, region_points: np.ndarray,
           target_tree: TriangleTree, target_normals: np.ndarray, reach: float):
    """(folds removed, moved, their new closest points, the triangles around
    them, which of those still face against the target) for re-placed
    vertices, or None when they remove no fold or leave more of the
    region's target points uncovered. Coverage is compared on the
    triangles that landed in the region (`in_region`: per target face) or
    touch a moved vertex."""
    back = target_tree.closest_points(positions, out.face[moved])
    candidate = out.points.copy()
    candidate[moved] = back.points
    near = np.flatnonzero(np.isin(faces, moved).any(axis=1))
    now = flipped_against(candidate, faces[near], target_tree, target_normals)
    gain = int(flipped[near].sum() - now.sum())
    landed_here = in_region[out.face]
    landed_here[moved] = True
    around = faces[landed_here[faces].any(axis=1)]
    if gain <= 0 or (_uncovered(candidate, around, region_points, reach) >
                     _uncovered(out.points, around, region_points, reach)):
        return None
    return gain, moved, back, near, now


def unfold(landed: ClosestPoints, faces: np.ndarray, edges: np.ndarray, held: np.ndarray,
           source_vertices: np.ndarray, target, target_tree: TriangleTree,
           reach: float) -> ClosestPoints:
    """The compatible mesh (its projection onto the target, `landed`; its
    faces and edges (e, 2); the source rest mesh's vertices, whose shape
    weights one of the placements) with its folds undone in every region
    of `target` (a Binding), smallest first; `held` (n,) bool: vertices
    that must not move; `reach`: how far a target vertex may lie from the
    compatible surface and still count as covered."""
    out = ClosestPoints(landed.points.copy(), landed.face.copy(), landed.distance.copy())
    target_normals = face_normals(target.vertices, target.faces)
    flipped = flipped_against(out.points, faces, target_tree, target_normals)
    labels = segment(target.skeleton, target.vertices, target.faces).labels
    face_label = np.where((labels[target.faces] == labels[target.faces[:, :1]]).all(axis=1),
                          labels[target.faces[:, 0]], -1)
    for label in np.argsort(np.bincount(labels)):
        if not flipped[(face_label[out.face[faces]] == label).any(axis=1)].any():
            continue  # nothing folded landed here
        region = np.flatnonzero(labels == label)
        patch = np.flatnonzero(face_label == label)
        patch = patch[_disk_like(target.faces[patch])] if len(patch) else patch
        if len(patch) == 0:
            continue
        lifted = _lift(out, faces, edges, held, target.vertices, target.faces[patch], patch)
        if lifted is None:
            continue
        # Two ways to re-place: uniform weights (Tutte) suit most regions;
        # the source's own mean value weights keep folded detail of the
        # source (a lion's mane strands) from being crushed. The better kept.
        best = None
        uniform = (lifted.both[:, 0], lifted.both[:, 1], np.ones(len(lifted.both)))
        for rows, cols, weights in (uniform, mean_value_weights(source_vertices, lifted.faces)):
            place = functools.partial(place_by_weights, rows=rows, cols=cols, weights=weights)
            try:
                result = _untangle(lifted, place)
            except MeshError:
                continue  # a piece of the mesh with nothing held around it: no unique placing
            if result is None:
                continue
            judged = _judge(out, faces, *result, flipped, face_label == label,
                            target.vertices[region], target_tree, target_normals, reach)
            if judged is not None and (best is None or judged[0] > best[0]):
                best = judged
                if not best[4].any():
                    break  # nothing left folded there: no need for the other way
        if best is not None:
            _, moved, back, near, now = best
            out.points[moved], out.face[moved], out.distance[moved] = back
            flipped[near] = now
    return out
