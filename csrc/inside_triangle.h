/* Internal: where a point of a triangle's plane lies in the triangle, by
 * its barycentric coordinates, and whether it lies well inside it: the test
 * by which the shortcuts of closest.c (a query on its hinted triangle) and
 * feature_normals.c (a triangle whose corners lie on one face) skip a
 * closest-point search. */
#ifndef SM_INSIDE_TRIANGLE_H
#define SM_INSIDE_TRIANGLE_H

#include <float.h>
#include <math.h>

/* A barycentric coordinate at most this puts a point on the opposite side. */
#define SM_ON_FEATURE 1e-9
/* A point within this part of a triangle's extent lies on the triangle. */
#define SM_ON_SURFACE 1e-12

/* The barycentric coordinates w (3) of point p in the plane of triangle
 * a b c (the normal equations' solution; finite for a degenerate one), and
 * whether the triangle has area (the sine of its angle at a above 1e-12). */
static inline int sm_barycentric(double w[3], const double *p, const double *a, const double *b,
                                 const double *c)
{
    double v0[3], v1[3], v2[3];
    for (int k = 0; k < 3; k++) {
        v0[k] = b[k] - a[k];
        v1[k] = c[k] - a[k];
        v2[k] = p[k] - a[k];
    }
    double d00 = v0[0] * v0[0] + v0[1] * v0[1] + v0[2] * v0[2];
    double d01 = v0[0] * v1[0] + v0[1] * v1[1] + v0[2] * v1[2];
    double d11 = v1[0] * v1[0] + v1[1] * v1[1] + v1[2] * v1[2];
    double d20 = v2[0] * v0[0] + v2[1] * v0[1] + v2[2] * v0[2];
    double d21 = v2[0] * v1[0] + v2[1] * v1[1] + v2[2] * v1[2];
    double det = d00 * d11 - d01 * d01;
    int has_area = det > 1e-24 * d00 * d11;
    if (!(fabs(det) > 1e-300))
        det = 1.0;
    w[1] = (d11 * d20 - d01 * d21) / det;
    w[2] = (d00 * d21 - d01 * d20) / det;
    w[0] = 1 - w[1] - w[2];
    return has_area;
}

/* The triangle's extent: the largest difference of two corners' coordinates. */
static inline double sm_extent(const double *a, const double *b, const double *c)
{
    double extent = 0.0;
    for (int d = 0; d < 3; d++)
        extent = fmax(extent, fmax(fabs(b[d] - a[d]), fmax(fabs(c[d] - a[d]), fabs(c[d] - b[d]))));
    return extent;
}

/* Whether p, a point of the plane of triangle a b c of extent `extent`, lies
 * inside it: each barycentric coordinate above SM_ON_FEATURE and above what
 * rounding of coordinates so far from the origin could move it by (far out,
 * a point on a side reads as a little inside either face). A triangle
 * without area has no inside. */
static inline int sm_well_inside(const double *p, const double *a, const double *b,
                                 const double *c, double extent)
{
    double magnitude = 0.0, w[3];
    for (int d = 0; d < 3; d++)
        magnitude = fmax(magnitude, fmax(fabs(a[d]), fmax(fabs(b[d]), fabs(c[d]))));
    if (!sm_barycentric(w, p, a, b, c))
        return 0;
    double margin = SM_ON_FEATURE + 64.0 * DBL_EPSILON * magnitude / extent;
    return w[0] > margin && w[1] > margin && w[2] > margin;
}

#endif
