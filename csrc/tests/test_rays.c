/* Ray crossings on the octahedron: first and last faces and parameters,
 * t_max, misses, rays through edges and corners, and the error paths. */
#include "check.h"

/* Rays from the centre of turned octahedra through each edge's midpoint and
 * each corner, where two or four triangles meet: every one crosses the
 * surface there (t = 1), whatever the rounding. Returns the misses. */
static int seam_misses(void)
{
    static const int32_t edge_ends[12][2] = {{0, 2}, {0, 3}, {0, 4}, {0, 5}, {1, 2}, {1, 3},
                                             {1, 4}, {1, 5}, {2, 4}, {2, 5}, {3, 4}, {3, 5}};
    unsigned state = 7;
    int misses = 0;
    for (int trial = 0; trial < 200; trial++) {
        /* a rotation about a random axis by a random angle (Rodrigues) */
        double k[3] = {uniform(&state, -1, 1), uniform(&state, -1, 1), uniform(&state, -1, 1)};
        double norm = sqrt(k[0] * k[0] + k[1] * k[1] + k[2] * k[2]);
        double angle = uniform(&state, 0, 3.1), c = cos(angle), s = sin(angle);
        for (int d = 0; d < 3; d++)
            k[d] /= norm;
        double turned[18];
        for (int v = 0; v < 6; v++) {
            const double *p = octahedron_vertices + 3 * v;
            double dot = k[0] * p[0] + k[1] * p[1] + k[2] * p[2];
            double cross[3] = {k[1] * p[2] - k[2] * p[1], k[2] * p[0] - k[0] * p[2],
                               k[0] * p[1] - k[1] * p[0]};
            for (int d = 0; d < 3; d++)
                turned[3 * v + d] = p[d] * c + cross[d] * s + k[d] * dot * (1 - c);
        }
        double origins[54] = {0}, directions[54];
        for (int e = 0; e < 12; e++)
            for (int d = 0; d < 3; d++)
                directions[3 * e + d] =
                    0.5 * (turned[3 * edge_ends[e][0] + d] + turned[3 * edge_ends[e][1] + d]);
        for (int v = 0; v < 6; v++)
            for (int d = 0; d < 3; d++)
                directions[36 + 3 * v + d] = turned[3 * v + d];
        int32_t first[18], last[18];
        double tf[18], tl[18];
        if (sm_ray_hits(first, tf, last, tl, turned, 6, octahedron_faces, 8, origins, directions,
                        18, INFINITY) != SM_OK)
            return -1;
        for (int r = 0; r < 18; r++)
            misses += !(first[r] >= 0 && fabs(tf[r] - 1.0) < 1e-9);
    }
    return misses;
}

int main(void)
{
    CHECK(seam_misses() == 0);

    /* From the centre along +x: one crossing at t = 0.5 (the surface at x = 1
     * is reached at t = 1 for direction (1, 0, 0); scale by 2 to get 0.5). */
    const double origins[] = {0, 0, 0, -3, 0.1, 0.1, 5, 5, 5};
    const double directions[] = {2, 0, 0, 1, 0, 0, 1, 0, 0};
    int32_t first[3], last[3];
    double tf[3], tl[3];
    CHECK(sm_ray_hits(first, tf, last, tl, octahedron_vertices, 6, octahedron_faces, 8, origins,
                      directions, 3, INFINITY) == SM_OK);
    CHECK(first[0] >= 0 && first[0] == last[0]);
    CHECK_CLOSE(tf[0], 0.5, 1e-12);
    /* through the whole octahedron: enters at x = -0.8, leaves at x = 0.8 */
    CHECK(first[1] >= 0 && last[1] >= 0 && first[1] != last[1]);
    CHECK_CLOSE(tf[1], 2.2, 1e-12);
    CHECK_CLOSE(tl[1], 3.8, 1e-12);
    CHECK(first[2] == -1 && last[2] == -1 && isinf(tf[2]) && tf[2] > 0 && isinf(tl[2]) &&
          tl[2] < 0);
    /* t_max cuts the second crossing off */
    CHECK(sm_ray_hits(first, tf, last, tl, octahedron_vertices, 6, octahedron_faces, 8,
                      origins + 3, directions + 3, 1, 3.0) == SM_OK);
    CHECK(first[0] == last[0]);
    CHECK_CLOSE(tl[0], 2.2, 1e-12);
    /* a degenerate face (repeated vertex) is never crossed, and is allowed */
    const int32_t degenerate[] = {0, 0, 2};
    CHECK(sm_ray_hits(first, tf, last, tl, octahedron_vertices, 6, degenerate, 1, origins,
                      directions, 1, INFINITY) == SM_OK);
    CHECK(first[0] == -1);
    /* errors */
    const int32_t bad[] = {0, 1, 9};
    CHECK(sm_ray_hits(first, tf, last, tl, octahedron_vertices, 6, bad, 1, origins, directions,
                      1, INFINITY) == SM_ERR_INDEX_OUT_OF_RANGE);
    const double nan_origin[] = {0, NAN, 0};
    CHECK(sm_ray_hits(first, tf, last, tl, octahedron_vertices, 6, octahedron_faces, 8,
                      nan_origin, directions, 1, INFINITY) == SM_ERR_NOT_FINITE);
    CHECK(sm_ray_hits(first, tf, last, tl, octahedron_vertices, 6, octahedron_faces, 8, origins,
                      directions, 1, NAN) == SM_ERR_BAD_COUNT);
    CHECK(sm_ray_hits(first, tf, last, tl, octahedron_vertices, 0, octahedron_faces, 8, origins,
                      directions, 1, INFINITY) == SM_ERR_BAD_COUNT);
    return check_report("test_rays");
}
