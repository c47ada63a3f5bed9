/* A triangle mesh's unit normals: each face's by the right-hand rule, each
 * vertex's the area-weighted sum of its faces' normalised. The template
 * fitting asks for both of the moving mesh every round (numpy's gather,
 * cross product and sums took 21 and 28 ms of 270k triangles, 6 rounds).
 * The operations are numpy's, in its order (np.cross, sums by vertex in the
 * faces' order, norm as the square root of x^2 + y^2 + z^2 summed in that
 * order, one division per coordinate), so either way gives the same bits,
 * but for normals so short or long that their squares leave a double's
 * range, which are scaled first. */
#include <math.h>

#include "seqmorph.h"

/* (b - a) x (c - a), as np.cross takes it */
static void area_normal(const double *vertices, const int32_t *f, double n[3])
{
    const double *a = vertices + 3 * (size_t)f[0], *b = vertices + 3 * (size_t)f[1],
                 *c = vertices + 3 * (size_t)f[2];
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    n[0] = u[1] * w[2] - u[2] * w[1];
    n[1] = u[2] * w[0] - u[0] * w[2];
    n[2] = u[0] * w[1] - u[1] * w[0];
}

static void normalise(double *n)
{
    double squares = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    double largest = fmax(fabs(n[0]), fmax(fabs(n[1]), fabs(n[2])));
    if (!(squares > 1e-280 && squares < 1e280) && largest > 0.0 && isfinite(largest)) {
        /* squares that underflow or overflow (numpy's formula made a sliver's
         * normal 1e140 long): scaled by the largest coordinate first */
        for (int d = 0; d < 3; d++)
            n[d] /= largest;
        squares = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    }
    double length = fmax(sqrt(squares), 1e-300);
    for (int d = 0; d < 3; d++)
        n[d] /= length;
}

sm_status sm_surface_normals(double *face_normals, double *vertex_normals,
                             const double *vertices, size_t vertex_count, const int32_t *faces,
                             size_t face_count)
{
    sm_status status = sm_check_face_indices(faces, face_count, vertex_count, NULL);
    if (status != SM_OK)
        return status;
    if (vertex_normals)
        for (size_t k = 0; k < 3 * vertex_count; k++)
            vertex_normals[k] = 0.0;
    for (size_t k = 0; k < face_count; k++) {
        const int32_t *f = faces + 3 * k;
        double n[3];
        area_normal(vertices, f, n);
        if (vertex_normals)
            for (int c = 0; c < 3; c++)
                for (int d = 0; d < 3; d++)
                    vertex_normals[3 * (size_t)f[c] + d] += n[d];
        if (face_normals) {
            normalise(n);
            for (int d = 0; d < 3; d++)
                face_normals[3 * k + d] = n[d];
        }
    }
    if (vertex_normals)
        for (size_t v = 0; v < vertex_count; v++)
            normalise(vertex_normals + 3 * v);
    return SM_OK;
}
