/* Sparse LU factorisation of a square non-symmetric matrix: KLU where the
 * work is small, UMFPACK where it is large.
 *
 * The unfolding's mean value placings and disks are a few dozen to some
 * 17,000 unknowns of a planar patch each. There KLU (left-looking, little
 * set-up) took half of UMFPACK's time, up to some 2e7 flops by KLU's own
 * estimate after its ordering; past that UMFPACK's dense frontal blocks
 * (BLAS) win, by 1.3-1.6x at 1e8-4e8 flops (a 16k-40k grid). Measured on
 * the cat -> lion's 102 systems and the 135k horse's 28 largest, factor and
 * two solves each, with results equal to 1.4e-14. */
#include <pthread.h>
#include <stdlib.h>
#include <klu.h>
#include <umfpack.h>

#include "seqmorph.h"

/* KLU's estimated flops up to which it factors (see above) */
#define SMALL_FACTOR_FLOPS 2e7

struct sm_lu {
    int n;
    /* KLU's factor; klu_solve works in the factor's own workspace, so
     * solves on one factor take turns */
    klu_symbolic *symbolic;
    klu_numeric *numeric;
    pthread_mutex_t solving;
    /* or UMFPACK's, with the matrix by columns, kept for its refinement */
    void *umfpack_numeric;
    int *col_starts, *row_indices;
    double *values;
};

static sm_status umfpack_status_of(int status)
{
    switch (status) {
    case UMFPACK_OK: return SM_OK;
    case UMFPACK_WARNING_singular_matrix: return SM_ERR_SINGULAR;
    case UMFPACK_ERROR_out_of_memory: return SM_ERR_NO_MEMORY;
    default: return SM_ERR_SOLVER;
    }
}

static sm_status klu_status_of(int status)
{
    switch (status) {
    case KLU_OK: return SM_OK;
    case KLU_SINGULAR: return SM_ERR_SINGULAR;
    case KLU_OUT_OF_MEMORY: return SM_ERR_NO_MEMORY;
    default: return SM_ERR_SOLVER;
    }
}

static void umfpack_quiet(double *control)
{
    umfpack_di_defaults(control);
    control[UMFPACK_PRL] = 0; /* never print */
}

/* KLU's factor of f's matrix, whose analysis is `symbolic` (taken over). */
static sm_status factor_with_klu(sm_lu *f, klu_symbolic *symbolic, klu_common *common)
{
    f->symbolic = symbolic;
    f->numeric = klu_factor(f->col_starts, f->row_indices, f->values, symbolic, common);
    /* a zero pivot leaves no factor, or one with status KLU_SINGULAR */
    if (!f->numeric || common->status != KLU_OK) {
        sm_status status = common->status == KLU_OK ? SM_ERR_SOLVER
                                                    : klu_status_of(common->status);
        klu_free_numeric(&f->numeric, common);
        return status;
    }
    if (pthread_mutex_init(&f->solving, NULL) != 0) {
        klu_free_numeric(&f->numeric, common);
        return SM_ERR_NO_MEMORY;
    }
    /* KLU keeps its own copy of the factors: the matrix is not needed */
    free(f->col_starts);
    free(f->row_indices);
    free(f->values);
    f->col_starts = f->row_indices = NULL;
    f->values = NULL;
    return SM_OK;
}

static sm_status factor_with_umfpack(sm_lu *f)
{
    double control[UMFPACK_CONTROL];
    umfpack_quiet(control);
    void *symbolic = NULL;
    int st = umfpack_di_symbolic(f->n, f->n, f->col_starts, f->row_indices, f->values, &symbolic,
                                 control, NULL);
    if (st == UMFPACK_OK)
        st = umfpack_di_numeric(f->col_starts, f->row_indices, f->values, symbolic,
                                &f->umfpack_numeric, control, NULL);
    umfpack_di_free_symbolic(&symbolic);
    return umfpack_status_of(st);
}

