/* Nearest points on closed polylines: a square worked by hand and a far
 * copy of it, a loop of one point, and the error paths. */
#include "check.h"

static int near(double a, double b) { return fabs(a - b) < 1e-15; }

int main(void)
{
    /* the unit square, then the same 5 above it */
    const double loops[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0,
                            0, 0, 5, 1, 0, 5, 1, 1, 5, 0, 1, 5};
    const int32_t ends[] = {4, 8};
    const double points[] = {0.5, -0.1, 0, 1.2, 0.5, 0, -0.3, 0.25, 0.1, 2, 2, 0, 0.5, 0.5, 4.9};
    int32_t which[5];
    double fraction[5];
    CHECK(sm_nearest_on_loops(which, fraction, points, 5, loops, ends, 2) == SM_OK);
    const int32_t want_which[] = {0, 0, 0, 0, 1};
    const double want_fraction[] = {0.125, 0.375, 0.9375, 0.5, 0.125};
    for (int k = 0; k < 5; k++)
        CHECK(which[k] == want_which[k] && near(fraction[k], want_fraction[k]));
    /* a loop of one point, at the origin, then the far square: nowhere along
     * it but its start */
    const double single_then_far[] = {0, 0, 0, 0, 0, 5, 1, 0, 5, 1, 1, 5, 0, 1, 5};
    const int32_t one[] = {1, 5};
    CHECK(sm_nearest_on_loops(which, fraction, points, 1, single_then_far, one, 2) == SM_OK);
    CHECK(which[0] == 0 && fraction[0] == 0.0);

    CHECK(sm_nearest_on_loops(which, fraction, points, 1, loops, ends, 0) == SM_ERR_BAD_COUNT);
    const int32_t empty_loop[] = {4, 4}, backwards[] = {8, 4};
    CHECK(sm_nearest_on_loops(which, fraction, points, 1, loops, empty_loop, 2) ==
          SM_ERR_BAD_COUNT);
    CHECK(sm_nearest_on_loops(which, fraction, points, 1, loops, backwards, 2) ==
          SM_ERR_BAD_COUNT);
    const double not_finite[] = {NAN, 0, 0};
    CHECK(sm_nearest_on_loops(which, fraction, not_finite, 1, loops, ends, 2) ==
          SM_ERR_NOT_FINITE);
    return check_report("test_polylines");
}
