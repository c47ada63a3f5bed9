/* CHOLMOD and LU (KLU, UMFPACK) factorisations against known solutions,
 * an SPD factor refactored with new values; a matrix by rows times a dense
 * block against the same product from triplets, and its Gram matrix; the
 * serial section CHOLMOD's calls run in. */
#include <pthread.h>
#include <stdlib.h>

#include "check.h"
#include "parallel.h"

enum { N = 30 };

/* The 1D Laplacian plus identity: tridiagonal, SPD, given in full. */
static size_t laplacian(int32_t *rows, int32_t *cols, double *vals)
{
    size_t k = 0;
    for (int i = 0; i < N; i++) {
        rows[k] = i, cols[k] = i, vals[k++] = 3.0;
        if (i + 1 < N) {
            rows[k] = i, cols[k] = i + 1, vals[k++] = -1.0;
            rows[k] = i + 1, cols[k] = i, vals[k++] = -1.0;
        }
    }
    return k;
}

/* y = A x for triplets (duplicates summed). */
static void multiply(const sm_triplets *a, const double *x, double *y, size_t k)
{
    for (size_t r = 0; r < a->row_count * k; r++)
        y[r] = 0.0;
    for (size_t e = 0; e < a->entry_count; e++)
        for (size_t c = 0; c < k; c++)
            y[a->rows[e] * k + c] += a->values[e] * x[a->cols[e] * k + c];
}

/* The largest residual of an LU solve, relative to the right-hand side,
 * on a side x side grid's non-symmetric 5-point operator (each neighbour
 * -1 +- 0.3 by direction, 4.5 on the diagonal), two right-hand sides: small
 * grids are KLU's work, large ones UMFPACK's. */