sm_status sm_lu_factor(sm_lu **out, const sm_triplets *a)
{
    sm_status status = sm_check_triplets(a, NULL);
    if (status != SM_OK)
        return status;
    if (a->row_count != a->col_count || a->entry_count == 0 || a->row_count > INT32_MAX ||
        a->entry_count > INT32_MAX)
        return SM_ERR_BAD_COUNT;
    int n = (int)a->row_count, nz = (int)a->entry_count;
    sm_lu *f = calloc(1, sizeof *f);
    if (!f)
        return SM_ERR_NO_MEMORY;
    f->n = n;
    f->col_starts = malloc(((size_t)n + 1) * sizeof(int));
    f->row_indices = malloc((size_t)nz * sizeof(int));
    f->values = malloc((size_t)nz * sizeof(double));
    if (!f->col_starts || !f->row_indices || !f->values) {
        sm_lu_free(f);
        return SM_ERR_NO_MEMORY;
    }
    /* by columns, rows ascending, duplicates summed: as both solvers take it */
    int st = umfpack_di_triplet_to_col(n, n, nz, a->rows, a->cols, a->values, f->col_starts,
                                       f->row_indices, f->values, NULL);
    status = umfpack_status_of(st);
    if (status == SM_OK) {
        klu_common common;
        klu_defaults(&common);
        /* no block triangular form: the placings' systems are one block,
         * and a matrix of several is factored whole, as UMFPACK does */
        common.btf = 0;
        klu_symbolic *symbolic = klu_analyze(n, f->col_starts, f->row_indices, &common);
        if (!symbolic)
            status = klu_status_of(common.status);
        else if (symbolic->est_flops <= SMALL_FACTOR_FLOPS)
            status = factor_with_klu(f, symbolic, &common);
        else {
            klu_free_symbolic(&symbolic, &common);
            status = factor_with_umfpack(f);
        }
    }
    if (status != SM_OK) {
        sm_lu_free(f);
        return status;
    }
    *out = f;
    return SM_OK;
}

size_t sm_lu_unknown_count(const sm_lu *f) { return (size_t)f->n; }

static sm_status solve_with_klu(const sm_lu *f, double *x, const double *b, size_t rhs_count)
{
    size_t n = (size_t)f->n;
    double *columns = malloc(n * rhs_count * sizeof *columns);
    if (!columns)
        return SM_ERR_NO_MEMORY;
    for (size_t r = 0; r < n; r++)
        for (size_t k = 0; k < rhs_count; k++)
            columns[k * n + r] = b[r * rhs_count + k];
    klu_common common;
    klu_defaults(&common);
    pthread_mutex_t *solving = (pthread_mutex_t *)&f->solving;
    pthread_mutex_lock(solving);
    int solved = klu_solve(f->symbolic, f->numeric, f->n, (int)rhs_count, columns, &common);
    pthread_mutex_unlock(solving);
    for (size_t r = 0; r < n; r++)
        for (size_t k = 0; k < rhs_count; k++)
            x[r * rhs_count + k] = columns[k * n + r];
    free(columns);
    return solved ? SM_OK : klu_status_of(common.status);
}

static sm_status solve_with_umfpack(const sm_lu *f, double *x, const double *b, size_t rhs_count)
{
    size_t n = (size_t)f->n;
    double *column = malloc(2 * n * sizeof(double));
    if (!column)
        return SM_ERR_NO_MEMORY;
    double *solution = column + n;
    double control[UMFPACK_CONTROL];
    umfpack_quiet(control);
    sm_status status = SM_OK;
    for (size_t k = 0; k < rhs_count && status == SM_OK; k++) {
        for (size_t r = 0; r < n; r++)
            column[r] = b[r * rhs_count + k];
        status = umfpack_status_of(umfpack_di_solve(UMFPACK_A, f->col_starts, f->row_indices,
                                                    f->values, solution, column,
                                                    f->umfpack_numeric, control, NULL));
        for (size_t r = 0; r < n; r++)
            x[r * rhs_count + k] = solution[r];
    }
    free(column);
    return status;
}

sm_status sm_lu_solve(const sm_lu *f, double *x, const double *b, size_t rhs_count)
{
    if (rhs_count == 0 || rhs_count > INT32_MAX)
        return SM_ERR_BAD_COUNT;
    sm_status status = sm_check_finite(b, (size_t)f->n * rhs_count, NULL);
    if (status != SM_OK)
        return status;
    return f->numeric ? solve_with_klu(f, x, b, rhs_count) : solve_with_umfpack(f, x, b, rhs_count);
}

void sm_lu_free(sm_lu *f)
{
    if (!f)
        return;
    klu_common common;
    klu_defaults(&common);
    if (f->numeric) {
        klu_free_numeric(&f->numeric, &common);
        pthread_mutex_destroy(&f->solving);
    }
    klu_free_symbolic(&f->symbolic, &common);
    if (f->umfpack_numeric)
        umfpack_di_free_numeric(&f->umfpack_numeric);
    free(f->col_starts);
    free(f->row_indices);
    free(f->values);
    free(f);
}
