/* Closest points on the octahedron: on a face, on an edge, at a vertex,
 * from inside, and the error paths. */
#include "check.h"

int main(void)
{
    const double queries[] = {1, 1, 1, 2, 2, 0, 3, 0, 0, 0.1, 0, 0};
    double points[12], distance[4];
    int32_t face[4];
    CHECK(sm_closest_points(points, face, distance, octahedron_vertices, 6, octahedron_faces, 8,
                            queries, 4) == SM_OK);
    /* (1, 1, 1): the centre of face x + y + z = 1 */
    for (int d = 0; d < 3; d++)
        CHECK_CLOSE(points[d], 1.0 / 3.0, 1e-12);
    CHECK_CLOSE(distance[0], sqrt(3.0) * 2.0 / 3.0, 1e-12);
    /* (2, 2, 0): the middle of the edge from (1, 0, 0) to (0, 1, 0) */
    CHECK_CLOSE(points[3], 0.5, 1e-12);
    CHECK_CLOSE(points[4], 0.5, 1e-12);
    CHECK_CLOSE(points[5], 0.0, 1e-12);
    /* (3, 0, 0): the vertex (1, 0, 0) */
    CHECK_CLOSE(points[6], 1.0, 1e-12);
    CHECK_CLOSE(distance[2], 2.0, 1e-12);
    /* from inside, near (0.1, 0, 0): a face at distance (1 - 0.1) / sqrt(3) */
    CHECK_CLOSE(distance[3], 0.9 / sqrt(3.0), 1e-12);
    for (int q = 0; q < 4; q++)
        CHECK(face[q] >= 0 && face[q] < 8);
    /* errors */
    const int32_t bad[] = {0, 1, 6};
    CHECK(sm_closest_points(points, face, distance, octahedron_vertices, 6, bad, 1, queries, 1) ==
          SM_ERR_INDEX_OUT_OF_RANGE);
    const double nan_query[] = {0, NAN, 0};
    CHECK(sm_closest_points(points, face, distance, octahedron_vertices, 6, octahedron_faces, 8,
                            nan_query, 1) == SM_ERR_NOT_FINITE);
    CHECK(sm_closest_points(points, face, distance, octahedron_vertices, 6, octahedron_faces, 0,
                            queries, 1) == SM_ERR_BAD_COUNT);
    return check_report("test_closest");
}
