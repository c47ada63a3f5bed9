/* Dynamic time warping of two skeleton sequences (paper Sec. 3.4, after
 * Kovar and Gleicher's registration curves): the monotone path of frame
 * pairs from (0, 0) to the two last frames with the least summed frame
 * distance, where neither sequence may stand still for more than
 * `max_stall` consecutive steps and, optionally, pairs stay within a band
 * around the diagonal. */
#include <math.h>
#include <stdlib.h>

#include "parallel.h"
#include "seqmorph.h"

/* Summed distance between corresponding joints of two frames. */
static double frame_distance(const double *a, const double *b, size_t joint_count)
{
    double total = 0.0;
    for (size_t k = 0; k < joint_count; k++) {
        double dx = a[3 * k] - b[3 * k], dy = a[3 * k + 1] - b[3 * k + 1],
               dz = a[3 * k + 2] - b[3 * k + 2];
        total += sqrt(dx * dx + dy * dy + dz * dz);
    }
    return total;
}

/* States of a cell: 0 reached by a step of both sequences, 1..L by the
 * r-th consecutive step of `a` alone (b stalls), L+1..2L of `b` alone. */
sm_status sm_timewarp(int32_t *pairs, size_t *pair_count, const double *a, size_t frames_a,
                      const double *b, size_t frames_b, size_t joint_count, size_t max_stall,
                      double window)
{
    if (frames_a == 0 || frames_b == 0 || joint_count == 0 || frames_a > INT32_MAX ||
        frames_b > INT32_MAX || max_stall > 64 || isnan(window))
        return SM_ERR_BAD_COUNT;
    sm_status status;
    if ((status = sm_check_finite(a, frames_a * joint_count * 3, NULL)) != SM_OK ||
        (status = sm_check_finite(b, frames_b * joint_count * 3, NULL)) != SM_OK)
        return status;
    size_t L = max_stall, states = 2 * L + 1, cells = frames_a * frames_b;
    if (cells / frames_a != frames_b || cells > ((size_t)1 << 31) / states)
        return SM_ERR_BAD_COUNT;
    double *distance = malloc(cells * sizeof *distance);
    double *cost = malloc(cells * states * sizeof *cost);
    unsigned char *from = malloc(cells * states);
    if (!distance || !cost || !from) {
        free(distance);
        free(cost);
        free(from);
        return SM_ERR_NO_MEMORY;
    }
    ptrdiff_t na = (ptrdiff_t)frames_a;
#pragma omp parallel for schedule(dynamic, 4) \
    if ((double)na * (double)frames_b * (double)joint_count >= SM_PARALLEL_WORK)
    for (ptrdiff_t i = 0; i < na; i++)
        for (size_t j = 0; j < frames_b; j++)
            distance[(size_t)i * frames_b + j] =
                frame_distance(a + 3 * joint_count * (size_t)i, b + 3 * joint_count * j,
                               joint_count);
    double last_a = frames_a > 1 ? (double)(frames_a - 1) : 1.0;
    double last_b = frames_b > 1 ? (double)(frames_b - 1) : 1.0;
    for (size_t i = 0; i < frames_a; i++) {
        for (size_t j = 0; j < frames_b; j++) {
            double *c = cost + (i * frames_b + j) * states;
            unsigned char *f = from + (i * frames_b + j) * states;
            for (size_t s = 0; s < states; s++)
                c[s] = INFINITY;
            if (window > 0 && fabs((double)i / last_a - (double)j / last_b) > window)
                continue;
            double d = distance[i * frames_b + j];
            if (i == 0 && j == 0) {
                c[0] = d;
                continue;
            }
            if (i > 0 && j > 0) { /* both advance: from any state */
                const double *p = cost + ((i - 1) * frames_b + j - 1) * states;
                for (size_t s = 0; s < states; s++)
                    if (p[s] + d < c[0]) {
                        c[0] = p[s] + d;
                        f[0] = (unsigned char)s;
                    }
            }
            for (int side = 0; side < 2 && L > 0; side++) {
                /* side 0: a advances alone (from (i-1, j)); side 1: b alone */
                if ((side == 0 && i == 0) || (side == 1 && j == 0))
                    continue;
                const double *p = cost + ((side == 0 ? (i - 1) * frames_b + j
                                                     : i * frames_b + j - 1) * states);
                size_t first = side == 0 ? 1 : L + 1, other = side == 0 ? L + 1 : 1;
                /* a new stall starts after a joint step or a stall of the other side */
                double best = p[0];
                unsigned char best_state = 0;
                for (size_t r = 0; r < L; r++)
                    if (p[other + r] < best) {
                        best = p[other + r];
                        best_state = (unsigned char)(other + r);
                    }
                if (best + d < c[first]) {
                    c[first] = best + d;
                    f[first] = best_state;
                }
                for (size_t r = 1; r < L; r++) /* a stall goes on */
                    if (p[first + r - 1] + d < c[first + r]) {
                        c[first + r] = p[first + r - 1] + d;
                        f[first + r] = (unsigned char)(first + r - 1);
                    }
            }
        }
    }
    size_t i = frames_a - 1, j = frames_b - 1, s = 0;
    const double *end = cost + (i * frames_b + j) * states;
    for (size_t t = 1; t < states; t++)
        if (end[t] < end[s])
            s = t;
    if (!isfinite(end[s])) {
        free(distance);
        free(cost);
        free(from);
        return SM_ERR_NO_PATH;
    }
    /* Walk back, writing the pairs from the end of the buffer; then move them forward. */
    size_t capacity = frames_a + frames_b - 1, k = capacity;
    for (;;) {
        k--;
        pairs[2 * k] = (int32_t)i;
        pairs[2 * k + 1] = (int32_t)j;
        if (i == 0 && j == 0)
            break;
        size_t previous = from[(i * frames_b + j) * states + s];
        if (s == 0) {
            i--;
            j--;
        } else if (s <= L) {
            i--;
        } else {
            j--;
        }
        s = previous;
    }
    *pair_count = capacity - k;
    for (size_t m = 0; m < *pair_count; m++) {
        pairs[2 * m] = pairs[2 * (k + m)];
        pairs[2 * m + 1] = pairs[2 * (k + m) + 1];
    }
    free(distance);
    free(cost);
    free(from);
    return SM_OK;
}
