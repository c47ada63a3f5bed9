/* Connected components: labels in order of the lowest vertex, isolated
 * vertices, edge order not mattering, and the error paths. */
#include "check.h"

int main(void)
{
    /* 0-3-5 and 1-2, 4 alone, 6-7 */
    const int32_t edges[] = {5, 3, 3, 0, 2, 1, 7, 6};
    const int32_t reversed[] = {6, 7, 1, 2, 0, 3, 3, 5};
    const int32_t expect[] = {0, 1, 1, 0, 2, 0, 3, 3};
    int32_t labels[8];
    size_t count = 0;
    CHECK(sm_connected_components(labels, &count, 8, edges, 4) == SM_OK);
    CHECK(count == 4);
    for (int i = 0; i < 8; i++)
        CHECK(labels[i] == expect[i]);
    CHECK(sm_connected_components(labels, &count, 8, reversed, 4) == SM_OK);
    for (int i = 0; i < 8; i++)
        CHECK(labels[i] == expect[i]);
    CHECK(sm_connected_components(labels, &count, 3, edges, 0) == SM_OK && count == 3);
    CHECK(sm_connected_components(labels, &count, 5, edges, 4) == SM_ERR_INDEX_OUT_OF_RANGE);
    const int32_t negative[] = {0, -1};
    CHECK(sm_connected_components(labels, &count, 5, negative, 1) == SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_connected_components(labels, &count, 0, edges, 0) == SM_ERR_BAD_COUNT);
    return check_report("test_components");
}