static double grid_lu_residual(int side)
{
    size_t n = (size_t)side * side, most = 5 * n;
    int32_t *rows = malloc(most * sizeof *rows), *cols = malloc(most * sizeof *cols);
    double *vals = malloc(most * sizeof *vals), *x = malloc(4 * n * sizeof *x);
    double *b = x + 2 * n, worst = INFINITY;
    if (!rows || !cols || !vals || !x)
        goto done;
    size_t k = 0;
    for (int i = 0; i < side; i++)
        for (int j = 0; j < side; j++) {
            int32_t at = i * side + j;
            rows[k] = cols[k] = at, vals[k++] = 4.5;
            const int step[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
            for (int d = 0; d < 4; d++) {
                int u = i + step[d][0], v = j + step[d][1];
                if (u >= 0 && u < side && v >= 0 && v < side)
                    rows[k] = at, cols[k] = u * side + v, vals[k++] = d % 2 ? -1.3 : -0.7;
            }
        }
    sm_triplets a = {n, n, k, rows, cols, vals};
    for (size_t r = 0; r < 2 * n; r++)
        b[r] = (double)(r % 7) - 3.0;
    sm_lu *lu = NULL;
    if (sm_lu_factor(&lu, &a) == SM_OK && sm_lu_solve(lu, x, b, 2) == SM_OK) {
        double *again = malloc(2 * n * sizeof *again);
        if (again) {
            multiply(&a, x, again, 2);
            worst = 0.0;
            for (size_t r = 0; r < 2 * n; r++)
                worst = fmax(worst, fabs(again[r] - b[r]) / 3.0);
            free(again);
        }
    }
    sm_lu_free(lu);
done:
    free(rows);
    free(cols);
    free(vals);
    free(x);
    return worst;
}

#ifdef _OPENMP
/* The team a region asking for `wanted` threads gets on this thread. */
static int team_size(int wanted)
{
    int size = 0;
#pragma omp parallel num_threads(wanted)
#pragma omp single
    size = omp_get_num_threads();
    return size;
}

static void *team_of_two(void *size)
{
    *(int *)size = team_size(2);
    return NULL;
}

/* Inside sm_serial_begin/end a region asking for 4 threads runs on 1 (as
 * CHOLMOD's do), while another thread's region keeps its team; after it,
 * and after every factorization and solve, successful or not, the
 * thread's setting is as it was. */
static void test_serial_section(const sm_triplets *a, const double *b)
{
    omp_set_max_active_levels(2); /* a setting of the caller's own, to be kept */
    int before = omp_get_max_active_levels();
    int alone = team_size(2) == 2; /* the machine and OMP_THREAD_LIMIT allow a team */
    int levels = sm_serial_begin();
    CHECK(team_size(4) == 1);
    int other = 0;
    pthread_t thread;
    CHECK(pthread_create(&thread, NULL, team_of_two, &other) == 0);
    pthread_join(thread, NULL);
    CHECK(other == (alone ? 2 : other));
    sm_serial_end(levels);
    CHECK(omp_get_max_active_levels() == before);
    CHECK(team_size(2) == (alone ? 2 : 1));

    sm_cholesky *chol = NULL;
    double got[2 * N], bad[8 * N];
    CHECK(sm_cholesky_factor_spd(&chol, a, 1) == SM_OK);
    CHECK(sm_cholesky_solve(chol, got, b, 2) == SM_OK);
    for (size_t e = 0; e < a->entry_count; e++)
        bad[e] = a->rows[e] == a->cols[e] ? -1.0 : a->values[e];
    CHECK(sm_cholesky_refactor(chol, bad, a->entry_count) == SM_ERR_NOT_POSITIVE_DEFINITE);
    sm_cholesky_free(chol);
    chol = NULL;
    sm_triplets not_positive = {N, N, a->entry_count, a->rows, a->cols, bad};
    CHECK(sm_cholesky_factor_spd(&chol, &not_positive, 0) == SM_ERR_NOT_POSITIVE_DEFINITE);
    CHECK(omp_get_max_active_levels() == before);
}
#endif

int main(void)
{
    int32_t rows[8 * N], cols[8 * N];
    double vals[8 * N], x[2 * N], b[2 * N], got[2 * N];
    unsigned rng = 11;
    for (int i = 0; i < 2 * N; i++)
        x[i] = uniform(&rng, -1.0, 1.0);

    sm_triplets a = {N, N, laplacian(rows, cols, vals), rows, cols, vals};
    multiply(&a, x, b, 2);
    sm_cholesky *chol = NULL;
    CHECK(sm_cholesky_factor_spd(&chol, &a, 1) == SM_OK);
    CHECK(sm_cholesky_solve(chol, got, b, 2) == SM_OK);
    for (int i = 0; i < 2 * N; i++)
        CHECK_CLOSE(got[i], x[i], 1e-12);
#ifdef _OPENMP
    test_serial_section(&a, b);
#endif
    /* Refactored: the same triplets with the diagonal 5 instead of 3. */
    double heavier[8 * N];
    for (size_t e = 0; e < a.entry_count; e++)
        heavier[e] = rows[e] == cols[e] ? 5.0 : vals[e];
    sm_triplets heavy = {N, N, a.entry_count, rows, cols, heavier};
    multiply(&heavy, x, b, 2);
    CHECK(sm_cholesky_refactor(chol, heavier, a.entry_count) == SM_OK);
    CHECK(sm_cholesky_solve(chol, got, b, 2) == SM_OK);
    for (int i = 0; i < 2 * N; i++)
        CHECK_CLOSE(got[i], x[i], 1e-12);
    CHECK(sm_cholesky_refactor(chol, heavier, a.entry_count - 1) == SM_ERR_BAD_COUNT);
    heavier[0] = -50.0; /* no longer positive definite: solving fails until refactored */
    CHECK(sm_cholesky_refactor(chol, heavier, a.entry_count) == SM_ERR_NOT_POSITIVE_DEFINITE);
    CHECK(sm_cholesky_solve(chol, got, b, 2) == SM_ERR_NOT_POSITIVE_DEFINITE);
    heavier[0] = NAN;
    CHECK(sm_cholesky_refactor(chol, heavier, a.entry_count) == SM_ERR_NOT_FINITE);
    heavier[0] = 5.0;
    CHECK(sm_cholesky_refactor(chol, heavier, a.entry_count) == SM_OK);
    CHECK(sm_cholesky_solve(chol, got, b, 2) == SM_OK);
    for (int i = 0; i < 2 * N; i++)
        CHECK_CLOSE(got[i], x[i], 1e-12);
    sm_cholesky_free(chol);

    sm_lu *lu = NULL;
    vals[1] = -2.0; /* no longer symmetric */
    multiply(&a, x, b, 2);
    CHECK(sm_lu_factor(&lu, &a) == SM_OK);
    CHECK(sm_lu_solve(lu, got, b, 2) == SM_OK);
    for (int i = 0; i < 2 * N; i++)
        CHECK_CLOSE(got[i], x[i], 1e-12);
    sm_lu_free(lu);
    /* Rows that must be exchanged (a zero diagonal) and scaled apart by
     * 1e6, a duplicate summed: [[0, 2, 0], [3e6, 0, 1e6], [0, 1, 4]],
     * x = (1, -2, 0.5) by hand. */
    int32_t p_rows[] = {0, 1, 1, 2, 2, 0}, p_cols[] = {1, 0, 2, 1, 2, 1};
    double p_values[] = {1.0, 3e6, 1e6, 1.0, 4.0, 1.0};
    sm_triplets pivoted = {3, 3, 6, p_rows, p_cols, p_values};
    double p_b[] = {-4.0, 3.5e6, 0.0}, p_x[3];
    CHECK(sm_lu_factor(&lu, &pivoted) == SM_OK);
    CHECK(sm_lu_solve(lu, p_x, p_b, 1) == SM_OK);
    CHECK_CLOSE(p_x[0], 1.0, 1e-12);
    CHECK_CLOSE(p_x[1], -2.0, 1e-12);
    CHECK_CLOSE(p_x[2], 0.5, 1e-12);
    sm_lu_free(lu);
    CHECK(grid_lu_residual(20) < 1e-12);
    CHECK(grid_lu_residual(160) < 1e-12);

    /* Least squares with an exact solution: A stacked on itself. */
    vals[1] = -1.0;
    size_t nnz = a.entry_count;
    for (size_t e = 0; e < nnz; e++) {
        rows[nnz + e] = rows[e] + N;
        cols[nnz + e] = cols[e];
        vals[nnz + e] = vals[e];
    }
    sm_triplets tall = {2 * N, N, 2 * nnz, rows, cols, vals};
    double tall_b[4 * N], one_x[N];
    for (int i = 0; i < N; i++)
        one_x[i] = x[i];
    multiply(&tall, one_x, tall_b, 1);
    CHECK(sm_cholesky_factor_least_squares(&chol, &tall, 0.0) == SM_OK);
    CHECK(sm_cholesky_rhs_row_count(chol) == 2 * N && sm_cholesky_unknown_count(chol) == N);
    CHECK(sm_cholesky_solve(chol, got, tall_b, 1) == SM_OK);
    for (int i = 0; i < N; i++)
        CHECK_CLOSE(got[i], x[i], 1e-10);
    CHECK(sm_cholesky_refactor(chol, vals, tall.entry_count) == SM_ERR_SOLVER);
    /* In another factor's order: the same solution, for this matrix and for
     * one of another pattern (the identity scaled by 2); a factor of
     * another unknown count is refused. */
    sm_cholesky *again = NULL;
    CHECK(sm_cholesky_factor_least_squares_like(&again, &tall, 0.0, chol) == SM_OK);
    CHECK(sm_cholesky_solve(again, got, tall_b, 1) == SM_OK);
    for (int i = 0; i < N; i++)
        CHECK_CLOSE(got[i], x[i], 1e-10);
    sm_cholesky_free(again);
    int32_t diagonal[N];
    double twos[N], twice_x[N];
    for (int i = 0; i < N; i++)
        diagonal[i] = i, twos[i] = 2.0, twice_x[i] = 2.0 * x[i];
    sm_triplets scaled_identity = {N, N, N, diagonal, diagonal, twos};
    again = NULL;
    CHECK(sm_cholesky_factor_least_squares_like(&again, &scaled_identity, 0.0, chol) == SM_OK);
    CHECK(sm_cholesky_solve(again, got, twice_x, 1) == SM_OK);
    for (int i = 0; i < N; i++)
        CHECK_CLOSE(got[i], x[i], 1e-12);
    sm_cholesky_free(again);
    sm_triplets narrow = {2 * N, N - 1, 0, rows, cols, vals};
    again = NULL;
    CHECK(sm_cholesky_factor_least_squares_like(&again, &narrow, 0.0, chol) == SM_ERR_BAD_COUNT &&
          again == NULL);
    sm_cholesky_free(chol);

    /* Failures: not positive definite, singular, bad input. */
    a.entry_count = nnz;
    vals[0] = -5.0;
    chol = NULL;
    CHECK(sm_cholesky_factor_spd(&chol, &a, 0) == SM_ERR_NOT_POSITIVE_DEFINITE && chol == NULL);
    sm_triplets zero_row = {N, N, nnz, rows, cols, vals};
    for (size_t e = 0; e < nnz; e++)
        if (rows[e] == 0 || cols[e] == 0)
            vals[e] = 0.0;
    lu = NULL;
    CHECK(sm_lu_factor(&lu, &zero_row) == SM_ERR_SINGULAR && lu == NULL);
    rows[0] = N;
    CHECK(sm_lu_factor(&lu, &zero_row) == SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_cholesky_factor_least_squares(&chol, &tall, -1.0) != SM_OK);

    /* By rows: the Laplacian again, rows in order, two columns at once. */
    rows[0] = 0;
    nnz = laplacian(rows, cols, vals);
    int32_t starts[N + 1] = {0};
    for (size_t e = 0; e < nnz; e++)
        starts[rows[e] + 1]++;
    for (int r = 0; r < N; r++)
        starts[r + 1] += starts[r];
    sm_rows by_rows = {N, N, starts, cols, vals};
    sm_triplets same = {N, N, nnz, rows, cols, vals};
    multiply(&same, x, b, 2);
    CHECK(sm_rows_times(&by_rows, x, 2, got) == SM_OK);
    for (int i = 0; i < 2 * N; i++)
        CHECK_CLOSE(got[i], b[i], 1e-14);
    size_t bad = 0;
    x[7] = NAN;
    CHECK(sm_rows_times(&by_rows, x, 2, got) == SM_ERR_NOT_FINITE);
    x[7] = 0.5;
    cols[4] = N;
    CHECK(sm_rows_times(&by_rows, x, 2, got) == SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_check_rows(&by_rows, &bad) == SM_ERR_INDEX_OUT_OF_RANGE && bad == 4);
    cols[4] = 1;
    starts[3] = starts[2] - 1;
    CHECK(sm_check_rows(&by_rows, &bad) == SM_ERR_BAD_COUNT && bad == 2);
    CHECK(sm_rows_times(&by_rows, x, 0, got) == SM_ERR_BAD_COUNT);

    /* Its Gram matrix: the upper triangle of L^T L = L^2 (L symmetric,
     * pentadiagonal), each row's columns ascending. */
    nnz = laplacian(rows, cols, vals);
    for (int r = 0; r < N; r++)
        starts[r + 1] = starts[r] + (r == 0 || r == N - 1 ? 2 : 3);
    size_t count = 0;
    CHECK(sm_rows_gram_count(&by_rows, &count) == SM_OK && count == 3 * N - 3);
    int32_t gram_starts[N + 1], gram_cols[3 * N];
    double gram_values[3 * N];
    CHECK(sm_rows_gram(&by_rows, gram_starts, gram_cols, gram_values, count) == SM_OK);
    for (int i = 0; i < N; i++) {
        int k = gram_starts[i];
        CHECK(gram_starts[i + 1] - k == (i < N - 2 ? 3 : N - i));
        /* (L^2)_ii = 9 + one per neighbour, _i,i+1 = -6, _i,i+2 = 1 */
        CHECK(gram_cols[k] == i && gram_values[k] == 9.0 + (i > 0) + (i < N - 1));
        if (i + 1 < N)
            CHECK(gram_cols[k + 1] == i + 1 && gram_values[k + 1] == -6.0);
        if (i + 2 < N)
            CHECK(gram_cols[k + 2] == i + 2 && gram_values[k + 2] == 1.0);
    }
    CHECK(sm_rows_gram(&by_rows, gram_starts, gram_cols, gram_values, count - 1) ==
          SM_ERR_BAD_COUNT);
    cols[4] = -1;
    CHECK(sm_rows_gram_count(&by_rows, &count) == SM_ERR_INDEX_OUT_OF_RANGE);
    return check_report("test_sparse");
}
