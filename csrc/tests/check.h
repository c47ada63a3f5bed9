/* A minimal test harness and the fixtures the C unit tests share. */
#ifndef SM_TEST_CHECK_H
#define SM_TEST_CHECK_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "seqmorph.h"

static int check_failures;

#define CHECK(cond)                                                                  \
    do {                                                                             \
        if (!(cond)) {                                                               \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
            check_failures++;                                                        \
        }                                                                            \
    } while (0)

#define CHECK_CLOSE(a, b, tol) CHECK(fabs((a) - (b)) <= (tol))

static inline int check_report(const char *name)
{
    if (check_failures)
        fprintf(stderr, "%s: %d check(s) failed\n", name, check_failures);
    else
        printf("%s: all checks passed\n", name);
    return check_failures ? 1 : 0;
}

/* Deterministic uniform numbers in [lo, hi). */
static inline double uniform(unsigned *state, double lo, double hi)
{
    *state = *state * 1103515245u + 12345u;
    return lo + (hi - lo) * ((*state >> 8) & 0xffffff) / (double)0x1000000;
}

/* The regular octahedron with vertices at +-1 on each axis, faces outward. */
static const double octahedron_vertices[18] = {1, 0, 0, -1, 0, 0, 0, 1, 0,
                                               0, -1, 0, 0, 0, 1, 0, 0, -1};
static const int32_t octahedron_faces[24] = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4,
                                             2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};

#endif
