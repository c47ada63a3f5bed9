/* Sparse Cholesky factorisation on CHOLMOD: factor once, solve for many
 * right-hand sides. Serves SPD systems and regularised least squares. */
#include <cholmod.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "parallel.h"
#include "seqmorph.h"

struct sm_cholesky {
    cholmod_factor *factor;
    cholmod_sparse *a_transpose; /* least squares only: forms A^T b */
    size_t unknown_count, rhs_row_count;
    /* SPD only: the matrix as factored (upper triangle), and where each of
     * the triplets it was made from went in its values (SIZE_MAX: below
     * the diagonal, ignored), to refactor it with new values */
    cholmod_sparse *matrix;
    size_t *slot, entry_count;
    int usable; /* 0 after a refactorization failed */
};

/* Flops per entry of L from which a factor is supernodal (BLAS on dense
 * blocks) rather than simplicial. A factor solved many times (the LS-mesh's,
 * a stretch guard's patches, each frame's solve) takes supernodal only for
 * denser factors than CHOLMOD's default (40), as its solves are slower: on
 * the LS-mesh matrices of 6-15k-vertex meshes (about 90-140) the simplicial
 * factorization took 15-16 ms against 27-44 ms supernodal here, while at
 * 25k vertices (about 190) supernodal was faster (106 against 180 ms), and
 * at 135k vertices 0.9 s against 2.9 s. A refactorable factor is factored
 * as often as it is solved (the template fitting's rounds), and there
 * supernodal pays from CHOLMOD's own switch: cat -> lion's fitting matrix
 * (7k unknowns, 85 flops an entry) refactored in 13.1 ms simplicial, 6.1 ms
 * supernodal (its solves 0.7 against 2.0 ms), the fitting 182 -> 152 ms.
 * (The cat's figures with CHOLMOD's own threads run alone, sm_serial_begin;
 * the LS-mesh's above from before that. Run alone, a switch of 40 for every
 * factor still made the stretch guard's patches slower: Strategy I
 * cat -> lion's transfer 138 -> 158 ms.) */
#define SOLVED_MANY_TIMES_SWITCH 150
#define REFACTORED_SWITCH 40

/* A quiet CHOLMOD context: errors come back as status, nothing is printed. */
static int start_quiet(cholmod_common *common)
{
    if (!cholmod_start(common))
        return 0;
    common->print = 0;
    common->error_handler = NULL;
    common->final_ll = 1; /* LL^T: a non-positive pivot then fails instead of entering D */
    /* Supernodal (BLAS on dense blocks) only for denser factors than
     * CHOLMOD's default switch: see SOLVED_MANY_TIMES_SWITCH. */
    common->supernodal = CHOLMOD_AUTO;
    common->supernodal_switch = SOLVED_MANY_TIMES_SWITCH;
    /* Supernodes amalgamated more freely than CHOLMOD's defaults (4/16/48
     * columns, 80/10/5 % zeros): larger dense blocks run BLAS faster than
     * the explicit zeros they add cost, up to a point. The 135k-vertex
     * fitting matrix (xparam), a refactorization on one thread and its
     * factor: defaults 0.415 s, 176 MB; 32/96/256 columns with 90/30/18 %
     * zeros 0.36 s, 296 MB; these 0.31-0.32 s, 220 MB (at 34k vertices the
     * same time as those, 20 MB less). Memory first touched is slow, so
     * the first factorization gains too. */
    common->nrelax[0] = 16;
    common->nrelax[1] = 48;
    common->nrelax[2] = 128;
    common->zrelax[0] = 0.8;
    common->zrelax[1] = 0.15;
    common->zrelax[2] = 0.08;
    return 1;
}

/* Triplets into a CHOLMOD sparse matrix. `transpose` swaps rows and
 * columns; `upper_only` keeps the entries on or above the diagonal and
 * marks the matrix symmetric. Each column's rows come out sorted, and
 * duplicates are summed in the triplets' order, as
 * cholmod_triplet_to_sparse sums them (the same values to the bit), but by
 * two stable counting sorts (by row, then by column) straight from the
 * given arrays, with no CHOLMOD triplet copy of them (50 MB for the
 * 135k-vertex fitting matrix's 3.1M triplets) and no row form: memory
 * touched for the first time is slow, and that matrix's first
 * factorization in a new process went 0.93-0.97 -> 0.55-0.68 s (warm, the
 * same 0.52 s). `slot` (entry_count, may be NULL) receives where each
 * triplet's value went in the matrix's values (SIZE_MAX where left out),
 * for refactoring with new values: from the sort, not from a search. A
 * failure sets common->status. */
