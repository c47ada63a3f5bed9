/* Patch boundaries: a closed surface has none, a square's runs round it in
 * the faces' order, a face with a repeated corner or a face given twice,
 * and the error paths; boundaries walked into loops (two, in the edges'
 * order), and the faults: a vertex started twice, a walk into a walked
 * loop, a walk that stops. */
#include "check.h"

static int same(const int32_t *got, size_t count, const int32_t *want, size_t want_count)
{
    if (count != want_count)
        return 0;
    for (size_t k = 0; k < 2 * count; k++)
        if (got[k] != want[k])
            return 0;
    return 1;
}

int main(void)
{
    int32_t boundary[2 * 3 * 8];
    size_t count = 99;
    const int32_t tetrahedron[] = {0, 2, 1, 0, 1, 3, 1, 2, 3, 2, 0, 3};
    CHECK(sm_boundary_edges(boundary, &count, tetrahedron, 4, 4) == SM_OK && count == 0);

    /* (0, 2) is shared; the first sides come first, then the second, then
     * the third */
    const int32_t square[] = {0, 1, 2, 0, 2, 3};
    const int32_t around[] = {0, 1, 1, 2, 2, 3, 3, 0};
    CHECK(sm_boundary_edges(boundary, &count, square, 2, 4) == SM_OK);
    CHECK(same(boundary, count, around, 4));
    /* more vertices than the faces use change nothing */
    CHECK(sm_boundary_edges(boundary, &count, square, 2, 9) == SM_OK);
    CHECK(same(boundary, count, around, 4));

    /* a corner twice: its side from a vertex to itself is no edge, and its
     * other two run against each other */
    const int32_t repeated[] = {0, 0, 1};
    CHECK(sm_boundary_edges(boundary, &count, repeated, 1, 2) == SM_OK && count == 0);

    /* a face given twice the same way: each side twice, none run back */
    const int32_t twice[] = {0, 1, 2, 0, 1, 2};
    const int32_t doubled[] = {0, 1, 0, 1, 1, 2, 1, 2, 2, 0, 2, 0};
    CHECK(sm_boundary_edges(boundary, &count, twice, 2, 3) == SM_OK);
    CHECK(same(boundary, count, doubled, 6));

    /* three faces on one edge (0, 1), two running it one way: the edge runs
     * back in the third, so it is on no boundary */
    const int32_t fin[] = {0, 1, 2, 1, 0, 3, 0, 1, 4};
    CHECK(sm_boundary_edges(boundary, &count, fin, 3, 5) == SM_OK && count == 6);
    for (size_t k = 0; k < count; k++)
        CHECK(!(boundary[2 * k] == 0 && boundary[2 * k + 1] == 1) &&
              !(boundary[2 * k] == 1 && boundary[2 * k + 1] == 0));

    CHECK(sm_boundary_edges(boundary, &count, square, 0, 4) == SM_OK && count == 0);
    CHECK(sm_boundary_edges(boundary, &count, square, 2, 3) == SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(count == 0);
    const int32_t negative[] = {0, -1, 2};
    CHECK(sm_boundary_edges(boundary, &count, negative, 1, 3) == SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_boundary_edges(boundary, &count, square, 2, 0) == SM_ERR_BAD_COUNT);

    /* a triangle's loop and a square's, the square's edges first */
    const int32_t two[] = {5, 6, 6, 7, 7, 8, 8, 5, 0, 1, 1, 2, 2, 0};
    const int32_t walked[] = {5, 6, 7, 8, 0, 1, 2};
    int32_t loop_vertices[7], loop_ends[7];
    size_t loops = 99;
    int fault = 99;
    CHECK(sm_boundary_loops(loop_vertices, loop_ends, &loops, &fault, two, 7, 9) == SM_OK);
    CHECK(fault == 0 && loops == 2 && loop_ends[0] == 4 && loop_ends[1] == 7);
    for (int k = 0; k < 7; k++)
        CHECK(loop_vertices[k] == walked[k]);
    const int32_t started_twice[] = {0, 1, 1, 0, 0, 2, 2, 0};
    const int32_t runs_into[] = {1, 3, 2, 3, 3, 4, 4, 1}, stops[] = {0, 1, 1, 0, 2, 3};
    CHECK(sm_boundary_loops(loop_vertices, loop_ends, &loops, &fault, started_twice, 4, 3) ==
          SM_OK);
    CHECK(fault == 1 && loops == 0);
    CHECK(sm_boundary_loops(loop_vertices, loop_ends, &loops, &fault, runs_into, 4, 5) == SM_OK);
    CHECK(fault == 2 && loops == 0);
    CHECK(sm_boundary_loops(loop_vertices, loop_ends, &loops, &fault, stops, 3, 4) == SM_OK);
    CHECK(fault == 2 && loops == 0);
    CHECK(sm_boundary_loops(loop_vertices, loop_ends, &loops, &fault, two, 0, 9) == SM_OK);
    CHECK(fault == 0 && loops == 0);
    const int32_t below_zero[] = {0, -2, -2, 0};
    CHECK(sm_boundary_loops(loop_vertices, loop_ends, &loops, &fault, below_zero, 2, 3) ==
          SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_boundary_loops(loop_vertices, loop_ends, &loops, &fault, two, 7, 8) ==
          SM_ERR_INDEX_OUT_OF_RANGE); /* vertex 8 of 8 */
    CHECK(sm_boundary_loops(loop_vertices, loop_ends, &loops, &fault, two, 7, 0) ==
          SM_ERR_BAD_COUNT);
    return check_report("test_boundary");
}
