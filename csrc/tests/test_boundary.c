/* Patch boundaries: a closed surface has none, a square's runs round it in
 * the faces' order, a face with a repeated corner or a face given twice,
 * and the error paths. */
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
    return check_report("test_boundary");
}