static cholmod_sparse *to_sparse(const sm_triplets *m, int transpose, int upper_only,
                                 size_t *slot, cholmod_common *common)
{
    size_t nrow = transpose ? m->col_count : m->row_count;
    size_t ncol = transpose ? m->row_count : m->col_count;
    const int32_t *row_of = transpose ? m->cols : m->rows;
    const int32_t *col_of = transpose ? m->rows : m->cols;
    size_t count = m->entry_count, most = nrow > ncol ? nrow : ncol;
    size_t *row_start = calloc(nrow + 1, sizeof *row_start);
    size_t *col_start = calloc(ncol + 1, sizeof *col_start);
    size_t *next = malloc(most * sizeof *next);
    int32_t *by_row = malloc((count ? count : 1) * sizeof *by_row);
    int32_t *by_col = malloc((count ? count : 1) * sizeof *by_col);
    cholmod_sparse *s = NULL;
    if (!row_start || !col_start || !next || !by_row || !by_col) {
        common->status = CHOLMOD_OUT_OF_MEMORY;
        goto done;
    }
    size_t kept = 0;
    for (size_t e = 0; e < count; e++) {
        if (upper_only && row_of[e] > col_of[e]) {
            if (slot)
                slot[e] = SIZE_MAX;
            continue;
        }
        row_start[row_of[e] + 1]++;
        col_start[col_of[e] + 1]++;
        kept++;
    }
    for (size_t r = 0; r < nrow; r++)
        row_start[r + 1] += row_start[r];
    for (size_t c = 0; c < ncol; c++)
        col_start[c + 1] += col_start[c];
    memcpy(next, row_start, nrow * sizeof *next);
    for (size_t e = 0; e < count; e++)
        if (!upper_only || row_of[e] <= col_of[e])
            by_row[next[row_of[e]]++] = (int32_t)e;
    memcpy(next, col_start, ncol * sizeof *next);
    for (size_t k = 0; k < kept; k++)
        by_col[next[col_of[by_row[k]]]++] = by_row[k];
    /* each column now holds its rows ascending, duplicates in the triplets' order */
    size_t distinct = 0;
    for (size_t c = 0; c < ncol; c++)
        for (size_t k = col_start[c]; k < col_start[c + 1]; k++)
            distinct += k == col_start[c] || row_of[by_col[k]] != row_of[by_col[k - 1]];
    s = cholmod_allocate_sparse(nrow, ncol, distinct ? distinct : 1, 1, 1, upper_only ? 1 : 0,
                                CHOLMOD_REAL, common);
    if (!s)
        goto done;
    int *start = s->p, *rows = s->i;
    double *values = s->x;
    size_t at = 0;
    for (size_t c = 0; c < ncol; c++) {
        start[c] = (int)at;
        for (size_t k = col_start[c]; k < col_start[c + 1]; k++) {
            int32_t e = by_col[k];
            if (k == col_start[c] || row_of[e] != row_of[by_col[k - 1]]) {
                rows[at] = row_of[e];
                values[at++] = m->values[e];
            } else {
                values[at - 1] += m->values[e];
            }
            if (slot)
                slot[e] = at - 1;
        }
    }
    start[ncol] = (int)at;
done:
    free(row_start);
    free(col_start);
    free(next);
    free(by_row);
    free(by_col);
    return s;
}

static sm_status status_of(const cholmod_common *common)
{
    if (common->status == CHOLMOD_OUT_OF_MEMORY)
        return SM_ERR_NO_MEMORY;
    if (common->status == CHOLMOD_NOT_POSDEF)
        return SM_ERR_NOT_POSITIVE_DEFINITE;
    return SM_ERR_SOLVER;
}

/* Factors beta I + `a` (symmetric), or beta I + a a^T (unsymmetric `a`,
 * the transpose of a least-squares matrix), in the fill-reducing order
 * `ordering` (a->nrow entries) when given, else in one CHOLMOD chooses.
 * Takes ownership of `a`: keeps it in the factor when `keep_matrix`, else
 * frees it. */
