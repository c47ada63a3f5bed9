/* Internal: an inline arctangent, to about an ulp, where libm's atan2 was a
 * third of the mean value and winding number kernels' time. Reduced to
 * |t| <= tan(pi/8) (t = y / x or x / y, then (t - 1) / (t + 1) above
 * tan(pi/8)) and evaluated by Cephes' rational approximation of atan
 * (S. Moshier). */
#ifndef SM_FAST_ATAN_H
#define SM_FAST_ATAN_H

#define SM_PI 3.14159265358979323846
#define SM_TAN_PI_8 0.41421356237309504880

static const double SM_ATAN_P[5] = {-8.750608600031904122785e-1, -1.615753718733365076637e1,
                                    -7.500855792314704667340e1, -1.228866684490136173410e2,
                                    -6.485021904942025371773e1};
static const double SM_ATAN_Q[5] = {2.485846490142306297962e1, 1.650270098316988542046e2,
                                    4.328810604912902668951e2, 4.853903996359136964868e2,
                                    1.945506571482613964425e2};

/* atan(t) for |t| <= tan(pi/8), z = t * t, by the rational approximation:
 * a macro so that the one-point path (double) and mvc.c's lanes (GCC
 * vectors) evaluate it with the same operations in the same order. */
#define SM_ATAN_NUM(z)                                                                         \
    ((((SM_ATAN_P[0] * (z) + SM_ATAN_P[1]) * (z) + SM_ATAN_P[2]) * (z) + SM_ATAN_P[3]) * (z) +     \
     SM_ATAN_P[4])
#define SM_ATAN_DEN(z)                                                                         \
    ((((((z) + SM_ATAN_Q[0]) * (z) + SM_ATAN_Q[1]) * (z) + SM_ATAN_Q[2]) * (z) + SM_ATAN_Q[3]) *   \
         (z) +                                                                                 \
     SM_ATAN_Q[4])
#define SM_ATAN_REDUCED(t, z) ((t) + (t) * (z) * SM_ATAN_NUM(z) / SM_ATAN_DEN(z))

/* atan(y / x) for y, x >= 0, not both zero: an angle in [0, pi/2]. */
static inline double sm_quadrant_atan(double y, double x)
{
    int swapped = y > x;
    double t = swapped ? x / y : y / x, base = 0.0;
    if (t > SM_TAN_PI_8) {
        base = 0.25 * SM_PI;
        t = (t - 1.0) / (t + 1.0);
    }
    double z = t * t;
    double angle = base + SM_ATAN_REDUCED(t, z);
    return swapped ? 0.5 * SM_PI - angle : angle;
}

/* atan2(y, x) in (-pi, pi], 0 for (0, 0) as libm gives for +0. */
static inline double sm_atan2(double y, double x)
{
    double ay = y < 0.0 ? -y : y, ax = x < 0.0 ? -x : x;
    if (ay == 0.0 && ax == 0.0)
        return x < 0.0 ? (y < 0.0 ? -SM_PI : SM_PI) : 0.0;
    double angle = sm_quadrant_atan(ay, ax);
    if (x < 0.0)
        angle = SM_PI - angle;
    return y < 0.0 ? -angle : angle;
}

#endif
