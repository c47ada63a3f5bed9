/* How deep the surface folds at each of some vertices: the most by which a
 * vertex of a pool, near in space, is farther along the surface, beyond
 * their distance apart (seqmorph.cage.limb_roots: a crease where a limb's
 * skin folds against the trunk). The pool is sorted by grid cell, so each
 * query looks at the 27 cells round its own only; in numpy this took a
 * dozen array passes over every (query, candidate) pair.
 *
 * The depths are numpy's to the bit: a gap is the square root of dx^2 +
 * dy^2 + dz^2 summed in that order, an excess (along[other] - along[query])
 * - gap, and the depth the largest excess of the candidates nearer than
 * `near`, or 0. */
#include <math.h>
#include <stdlib.h>

#include "seqmorph.h"

typedef struct {
    int64_t cell[3];
    int32_t id;
} celled;

static int compare_cells(const int64_t *a, const int64_t *b)
{
    for (int k = 0; k < 3; k++)
        if (a[k] != b[k])
            return a[k] < b[k] ? -1 : 1;
    return 0;
}

static int by_cell(const void *a, const void *b)
{
    return compare_cells(((const celled *)a)->cell, ((const celled *)b)->cell);
}

/* The cell of a point, in cells `near` wide; 0 where a coordinate is too
 * far out for the grid (beyond 2^52 cells, where neighbouring cells are
 * no longer apart in a double). */
static int cell_of(int64_t cell[3], const double *p, double near)
{
    for (int k = 0; k < 3; k++) {
        const double c = floor(p[k] / near);
        if (!(fabs(c) < 4503599627370496.0))
            return 0;
        cell[k] = (int64_t)c;
    }
    return 1;
}

/* The first entry of `sorted` (count, by cell) whose cell is not below `cell`. */
static size_t lower_bound(const celled *sorted, size_t count, const int64_t cell[3])
{
    size_t low = 0, high = count;
    while (low < high) {
        size_t middle = low + (high - low) / 2;
        if (compare_cells(sorted[middle].cell, cell) < 0)
            low = middle + 1;
        else
            high = middle;
    }
    return low;
}

sm_status sm_fold_depths(double *depth, const double *points, size_t point_count,
                         const double *along, const int32_t *queries, size_t query_count,
                         const int32_t *pool, size_t pool_count, double near)
{
    if (point_count > INT32_MAX || query_count > INT32_MAX || pool_count > INT32_MAX)
        return SM_ERR_BAD_COUNT;
    if (!(near > 0.0) || !isfinite(near))
        return SM_ERR_NOT_FINITE;
    sm_status status = sm_check_indices(queries, query_count, point_count, NULL);
    if (status == SM_OK)
        status = sm_check_indices(pool, pool_count, point_count, NULL);
    if (status == SM_OK)
        status = sm_check_finite(points, 3 * point_count, NULL);
    if (status == SM_OK)
        status = sm_check_finite(along, point_count, NULL);
    if (status != SM_OK)
        return status;
    celled *sorted = malloc((pool_count ? pool_count : 1) * sizeof *sorted);
    if (!sorted)
        return SM_ERR_NO_MEMORY;
    for (size_t k = 0; k < pool_count; k++) {
        sorted[k].id = pool[k];
        if (!cell_of(sorted[k].cell, points + 3 * (size_t)pool[k], near)) {
            free(sorted);
            return SM_ERR_NOT_FINITE;
        }
    }
    qsort(sorted, pool_count, sizeof *sorted, by_cell);
    for (size_t q = 0; q < query_count; q++) {
        const double *p = points + 3 * (size_t)queries[q];
        int64_t own[3];
        if (!cell_of(own, p, near)) {
            free(sorted);
            return SM_ERR_NOT_FINITE;
        }
        double deepest = 0.0;
        for (int offset = 0; offset < 27; offset++) {
            const int64_t cell[3] = {own[0] + offset / 9 - 1, own[1] + offset / 3 % 3 - 1,
                                     own[2] + offset % 3 - 1};
            for (size_t k = lower_bound(sorted, pool_count, cell);
                 k < pool_count && compare_cells(sorted[k].cell, cell) == 0; k++) {
                const double *o = points + 3 * (size_t)sorted[k].id;
                const double dx = o[0] - p[0], dy = o[1] - p[1], dz = o[2] - p[2];
                const double gap = sqrt(dx * dx + dy * dy + dz * dz);
                if (gap < near) {
                    const double excess = (along[sorted[k].id] - along[queries[q]]) - gap;
                    if (excess > deepest)
                        deepest = excess;
                }
            }
        }
        depth[q] = deepest;
    }
    free(sorted);
    return SM_OK;
}
