/* Placing vertices by weights: a square's centre at the mean of its
 * corners, a weighted mean on a line, the same by Cholesky and by LU; a
 * part reaching no held vertex, a zero row, and the error paths, each
 * leaving uv as it was. Mean value weights of a right triangle, a flat
 * corner and an edge of no length, and their error paths. */
#include <string.h>

#include "check.h"

static int near(double a, double b) { return fabs(a - b) < 1e-12; }

int main(void)
{
    /* corners 0-3 of the unit square held, its centre 4 placed */
    double uv[10] = {0, 0, 1, 0, 1, 1, 0, 1, 7, 7}, before[10];
    const unsigned char placed[5] = {0, 0, 0, 0, 1};
    const int32_t rows[] = {4, 4, 4, 4, 0, 1}, cols[] = {0, 1, 2, 3, 4, 4};
    const double ones[] = {1, 1, 1, 1, 1, 1};
    for (int symmetric = 0; symmetric < 2; symmetric++) {
        uv[8] = uv[9] = 7;
        CHECK(sm_place_by_weights(uv, 5, placed, rows, cols, ones, 6, symmetric) == SM_OK);
        CHECK(near(uv[8], 0.5) && near(uv[9], 0.5) && uv[2] == 1 && uv[3] == 0);
    }
    /* a line 0 - 1 - 2, vertex 1 pulled twice as hard towards 0 at x = 0
     * as towards 2 at x = 3 */
    double line[6] = {0, 0, 5, 5, 3, 0};
    const unsigned char middle[3] = {0, 1, 0};
    const int32_t line_rows[] = {1, 1}, line_cols[] = {0, 2};
    const double line_weights[] = {2, 1};
    CHECK(sm_place_by_weights(line, 3, middle, line_rows, line_cols, line_weights, 2, 0) == SM_OK);
    CHECK(near(line[2], 1.0) && near(line[3], 0.0));

    /* everything placed: no part reaches a held vertex */
    const unsigned char all[5] = {1, 1, 1, 1, 1};
    memcpy(before, uv, sizeof uv);
    CHECK(sm_place_by_weights(uv, 5, all, rows, cols, ones, 6, 1) == SM_ERR_UNANCHORED);
    CHECK(memcmp(before, uv, sizeof uv) == 0);
    /* the centre tied to its corners with no weight: singular either way */
    const double zeros[] = {0, 0, 0, 0, 0, 0};
    CHECK(sm_place_by_weights(uv, 5, placed, rows, cols, zeros, 6, 1) ==
          SM_ERR_NOT_POSITIVE_DEFINITE);
    CHECK(sm_place_by_weights(uv, 5, placed, rows, cols, zeros, 6, 0) == SM_ERR_SINGULAR);
    CHECK(memcmp(before, uv, sizeof uv) == 0);
    /* nothing placed: nothing moves */
    const unsigned char none[5] = {0};
    CHECK(sm_place_by_weights(uv, 5, none, rows, cols, ones, 6, 0) == SM_OK);
    CHECK(memcmp(before, uv, sizeof uv) == 0);

    const int32_t past[] = {4, 5};
    CHECK(sm_place_by_weights(uv, 5, placed, past, cols, ones, 2, 0) ==
          SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_place_by_weights(uv, 5, placed, rows, past, ones, 2, 0) ==
          SM_ERR_INDEX_OUT_OF_RANGE);
    const double nan_weight[] = {1, NAN, 1, 1, 1, 1};
    CHECK(sm_place_by_weights(uv, 5, placed, rows, cols, nan_weight, 6, 0) == SM_ERR_NOT_FINITE);
    uv[0] = INFINITY;
    CHECK(sm_place_by_weights(uv, 5, placed, rows, cols, ones, 6, 0) == SM_ERR_NOT_FINITE);
    uv[0] = 0;
    CHECK(sm_place_by_weights(uv, 0, placed, rows, cols, ones, 6, 0) == SM_ERR_BAD_COUNT);
    CHECK(memcmp(before, uv, sizeof uv) == 0);

    /* a right triangle, its right angle at 0 and legs of 1 and 2: there
     * tan(45) = 1 over each leg; at 1, tan(atan(2) / 2) over its two sides */
    const double right[] = {0, 0, 0, 1, 0, 0, 0, 2, 0};
    const int32_t triangle[] = {0, 1, 2};
    int32_t w_rows[6], w_cols[6];
    double w[6];
    CHECK(sm_mean_value_weights(w_rows, w_cols, w, right, 3, triangle, 1) == SM_OK);
    const int32_t want_rows[] = {0, 0, 1, 1, 2, 2}, want_cols[] = {1, 2, 2, 0, 0, 1};
    for (int k = 0; k < 6; k++)
        CHECK(w_rows[k] == want_rows[k] && w_cols[k] == want_cols[k]);
    double at_1 = tan(0.5 * atan(2.0)), at_2 = tan(0.5 * atan(0.5));
    CHECK(near(w[0], 1.0) && near(w[1], 0.5));
    CHECK(near(w[2], at_1 / sqrt(5.0)) && near(w[3], at_1));
    CHECK(near(w[4], at_2 / 2.0) && near(w[5], at_2 / sqrt(5.0)));
    /* a corner of 180 degrees (2 between 0 and 1): tan(90) as large as acos
     * makes it, finite; an edge of no length: 1 over 1e-300 */
    const double flat[] = {0, 0, 0, 2, 0, 0, 1, 0, 0};
    const int32_t through[] = {0, 1, 2}, twice[] = {0, 0, 1};
    CHECK(sm_mean_value_weights(w_rows, w_cols, w, flat, 3, through, 1) == SM_OK);
    CHECK(isfinite(w[4]) && w[4] > 1e15 && w[5] > 1e15);
    CHECK(sm_mean_value_weights(w_rows, w_cols, w, right, 3, twice, 1) == SM_OK);
    CHECK(w[0] == 1.0 / 1e-300);
    const int32_t past_end[] = {0, 1, 3};
    CHECK(sm_mean_value_weights(w_rows, w_cols, w, right, 3, past_end, 1) ==
          SM_ERR_INDEX_OUT_OF_RANGE);
    const double not_finite[] = {0, 0, 0, NAN, 0, 0, 0, 2, 0};
    CHECK(sm_mean_value_weights(w_rows, w_cols, w, not_finite, 3, triangle, 1) ==
          SM_ERR_NOT_FINITE);
    CHECK(sm_mean_value_weights(w_rows, w_cols, w, right, 3, triangle, 0) == SM_OK);
    return check_report("test_placement");
}
