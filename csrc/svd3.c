/* Singular value decompositions of many 3 x 3 matrices: the stretch
 * guard's triangle gradients, thousands a round. LAPACK's, through numpy,
 * costs some 3 us a matrix, most of it per-matrix overhead; this one a
 * fifth of that.
 *
 * One-sided Jacobi (Hestenes): plane rotations V applied to the columns of
 * A until they are orthogonal to rounding, so A V = U S column by column.
 * It works on A itself, not on A^T A (whose eigenvectors for two small
 * singular values are ill determined: a sliver's gradient, singular values
 * 1, 1e-6 and 0, came back 7e-11 off that way), and on A scaled by a power
 * of two to entries of order 1 (exact), so tiny and huge matrices neither
 * underflow nor overflow. */
#include <math.h>

#include "parallel.h"
#include "seqmorph.h"

#define SWEEPS 30 /* converges in 3-6; a bound for matrices rounding keeps from settling */

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross(double out[3], const double a[3], const double b[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* A unit vector orthogonal to the unit vector a. */
static void orthogonal(double out[3], const double a[3])
{
    int least = fabs(a[0]) <= fabs(a[1]) ? (fabs(a[0]) <= fabs(a[2]) ? 0 : 2)
                                          : (fabs(a[1]) <= fabs(a[2]) ? 1 : 2);
    double e[3] = {0, 0, 0};
    e[least] = 1.0;
    cross(out, a, e);
    double length = sqrt(dot(out, out));
    for (int d = 0; d < 3; d++)
        out[d] /= length;
}

/* Rotates columns p and q of w (and of v) to make them orthogonal; returns
 * whether they were not already, to rounding. */
static int rotate(double w[3][3], double v[3][3], int p, int q)
{
    double alpha = dot(w[p], w[p]), beta = dot(w[q], w[q]), gamma = dot(w[p], w[q]);
    if (!(fabs(gamma) > 1e-15 * sqrt(alpha * beta)))
        return 0;
    double zeta = (beta - alpha) / (2.0 * gamma);
    double t = (zeta >= 0 ? 1.0 : -1.0) / (fabs(zeta) + sqrt(1.0 + zeta * zeta));
    double c = 1.0 / sqrt(1.0 + t * t), s = c * t;
    for (int d = 0; d < 3; d++) {
        double wp = w[p][d], wq = w[q][d], vp = v[p][d], vq = v[q][d];
        w[p][d] = c * wp - s * wq;
        w[q][d] = s * wp + c * wq;
        v[p][d] = c * vp - s * vq;
        v[q][d] = s * vp + c * vq;
    }
    return 1;
}

static void svd_one(double u[9], double s[3], double vt[9], const double a[9])
{
    double largest = 0.0;
    for (int k = 0; k < 9; k++)
        largest = fabs(a[k]) > largest ? fabs(a[k]) : largest;
    if (largest == 0.0) { /* A = 0: U and V the identity */
        for (int k = 0; k < 9; k++)
            u[k] = vt[k] = k % 4 == 0 ? 1.0 : 0.0;
        s[0] = s[1] = s[2] = 0.0;
        return;
    }
    int exponent = 0;
    frexp(largest, &exponent);
    /* w[k]: column k of A, scaled; v[k]: column k of V */
    double w[3][3], v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int k = 0; k < 3; k++)
        for (int d = 0; d < 3; d++)
            w[k][d] = ldexp(a[3 * d + k], -exponent);
    for (int sweep = 0; sweep < SWEEPS; sweep++)
        if (!(rotate(w, v, 0, 1) | rotate(w, v, 0, 2) | rotate(w, v, 1, 2)))
            break;
    double length[3];
    int order[3] = {0, 1, 2}; /* columns by length, longest first */
    for (int k = 0; k < 3; k++)
        length[k] = sqrt(dot(w[k], w[k]));
    for (int i = 0; i < 2; i++)
        for (int j = i + 1; j < 3; j++)
            if (length[order[j]] > length[order[i]]) {
                int swap = order[i];
                order[i] = order[j];
                order[j] = swap;
            }
    double left[3][3];
    for (int k = 0; k < 3; k++) {
        int c = order[k];
        s[k] = ldexp(length[c], exponent);
        for (int d = 0; d < 3; d++)
            vt[3 * k + d] = v[c][d];
        if (length[c] > 0) { /* the longest is, A not being 0 */
            for (int d = 0; d < 3; d++)
                left[k][d] = w[c][d] / length[c];
        } else if (k == 1) {
            orthogonal(left[1], left[0]);
        } else {
            cross(left[2], left[0], left[1]);
        }
    }
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++)
            u[3 * i + k] = left[k][i]; /* U's columns are the left vectors */
}

sm_status sm_svd3(double *u, double *s, double *vt, const double *a, size_t count)
{
    sm_status status = sm_check_finite(a, 9 * count, NULL);
    if (status != SM_OK)
        return status;
    ptrdiff_t n = (ptrdiff_t)count;
/* some 300 flops a matrix, about a point-triangle evaluation's ten */
#pragma omp parallel for schedule(dynamic, 256) if (10.0 * (double)n >= SM_PARALLEL_WORK)
    for (ptrdiff_t k = 0; k < n; k++)
        svd_one(u + 9 * k, s + 3 * k, vt + 9 * k, a + 9 * k);
    return SM_OK;
}
