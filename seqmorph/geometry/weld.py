"""Coincident vertices welded into one, as glTF and FBX importers do not:
they give every triangle corner (or every UV seam) a vertex of its own, so
the mesh falls apart into separate triangles that no cross-section can go
round. The binding works on the welded mesh and gives results back in the
input's own vertex order and count (seqmorph.cage.binding)."""
from __future__ import annotations

import dataclasses

import numpy as np

from .kernels import connected_components
from .triangles import ranges

__all__ = ["Weld", "weld"]

TOLERANCE = 1e-7  # vertices closer than this (of the bounding-box diagonal) are one
PAIRS_PER_POINT = 8  # pairs compared per vertex, past which piles of copies are merged first
_ACROSS = np.array([0.3572, 0.5291, 0.7697]) / np.linalg.norm([0.3572, 0.5291, 0.7697])


@dataclasses.dataclass
class Weld:
    """index (n,): each input vertex's welded vertex; count: how many
    welded vertices there are."""

    index: np.ndarray
    count: int

    @property
    def identity(self) -> bool:
        """Nothing was welded."""
        return self.count == len(self.index)

    def merge(self, values: np.ndarray) -> np.ndarray:
        """Per welded vertex the mean of its input vertices' values, for
        values (..., n, 3) -> (..., count, 3)."""
        values = np.asarray(values, dtype=np.float64)
        if self.identity:
            return values
        order = np.argsort(self.index, kind="stable")
        starts = np.searchsorted(self.index[order], np.arange(self.count))
        sums = np.add.reduceat(values[..., order, :], starts, axis=-2)
        return sums / np.bincount(self.index, minlength=self.count)[:, None]

    def spread(self, values: np.ndarray) -> np.ndarray:
        """Welded values (..., count, k) given back to every input vertex:
        (..., n, k)."""
        return values if self.identity else values[..., self.index, :]


def _close_pairs(points: np.ndarray, tolerance: float) -> np.ndarray | None:
    """Pairs (k, 2) of points within `tolerance` of each other, or None
    when there would be more than PAIRS_PER_POINT per point to compare (a
    pile of copies at one place). Sorted along a direction no mesh lines up
    with, each point is compared with those that follow it within the
    tolerance along it: its own copies, rarely another."""
    n = len(points)
    along = points @ _ACROSS
    order = np.argsort(along, kind="stable")
    following = np.searchsorted(along[order], along[order] + tolerance, side="right")
    following -= np.arange(n) + 1
    if following.sum() > PAIRS_PER_POINT * n:
        return None
    i = order[np.repeat(np.arange(n), following)]
    j = order[ranges(np.arange(n) + 1, following)]
    close = np.linalg.norm(points[i] - points[j], axis=1) <= tolerance
    return np.column_stack([i[close], j[close]])


def weld(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, Weld]:
    """(welded vertices (k, 3), welded faces (m', 3) int32, Weld): vertices
    within TOLERANCE of the diagonal of one another, or through a chain of
    such, merged (the first of each group keeps its position), faces
    renumbered, and faces that collapse (two corners welded together)
    dropped. A mesh without coincident vertices comes back as it is.
    (Rounding to a grid of the tolerance missed copies a rounding error
    apart on either side of a grid line.)"""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    n = len(v)
    tolerance = TOLERANCE * max(float(np.linalg.norm(np.ptp(v, axis=0))), 1e-300)
    pairs = _close_pairs(v, tolerance)
    if pairs is None:
        # piles of exact copies (unused vertices at the origin) merged
        # first; a pile of near ones rounded to the tolerance's grid
        _, first, exact = np.unique(v, axis=0, return_index=True, return_inverse=True)
        exact = exact.ravel()
        between = _close_pairs(v[first], tolerance)
        if between is None:
            keys = np.round((v[first] - v.min(axis=0)) / tolerance).astype(np.int64)
            _, head, cell = np.unique(keys, axis=0, return_index=True, return_inverse=True)
            between = np.column_stack([np.arange(len(first)), head[cell.ravel()]])
        pairs = np.concatenate([np.column_stack([np.arange(n), first[exact]]), first[between]])
    if not len(pairs):
        return v, f.astype(np.int32), Weld(np.arange(n), n)
    # numbered in the order of each group's first input vertex, which keeps its place
    index = connected_components(n, pairs)
    _, kept = np.unique(index, return_index=True)
    if len(kept) == n:
        return v, f.astype(np.int32), Weld(np.arange(n), n)
    welded_faces = index[f]
    whole = ((welded_faces[:, 0] != welded_faces[:, 1]) & (welded_faces[:, 1] != welded_faces[:, 2])
             & (welded_faces[:, 2] != welded_faces[:, 0]))
    return v[kept], welded_faces[whole].astype(np.int32), Weld(index.astype(np.int64), len(kept))
