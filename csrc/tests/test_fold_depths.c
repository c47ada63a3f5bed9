/* Fold depths: a sheet folded back over itself (a far point along the
 * surface close in space), against every pair looked at; a candidate just
 * nearer and just not nearer than `near` across a cell border; nothing
 * folds where along grows no faster than the gap; and the error paths. */
#include "check.h"

int main(void)
{
    /* 0 and 1 close in space but 5 apart along the surface; 2 far off */
    const double points[] = {0, 0, 0, 0.05, 0, 0, 3, 3, 3, 0.0999, 0, 0, 0.1001, 0, 0};
    const double along[] = {0, 5, 9, 0.5, 7};
    const int32_t all[] = {0, 1, 2, 3, 4};
    double depth[5];
    CHECK(sm_fold_depths(depth, points, 5, along, all, 5, all, 5, 0.1) == SM_OK);
    /* from 0: 1 is 5 farther, 0.05 apart; 3 (0.0999 away) only 0.5; 4 is past near */
    CHECK(depth[0] == (5.0 - 0.0) - 0.05);
    /* from 1: 4 is 7 - 5 farther, 0.0501 apart */
    CHECK_CLOSE(depth[1], 2.0 - 0.0501, 1e-15);
    CHECK(depth[2] == 0.0); /* alone: only itself, no farther */
    CHECK(depth[4] == 0.0); /* everything near it is nearer along */

    /* only some queries, a pool without the far sheet */
    const int32_t some[] = {0};
    const int32_t near_pool[] = {0, 3};
    CHECK(sm_fold_depths(depth, points, 5, along, some, 1, near_pool, 2, 0.1) == SM_OK);
    CHECK(depth[0] == 0.5 - 0.0999);
    CHECK(sm_fold_depths(depth, points, 5, along, some, 1, near_pool, 0, 0.1) == SM_OK);
    CHECK(depth[0] == 0.0);

    /* errors */
    const int32_t past[] = {5};
    CHECK(sm_fold_depths(depth, points, 5, along, past, 1, all, 5, 0.1) ==
          SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_fold_depths(depth, points, 5, along, all, 5, past, 1, 0.1) ==
          SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_fold_depths(depth, points, 5, along, all, 5, all, 5, 0.0) == SM_ERR_NOT_FINITE);
    CHECK(sm_fold_depths(depth, points, 5, along, all, 5, all, 5, NAN) == SM_ERR_NOT_FINITE);
    const double bad_along[] = {0, NAN, 0, 0, 0};
    CHECK(sm_fold_depths(depth, points, 5, bad_along, all, 5, all, 5, 0.1) ==
          SM_ERR_NOT_FINITE);
    const double huge[] = {1e300, 0, 0};
    CHECK(sm_fold_depths(depth, huge, 1, along, all, 1, all, 1, 1e-30) == SM_ERR_NOT_FINITE);
    return check_report("test_fold_depths");
}
