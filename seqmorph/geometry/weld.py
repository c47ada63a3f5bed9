"""Coincident vertices welded into one, as glTF and FBX importers do not:
they give every triangle corner (or every UV seam) a vertex of its own, so
the mesh falls apart into separate triangles that no cross-section can go
round. The binding works on the welded mesh and gives results back in the
input's own vertex order and count (seqmorph.cage.binding)."""
from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["Weld", "weld"]

TOLERANCE = 1e-7  # vertices closer than this (of the bounding-box diagonal) are one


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


def weld(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, Weld]:
    """(welded vertices (k, 3), welded faces (m', 3) int32, Weld): vertices
    within TOLERANCE of the diagonal merged (the first of each group keeps
    its position), faces renumbered, and faces that collapse (two corners
    welded together) dropped. A mesh without coincident vertices comes back
    as it is."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    step = TOLERANCE * max(float(np.linalg.norm(np.ptp(v, axis=0))), 1e-300)
    keys = np.round((v - v.min(axis=0)) / step).astype(np.int64)
    _, first, index = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    index = index.ravel()
    if len(first) == len(v):
        return v, f.astype(np.int32), Weld(np.arange(len(v)), len(v))
    # Number welded vertices in the order of their first input vertex.
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    index = rank[index]
    welded_faces = index[f]
    whole = ((welded_faces[:, 0] != welded_faces[:, 1]) & (welded_faces[:, 1] != welded_faces[:, 2])
             & (welded_faces[:, 2] != welded_faces[:, 0]))
    return v[np.sort(first)], welded_faces[whole].astype(np.int32), Weld(index, len(first))
