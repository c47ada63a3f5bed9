"""Sparse factorisations against dense numpy solves on random problems."""
import threading

import numpy as np
import pytest

import seqmorph


def random_sparse(rng, rows, cols, density):
    mask = rng.uniform(size=(rows, cols)) < density
    return np.where(mask, rng.normal(size=(rows, cols)), 0.0)


def as_triplets(dense):
    r, c = np.nonzero(dense)
    return (r, c, dense[r, c], dense.shape)


@pytest.mark.parametrize("n", [1, 10, 200])
def test_spd_solve_matches_dense(rng, n):
    b = random_sparse(rng, n, n, 0.05)
    a = b.T @ b + np.eye(n)
    rhs = rng.normal(size=(n, 3))
    factor = seqmorph.CholeskyFactor.spd(a)
    np.testing.assert_allclose(factor.solve(rhs), np.linalg.solve(a, rhs), atol=1e-9)
    np.testing.assert_allclose(factor.solve(rhs[:, 0]), np.linalg.solve(a, rhs[:, 0]), atol=1e-9)


def test_least_squares_matches_dense_normal_equations(rng):
    a = random_sparse(rng, 300, 80, 0.05) + np.eye(300, 80)
    rhs = rng.normal(size=(300, 4))
    for reg in (0.0, 0.25):
        factor = seqmorph.CholeskyFactor.least_squares(as_triplets(a), regularization=reg)
        expected = np.linalg.solve(a.T @ a + reg * np.eye(80), a.T @ rhs)
        np.testing.assert_allclose(factor.solve(rhs), expected, atol=1e-9)
    plain = seqmorph.CholeskyFactor.least_squares(a)
    np.testing.assert_allclose(plain.solve(rhs), np.linalg.lstsq(a, rhs, rcond=None)[0], atol=1e-9)


def test_least_squares_in_another_factors_order_is_exact(rng):
    # `like` lends only its fill-reducing order: a matrix of the same
    # pattern and one of another (more entries, other rows) both solve
    # exactly; a factor of another width or kind is refused
    a = random_sparse(rng, 300, 80, 0.05) + np.eye(300, 80)
    first = seqmorph.CholeskyFactor.least_squares(a)
    for b in (2.0 * a, a + random_sparse(rng, 300, 80, 0.05)):
        rhs = rng.normal(size=(300, 3))
        factor = seqmorph.CholeskyFactor.least_squares(as_triplets(b), 0.1, like=first)
        expected = np.linalg.solve(b.T @ b + 0.1 * np.eye(80), b.T @ rhs)
        np.testing.assert_allclose(factor.solve(rhs), expected, atol=1e-9)
    with pytest.raises(ValueError, match="like: a factor of 80 unknowns for 79 columns"):
        seqmorph.CholeskyFactor.least_squares(a[:, :79], like=first)
    with pytest.raises(TypeError, match="like: expected a CholeskyFactor"):
        seqmorph.CholeskyFactor.least_squares(a, like=seqmorph.LUFactor(np.eye(80)))
    with pytest.raises(TypeError, match="like: expected a factor from cholesky_factor"):
        seqmorph._core.cholesky_factor([0], [0], [1.0], 1, 1, True, 0.0, object())


def test_lu_solve_matches_dense(rng):
    n = 150
    a = random_sparse(rng, n, n, 0.05) + 4 * np.eye(n)
    assert not np.allclose(a, a.T)
    rhs = rng.normal(size=(n, 2))
    np.testing.assert_allclose(seqmorph.LUFactor(a).solve(rhs), np.linalg.solve(a, rhs), atol=1e-10)


def test_duplicates_are_summed_and_scipy_matrices_accepted(rng):
    scipy_sparse = pytest.importorskip("scipy.sparse")
    rows, cols = np.array([0, 1, 1, 0, 2]), np.array([0, 1, 1, 0, 2])
    values = np.array([1.0, 2.0, 3.0, 1.0, 4.0])
    factor = seqmorph.CholeskyFactor.spd((rows, cols, values, (3, 3)))
    np.testing.assert_allclose(factor.solve(np.ones(3)), [0.5, 0.2, 0.25])
    a = scipy_sparse.random(60, 60, density=0.1, random_state=1) + 3 * scipy_sparse.eye(60)
    rhs = rng.normal(size=60)
    np.testing.assert_allclose(seqmorph.LUFactor(a.tocsr()).solve(rhs),
                               np.linalg.solve(a.toarray(), rhs), atol=1e-10)


