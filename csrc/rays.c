/* Ray-triangle crossings (Moller and Trumbore 1997), the first and the
 * last along each ray: how far a mesh reaches from a joint, and which cage
 * face a mesh vertex leaves through. */
#include <math.h>

#include "parallel.h"
#include "seqmorph.h"

/* Barycentric slack: a ray through an edge or a vertex hits the triangles
 * beside it (at least one of them, whatever the rounding), so no ray
 * slips through the seam between two triangles. Only the first and last
 * crossing are kept, so hitting two at one place does no harm. */
#define EDGE_SLACK 1e-12

/* The ray parameter t at which origin + t direction crosses triangle
 * (a, b, c), or NAN when it misses (degenerate triangles never hit). */
static double crossing(const double *origin, const double *direction, const double *a,
                       const double *b, const double *c)
{
    double e1[3], e2[3], s[3], h[3], q[3];
    for (int d = 0; d < 3; d++) {
        e1[d] = b[d] - a[d];
        e2[d] = c[d] - a[d];
        s[d] = origin[d] - a[d];
    }
    h[0] = direction[1] * e2[2] - direction[2] * e2[1];
    h[1] = direction[2] * e2[0] - direction[0] * e2[2];
    h[2] = direction[0] * e2[1] - direction[1] * e2[0];
    double det = e1[0] * h[0] + e1[1] * h[1] + e1[2] * h[2];
    if (det == 0.0 || !isfinite(det))
        return NAN;
    double inv = 1.0 / det;
    double u = (s[0] * h[0] + s[1] * h[1] + s[2] * h[2]) * inv;
    if (u < -EDGE_SLACK || u > 1.0 + EDGE_SLACK)
        return NAN;
    q[0] = s[1] * e1[2] - s[2] * e1[1];
    q[1] = s[2] * e1[0] - s[0] * e1[2];
    q[2] = s[0] * e1[1] - s[1] * e1[0];
    double v = (direction[0] * q[0] + direction[1] * q[1] + direction[2] * q[2]) * inv;
    if (v < -EDGE_SLACK || u + v > 1.0 + EDGE_SLACK)
        return NAN;
    return (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) * inv;
}

sm_status sm_ray_hits(int32_t *first_face, double *first_t, int32_t *last_face, double *last_t,
                      const double *vertices, size_t vertex_count, const int32_t *faces,
                      size_t face_count, const double *origins, const double *directions,
                      size_t ray_count, double t_max)
{
    if (vertex_count == 0 || face_count > INT32_MAX || isnan(t_max))
        return SM_ERR_BAD_COUNT;
    sm_status status;
    if ((status = sm_check_finite(vertices, vertex_count * 3, NULL)) != SM_OK ||
        (status = sm_check_finite(origins, ray_count * 3, NULL)) != SM_OK ||
        (status = sm_check_finite(directions, ray_count * 3, NULL)) != SM_OK)
        return status;
    if ((status = sm_check_face_indices(faces, face_count, vertex_count, NULL)) != SM_OK)
        return status;
    ptrdiff_t n = (ptrdiff_t)ray_count;
#pragma omp parallel for schedule(dynamic, 64) \
    if ((double)n * (double)face_count >= SM_PARALLEL_WORK)
    for (ptrdiff_t i = 0; i < n; i++) {
        const double *o = origins + 3 * i, *d = directions + 3 * i;
        int32_t first = -1, last = -1;
        double t_first = INFINITY, t_last = -INFINITY;
        for (size_t f = 0; f < face_count; f++) {
            const int32_t *t = faces + 3 * f;
            double hit = crossing(o, d, vertices + 3 * (size_t)t[0], vertices + 3 * (size_t)t[1],
                                  vertices + 3 * (size_t)t[2]);
            if (!(hit > 0.0 && hit <= t_max))  /* also false for NAN */
                continue;
            if (hit < t_first) {
                t_first = hit;
                first = (int32_t)f;
            }
            if (hit > t_last) {
                t_last = hit;
                last = (int32_t)f;
            }
        }
        first_face[i] = first;
        first_t[i] = t_first;
        last_face[i] = last;
        last_t[i] = t_last;
    }
    return SM_OK;
}
