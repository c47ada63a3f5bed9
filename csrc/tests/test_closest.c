/* Closest points on the octahedron: on a face, on an edge, at a vertex,
 * from inside; a tree queried with hints (good, bad and out of range) and
 * moved; and the error paths. */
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
    /* A tree answers the same with any hints, and follows a moved mesh. */
    sm_triangle_tree *tree = NULL;
    CHECK(sm_triangle_tree_build(&tree, octahedron_vertices, 6, octahedron_faces, 8) == SM_OK);
    const int32_t hints[] = {face[0], 7, -1, 1000};
    double hinted[12], hinted_distance[4];
    int32_t hinted_face[4];
    CHECK(sm_triangle_tree_closest(tree, hinted, hinted_face, hinted_distance, queries, 4, hints) ==
          SM_OK);
    for (int q = 0; q < 4; q++)
        CHECK_CLOSE(hinted_distance[q], distance[q], 1e-12);
    double moved[18];
    for (int k = 0; k < 18; k++)
        moved[k] = 2.0 * octahedron_vertices[k] + (k % 3 == 0 ? 5.0 : 0.0);
    CHECK(sm_triangle_tree_move(tree, moved) == SM_OK);
    const double outside[] = {5 + 2, 2, 2};
    CHECK(sm_triangle_tree_closest(tree, hinted, hinted_face, hinted_distance, outside, 1, NULL) ==
          SM_OK);
    for (int d = 0; d < 3; d++) /* the centre of the moved face x + y + z = 2 (x from 5) */
        CHECK_CLOSE(hinted[d], (d == 0 ? 5.0 : 0.0) + 2.0 / 3.0, 1e-12);
    /* one vertex pushed far out: its triangles' boxes follow it */
    const int32_t tip[] = {0};
    const double far_out[] = {20.0, 0.0, 0.0}, beyond[] = {21.0, 0.0, 0.0};
    CHECK(sm_triangle_tree_move_some(tree, tip, far_out, 1) == SM_OK);
    CHECK(sm_triangle_tree_closest(tree, hinted, hinted_face, hinted_distance, beyond, 1, NULL) ==
          SM_OK);
    CHECK_CLOSE(hinted_distance[0], 1.0, 1e-12);
    const int32_t past_end[] = {6}, negative[] = {-1};
    CHECK(sm_triangle_tree_move_some(tree, past_end, far_out, 1) == SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_triangle_tree_move_some(tree, negative, far_out, 1) == SM_ERR_INDEX_OUT_OF_RANGE);
    const double nan_position[] = {0.0, NAN, 0.0};
    CHECK(sm_triangle_tree_move_some(tree, tip, nan_position, 1) == SM_ERR_NOT_FINITE);
    CHECK(sm_triangle_tree_move_some(tree, tip, far_out, 0) == SM_OK);
    const double nan_vertices[18] = {NAN};
    CHECK(sm_triangle_tree_move(tree, nan_vertices) == SM_ERR_NOT_FINITE);
    sm_triangle_tree_free(tree);
    sm_triangle_tree_free(NULL);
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
