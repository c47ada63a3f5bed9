/* Generalized winding numbers (Jacobson et al. 2013): the sum of the solid
 * angles the triangles subtend at a point, over 4 pi. Used to check that a
 * cage encloses its mesh. */
#include <math.h>
#include <stdlib.h>

#include "fast_atan.h"
#include "lanes.h"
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

/* Every vertex's offset from the point p and its length, 4 per vertex:
 * once per point rather than once per face corner. */
static void corners_from(double *corner, const double *vertices, size_t vertex_count,
                         const double *p)
{
    for (size_t j = 0; j < vertex_count; j++) {
        double *c = corner + 4 * j;
        for (int d = 0; d < 3; d++)
            c[d] = vertices[3 * j + d] - p[d];
        c[3] = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    }
}

static double point_winding(const double *corner, const int32_t *faces, size_t face_count)
{
    double total = 0.0;
    for (size_t f = 0; f < face_count; f++) {
        const int32_t *vid = faces + 3 * f;
        total += solid_angle(corner + 4 * (size_t)vid[0], corner + 4 * (size_t)vid[1],
                             corner + 4 * (size_t)vid[2]);
    }
    return total / SM_FOUR_PI;
}

/* The winding numbers of LANES points at once, each lane a point, on
 * lanes.h's vector types, by the same operations in the same order as
 * corners_from, solid_angle and point_winding: the same numbers either
 * way, in a quarter of the instructions with AVX2 (Strategy I cat -> lion's
 * bindings: 310.7 -> 75.1 M). corner: scratch, 4 lanes per vertex. */
SM_LANE_CLONES
static void lanes_winding(double *winding, const double *points, const double *vertices,
                          size_t vertex_count, const int32_t *faces, size_t face_count,
                          lanes_d *corner)
{
    lanes_d p[3];
    for (int d = 0; d < 3; d++)
        for (int k = 0; k < LANES; k++)
            p[d][k] = points[3 * k + d];
    for (size_t j = 0; j < vertex_count; j++) {
        lanes_d *c = corner + 4 * j;
        for (int d = 0; d < 3; d++)
            c[d] = vertices[3 * j + d] - p[d];
        c[3] = lanes_sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    }
    lanes_d total = lanes_splat(0.0);
    for (size_t f = 0; f < face_count; f++) {
        const int32_t *vid = faces + 3 * f;
        const lanes_d *a = corner + 4 * (size_t)vid[0], *b = corner + 4 * (size_t)vid[1],
                      *c = corner + 4 * (size_t)vid[2];
        lanes_d bc[3] = {b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2],
                         b[0] * c[1] - b[1] * c[0]};
        lanes_d det = a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2];
        lanes_d ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        lanes_d ac = a[0] * c[0] + a[1] * c[1] + a[2] * c[2];
        lanes_d bcdot = b[0] * c[0] + b[1] * c[1] + b[2] * c[2];
        total += 2.0 * lanes_atan2(det, a[3] * b[3] * c[3] + ab * c[3] + ac * b[3] + bcdot * a[3]);
    }
    for (int k = 0; k < LANES; k++)
        winding[k] = total[k] / SM_FOUR_PI;
}

sm_status sm_winding_numbers(double *winding, const double *vertices, size_t vertex_count,
                             const int32_t *faces, size_t face_count, const double *points,
                             size_t point_count)
{
    if (vertex_count == 0 || face_count == 0 || vertex_count > SIZE_MAX / (4 * sizeof(lanes_d)))
        return SM_ERR_BAD_COUNT;
    sm_status status;
    if ((status = sm_check_finite(vertices, vertex_count * 3, NULL)) != SM_OK ||
        (status = sm_check_finite(points, point_count * 3, NULL)) != SM_OK ||
        (status = sm_check_triangles(faces, face_count, vertex_count, NULL)) != SM_OK)
        return status;
    ptrdiff_t batch_count = (ptrdiff_t)((point_count + LANES - 1) / LANES);
    int out_of_memory = 0;
#pragma omp parallel if ((double)point_count * (double)face_count >= SM_PARALLEL_WORK)
    {
        /* the whole batches' corners in lanes, the rest's one point at a time */
        lanes_d *lanes = aligned_alloc(sizeof(lanes_d), 4 * vertex_count * sizeof(lanes_d));
        double *corner = malloc(4 * vertex_count * sizeof(double));
        if (!lanes || !corner) {
#pragma omp atomic write
            out_of_memory = 1;
        }
#pragma omp for schedule(dynamic, 16)
        for (ptrdiff_t b = 0; b < batch_count; b++) {
            if (!lanes || !corner)
                continue;
            size_t first = (size_t)b * LANES;
            if (point_count - first >= LANES) {
                lanes_winding(winding + first, points + 3 * first, vertices, vertex_count, faces,
                              face_count, lanes);
                continue;
            }
            for (size_t i = first; i < point_count; i++) {
                corners_from(corner, vertices, vertex_count, points + 3 * i);
                winding[i] = point_winding(corner, faces, face_count);
            }
        }
        free(lanes);
        free(corner);
    }
    return out_of_memory ? SM_ERR_NO_MEMORY : SM_OK;
}