def test_triplets_in_any_order_with_duplicates_spread_give_the_matrix_they_sum_to(rng):
    # The triplets are sorted into columns by two counting sorts (by row,
    # then by column): shuffled, each entry split in three parts far apart
    # in the list (of _spd_triplets, which gives each upper entry twice),
    # and with ignored lower entries among them, they stand for the same
    # matrix, for an SPD factor, its refactorization and a least squares
    # factor (whose matrix is sorted transposed).
    n = 90
    rows, cols, dense = _spd_triplets(rng, n, 0.05)
    upper = rows <= cols
    parts = np.array([0.25, 0.5, 0.25])
    order = rng.permutation(3 * len(rows))
    r, c = np.tile(rows, 3)[order], np.tile(cols, 3)[order]
    share = np.repeat(parts, len(rows))[order]

    def values_of(matrix):
        return np.where(np.tile(upper, 3)[order], share * matrix[r, c] / 2, np.nan)  # given twice

    b = rng.normal(size=(n, 2))
    with pytest.raises(ValueError):  # the lower entries' NaN is checked, not ignored
        seqmorph.CholeskyFactor.spd((r, c, values_of(dense), (n, n)))

    def junk(matrix):  # the lower entries' values, which are ignored
        return np.nan_to_num(values_of(matrix), nan=1e6)

    factor = seqmorph.CholeskyFactor.spd((r, c, junk(dense), (n, n)), refactorable=True)
    np.testing.assert_allclose(factor.solve(b), np.linalg.solve(dense, b), atol=1e-10)
    other = dense + np.diag(rng.uniform(1.0, 2.0, n))
    factor.refactor(junk(other))
    np.testing.assert_allclose(factor.solve(b), np.linalg.solve(other, b), atol=1e-10)
    a = random_sparse(rng, 200, 60, 0.05) + np.eye(200, 60)
    ar, ac = np.nonzero(a)
    order = rng.permutation(2 * len(ar))
    halves = (np.tile(ar, 2)[order], np.tile(ac, 2)[order], np.tile(a[ar, ac] / 2, 2)[order])
    rhs = rng.normal(size=(200, 2))
    np.testing.assert_allclose(
        seqmorph.CholeskyFactor.least_squares((*halves, a.shape)).solve(rhs),
        np.linalg.solve(a.T @ a, a.T @ rhs), atol=1e-9)


