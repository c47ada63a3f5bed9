"""Convex hulls of small point sets as polygons, with nearly coplanar
facets merged so that two similar point sets get the same polygons (and,
triangulated by vertex index, the same triangles)."""
from __future__ import annotations

import functools
import itertools
import math

import numpy as np

from ..errors import ArgumentError

__all__ = ["hull_polygons"]


@functools.lru_cache(maxsize=8)
def _triples(n: int) -> np.ndarray:
    """Every triple of n point indices (t, 3), in lexicographic order (read
    from the iterator straight into the array: a list of tuples first took
    3.8 ms of 37 points' 7,770 triples, 0.8 ms so)."""
    flat = itertools.chain.from_iterable(itertools.combinations(range(n), 3))
    return np.fromiter(flat, dtype=np.int64, count=3 * math.comb(n, 3)).reshape(-1, 3)


def _polygons(points: np.ndarray, tolerance: float) -> list[list[int]] | None:
    triples = _triples(len(points))
    a, b, c = points[triples[:, 0]], points[triples[:, 1]], points[triples[:, 2]]
    normal = np.cross(b - a, c - a)
    length = np.linalg.norm(normal, axis=1)
    keep = length > 1e-12
    normal = normal[keep] / length[keep, None]
    a = a[keep]
    distance = normal @ points.T - np.einsum("tk,tk->t", normal, a)[:, None]  # (t, n)
    below, above = (distance <= tolerance).all(axis=1), (distance >= -tolerance).all(axis=1)
    # Each supporting plane's set of points on it, once (its first triple's
    # normal, turned outward), in the order of the triples.
    supporting = np.flatnonzero(below | above)
    on = np.abs(distance[supporting]) <= tolerance                        # (k, n)
    _, first = np.unique(np.packbits(on, axis=1), axis=0, return_index=True)
    first = np.sort(first)
    on, t = on[first], supporting[first]
    outward = np.where(below[t, None], normal[t], -normal[t])
    # Keep maximal facets only (a subset is the same plane seen through
    # fewer points): facet i lies within j when all its points are j's.
    count = on.astype(np.int64)
    within = (count @ count.T) == count.sum(axis=1)[:, None]
    np.fill_diagonal(within, False)
    maximal = ~within.any(axis=1)
    facets = [(np.flatnonzero(row), direction) for row, direction in
              zip(on[maximal], outward[maximal])]
    polygons = []
    for ids, outward in facets:
        p = points[ids] - points[ids].mean(axis=0)
        e1 = p[0] / np.linalg.norm(p[0])
        e2 = np.cross(outward, e1)
        order = np.argsort(np.arctan2(p @ e2, p @ e1))  # counter-clockwise seen from outside
        polygons.append([int(i) for i in ids[order]])
    # A valid hull uses every polygon edge exactly once in each direction.
    directed = [(p[i], p[(i + 1) % len(p)]) for p in polygons for i in range(len(p))]
    unique = set(directed)
    if len(unique) != len(directed) or any((b, a) not in unique for a, b in directed):
        return None
    return polygons


def hull_polygons(points, tolerance: float = 0.02,
                  required: list[set[int]] = ()) -> list[list[int]]:
    """Facets of the convex hull of `points` (n, 3) as vertex-index polygons,
    counter-clockwise seen from outside. Points within `tolerance` of a
    facet's plane belong to it; the tolerance is lowered until the facets
    close up and each `required` index set is a facet of its own (not merged
    into a larger one). Raises ValueError when the points are (nearly) flat
    or a required set is no facet. Results are remembered: every mesh of a
    standard skeleton asks for the same hulls."""
    p = np.ascontiguousarray(points, dtype=np.float64)
    key = tuple(frozenset(r) for r in required)
    return [list(polygon) for polygon in _hull(p.tobytes(), p.shape, float(tolerance), key)]


@functools.lru_cache(maxsize=64)
def _hull(data: bytes, shape: tuple, tolerance: float, required: tuple) -> tuple:
    p = np.frombuffer(data, dtype=np.float64).reshape(shape)
    scale = np.ptp(p, axis=0).max()
    for factor in (1.0, 0.5, 0.2, 0.05, 0.0):
        polygons = _polygons(p, tolerance * factor * scale + 1e-12 * scale)
        if polygons and all(set(r) in map(set, polygons) for r in required):
            return tuple(tuple(polygon) for polygon in polygons)
    raise ArgumentError("points: no closed convex hull with the required facets "
                        "(the points are flat or degenerate)")
