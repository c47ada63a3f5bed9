"""Folds of the compatible mesh undone region by region in the target's
parameter disks (the paper's S1 tool, Sec. 3.3, used here as a repair).

Fitting leaves triangles folded over where two shapes differ most (a cat's
chin on a lion's mane, toes on paws). Each region of the target (an end
cap, a tube between two cross-sections, a branch region), its smaller
boundary loops closed by fans, is laid in the unit disk by mean value
parameterization: a plane where a fold is a triangle of negative area. The
compatible vertices that landed in the region are carried into the disk
through their target triangles; the corners of folded triangles and one
ring around them are placed afresh at the mean of their neighbours, the
rest held (Tutte's embedding, which cannot fold inside a convex ring), the
set growing while folds remain; then they are carried back onto the
target. Vertices of triangles that leave the region, and the rig's
markers, are held. A region's new positions are kept only when fewer
triangles face against the target and no more of its target vertices are
left uncovered. Measured (bench/bench_xparam.py), flipped triangles went
5.4 -> 2.3 % for cat -> lion, 7.3 -> 4.6 % for horse -> lion and 9.7 ->
8.4 % for lion -> cat (whose source, the lion's mane, is folded itself).
"""
from __future__ import annotations

import numpy as np

from .errors import MeshError
from .kernels import ClosestPoints, TriangleTree, connected_components
from .parameterization import disk_parameterization
from .segmentation import segment
from .sparse import CholeskyFactor
from .triangles import barycentric, face_normals

__all__ = ["unfold", "flipped_against"]

ROUNDS = 8  # times the set of placed vertices may grow by one ring


def _signed_areas(uv: np.ndarray, faces: np.ndarray) -> np.ndarray:
    a, b, c = uv[faces[:, 0]], uv[faces[:, 1]], uv[faces[:, 2]]
    return (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]


def _tutte(uv: np.ndarray, placed: np.ndarray, both: np.ndarray) -> np.ndarray:
    """uv with every `placed` vertex at the mean of its neighbours (along
    the edges `both`, each once in either direction), the others held: one
    SPD solve. Uniform weights: mean value weights from the landed points
    blow up where projection put two vertices on one spot."""
    ids = np.flatnonzero(placed)
    local = np.full(len(uv), -1)
    local[ids] = np.arange(len(ids))
    both = both[placed[both[:, 0]]]
    degree = np.bincount(local[both[:, 0]], minlength=len(ids)).astype(np.float64)
    among = placed[both[:, 1]]
    upper = among & (local[both[:, 0]] < local[both[:, 1]])
    matrix = (np.concatenate([np.arange(len(ids)), local[both[upper, 0]]]),
              np.concatenate([np.arange(len(ids)), local[both[upper, 1]]]),
              np.concatenate([degree, -np.ones(upper.sum())]), (len(ids), len(ids)))
    held = both[~among]
    rhs = np.stack([np.bincount(local[held[:, 0]], uv[held[:, 1], axis], minlength=len(ids))
                    for axis in range(2)], axis=1)
    out = uv.copy()
    out[ids] = CholeskyFactor.spd(matrix).solve(rhs)
    return out


