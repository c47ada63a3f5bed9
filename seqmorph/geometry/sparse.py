"""Sparse matrices: factor once, solve for many right-hand sides; multiply
a fixed matrix with many columns.

:class:`CholeskyFactor` (CHOLMOD) serves symmetric positive definite systems
and regularised least squares (cage fitting, LS-mesh solves);
:class:`LUFactor` (KLU, or UMFPACK where the factorization is large)
serves square non-symmetric systems (mean value parameterization);
:class:`SparseRows` multiplies (the refinement's fixed maps from source
positions to right-hand sides). A matrix is given as a scipy.sparse matrix
(anything with ``tocoo()``), a dense 2-D array, or a ``(rows, cols, values,
shape)`` tuple of triplets whose duplicates are summed.
"""
from __future__ import annotations

import contextlib
import threading

import numpy as np

from ..errors import ArgumentError
from .. import _core
from .._arrays import as_float64, as_int32

__all__ = ["CholeskyFactor", "LUFactor", "SparseRows"]


def _triplets(matrix):
    """(rows int32, cols int32, values float64, (row_count, col_count))."""
    if hasattr(matrix, "tocoo"):
        coo = matrix.tocoo()
        rows, cols, values, shape = coo.row, coo.col, coo.data, coo.shape
    elif isinstance(matrix, tuple) and len(matrix) == 4:
        rows, cols, values, shape = matrix
    else:
        dense = as_float64(matrix, "matrix")
        if dense.ndim != 2:
            raise ArgumentError(f"matrix: expected 2 dimensions, got {dense.ndim}")
        rows, cols = np.nonzero(dense)
        values, shape = dense[rows, cols], dense.shape
    rows, cols = as_int32(rows, "rows"), as_int32(cols, "cols")
    values = as_float64(values, "values")
    if len(shape) != 2:
        raise ArgumentError(f"shape: expected (rows, cols), got {shape}")
    return rows.ravel(), cols.ravel(), values.ravel(), (int(shape[0]), int(shape[1]))


class _Factor:
    """Common solve for a factor held in a capsule of seqmorph._core."""

    _capsule: object
    shape: tuple[int, int]

    def solve(self, b) -> np.ndarray:
        """Solve for `b` of shape (rows,) or (rows, k); returns (n,) or (n, k).

        The GIL is released during the solve, and one factor may be used from
        several threads at once."""
        rhs = as_float64(b, "b")
        vector = rhs.ndim == 1
        if vector:
            rhs = rhs[:, np.newaxis]
        if rhs.ndim != 2:
            raise ArgumentError(f"b: expected 1 or 2 dimensions, got {rhs.ndim}")
        if len(rhs) != self.shape[0]:
            raise ArgumentError(f"b: dimension 0 must be {self.shape[0]}, got {len(rhs)}")
        out = np.empty((self.shape[1], rhs.shape[1]), dtype=np.float64)
        _core.factor_solve(self._capsule, rhs, out)
        return out[:, 0] if vector else out


class _Shared:
    """A lock held by many at once (solves) or by one alone (a
    refactorization, which waits for the solves running, as they wait
    for it)."""

    def __init__(self):
        self._condition = threading.Condition()
        self._holders = 0

    @contextlib.contextmanager
    def shared(self):
        with self._condition:
            self._holders += 1
        try:
            yield
        finally:
            with self._condition:
                self._holders -= 1
                self._condition.notify_all()

    @contextlib.contextmanager
    def alone(self):
        with self._condition:
            self._condition.wait_for(lambda: self._holders == 0)
            yield