static sm_status factor(sm_cholesky **out, cholmod_sparse *a, double beta, const int *ordering,
                        size_t rhs_row_count, int keep_matrix, cholmod_common *common)
{
    sm_status status = SM_OK;
    if (ordering) {
        common->nmethods = 1;
        common->method[0].ordering = CHOLMOD_GIVEN;
    }
    int levels = sm_serial_begin();
    /* the cast: CHOLMOD only reads the order, its prototype lacks the const */
    cholmod_factor *l = cholmod_analyze_p(a, (int *)ordering, NULL, 0, common);
    double beta2[2] = {beta, 0.0};
    int factored = l && cholmod_factorize_p(a, beta2, NULL, 0, l, common);
    sm_serial_end(levels);
    if (!factored || common->status != CHOLMOD_OK || l->minor < l->n) {
        status = common->status == CHOLMOD_OK ? SM_ERR_NOT_POSITIVE_DEFINITE : status_of(common);
        goto fail;
    }
    sm_cholesky *f = malloc(sizeof *f);
    if (!f) {
        status = SM_ERR_NO_MEMORY;
        goto fail;
    }
    f->factor = l;
    f->a_transpose = keep_matrix ? a : NULL;
    f->matrix = NULL;
    f->slot = NULL;
    f->entry_count = 0;
    f->usable = 1;
    f->unknown_count = a->nrow;
    f->rhs_row_count = rhs_row_count;
    if (!keep_matrix)
        cholmod_free_sparse(&a, common);
    *out = f;
    return SM_OK;
fail:
    cholmod_free_factor(&l, common);
    cholmod_free_sparse(&a, common);
    return status;
}

sm_status sm_cholesky_factor_spd(sm_cholesky **out, const sm_triplets *a, int refactorable)
{
    sm_status status = sm_check_triplets(a, NULL);
    if (status != SM_OK)
        return status;
    if (a->row_count != a->col_count)
        return SM_ERR_BAD_COUNT;
    cholmod_common common;
    if (!start_quiet(&common))
        return SM_ERR_NO_MEMORY;
    size_t *slot = NULL;
    if (refactorable && !(slot = malloc((a->entry_count ? a->entry_count : 1) * sizeof *slot))) {
        cholmod_finish(&common);
        return SM_ERR_NO_MEMORY;
    }
    cholmod_sparse *s = to_sparse(a, 0, 1, slot, &common), *kept = NULL;
    if (!s || (refactorable && !(kept = cholmod_copy_sparse(s, &common)))) {
        status = common.status == CHOLMOD_OK ? SM_ERR_NO_MEMORY : status_of(&common);
        cholmod_free_sparse(&s, &common);
        cholmod_free_sparse(&kept, &common);
        free(slot);
        cholmod_finish(&common);
        return status;
    }
    if (refactorable)
        common.supernodal_switch = REFACTORED_SWITCH;
    status = factor(out, s, 0.0, NULL, a->row_count, 0, &common);
    if (status == SM_OK && refactorable) {
        (*out)->matrix = kept;
        (*out)->slot = slot;
        (*out)->entry_count = a->entry_count;
    } else {
        cholmod_free_sparse(&kept, &common);
        free(slot);
    }
    cholmod_finish(&common);
    return status;
}

sm_status sm_cholesky_refactor(sm_cholesky *f, const double *values, size_t entry_count)
{
    if (!f->matrix)
        return SM_ERR_SOLVER;
    if (entry_count != f->entry_count)
        return SM_ERR_BAD_COUNT;
    sm_status status = sm_check_finite(values, entry_count, NULL);
    if (status != SM_OK)
        return status;
    cholmod_common common;
    if (!start_quiet(&common))
        return SM_ERR_NO_MEMORY;
    double *x = f->matrix->x;
    size_t stored = (size_t)((const int *)f->matrix->p)[f->matrix->ncol]; /* packed */
    for (size_t k = 0; k < stored; k++)
        x[k] = 0.0;
    for (size_t e = 0; e < entry_count; e++)
        if (f->slot[e] != SIZE_MAX)
            x[f->slot[e]] += values[e];
    /* the symbolic factor (ordering, supernodes) is kept: the pattern is
     * the one analysed, as CHOLMOD requires */
    int levels = sm_serial_begin();
    int factored = cholmod_factorize(f->matrix, f->factor, &common);
    sm_serial_end(levels);
    if (!factored || common.status != CHOLMOD_OK || f->factor->minor < f->factor->n) {
        status = common.status == CHOLMOD_OK ? SM_ERR_NOT_POSITIVE_DEFINITE
                                             : status_of(&common);
        f->usable = 0;
    } else {
        f->usable = 1;
    }
    cholmod_finish(&common);
    return status;
}

