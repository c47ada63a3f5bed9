/* Internal: LANES doubles at a time on GCC's vector types, for kernels that
 * take four query points at once (each lane a point), so that square roots,
 * divisions and the arctangent run as SIMD instructions: AVX2 where the
 * processor has it (a kernel's lane function carries SM_LANE_CLONES, chosen
 * when the library loads), two SSE2 halves otherwise. The square roots
 * vectorise because the library is built with -fno-math-errno. Each
 * function performs the same operations in the same order as its one-point
 * counterpart in fast_atan.h, so a point gets the same result either way. */
#ifndef SM_LANES_H
#define SM_LANES_H

#include <math.h>
#include <stdint.h>

#include "fast_atan.h"

#define LANES 4
typedef double lanes_d __attribute__((vector_size(LANES * sizeof(double))));
typedef int64_t lanes_i __attribute__((vector_size(LANES * sizeof(double))));

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define SM_LANE_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define SM_LANE_CLONES
#endif

/* Vector values cross no function boundary that is not inlined, so the
 * ABI note GCC gives for 32-byte vector arguments does not apply. */
#pragma GCC diagnostic ignored "-Wpsabi"
#define LANE_INLINE static inline __attribute__((always_inline))

LANE_INLINE lanes_d lanes_sqrt(lanes_d x)
{
    lanes_d r;
    for (int k = 0; k < LANES; k++)
        r[k] = sqrt(x[k]);
    return r;
}

LANE_INLINE lanes_d lanes_select(lanes_i mask, lanes_d yes, lanes_d no)
{
    return (lanes_d)(((lanes_i)yes & mask) | ((lanes_i)no & ~mask));
}

LANE_INLINE lanes_d lanes_splat(double x)
{
    return (lanes_d){x, x, x, x};
}

/* sm_quadrant_atan on every lane: the two branches become selects. */
LANE_INLINE lanes_d lanes_quadrant_atan(lanes_d y, lanes_d x)
{
    lanes_i swapped = y > x;
    lanes_d t = lanes_select(swapped, x, y) / lanes_select(swapped, y, x);
    lanes_i reduced = t > SM_TAN_PI_8;
    lanes_d base = lanes_select(reduced, lanes_splat(0.25 * SM_PI), lanes_splat(0.0));
    t = lanes_select(reduced, (t - 1.0) / (t + 1.0), t);
    lanes_d z = t * t;
    lanes_d angle = base + SM_ATAN_REDUCED(t, z);
    return lanes_select(swapped, 0.5 * SM_PI - angle, angle);
}

/* sm_atan2 on every lane; a lane with y and x both zero (whose quotient is
 * not a number) takes the value sm_atan2 gives it. */
LANE_INLINE lanes_d lanes_atan2(lanes_d y, lanes_d x)
{
    lanes_i y_negative = y < 0.0, x_negative = x < 0.0;
    lanes_d ay = lanes_select(y_negative, -y, y), ax = lanes_select(x_negative, -x, x);
    lanes_d angle = lanes_quadrant_atan(ay, ax);
    angle = lanes_select(x_negative, SM_PI - angle, angle);
    angle = lanes_select(y_negative, -angle, angle);
    lanes_d at_origin = lanes_select(x_negative, lanes_select(y_negative, lanes_splat(-SM_PI),
                                                               lanes_splat(SM_PI)),
                                     lanes_splat(0.0));
    return lanes_select((ay == 0.0) & (ax == 0.0), at_origin, angle);
}

#endif
