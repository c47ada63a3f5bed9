/* Ray crossings on the octahedron: first and last faces and parameters,
 * t_max, misses, and the error paths. */
#include "check.h"

int main(void)
{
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
