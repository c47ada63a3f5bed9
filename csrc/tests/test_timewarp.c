/* Time warping: identical sequences give the diagonal, a sequence with a
 * frame held twice gives one stall, the stall limit and the window are
 * obeyed, and the error paths. */
#include "check.h"

/* One joint moving along x: frame i at x = positions[i]. */
static void line(double *joints, const double *positions, size_t count)
{
    for (size_t i = 0; i < count; i++) {
        joints[3 * i] = positions[i];
        joints[3 * i + 1] = joints[3 * i + 2] = 0.0;
    }
}

int main(void)
{
    const double xa[] = {0, 1, 2, 3, 4}, xb[] = {0, 1, 1, 2, 3, 4};
    double a[15], b[18];
    line(a, xa, 5);
    line(b, xb, 6);
    int32_t pairs[2 * 10];
    size_t count = 0;
    CHECK(sm_timewarp(pairs, &count, a, 5, a, 5, 1, 3, 0.0) == SM_OK);
    CHECK(count == 5);
    for (size_t k = 0; k < count; k++)
        CHECK(pairs[2 * k] == (int32_t)k && pairs[2 * k + 1] == (int32_t)k);
    CHECK(sm_timewarp(pairs, &count, a, 5, b, 6, 1, 3, 0.0) == SM_OK);
    CHECK(count == 6);
    const int32_t expect[] = {0, 0, 1, 1, 1, 2, 2, 3, 3, 4, 4, 5};
    for (size_t k = 0; k < 12; k++)
        CHECK(pairs[k] == expect[k]);
    /* no stall allowed: frame counts differ, no path */
    CHECK(sm_timewarp(pairs, &count, a, 5, b, 6, 1, 0, 0.0) == SM_ERR_NO_PATH);
    /* a tight window keeps pairs near the diagonal */
    CHECK(sm_timewarp(pairs, &count, a, 5, b, 6, 1, 3, 0.25) == SM_OK);
    for (size_t k = 0; k < count; k++)
        CHECK(fabs(pairs[2 * k] / 4.0 - pairs[2 * k + 1] / 5.0) <= 0.25);
    /* a single frame against many: all of b stalls on it, allowed only up to the limit */
    CHECK(sm_timewarp(pairs, &count, a, 1, b, 6, 1, 5, 0.0) == SM_OK && count == 6);
    CHECK(sm_timewarp(pairs, &count, a, 1, b, 6, 1, 4, 0.0) == SM_ERR_NO_PATH);
    /* errors */
    double nan_joints[15];
    line(nan_joints, xa, 5);
    nan_joints[7] = NAN;
    CHECK(sm_timewarp(pairs, &count, nan_joints, 5, b, 6, 1, 3, 0.0) == SM_ERR_NOT_FINITE);
    CHECK(sm_timewarp(pairs, &count, a, 0, b, 6, 1, 3, 0.0) == SM_ERR_BAD_COUNT);
    CHECK(sm_timewarp(pairs, &count, a, 5, b, 6, 0, 3, 0.0) == SM_ERR_BAD_COUNT);
    CHECK(sm_timewarp(pairs, &count, a, 5, b, 6, 1, 65, 0.0) == SM_ERR_BAD_COUNT);
    CHECK(sm_timewarp(pairs, &count, a, 5, b, 6, 1, 3, NAN) == SM_ERR_BAD_COUNT);
    return check_report("test_timewarp");
}