class CholeskyFactor(_Factor):
    """A sparse Cholesky factorisation; build with :meth:`spd` or
    :meth:`least_squares`."""

    def __init__(self, capsule, shape, entry_count: int | None = None):
        self._capsule = capsule
        self.shape = shape
        self._entry_count = entry_count  # a refactorable factor's triplets, which refactor takes
        self._lock = _Shared()

    def solve(self, b) -> np.ndarray:
        with self._lock.shared():
            return super().solve(b)

    solve.__doc__ = _Factor.solve.__doc__

    def refactor(self, values) -> None:
        """Factor, in place, the matrix of the triplets this factor was made
        from (CholeskyFactor.spd(..., refactorable=True)) with new `values`,
        one per triplet in their order, the rows and cols kept: for a
        sequence of matrices of one pattern, as the rounds of an iteration,
        the ordering and symbolic analysis are done once. Waits for the
        solves running. Raises SolverError when the new matrix is not
        positive definite, and the factor then refuses to solve until a
        refactorization succeeds."""
        if self._entry_count is None:
            raise ArgumentError("refactor: only a factor made by CholeskyFactor.spd with "
                                "refactorable=True can be refactored")
        v = as_float64(values, "values").ravel()
        if len(v) != self._entry_count:
            raise ArgumentError(f"values: expected {self._entry_count}, one per triplet of the "
                                f"factored matrix, got {len(v)}")
        if not np.isfinite(v).all():
            raise ArgumentError(f"values: value is NaN or infinite (entry "
                                f"{np.flatnonzero(~np.isfinite(v))[0]})")
        with self._lock.alone():
            _core.cholesky_refactor(self._capsule, v)

    @classmethod
    def spd(cls, matrix, refactorable: bool = False) -> "CholeskyFactor":
        """Factor a symmetric positive definite matrix (its upper triangle is
        read). Raises SolverError when it is not positive definite.
        `refactorable`: keep its pattern, so that :meth:`refactor` can
        factor it again with new values for its triplets."""
        rows, cols, values, shape = _triplets(matrix)
        capsule = _core.cholesky_factor(rows, cols, values, shape[0], shape[1], False, 0.0,
                                        refactorable=bool(refactorable))
        return cls(capsule, shape, len(values) if refactorable else None)

    @classmethod
    def least_squares(cls, matrix, regularization: float = 0.0,
                      like: "CholeskyFactor | None" = None) -> "CholeskyFactor":
        """Factor A^T A + regularization * I; :meth:`solve` then minimises
        ||A x - b||^2 + regularization ||x||^2 for b with A's row count.
        `like`: a factor of a matrix with as many columns and (nearly) the
        same pattern, such as the last round's of an iteration, whose
        fill-reducing ordering is taken instead of finding one (most of the
        analysis); the factor is exact whatever the pattern."""
        if not (np.isfinite(regularization) and regularization >= 0):
            raise ArgumentError(f"regularization: must be a finite number >= 0, got "
                                f"{regularization!r}")
        if like is not None and not isinstance(like, CholeskyFactor):
            raise TypeError(f"like: expected a CholeskyFactor, got {type(like).__name__}")
        rows, cols, values, shape = _triplets(matrix)
        capsule = _core.cholesky_factor(rows, cols, values, shape[0], shape[1], True,
                                        float(regularization),
                                        None if like is None else like._capsule)
        return cls(capsule, shape)


class LUFactor(_Factor):
    """A sparse LU factorisation of a square matrix. Raises SolverError when
    the matrix is singular."""

    def __init__(self, matrix):
        rows, cols, values, shape = _triplets(matrix)
        if shape[0] != shape[1]:
            raise ArgumentError(f"matrix: must be square, got shape {shape}")
        self._capsule = _core.lu_factor(rows, cols, values, shape[0])
        self.shape = shape


class SparseRows:
    """A sparse matrix stored by rows, for products with dense blocks of
    many columns (every frame's coordinates side by side), in C, in
    parallel and without the GIL."""

    def __init__(self, matrix):
        rows, cols, values, shape = _triplets(matrix)
        key = rows.astype(np.int64) * shape[1] + cols
        unique, inverse = np.unique(key, return_inverse=True)
        self.values = np.bincount(inverse.ravel(), values, len(unique))
        self.cols = (unique % shape[1]).astype(np.int32)
        self.starts = np.searchsorted(unique // shape[1], np.arange(shape[0] + 1)).astype(np.int32)
        self.shape = shape

    def gram(self) -> tuple:
        """A^T A, this matrix's transpose times itself, as the triplets
        (rows, cols, values, shape) of its upper triangle (row <= col),
        ordered by row, each row's columns ascending: in C, in time that
        grows with the products of each row's entries."""
        args = (self.starts, self.cols, self.values, self.shape[1])
        count = _core.rows_gram_count(*args)
        starts = np.empty(self.shape[1] + 1, dtype=np.int32)
        cols, values = np.empty(count, dtype=np.int32), np.empty(count)
        _core.rows_gram(*args, starts, cols, values)
        rows = np.repeat(np.arange(self.shape[1], dtype=np.int32), np.diff(starts))
        return rows, cols, values, (self.shape[1], self.shape[1])

    def times(self, x) -> np.ndarray:
        """This matrix times x (cols, k) -> (rows, k)."""
        x = as_float64(x, "x")
        out = np.empty((self.shape[0], x.shape[1] if x.ndim == 2 else 0))
        _core.rows_times(self.starts, self.cols, self.values, self.shape[1], x, out)
        return out
