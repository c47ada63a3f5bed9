/* Sparse LU factorisation of a square non-symmetric matrix on UMFPACK. */
#include <stdlib.h>
#include <umfpack.h>

#include "seqmorph.h"

struct sm_lu {
    void *numeric;
    int n;
    int *col_starts, *row_indices; /* compressed columns, kept for refinement */
    double *values;
};

static sm_status status_of(int umfpack_status)
{
    switch (umfpack_status) {
    case UMFPACK_OK: return SM_OK;
    case UMFPACK_WARNING_singular_matrix: return SM_ERR_SINGULAR;
    case UMFPACK_ERROR_out_of_memory: return SM_ERR_NO_MEMORY;
    default: return SM_ERR_SOLVER;
    }
}

sm_status sm_lu_factor(sm_lu **out, const sm_triplets *a)
{
    sm_status status = sm_check_triplets(a, NULL);
    if (status != SM_OK)
        return status;
    if (a->row_count != a->col_count || a->entry_count == 0)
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
    double control[UMFPACK_CONTROL];
    umfpack_di_defaults(control);
    control[UMFPACK_PRL] = 0; /* never print */
    int st = umfpack_di_triplet_to_col(n, n, nz, a->rows, a->cols, a->values, f->col_starts,
                                       f->row_indices, f->values, NULL);
    void *symbolic = NULL;
    if (st == UMFPACK_OK)
        st = umfpack_di_symbolic(n, n, f->col_starts, f->row_indices, f->values, &symbolic,
                                 control, NULL);
    if (st == UMFPACK_OK)
        st = umfpack_di_numeric(f->col_starts, f->row_indices, f->values, symbolic,
                                &f->numeric, control, NULL);
    umfpack_di_free_symbolic(&symbolic);
    status = status_of(st);
    if (status != SM_OK) {
        sm_lu_free(f);
        return status;
    }
    *out = f;
    return SM_OK;
}

size_t sm_lu_unknown_count(const sm_lu *f) { return (size_t)f->n; }

sm_status sm_lu_solve(const sm_lu *f, double *x, const double *b, size_t rhs_count)
{
    size_t n = (size_t)f->n;
    if (rhs_count == 0)
        return SM_ERR_BAD_COUNT;
    sm_status status = sm_check_finite(b, n * rhs_count, NULL);
    if (status != SM_OK)
        return status;
    double *column = malloc(2 * n * sizeof(double));
    if (!column)
        return SM_ERR_NO_MEMORY;
    double *solution = column + n;
    double control[UMFPACK_CONTROL];
    umfpack_di_defaults(control);
    control[UMFPACK_PRL] = 0;
    for (size_t k = 0; k < rhs_count && status == SM_OK; k++) {
        for (size_t r = 0; r < n; r++)
            column[r] = b[r * rhs_count + k];
        status = status_of(umfpack_di_solve(UMFPACK_A, f->col_starts, f->row_indices, f->values,
                                            solution, column, f->numeric, control, NULL));
        for (size_t r = 0; r < n; r++)
            x[r * rhs_count + k] = solution[r];
    }
    free(column);
    return status;
}

void sm_lu_free(sm_lu *f)
{
    if (!f)
        return;
    if (f->numeric)
        umfpack_di_free_numeric(&f->numeric);
    free(f->col_starts);
    free(f->row_indices);
    free(f->values);
    free(f);
}
