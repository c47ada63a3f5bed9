/* Generalized winding numbers (Jacobson et al. 2013): the sum of the solid
 * angles the triangles subtend at a point, over 4 pi. Used to check that a
 * cage encloses its mesh. */
#include <math.h>

#include "parallel.h"
#include "seqmorph.h"

#define SM_FOUR_PI 12.566370614359172954

/* Signed solid angle of triangle (a, b, c) seen from the origin (Van
 * Oosterom and Strackee 1983); positive when the triangle's right-hand
 * normal points away from the origin. */
static double solid_angle(const double a[3], const double b[3], const double c[3])
{
    double la = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    double lb = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    double lc = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    double bc[3] = {b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2],
                    b[0] * c[1] - b[1] * c[0]};
    double det = a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2];
    double ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    double ac = a[0] * c[0] + a[1] * c[1] + a[2] * c[2];
    double bcdot = b[0] * c[0] + b[1] * c[1] + b[2] * c[2];
    return 2.0 * atan2(det, la * lb * lc + ab * lc + ac * lb + bcdot * la);
}

sm_status sm_winding_numbers(double *winding, const double *vertices, size_t vertex_count,
                             const int32_t *faces, size_t face_count, const double *points,
                             size_t point_count)
{
    if (vertex_count == 0 || face_count == 0)
        return SM_ERR_BAD_COUNT;
    sm_status status;
    if ((status = sm_check_finite(vertices, vertex_count * 3, NULL)) != SM_OK ||
        (status = sm_check_finite(points, point_count * 3, NULL)) != SM_OK ||
        (status = sm_check_triangles(faces, face_count, vertex_count, NULL)) != SM_OK)
        return status;
    ptrdiff_t n = (ptrdiff_t)point_count;
#pragma omp parallel for schedule(dynamic, 64) \
    if ((double)n * (double)face_count >= SM_PARALLEL_WORK)
    for (ptrdiff_t i = 0; i < n; i++) {
        const double *p = points + 3 * i;
        double total = 0.0;
        for (size_t f = 0; f < face_count; f++) {
            double corner[3][3];
            for (int k = 0; k < 3; k++)
                for (int d = 0; d < 3; d++)
                    corner[k][d] = vertices[3 * (size_t)faces[3 * f + k] + d] - p[d];
            total += solid_angle(corner[0], corner[1], corner[2]);
        }
        winding[i] = total / SM_FOUR_PI;
    }
    return SM_OK;
}
