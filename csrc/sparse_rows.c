/* A sparse matrix stored by rows times a dense block: the fixed linear maps
 * that turn each frame's source positions into a right-hand side. */
#include <stdlib.h>

#include "parallel.h"
#include "seqmorph.h"

sm_status sm_check_rows(const sm_rows *a, size_t *bad_index)
{
    if (a->row_count == 0 || a->col_count == 0 || a->row_count > INT32_MAX ||
        a->col_count > INT32_MAX || a->starts[0] != 0)
        return SM_ERR_BAD_COUNT;
    for (size_t r = 0; r < a->row_count; r++)
        if (a->starts[r + 1] < a->starts[r]) {
            if (bad_index)
                *bad_index = r;
            return SM_ERR_BAD_COUNT;
        }
    size_t entries = (size_t)a->starts[a->row_count];
    for (size_t e = 0; e < entries; e++)
        if (a->cols[e] < 0 || (size_t)a->cols[e] >= a->col_count) {
            if (bad_index)
                *bad_index = e;
            return SM_ERR_INDEX_OUT_OF_RANGE;
        }
    return sm_check_finite(a->values, entries, bad_index);
}

sm_status sm_rows_times(const sm_rows *a, const double *x, size_t width, double *out)
{
    if (width == 0)
        return SM_ERR_BAD_COUNT;
    sm_status status = sm_check_rows(a, NULL);
    if (status != SM_OK)
        return status;
    if (a->col_count > SIZE_MAX / width ||
        (status = sm_check_finite(x, a->col_count * width, NULL)) != SM_OK)
        return status == SM_OK ? SM_ERR_BAD_COUNT : status;
    ptrdiff_t rows = (ptrdiff_t)a->row_count;
#pragma omp parallel for schedule(dynamic, 256) \
    if ((double)a->starts[a->row_count] * (double)width >= SM_PARALLEL_WORK)
    for (ptrdiff_t r = 0; r < rows; r++) {
        double *row = out + (size_t)r * width;
        for (size_t k = 0; k < width; k++)
            row[k] = 0.0;
        for (int32_t e = a->starts[r]; e < a->starts[r + 1]; e++) {
            const double value = a->values[e];
            const double *from = x + (size_t)a->cols[e] * width;
            for (size_t k = 0; k < width; k++)
                row[k] += value * from[k];
        }
    }
    return SM_OK;
}
