"""Distances over a mesh's surface, along its edges: how far a vertex is
from a curve on the surface for someone walking on it, which tells apart
two sheets of skin that lie close in space (a leg pressed against the
chest) when one is near the curve and the other is not."""
from __future__ import annotations

import numpy as np

from .. import _core
from .._arrays import as_float64, as_int32, check_shape
from ..errors import ArgumentError

__all__ = ["edge_path_distances"]


def edge_path_distances(vertices: np.ndarray, edges: np.ndarray, seeds: np.ndarray,
                        start: np.ndarray, limit: float) -> np.ndarray:
    """The length (n,) of the shortest path along `edges` (e, 2) to each
    vertex from any of the `seeds` (k,), seed i being `start[i]` away from
    where the paths begin; inf where no path is shorter than `limit`.

    Dijkstra's algorithm in C (csrc/surface_distance.c), over the band of
    the mesh nearer the seeds than `limit` only: the cost follows that
    band, not the mesh."""
    v = as_float64(vertices, "vertices")
    check_shape(v, "vertices", (None, 3))
    e = as_int32(np.asarray(edges).reshape(-1, 2), "edges")
    s = as_int32(np.asarray(seeds).ravel(), "seeds")
    begin = as_float64(np.asarray(start).ravel(), "start")
    check_shape(begin, "start", (len(s),))
    if s.size and (s.min() < 0 or s.max() >= len(v)):
        raise ArgumentError("seeds: vertex index out of range")
    distance = np.empty(len(v))
    if len(v):
        _core.edge_path_distances(v, e, s, begin, float(limit), distance)
    return distance
