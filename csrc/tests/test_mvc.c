/* Mean value coordinates: partition of unity and linear precision inside,
 * outside, on a face, on an edge and at a vertex; error codes. */
#include <string.h>

#include "check.h"

/* Checks row sums and W @ cage == point for `n` points; returns max error. */
static double precision_error(const double *w, const double *points, size_t n)
{
    double worst = 0.0;
    for (size_t p = 0; p < n; p++) {
        double sum = 0.0, x[3] = {0, 0, 0};
        for (size_t j = 0; j < 6; j++) {
            sum += w[p * 6 + j];
            for (int k = 0; k < 3; k++)
                x[k] += w[p * 6 + j] * octahedron_vertices[3 * j + k];
        }
        worst = fmax(worst, fabs(sum - 1.0));
        for (int k = 0; k < 3; k++)
            worst = fmax(worst, fabs(x[k] - points[3 * p + k]));
    }
    return worst;
}

int main(void)
{
    enum { N = 200 };
    double points[3 * N], w[6 * N];
    unsigned rng = 7;
    for (size_t p = 0; p < N; p++)
        for (int k = 0; k < 3; k++)
            points[3 * p + k] = uniform(&rng, -2.0, 2.0); /* inside and outside */
    CHECK(sm_mvc_weights(w, octahedron_vertices, 6, octahedron_faces, 8, points, N, NULL) == SM_OK);
    CHECK(precision_error(w, points, N) < 1e-9);

    /* Inside a convex cage every coordinate is positive. */
    double centre[3] = {0.1, -0.2, 0.15};
    CHECK(sm_mvc_weights(w, octahedron_vertices, 6, octahedron_faces, 8, centre, 1, NULL) == SM_OK);
    for (int j = 0; j < 6; j++)
        CHECK(w[j] > 0.0);

    /* On a face, on an edge, at a vertex: only that element's vertices count. */
    double special[9] = {0.2, 0.3, 0.5, /* face 0 */
                         0.5, 0.5, 0.0, /* edge 0-2 */
                         0.0, 0.0, -1.0 /* vertex 5 */};
    CHECK(sm_mvc_weights(w, octahedron_vertices, 6, octahedron_faces, 8, special, 3, NULL) == SM_OK);
    CHECK(precision_error(w, special, 3) < 1e-12);
    CHECK_CLOSE(w[0], 0.2, 1e-12);
    CHECK_CLOSE(w[2], 0.3, 1e-12);
    CHECK_CLOSE(w[4], 0.5, 1e-12);
    CHECK_CLOSE(w[6 + 0], 0.5, 1e-12);
    CHECK_CLOSE(w[6 + 2], 0.5, 1e-12);
    CHECK_CLOSE(w[12 + 5], 1.0, 0.0);

    /* In the plane of a face but outside it (x + y + z = 1 beyond face 0). */
    double coplanar[3] = {1.5, 0.5, -1.0};
    CHECK(sm_mvc_weights(w, octahedron_vertices, 6, octahedron_faces, 8, coplanar, 1, NULL) == SM_OK);
    CHECK(precision_error(w, coplanar, 1) < 1e-9);

    /* Errors: too small, open, non-finite, bad index. */
    CHECK(sm_mvc_weights(w, octahedron_vertices, 3, octahedron_faces, 8, points, 1, NULL) == SM_ERR_BAD_COUNT);
    CHECK(sm_mvc_weights(w, octahedron_vertices, 6, octahedron_faces, 7, points, 1, NULL) == SM_ERR_OPEN_SURFACE);
    double nan_point[3] = {0.0, NAN, 0.0};
    CHECK(sm_mvc_weights(w, octahedron_vertices, 6, octahedron_faces, 8, nan_point, 1, NULL) == SM_ERR_NOT_FINITE);
    int32_t faces[24];
    memcpy(faces, octahedron_faces, sizeof faces);
    faces[7] = 6;
    CHECK(sm_mvc_weights(w, octahedron_vertices, 6, faces, 8, points, 1, NULL) == SM_ERR_INDEX_OUT_OF_RANGE);
    return check_report("test_mvc");
}
