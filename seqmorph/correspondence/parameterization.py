"""Mean value parameterization of disk-like patches (Floater 2003), the
paper's tool for S1 sections (Sec. 3.3): a patch of a triangle mesh laid
flat in the plane with its boundary on a convex polygon, one sparse
non-symmetric solve (KLU, or UMFPACK where large: csrc/sparse_lu.c).

Every interior vertex becomes the mean value combination of its neighbours
(weights (tan(a/2) + tan(b/2)) / |edge|, from the angles a, b beside the
edge at the vertex), so with the boundary on a convex polygon no triangle
folds over (Floater's theorem), and a planar patch whose boundary keeps its
own positions maps to itself.
"""
from __future__ import annotations

import numpy as np

from .. import _core
from .._arrays import as_float64, as_int32, check_shape
from ..errors import ArgumentError, MeshError, SolverError
from ..geometry.triangles import boundary_edges, used_vertices

__all__ = ["boundary_loops", "mean_value_weights", "place_by_weights",
           "mean_value_parameterization", "disk_parameterization"]


def boundary_loops(faces) -> list[np.ndarray]:
    """The boundary loops of a consistently oriented triangle patch, each a
    vertex array in the order of the faces' orientation, longest first.
    Raises MeshError where the boundary is not a set of simple loops."""
    f = as_int32(faces, "faces")
    check_shape(f, "faces", (None, 3))
    boundary = boundary_edges(f)
    # walked in C, from each edge's start not walked yet (in Python, a
    # dictionary walk took 70 us a patch of the unfolding's 100)
    vertices = np.empty(len(boundary), dtype=np.int32)
    ends = np.empty(len(boundary), dtype=np.int32)
    count, fault = _core.boundary_loops(boundary, int(f.max(initial=0)) + 1, vertices, ends)
    if fault == 1:
        raise MeshError("faces: the patch's boundary passes a vertex twice")
    if fault:
        raise MeshError("faces: the patch's boundary is not a set of closed loops")
    loops = np.split(vertices.astype(np.int64), ends[:count - 1]) if count else []
    return sorted(loops, key=len, reverse=True)


def mean_value_weights(vertices: np.ndarray, faces: np.ndarray):
    """(rows, cols, weights): for every face corner, the weights of its two
    neighbours along the face in the mean value combination of the corner
    (Floater's (tan(a/2) + tan(b/2)) / |edge|, summed over an edge's faces
    when the triplets are summed); in C (in numpy, 0.3 ms a patch of the
    unfolding)."""
    v, f = as_float64(vertices, "vertices"), as_int32(faces, "faces")
    check_shape(v, "vertices", (None, 3))
    check_shape(f, "faces", (None, 3))
    rows, cols = np.empty(6 * len(f), dtype=np.int32), np.empty(6 * len(f), dtype=np.int32)
    weights = np.empty(6 * len(f))
    _core.mean_value_weights(v, f, rows, cols, weights)
    return rows, cols, weights


def place_by_weights(uv: np.ndarray, placed: np.ndarray, rows: np.ndarray, cols: np.ndarray,
                     weights: np.ndarray, symmetric: bool = False) -> np.ndarray:
    """uv (n, 2) with every `placed` vertex i at the weighted mean of its
    neighbours j over the directed edges (rows i, cols j, positive weights,
    duplicates summed), the other vertices held where they are: one sparse
    solve, in C without the GIL (csrc/placement.c). With the held vertices
    on a convex polygon around the placed ones, no triangle folds (Tutte,
    Floater). `symmetric`: the weights are the same both ways along every
    edge (uniform ones, say), so the system is symmetric positive definite
    and CHOLMOD solves it (on the unfolding's few hundred vertices 2.5-4x
    faster than UMFPACK, a little faster than KLU). Raises MeshError when a
    part of the placed vertices does not reach a held one."""
    out = as_float64(uv, "uv").copy()
    check_shape(out, "uv", (None, 2))
    mask = np.ascontiguousarray(placed, dtype=bool)
    check_shape(mask, "placed", (len(out),))
    if len(out) == 0:
        return out
    try:
        _core.place_by_weights(out, mask, as_int32(rows, "rows").ravel(),
                               as_int32(cols, "cols").ravel(),
                               as_float64(weights, "weights").ravel(), bool(symmetric))
    except SolverError as error:
        raise MeshError("faces: the patch has degenerate triangles that leave its mean value "
                        "combinations undefined") from error
    return out


