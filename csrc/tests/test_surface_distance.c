/* Shortest paths along edges: a row of vertices walked from two seeds,
 * with and without a limit; a vertex reached by a longer path before a
 * shorter one; seeds that start nothing (past the limit, NaN, a
 * later seed of the same vertex starting farther); a vertex no edge
 * reaches; and the error paths. */
#include "check.h"

static int same(const double *got, const double *want, size_t count)
{
    for (size_t k = 0; k < count; k++)
        if (!(got[k] == want[k]))
            return 0;
    return 1;
}

int main(void)
{
    /* 0 - 1 - 2 - 3 along x, one apart; 4 apart from all */
    const double row[] = {0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0, 9, 9, 9};
    const int32_t chain[] = {0, 1, 1, 2, 3, 2};
    const int32_t seeds[] = {0, 3, 3};
    const double start[] = {0.5, 0.0, 0.25};
    double d[5];
    CHECK(sm_edge_path_distances(d, row, 5, chain, 3, seeds, start, 3, 10.0) == SM_OK);
    const double all[] = {0.5, 1.5, 1.0, 0.0, INFINITY};
    CHECK(same(d, all, 5));
    CHECK(sm_edge_path_distances(d, row, 5, chain, 3, seeds, start, 3, 1.2) == SM_OK);
    const double near[] = {0.5, INFINITY, 1.0, 0.0, INFINITY};
    CHECK(same(d, near, 5));
    /* a seed at or past the limit, or NaN, starts nothing */
    const double far[] = {10.0, NAN, NAN};
    CHECK(sm_edge_path_distances(d, row, 5, chain, 3, seeds, far, 3, 10.0) == SM_OK);
    for (int k = 0; k < 5; k++)
        CHECK(isinf(d[k]));

    /* t is reached first through a (0.9 + 2.0025), then through b, popped
     * later, by a shorter path (1 + sqrt 2): the heap's entry for the
     * first is passed over */
    const double bend[] = {0, 0, 0, 0.9, 0, 0, 0, 1, 0, 1, 2, 0};
    const int32_t routes[] = {0, 1, 1, 3, 0, 2, 2, 3};
    const int32_t one_seed[] = {0};
    const double zero[] = {0.0};
    CHECK(sm_edge_path_distances(d, bend, 4, routes, 4, one_seed, zero, 1, INFINITY) == SM_OK);
    CHECK(d[3] == 1.0 + sqrt(2.0) && d[1] == 0.9 && d[2] == 1.0 && d[0] == 0.0);

    /* nothing to walk: no edges, no seeds */
    CHECK(sm_edge_path_distances(d, row, 5, chain, 0, seeds, start, 3, 10.0) == SM_OK);
    CHECK(d[0] == 0.5 && d[3] == 0.0 && isinf(d[1]));
    CHECK(sm_edge_path_distances(d, row, 5, chain, 3, seeds, start, 0, 10.0) == SM_OK);
    CHECK(isinf(d[0]) && isinf(d[3]));

    /* errors: no vertices, an edge or a seed past the vertices, a NaN vertex */
    CHECK(sm_edge_path_distances(d, row, 0, chain, 0, seeds, start, 0, 10.0) ==
          SM_ERR_BAD_COUNT);
    const int32_t past[] = {0, 5};
    CHECK(sm_edge_path_distances(d, row, 5, past, 1, seeds, start, 1, 10.0) ==
          SM_ERR_INDEX_OUT_OF_RANGE);
    const int32_t negative[] = {-1};
    CHECK(sm_edge_path_distances(d, row, 5, chain, 3, negative, start, 1, 10.0) ==
          SM_ERR_INDEX_OUT_OF_RANGE);
    const double nan_vertex[] = {0, 0, 0, NAN, 0, 0};
    CHECK(sm_edge_path_distances(d, nan_vertex, 2, chain, 1, seeds, start, 1, 10.0) ==
          SM_ERR_NOT_FINITE);
    return check_report("test_surface_distance");
}