sm_status sm_cholesky_factor_least_squares(sm_cholesky **out, const sm_triplets *a,
                                           double regularization)
{
    return sm_cholesky_factor_least_squares_like(out, a, regularization, NULL);
}

sm_status sm_cholesky_factor_least_squares_like(sm_cholesky **out, const sm_triplets *a,
                                                double regularization, const sm_cholesky *like)
{
    sm_status status = sm_check_triplets(a, NULL);
    if (status != SM_OK)
        return status;
    if (!(regularization >= 0.0) || !isfinite(regularization))
        return SM_ERR_NOT_FINITE;
    if (like && like->unknown_count != a->col_count)
        return SM_ERR_BAD_COUNT;
    cholmod_common common;
    if (!start_quiet(&common))
        return SM_ERR_NO_MEMORY;
    /* CHOLMOD factors M M^T + beta I of an unsymmetric M: with M = A^T
     * that is the normal matrix A^T A + beta I. */
    cholmod_sparse *at = to_sparse(a, 1, 0, NULL, &common);
    const int *ordering = like ? (const int *)like->factor->Perm : NULL;
    status = at ? factor(out, at, regularization, ordering, a->row_count, 1, &common)
                : status_of(&common);
    cholmod_finish(&common);
    return status;
}

size_t sm_cholesky_unknown_count(const sm_cholesky *f) { return f->unknown_count; }
size_t sm_cholesky_rhs_row_count(const sm_cholesky *f) { return f->rhs_row_count; }

sm_status sm_cholesky_solve(const sm_cholesky *f, double *x, const double *b, size_t rhs_count)
{
    if (rhs_count == 0)
        return SM_ERR_BAD_COUNT;
    if (!f->usable)
        return SM_ERR_NOT_POSITIVE_DEFINITE;
    sm_status status = sm_check_finite(b, f->rhs_row_count * rhs_count, NULL);
    if (status != SM_OK)
        return status;
    cholmod_common common;
    if (!start_quiet(&common))
        return SM_ERR_NO_MEMORY;
    size_t n = f->unknown_count, m = f->rhs_row_count;
    cholmod_dense *rhs = cholmod_allocate_dense(m, rhs_count, m, CHOLMOD_REAL, &common);
    cholmod_dense *normal = NULL, *solution = NULL;
    if (!rhs)
        goto done;
    double *bx = rhs->x; /* column-major */
    for (size_t r = 0; r < m; r++)
        for (size_t k = 0; k < rhs_count; k++)
            bx[k * m + r] = b[r * rhs_count + k];
    if (f->a_transpose) {
        normal = cholmod_allocate_dense(n, rhs_count, n, CHOLMOD_REAL, &common);
        double one[2] = {1.0, 0.0}, zero[2] = {0.0, 0.0};
        if (!normal || !cholmod_sdmult(f->a_transpose, 0, one, zero, rhs, normal, &common))
            goto done;
    }
    int levels = sm_serial_begin();
    solution = cholmod_solve(CHOLMOD_A, f->factor, normal ? normal : rhs, &common);
    sm_serial_end(levels);
    if (!solution)
        goto done;
    const double *sx = solution->x;
    for (size_t r = 0; r < n; r++)
        for (size_t k = 0; k < rhs_count; k++)
            x[r * rhs_count + k] = sx[k * n + r];
done:
    status = solution ? SM_OK : status_of(&common);
    cholmod_free_dense(&rhs, &common);
    cholmod_free_dense(&normal, &common);
    cholmod_free_dense(&solution, &common);
    cholmod_finish(&common);
    return status;
}

void sm_cholesky_free(sm_cholesky *f)
{
    if (!f)
        return;
    cholmod_common common;
    if (start_quiet(&common)) {
        cholmod_free_factor(&f->factor, &common);
        cholmod_free_sparse(&f->a_transpose, &common);
        cholmod_free_sparse(&f->matrix, &common);
        cholmod_finish(&common);
    }
    free(f->slot);
    free(f);
}