def _unfold_region(landed: ClosestPoints, faces: np.ndarray, edges: np.ndarray, held: np.ndarray,
                target_vertices: np.ndarray, cap_faces: np.ndarray,
                target_face_ids: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Vertex ids and their new 3-D positions (off the target where they fell
    into a filled hole), or None when nothing in this cap is folded."""
    corners, local = np.unique(cap_faces, return_inverse=True)
    local = local.reshape(-1, 3).astype(np.int32)
    try:
        disk, closed_vertices, closed_faces = disk_parameterization(target_vertices[corners],
                                                                    local)
    except MeshError:
        return None  # not a disk (a handle, a torn boundary): left as fitted
    in_cap = np.full(max(int(target_face_ids.max()) + 1, int(landed.face.max()) + 1), -1)
    in_cap[target_face_ids] = np.arange(len(target_face_ids))
    cap_face = in_cap[landed.face]
    inside = cap_face >= 0
    whole = inside[faces].all(axis=1)
    fixed = held | ~inside
    fixed[faces[~whole].ravel()] = True
    cap_faces_of_mesh = faces[whole]
    both = np.concatenate([edges, edges[:, ::-1]])
    both = both[inside[both].all(axis=1)]
    uv = np.zeros((len(landed.points), 2))
    ids = np.flatnonzero(inside)
    weights = barycentric(landed.points[ids], target_vertices[corners][local[cap_face[ids]]])
    uv[ids] = np.einsum("ij,ijk->ik", weights, disk[local[cap_face[ids]]])
    placed = np.zeros(len(uv), dtype=bool)
    for _ in range(ROUNDS):
        folded = _signed_areas(uv, cap_faces_of_mesh) <= 0
        if not folded.any():
            break
        placed[cap_faces_of_mesh[folded].ravel()] = True
        ring = placed.copy()
        ring[both[placed[both[:, 0]], 1]] = True
        placed = ring & ~fixed
        if not placed.any():
            break
        uv = _tutte(uv, placed, both)
    if not placed.any():
        return None
    moved = np.flatnonzero(placed)
    plane = TriangleTree(np.column_stack([disk, np.zeros(len(disk))]), closed_faces)
    found = plane.closest_points(np.column_stack([uv[moved], np.zeros(len(moved))]))
    weights = barycentric(found.points[:, :2], disk[closed_faces[found.face]])
    return moved, np.einsum("ij,ijk->ik", weights, closed_vertices[closed_faces[found.face]])


def _disk_like(faces: np.ndarray, rounds: int = 10) -> np.ndarray:
    """Which of a region's faces (m, 3) to parameterize: the region without
    the faces at pinch vertices (where it touches itself, so its boundary
    would pass a vertex twice), then its largest connected piece."""
    keep = np.ones(len(faces), dtype=bool)
    for _ in range(rounds):
        kept = faces[keep]
        directed = np.concatenate([kept[:, [0, 1]], kept[:, [1, 2]], kept[:, [2, 0]]])
        width = int(faces.max()) + 1
        keys = directed[:, 0].astype(np.int64) * width + directed[:, 1]
        boundary = directed[~np.isin(keys, directed[:, 1].astype(np.int64) * width +
                                     directed[:, 0])]
        starts, count = np.unique(boundary[:, 0], return_counts=True)
        pinch = starts[count > 1]
        if pinch.size == 0:
            break
        keep &= ~np.isin(faces, pinch).any(axis=1)
    if not keep.any():
        return keep
    kept = np.flatnonzero(keep)
    piece = connected_components(width, np.concatenate([faces[kept][:, [0, 1]],
                                                        faces[kept][:, [1, 2]]]))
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


def unfold(landed: ClosestPoints, faces: np.ndarray, edges: np.ndarray, held: np.ndarray,
           target, target_tree: TriangleTree, reach: float) -> ClosestPoints:
    """The compatible mesh (its projection onto the target, `landed`; its
    faces and edges (e, 2)) with its folds undone in every region of
    `target` (a Binding), smallest first; `held` (n,) bool: vertices that
    must not move; `reach`: how far a target vertex may lie from the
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
        result = _unfold_region(out, faces, edges, held, target.vertices, target.faces[patch],
                                patch)
        if result is None:
            continue
        moved, positions = result
        back = target_tree.closest_points(positions, out.face[moved])
        candidate = out.points.copy()
        candidate[moved] = back.points
        near = np.flatnonzero(np.isin(faces, moved).any(axis=1))
        now = flipped_against(candidate, faces[near], target_tree, target_normals)
        # coverage is compared on the triangles that landed in or around the region
        landed_here = face_label[out.face] == label
        landed_here[moved] = True
        around = faces[landed_here[faces].any(axis=1)]
        points = target.vertices[region]
        if (now.sum() < flipped[near].sum() and _uncovered(candidate, around, points, reach) <=
                _uncovered(out.points, around, points, reach)):
            out.points[moved], out.face[moved], out.distance[moved] = back
            flipped[near] = now
    return out