def mean_value_parameterization(vertices, faces, boundary, boundary_uv) -> np.ndarray:
    """Plane positions (n, 2) of the patch (vertices (n, 3), faces (m, 3))
    with the vertices `boundary` (b,) held at `boundary_uv` (b, 2) and every
    other vertex at the mean value combination of its neighbours (vertices
    in no face at (0, 0)). Raises MeshError when a part of the patch is not
    connected to the boundary."""
    v = as_float64(vertices, "vertices")
    f = as_int32(faces, "faces")
    check_shape(v, "vertices", (None, 3))
    check_shape(f, "faces", (None, 3))
    held = as_int32(boundary, "boundary")
    held_uv = as_float64(boundary_uv, "boundary_uv")
    check_shape(held_uv, "boundary_uv", (len(held), 2))
    n = len(v)
    # ArgumentError, not MeshError: the unfolding takes a MeshError from
    # the solve for a piece with nothing held, and must not skip these
    if f.size and (f.min() < 0 or f.max() >= n):
        raise ArgumentError("faces: index out of range")
    if held.size == 0 or held.min() < 0 or held.max() >= n:
        raise ArgumentError("boundary: needs vertex indices within the patch")
    for name, array in (("vertices", v), ("boundary_uv", held_uv)):
        if not np.isfinite(array).all():
            raise ArgumentError(f"{name}: contains NaN or infinite values")
    placed = used_vertices(f, n)
    placed[held] = False
    uv = np.zeros((n, 2))
    uv[held] = held_uv
    return place_by_weights(uv, placed, *mean_value_weights(v, f))


def disk_parameterization(vertices, faces, loops: list[np.ndarray] | None = None):
    """A patch with one outer boundary (its longest loop) and perhaps holes,
    laid in the unit disk: the outer loop on the circle by arc length, each
    hole closed by a fan to a new vertex at its centre. Returns (uv (n', 2),
    vertices (n', 3), faces (m', 3)) of the closed-up patch; its first n
    vertices and m faces are the given ones. loops: the patch's
    boundary_loops, where the caller has them already."""
    v = as_float64(vertices, "vertices")
    f = as_int32(faces, "faces")
    if loops is None:
        loops = boundary_loops(f)
    if not loops:
        raise MeshError("faces: the patch is closed; a disk needs a boundary")
    extra_vertices, extra_faces = [v], [f]
    count = len(v)
    for hole in loops[1:]:
        extra_vertices.append(v[hole].mean(axis=0, keepdims=True))
        extra_faces.append(np.column_stack([hole, np.full(len(hole), count),
                                            np.roll(hole, -1)]).astype(np.int32))
        count += 1
    closed_v, closed_f = np.concatenate(extra_vertices), np.concatenate(extra_faces)
    outer = loops[0]
    step = np.linalg.norm(v[np.roll(outer, -1)] - v[outer], axis=1)
    angle = 2 * np.pi * np.concatenate([[0.0], np.cumsum(step)[:-1]]) / step.sum()
    # The outer loop runs with the faces' orientation, counter-clockwise seen
    # from the side the normals face: so it goes counter-clockwise round the
    # circle, and every face keeps a positive area in the plane.
    circle = np.column_stack([np.cos(angle), np.sin(angle)])
    return (mean_value_parameterization(closed_v, closed_f, outer, circle), closed_v, closed_f)
