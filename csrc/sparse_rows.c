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

/* Row i of A^T A is the sum, over the rows r of A with an entry in column
 * i, of A[r, i] times row r: its columns j >= i are gathered in a dense
 * accumulator (`sum`, `seen`), sorted and written, at most `room` entries
 * (`cols` NULL: only counted, into *entry_count). */
static sm_status gram(const sm_rows *a, int32_t *starts, int32_t *cols, double *values,
                      size_t room, size_t *entry_count)
{
    size_t n = a->col_count, entries = (size_t)a->starts[a->row_count];
    /* A by columns: the entries of each column, as indices into A's */
    int32_t *column_start = calloc(n + 1, sizeof *column_start);
    int32_t *fill = malloc((n ? n : 1) * sizeof *fill);
    int32_t *by_column = malloc((entries ? entries : 1) * sizeof *by_column);
    int32_t *row_of = malloc((entries ? entries : 1) * sizeof *row_of);
    double *sum = calloc(n, sizeof *sum);
    int32_t *seen = malloc(n * sizeof *seen), *found = malloc(n * sizeof *found);
    sm_status status = SM_OK;
    if (!column_start || !fill || !by_column || !row_of || !sum || !seen || !found) {
        status = SM_ERR_NO_MEMORY;
        goto done;
    }
    for (size_t r = 0; r < a->row_count; r++)
        for (int32_t e = a->starts[r]; e < a->starts[r + 1]; e++) {
            row_of[e] = (int32_t)r;
            column_start[a->cols[e] + 1]++;
        }
    for (size_t i = 0; i < n; i++) {
        column_start[i + 1] += column_start[i];
        fill[i] = column_start[i];
        seen[i] = -1;
    }
    for (size_t e = 0; e < entries; e++)
        by_column[fill[a->cols[e]]++] = (int32_t)e;
    size_t count = 0;
    for (size_t i = 0; i < n; i++) {
        size_t here = 0;
        for (int32_t k = column_start[i]; k < column_start[i + 1]; k++) {
            int32_t e = by_column[k], r = row_of[e];
            for (int32_t f = a->starts[r]; f < a->starts[r + 1]; f++) {
                int32_t j = a->cols[f];
                if ((size_t)j < i)
                    continue;
                if (seen[j] != (int32_t)i) {
                    seen[j] = (int32_t)i;
                    sum[j] = 0.0;
                    found[here++] = j;
                }
                sum[j] += a->values[e] * a->values[f];
            }
        }
        if (count + here > INT32_MAX || (cols && count + here > room)) {
            status = SM_ERR_BAD_COUNT;
            goto done;
        }
        if (cols) {
            /* a row holds a few dozen columns: insertion sort */
            for (size_t p = 1; p < here; p++)
                for (size_t q = p; q > 0 && found[q - 1] > found[q]; q--) {
                    int32_t swap = found[q];
                    found[q] = found[q - 1];
                    found[q - 1] = swap;
                }
            starts[i] = (int32_t)count;
            for (size_t p = 0; p < here; p++) {
                cols[count + p] = found[p];
                values[count + p] = sum[found[p]];
            }
        }
        count += here;
    }
    if (cols)
        starts[n] = (int32_t)count;
    *entry_count = count;
done:
    free(column_start);
    free(fill);
    free(by_column);
    free(row_of);
    free(sum);
    free(seen);
    free(found);
    return status;
}

sm_status sm_rows_gram_count(const sm_rows *a, size_t *entry_count)
{
    sm_status status = sm_check_rows(a, NULL);
    return status == SM_OK ? gram(a, NULL, NULL, NULL, 0, entry_count) : status;
}

sm_status sm_rows_gram(const sm_rows *a, int32_t *starts, int32_t *cols, double *values,
                       size_t entry_count)
{
    size_t count = 0;
    sm_status status = sm_check_rows(a, NULL);
    if (status == SM_OK)
        status = gram(a, starts, cols, values, entry_count, &count);
    return status == SM_OK && count != entry_count ? SM_ERR_BAD_COUNT : status;
}
