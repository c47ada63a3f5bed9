/* Generalized winding numbers (Jacobson et al. 2013): the sum of the solid
 * angles the triangles subtend at a point, over 4 pi. Used to check that a
 * cage encloses its mesh. */
#include <math.h>
#include <stdlib.h>

#include "fast_atan.h"
#include "parallel.h"
#include "seqmorph.h"

#define SM_FOUR_PI 12.566370614359172954

/* Signed solid angle of triangle (a, b, c) seen from the origin (Van
 * Oosterom and Strackee 1983), each corner given with its length; positive
 * when the triangle's right-hand normal points away from the origin. */
static inline double solid_angle(const double a[4], const double b[4], const double c[4])
{
    double bc[3] = {b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2],
                    b[0] * c[1] - b[1] * c[0]};
    double det = a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2];
    double ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    double ac = a[0] * c[0] + a[1] * c[1] + a[2] * c[2];
    double bcdot = b[0] * c[0] + b[1] * c[1] + b[2] * c[2];
    return 2.0 * sm_atan2(det, a[3] * b[3] * c[3] + ab * c[3] + ac * b[3] + bcdot * a[3]);
}

sm_status sm_winding_numbers(double *winding, const double *vertices, size_t vertex_count,
                             const int32_t *faces, size_t face_count, const double *points,
                             size_t point_count)
{
    if (vertex_count == 0 || face_count == 0 || vertex_count > SIZE_MAX / (4 * sizeof(double)))
        return SM_ERR_BAD_COUNT;
    sm_status status;
    if ((status = sm_check_finite(vertices, vertex_count * 3, NULL)) != SM_OK ||
        (status = sm_check_finite(points, point_count * 3, NULL)) != SM_OK ||
        (status = sm_check_triangles(faces, face_count, vertex_count, NULL)) != SM_OK)
        return status;
    ptrdiff_t n = (ptrdiff_t)point_count;
    int out_of_memory = 0;
#pragma omp parallel if ((double)n * (double)face_count >= SM_PARALLEL_WORK)
    {
        /* Every vertex's offset from the point and its length, once per
         * point rather than once per face corner. */
        double *corner = malloc(4 * vertex_count * sizeof(double));
        if (!corner) {
#pragma omp atomic write
            out_of_memory = 1;
        }
#pragma omp for schedule(dynamic, 64)
        for (ptrdiff_t i = 0; i < n; i++) {
            if (!corner)
                continue;
            const double *p = points + 3 * i;
            for (size_t j = 0; j < vertex_count; j++) {
                double *c = corner + 4 * j;
                for (int d = 0; d < 3; d++)
                    c[d] = vertices[3 * j + d] - p[d];
                c[3] = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
            }
            double total = 0.0;
            for (size_t f = 0; f < face_count; f++) {
                const int32_t *vid = faces + 3 * f;
                total += solid_angle(corner + 4 * (size_t)vid[0], corner + 4 * (size_t)vid[1],
                                     corner + 4 * (size_t)vid[2]);
            }
            winding[i] = total / SM_FOUR_PI;
        }
        free(corner);
    }
    return out_of_memory ? SM_ERR_NO_MEMORY : SM_OK;
}
