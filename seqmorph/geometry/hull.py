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
    # normal, turned outward), in the order of the triples; a set's key is
    # its row of bits as one opaque value (np.unique over rows sorts
    # columns one by one).
    supporting = np.flatnonzero(below | above)
    on = np.abs(distance[supporting]) <= tolerance                        # (k, n)
    bits = np.ascontiguousarray(np.packbits(on, axis=1))
    _, first = np.unique(bits.view(f"V{bits.shape[1]}").ravel(), return_index=True)
    first = np.sort(first)
    on, t = on[first], supporting[first]
    outward = np.where(below[t, None], normal[t], -normal[t])
    # Keep maximal facets only (a subset is the same plane seen through
    # fewer points): facet i lies within j when all its points are j's.
    count = on.astype(np.int64)
    within = (count @ count.T) == count.sum(axis=1)[:, None]
    np.fill_diagonal(within, False)
    maximal = ~within.any(axis=1)
    # Every facet's points (ascending) counter-clockwise seen from outside,
    # all facets at once: by their angle about the facet's centre, from its
    # first point.
    facet, ids = np.nonzero(on[maximal])
    starts = np.flatnonzero(np.diff(facet, prepend=-1))
    sizes = np.diff(np.append(starts, len(facet)))
    p = points[ids] - (np.add.reduceat(points[ids], starts, axis=0) / sizes[:, None])[facet]
    e1 = p[starts] / np.linalg.norm(p[starts], axis=1)[:, None]
    e2 = np.cross(outward[maximal], e1)
    angle = np.arctan2(np.einsum("ij,ij->i", p, e2[facet]), np.einsum("ij,ij->i", p, e1[facet]))
    ordered = ids[np.lexsort((angle, facet))]
    following = np.roll(ordered, -1)
    following[starts + sizes - 1] = ordered[starts]
    # A valid hull uses every polygon edge exactly once in each direction.
    step, back = ordered * len(points) + following, following * len(points) + ordered
    if len(np.unique(step)) != len(step) or not np.isin(back, step).all():
        return None
    # each from its lowest index, so that a fan from its first vertex is
    # the same whatever rounding chose as the first angle
    return [np.roll(polygon, -int(np.argmin(polygon))).tolist()
            for polygon in np.split(ordered, starts[1:])]


def hull_polygons(points, tolerance: float = 0.02,
                  required: list[set[int]] = ()) -> list[list[int]]:
    """Facets of the convex hull of `points` (n, 3) as vertex-index polygons,
    counter-clockwise seen from outside, each from its lowest index. Points
    within `tolerance` of a facet's plane belong to it; the tolerance is
    lowered until the facets close up and each `required` index set is a
    facet of its own (not merged into a larger one). Raises ValueError when
    the points are (nearly) flat or a required set is no facet. Results are
    remembered: every mesh of a standard skeleton asks for the same hulls."""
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