@pytest.mark.parametrize("kind", ["cholesky", "lu"])
def test_concurrent_solves_on_one_factor(rng, kind):
    # an LU factor this small is KLU's, whose solves take turns in its workspace
    n = 400
    b = random_sparse(rng, n, n, 0.02)
    factor = (seqmorph.CholeskyFactor.spd(b.T @ b + np.eye(n)) if kind == "cholesky" else
              seqmorph.LUFactor(b + 4 * np.eye(n)))
    rhs = [rng.normal(size=(n, 3)) for _ in range(8)]
    expected = [factor.solve(r) for r in rhs]
    results = [[] for _ in range(8)]

    def work(i):
        results[i] = [factor.solve(rhs[i]) for _ in range(20)]

    threads = [threading.Thread(target=work, args=(i,)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for got, want in zip(results, expected):
        assert len(got) == 20
        for each in got:
            np.testing.assert_array_equal(each, want)


def test_failures_raise_clear_errors():
    with pytest.raises(seqmorph.SolverError, match="not positive definite"):
        seqmorph.CholeskyFactor.spd(np.diag([1.0, -2.0, 3.0]))
    with pytest.raises(seqmorph.SolverError, match="singular"):
        seqmorph.LUFactor(np.array([[1.0, 2.0], [2.0, 4.0]]))
    with pytest.raises(ValueError, match=r"rows/cols: index out of range \(entry 1\)"):
        seqmorph.LUFactor(([0, 5], [0, 1], [1.0, 1.0], (2, 2)))
    with pytest.raises(ValueError, match=r"values: value is NaN or infinite \(entry 0\)"):
        seqmorph.CholeskyFactor.spd(([0], [0], [np.nan], (1, 1)))
    with pytest.raises(ValueError, match="must be square"):
        seqmorph.LUFactor(np.ones((2, 3)))
    with pytest.raises(ValueError, match="an SPD matrix must be square"):
        seqmorph.CholeskyFactor.spd(np.ones((2, 3)))
    factor = seqmorph.CholeskyFactor.least_squares(np.eye(4, 2))
    with pytest.raises(ValueError, match="b: dimension 0 must be 4"):
        factor.solve(np.ones(2))
    with pytest.raises(seqmorph.MeshError, match="b: value is NaN"):
        factor.solve(np.array([1.0, np.nan, 0.0, 0.0]))
    with pytest.raises(TypeError, match="factor: expected a factor"):
        seqmorph._core.factor_solve(object(), np.ones((2, 1)), np.ones((2, 1)))


def test_sparse_rows_times_matches_dense(rng):
    from seqmorph.geometry.sparse import SparseRows
    dense = random_sparse(rng, 40, 25, 0.2)
    dense[3] = 0.0                                  # an empty row
    r, c, v, shape = as_triplets(dense)
    # duplicates summed: each entry given as two halves
    rows = SparseRows((np.concatenate([r, r]), np.concatenate([c, c]),
                       np.concatenate([v, v]) / 2, shape))
    x = rng.normal(size=(25, 7))
    assert np.allclose(rows.times(x), dense @ x)


def test_sparse_rows_refuse_bad_input():
    from seqmorph.geometry.sparse import SparseRows
    rows = SparseRows(np.eye(3))
    with pytest.raises(ValueError, match="x: dimension 0 must be 3"):
        rows.times(np.ones((2, 1)))
    with pytest.raises(seqmorph.MeshError, match=r"x: value is NaN or infinite \(row 1\)"):
        rows.times(np.array([[0.0], [np.inf], [1.0]]))
    core = seqmorph._core
    x, out = np.ones((3, 1)), np.empty((3, 1))
    starts = np.array([0, 1, 2, 3], np.int32)
    with pytest.raises(ValueError, match=r"cols: index out of range \(entry 2\)"):
        core.rows_times(starts, np.array([0, 1, 3], np.int32), np.ones(3), 3, x, out)
    with pytest.raises(ValueError, match=r"starts: .*\(entry 1\)"):
        core.rows_times(np.array([0, 2, 1, 3], np.int32), np.zeros(3, np.int32), np.ones(3), 3,
                        x, out)
    with pytest.raises(ValueError, match="the last start must be the number of entries"):
        core.rows_times(starts, np.zeros(2, np.int32), np.ones(2), 3, x, out)
    with pytest.raises(ValueError, match="col_count: must be from 1 to"):
        core.rows_times(starts, np.zeros(3, np.int32), np.ones(3), 0, x, out)
    with pytest.raises(ValueError, match="col_count: must be from 1 to"):
        core.rows_gram_count(starts, np.zeros(3, np.int32), np.ones(3), 2 ** 31)
    with pytest.raises(ValueError, match=r"values: value is NaN or infinite \(entry 0\)"):
        core.rows_times(starts, np.zeros(3, np.int32), np.array([np.nan, 1, 1]), 3, x, out)


def _spd_triplets(rng, n, density):
    """An SPD matrix's triplets with lower-triangle entries (ignored) and
    duplicates (summed) among them, and the dense matrix they stand for."""
    b = random_sparse(rng, n, n, density)
    dense = b.T @ b + np.eye(n)
    r, c = np.nonzero(np.triu(dense))
    halves = (np.concatenate([r, r]), np.concatenate([c, c]))
    lower_r, lower_c = np.nonzero(np.tril(dense, -1))
    rows = np.concatenate([halves[0], lower_r])
    cols = np.concatenate([halves[1], lower_c])
    return rows, cols, dense


def test_refactor_answers_as_a_fresh_factor_of_the_new_values(rng):
    n = 120
    rows, cols, dense = _spd_triplets(rng, n, 0.03)
    upper = rows <= cols

    def values_of(matrix):
        # every upper entry given as two halves; the lower entries are junk, which is ignored
        return np.where(upper, matrix[rows, cols] / 2, 1e6)

    factor = seqmorph.CholeskyFactor.spd((rows, cols, values_of(dense), (n, n)), refactorable=True)
    b = rng.normal(size=(n, 3))
    np.testing.assert_allclose(factor.solve(b), np.linalg.solve(dense, b), atol=1e-10)
    # the same pattern, other values: heavier diagonal, the off-diagonal scaled
    other = 0.5 * dense + np.diag(rng.uniform(1.0, 3.0, n))
    factor.refactor(values_of(other))
    np.testing.assert_allclose(factor.solve(b), np.linalg.solve(other, b), atol=1e-10)
    fresh = seqmorph.CholeskyFactor.spd((rows, cols, values_of(other), (n, n)))
    np.testing.assert_allclose(factor.solve(b), fresh.solve(b), atol=1e-13)


def test_refactor_refuses_bad_values_and_a_failed_one_stops_solves(rng):
    n = 30
    rows, cols, dense = _spd_triplets(rng, n, 0.1)
    values = dense[rows, cols] / np.where(rows <= cols, 2.0, 1.0)
    factor = seqmorph.CholeskyFactor.spd((rows, cols, values, (n, n)), refactorable=True)
    b = rng.normal(size=n)
    expected = factor.solve(b)
    with pytest.raises(ValueError, match=f"values: expected {len(values)}"):
        factor.refactor(values[:-1])
    bad = values.copy()
    bad[3] = np.nan
    with pytest.raises(ValueError, match="values: value is NaN"):
        factor.refactor(bad)
    np.testing.assert_array_equal(factor.solve(b), expected)  # refused: the factor is kept
    with pytest.raises(seqmorph.SolverError, match="not positive definite"):
        factor.refactor(-values)
    with pytest.raises(seqmorph.SolverError, match="not positive definite"):
        factor.solve(b)
    factor.refactor(values)
    np.testing.assert_allclose(factor.solve(b), expected, atol=1e-12)
    squares = seqmorph.CholeskyFactor.least_squares(np.eye(4, 2))
    kept_no_pattern = seqmorph.CholeskyFactor.spd((rows, cols, values, (n, n)))
    for unable in (squares, kept_no_pattern):
        with pytest.raises(ValueError, match="only a factor made by CholeskyFactor.spd"):
            unable.refactor(values)
    with pytest.raises(ValueError, match="only a refactorable SPD factor"):
        seqmorph._core.cholesky_refactor(kept_no_pattern._capsule, values)
    with pytest.raises(TypeError, match="factor: expected a factor"):
        seqmorph._core.cholesky_refactor(object(), np.ones(2))


def test_sparse_rows_gram_is_the_upper_triangle_of_a_transpose_a(rng):
    from seqmorph.geometry.sparse import SparseRows
    dense = random_sparse(rng, 60, 30, 0.15)
    dense[5] = 0.0       # an empty row
    dense[:, 7] = 0.0    # an empty column: its row of A^T A is empty
    r, c, v, shape = as_triplets(dense)
    rows, cols, values, gram_shape = SparseRows((np.concatenate([r, r]), np.concatenate([c, c]),
                                                 np.concatenate([v, v]) / 2, shape)).gram()
    assert gram_shape == (30, 30)
    assert (rows <= cols).all()
    order = np.lexsort((cols, rows))
    np.testing.assert_array_equal(order, np.arange(len(rows)))  # by row, columns ascending
    got = np.zeros((30, 30))
    got[rows, cols] = values
    want = np.triu(dense.T @ dense)
    np.testing.assert_allclose(got, want, atol=1e-12)
    assert len(rows) == np.count_nonzero(want)   # no entry twice, none missing
    assert not rows[rows == 7].size


def test_sparse_rows_gram_refuses_bad_input():
    core = seqmorph._core
    starts = np.array([0, 1, 2, 3], np.int32)
    with pytest.raises(ValueError, match=r"cols: index out of range \(entry 2\)"):
        core.rows_gram_count(starts, np.array([0, 1, 3], np.int32), np.ones(3), 3)
    with pytest.raises(ValueError, match=r"values: value is NaN or infinite \(entry 1\)"):
        core.rows_gram_count(starts, np.arange(3, dtype=np.int32), np.array([1, np.nan, 1]), 3)
    cols, values = np.arange(3, dtype=np.int32), np.ones(3)
    assert core.rows_gram_count(starts, cols, values, 3) == 3
    out = np.empty(4, np.int32)
    with pytest.raises(ValueError, match="out_cols: not as many entries"):
        core.rows_gram(starts, cols, values, 3, out, np.empty(2, np.int32), np.empty(2))
    with pytest.raises(ValueError, match="out_starts: dimension 0 must be 4"):
        core.rows_gram(starts, cols, values, 3, out[:3], np.empty(3, np.int32), np.empty(3))


def test_solves_while_another_thread_refactors_answer_for_one_matrix_or_the_other(rng):
    n = 300
    rows, cols, dense = _spd_triplets(rng, n, 0.03)
    values = dense[rows, cols] / np.where(rows <= cols, 2.0, 1.0)
    factor = seqmorph.CholeskyFactor.spd((rows, cols, values, (n, n)), refactorable=True)
    b = rng.normal(size=(n, 2))
    answers = [np.linalg.solve(dense, b), np.linalg.solve(2.0 * dense, b)]
    wrong = []

    def solve_often():
        for _ in range(40):
            got = factor.solve(b)
            if not any(np.allclose(got, answer, atol=1e-8) for answer in answers):
                wrong.append(got)

    threads = [threading.Thread(target=solve_often) for _ in range(3)]
    for t in threads:
        t.start()
    for k in range(40):
        factor.refactor(values * (2.0 if k % 2 == 0 else 1.0))
    for t in threads:
        t.join()
    assert not wrong
