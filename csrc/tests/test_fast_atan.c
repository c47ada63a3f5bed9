/* The inline arctangent against libm's atan2: every quadrant, the axes,
 * the reduction's switch at tan(pi/8), and values near 0 and 1. */
#include "check.h"
#include "fast_atan.h"

int main(void)
{
    unsigned rng = 11;
    double worst = 0.0;
    for (int k = 0; k < 200000; k++) {
        double y = uniform(&rng, -1.0, 1.0), x = uniform(&rng, -1.0, 1.0);
        if (k % 4 == 1)
            y *= 1e-9; /* near the x axis */
        if (k % 4 == 2)
            x = y / SM_TAN_PI_8 * (1.0 + uniform(&rng, -1e-12, 1e-12)); /* at the switch */
        worst = fmax(worst, fabs(sm_atan2(y, x) - atan2(y, x)));
        if (y >= 0.0 && x >= 0.0)
            worst = fmax(worst, fabs(sm_quadrant_atan(y, x) - atan2(y, x)));
    }
    CHECK(worst < 1e-15); /* two ulps of pi */
    const double axes[][2] = {{0.0, 1.0}, {1.0, 0.0}, {0.0, -1.0}, {-1.0, 0.0}, {1.0, 1.0},
                              {-1.0, -1.0}, {0.0, 0.0}, {1e-300, 1.0}, {1.0, 1e-300}};
    for (size_t k = 0; k < sizeof axes / sizeof axes[0]; k++)
        CHECK_CLOSE(sm_atan2(axes[k][0], axes[k][1]), atan2(axes[k][0], axes[k][1]), 1e-15);
    return check_report("test_fast_atan");
}
