/* Cage-based reconstruction: every frame's mesh is the weights times that
 * frame's cage, all frames in one BLAS product. */
#include <cblas.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include "parallel.h"
#include "seqmorph.h"

sm_status sm_cage_deform(double *out, const double *weights, size_t point_count,
                         size_t cage_vertex_count, const double *cages,
                         size_t frame_count)
{
    if (point_count == 0 || cage_vertex_count == 0 || frame_count == 0 ||
        point_count > INT_MAX || cage_vertex_count > INT_MAX || frame_count > INT_MAX / 3 ||
        point_count > SIZE_MAX / cage_vertex_count)
        return SM_ERR_BAD_COUNT;
    sm_status status;
    if ((status = sm_check_finite(weights, point_count * cage_vertex_count, NULL)) != SM_OK ||
        (status = sm_check_finite(cages, frame_count * cage_vertex_count * 3, NULL)) != SM_OK)
        return status;

    const int n = (int)point_count, c = (int)cage_vertex_count, cols = (int)(3 * frame_count);
    if (frame_count == 1) {
        cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, n, 3, c, 1.0, weights, c,
                    cages, 3, 0.0, out, 3);
        return SM_OK;
    }
    /* Lay the cages side by side (c x 3F) so one product gives every frame,
     * then scatter the (n x 3F) product into frame-major order. */
    double *side_by_side = malloc((size_t)c * cols * sizeof(double));
    double *product = malloc((size_t)n * cols * sizeof(double));
    if (!side_by_side || !product) {
        free(side_by_side);
        free(product);
        return SM_ERR_NO_MEMORY;
    }
    for (size_t f = 0; f < frame_count; f++)
        for (size_t j = 0; j < cage_vertex_count; j++)
            memcpy(side_by_side + j * cols + 3 * f, cages + (f * cage_vertex_count + j) * 3,
                   3 * sizeof(double));
    cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, n, cols, c, 1.0, weights, c,
                side_by_side, cols, 0.0, product, cols);
    ptrdiff_t rows = (ptrdiff_t)point_count;
#pragma omp parallel for schedule(static) \
    if ((double)rows * (double)frame_count >= SM_PARALLEL_WORK)
    for (ptrdiff_t i = 0; i < rows; i++)
        for (size_t f = 0; f < frame_count; f++)
            memcpy(out + (f * point_count + (size_t)i) * 3, product + (size_t)i * cols + 3 * f,
                   3 * sizeof(double));
    free(side_by_side);
    free(product);
    return SM_OK;
}
