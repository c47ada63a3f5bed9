"""Distances over a mesh's surface, along its edges: how far a vertex is
from a curve on the surface for someone walking on it, which tells apart
two sheets of skin that lie close in space (a leg pressed against the
chest) when one is near the curve and the other is not."""
from __future__ import annotations

import numpy as np

from .triangles import spans

__all__ = ["edge_path_distances"]


def edge_path_distances(vertices: np.ndarray, edges: np.ndarray, seeds: np.ndarray,
                        start: np.ndarray, limit: float) -> np.ndarray:
    """The length (n,) of the shortest path along `edges` (e, 2) to each
    vertex from any of the `seeds` (k,), seed i being `start[i]` away from
    where the paths begin; inf where no path is shorter than `limit`.

    Label-correcting: each round relaxes only the edges leaving the
    vertices the previous round improved, so a band of the mesh near the
    seeds costs in proportion to that band, not to the mesh."""
    v = np.asarray(vertices, dtype=np.float64)
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    distance = np.full(len(v), np.inf)
    seeds = np.asarray(seeds, dtype=np.int64)
    start = np.asarray(start, dtype=np.float64)
    near = start < limit
    np.minimum.at(distance, seeds[near], start[near])
    # Both directions of every edge, grouped by the vertex they leave.
    tail = np.concatenate([e[:, 0], e[:, 1]])
    head = np.concatenate([e[:, 1], e[:, 0]])
    order = np.argsort(tail, kind="stable")
    tail, head = tail[order], head[order]
    length = np.linalg.norm(v[tail] - v[head], axis=1)
    first = np.searchsorted(tail, np.arange(len(v) + 1))
    frontier = np.unique(seeds[near])
    best = np.full(len(v), np.inf)
    while frontier.size:
        out = spans(first, frontier)[1]
        reach = distance[tail[out]] + length[out]
        to = head[out]
        better = (reach < distance[to]) & (reach < limit)
        to, reach = to[better], reach[better]
        np.minimum.at(best, to, reach)
        frontier = np.unique(to)
        distance[frontier] = best[frontier]
        best[frontier] = np.inf
    return distance
