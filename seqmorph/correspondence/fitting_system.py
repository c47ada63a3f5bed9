"""The normal equations of the template fitting's least squares (xparam
step 2) in one pattern for every round, so that its factorization is
analysed once and then only refactored (CholeskyFactor.refactor).

A round's least-squares matrix A stacks the mesh's Laplacian L (keep the
detail), rows pulling single vertices to points (each fitted vertex to
its closest target point, the markers onto theirs) and rows pulling a
barycentric point of a fitted triangle to a point (each target vertex to
its closest fitted point). A^T A is L^T L, which couples vertices up to
two rings apart, plus terms on the diagonal and between a triangle's
corners, which L^T L couples already: so every round's A^T A lies in
L^T L's pattern. It is given as one list of triplets whose duplicates are
summed: L^T L's, one per vertex on the diagonal, six per triangle (the
upper half of its corners' 3 x 3 block); each round only their values
change.
"""
from __future__ import annotations

import numpy as np

from ..geometry.sparse import CholeskyFactor, SparseRows
from ..geometry.triangles import scatter_add

__all__ = ["FittingSystem"]

# a triangle's corner pairs (a, b), a <= b: the upper half of its 3 x 3 block
_PAIRS = np.array([[0, 0], [1, 1], [2, 2], [0, 1], [0, 2], [1, 2]])


class FittingSystem:
    """The triplets (rows, cols: int32, row <= col) of every round's A^T A
    for the Laplacian triplets (rows, cols, values) with right-hand side
    `detail` (n, 3) of a mesh of `faces` (m, 3) and n vertices, and each
    round's values and A^T b (see the module docstring)."""

    def __init__(self, laplacian: tuple[np.ndarray, np.ndarray, np.ndarray],
                 detail: np.ndarray, faces: np.ndarray):
        n = len(detail)
        lap_rows, lap_cols, lap_values = laplacian
        gram_rows, gram_cols, self._gram, _ = SparseRows((lap_rows, lap_cols, lap_values,
                                                          (n, n))).gram()
        a, b = faces[:, _PAIRS[:, 0]], faces[:, _PAIRS[:, 1]]
        diagonal = np.arange(n, dtype=np.int32)
        self.rows = np.concatenate([gram_rows, diagonal, np.minimum(a, b).ravel()]).astype(np.int32)
        self.cols = np.concatenate([gram_cols, diagonal, np.maximum(a, b).ravel()]).astype(np.int32)
        self.vertex_count, self.faces = n, faces
        # a triangle with a repeated corner: that pair lands on the diagonal, twice over
        self._pair_scale = np.where((a == b) & (_PAIRS[:, 0] != _PAIRS[:, 1]), 2.0, 1.0)
        self._detail_rhs = scatter_add(lap_cols, lap_values[:, None] * detail[lap_rows], n)
        self._factor = None

    def solve(self, values: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        """The fitted vertices (n, 3) for a round's equations: factored in
        the first round, refactored in the later ones (one pattern)."""
        if self._factor is None:
            n = self.vertex_count
            self._factor = CholeskyFactor.spd((self.rows, self.cols, values, (n, n)),
                                              refactorable=True)
        else:
            self._factor.refactor(values)
        return self._factor.solve(rhs)

    def equations(self, points: list, surface: tuple) -> tuple[np.ndarray, np.ndarray]:
        """(values, one per triplet; right-hand side (n, 3)) of A^T A x =
        A^T b for the Laplacian rows and: `points`, a list of (ids (k,),
        weight, targets (k, 3)) of rows pulling vertices to points;
        `surface`, (faces (k,), barycentric coordinates (k, 3), weight,
        targets (k, 3)) of rows pulling points of the fitted triangles to
        points; each weight one number for all its rows."""
        n = self.vertex_count
        on_diagonal = np.zeros(n)
        rhs = self._detail_rhs.copy()
        for ids, weight, targets in points:
            on_diagonal += np.bincount(ids, minlength=n) * weight ** 2
            rhs += scatter_add(ids, weight ** 2 * targets, n)
        faces, bary, weight, targets = surface
        products = weight ** 2 * bary[:, _PAIRS[:, 0]] * bary[:, _PAIRS[:, 1]]
        slots = (faces[:, None] * len(_PAIRS) + np.arange(len(_PAIRS))).ravel()
        on_faces = np.bincount(slots, (products * self._pair_scale[faces]).ravel(),
                               len(self.faces) * len(_PAIRS))
        rhs += scatter_add(self.faces[faces].ravel(), np.repeat(targets, 3, axis=0) *
                           (weight ** 2 * bary.ravel())[:, None], n)
        return np.concatenate([self._gram, on_diagonal, on_faces]), rhs
