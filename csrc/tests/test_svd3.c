/* 3 x 3 singular value decompositions: A = U S V^T with S descending and
 * non-negative and U, V orthogonal, for random, rank-deficient, graded
 * (singular values 5, 5 2^-20, 5 2^-50, each to its own digits), zero,
 * tiny and huge matrices; NaN refused. */
#include <string.h>

#include "check.h"

/* The largest error of U S V^T against A, and of U^T U and V V^T against
 * the identity, over `count` matrices; checks the order and signs of S. */
static double worst_error(const double *a, size_t count, double *scale_out)
{
    double u[9 * 8], s[3 * 8], vt[9 * 8], worst = 0.0;
    CHECK(count <= 8);
    CHECK(sm_svd3(u, s, vt, a, count) == SM_OK);
    for (size_t m = 0; m < count; m++) {
        const double *um = u + 9 * m, *sm = s + 3 * m, *vm = vt + 9 * m, *am = a + 9 * m;
        CHECK(sm[0] >= sm[1] && sm[1] >= sm[2] && sm[2] >= 0.0);
        double scale = sm[0] > 0 ? sm[0] : 1.0;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double product = 0.0, uu = 0.0, vv = 0.0;
                for (int k = 0; k < 3; k++) {
                    product += um[3 * i + k] * sm[k] * vm[3 * k + j];
                    uu += um[3 * k + i] * um[3 * k + j];
                    vv += vm[3 * i + k] * vm[3 * j + k];
                }
                double identity = i == j ? 1.0 : 0.0;
                worst = fmax(worst, fabs(product - am[3 * i + j]) / scale);
                worst = fmax(worst, fmax(fabs(uu - identity), fabs(vv - identity)));
            }
        if (scale_out)
            scale_out[m] = sm[0];
    }
    return worst;
}

int main(void)
{
    unsigned seed = 3u;
    double random[9 * 8];
    for (int k = 0; k < 9 * 8; k++)
        random[k] = uniform(&seed, -1.0, 1.0);
    CHECK(worst_error(random, 8, NULL) < 1e-14);
    /* rank 2 (a triangle's gradient): the outer products of two pairs */
    double rank2[9 * 4];
    for (int m = 0; m < 4; m++)
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                rank2[9 * m + 3 * i + j] = random[9 * m + i] * random[9 * m + 3 + j] +
                                           random[9 * m + 6 + i] * random[9 * m + 3 + (j + 1) % 3];
    CHECK(worst_error(rank2, 4, NULL) < 1e-14);
    /* graded: orthogonal columns (3, 4, 0), (-4, 3, 0) 2^-20 and (0, 0, 5) 2^-50,
     * rows permuted: exactly, singular values 5, 5 2^-20 and 5 2^-50 */
    const double small = ldexp(1.0, -20), tiny = ldexp(1.0, -50);
    const double graded[9] = {0, 0, 5 * tiny, 3, -4 * small, 0, 4, 3 * small, 0};
    CHECK(worst_error(graded, 1, NULL) < 1e-15);
    double u[9], sv[3], vt[9];
    CHECK(sm_svd3(u, sv, vt, graded, 1) == SM_OK);
    CHECK_CLOSE(sv[0], 5.0, 1e-14);
    CHECK_CLOSE(sv[1] / (5 * small), 1.0, 1e-14); /* small singular values keep their digits */
    CHECK_CLOSE(sv[2] / (5 * tiny), 1.0, 1e-14);
    /* zero, a single entry, tiny and huge (no under- or overflow) */
    double special[9 * 4] = {0};
    special[9 + 5] = -5.0;
    for (int k = 0; k < 9; k++) {
        special[18 + k] = 1e-300 * random[k];
        special[27 + k] = 1e300 * random[9 + k];
    }
    double scales[4];
    CHECK(worst_error(special, 4, scales) < 1e-14);
    CHECK(scales[0] == 0.0 && scales[1] == 5.0 && scales[2] > 0.0 && isfinite(scales[3]));
    double bad[9] = {1, 0, 0, 0, NAN, 0, 0, 0, 1};
    CHECK(sm_svd3(u, sv, vt, bad, 1) == SM_ERR_NOT_FINITE);
    CHECK(sm_svd3(u, sv, vt, bad, 0) == SM_OK);
    return check_report("test_svd3");
}
