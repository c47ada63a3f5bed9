/* The nearest point on a set of closed polylines: which one it lies on and
 * where along it, as a fraction of its length. The unfolding lays a lifted
 * rim along the piece's boundary loop this way (some 90 rims a compatible
 * mesh, each against every loop of its piece). */
#include <math.h>

#include "seqmorph.h"

sm_status sm_nearest_on_loops(int32_t *which, double *fraction, const double *points,
                              size_t point_count, const double *loop_points,
                              const int32_t *loop_ends, size_t loop_count)
{
    if (loop_count == 0 || loop_count > INT32_MAX)
        return SM_ERR_BAD_COUNT;
    for (size_t l = 0; l < loop_count; l++)
        if (loop_ends[l] <= (l ? loop_ends[l - 1] : 0))
            return SM_ERR_BAD_COUNT; /* a loop of no points, or ends out of order */
    size_t loop_point_count = (size_t)loop_ends[loop_count - 1];
    sm_status status = sm_check_finite(points, 3 * point_count, NULL);
    if (status == SM_OK)
        status = sm_check_finite(loop_points, 3 * loop_point_count, NULL);
    if (status != SM_OK)
        return status;
    for (size_t p = 0; p < point_count; p++) {
        const double *x = points + 3 * p;
        double best = INFINITY;
        which[p] = 0;
        fraction[p] = 0.0;
        for (size_t l = 0; l < loop_count; l++) {
            size_t first = l ? (size_t)loop_ends[l - 1] : 0, last = (size_t)loop_ends[l];
            double along = 0.0, total = 0.0, nearest = INFINITY, at = 0.0;
            for (size_t i = first; i < last; i++) {
                const double *a = loop_points + 3 * i;
                const double *b = loop_points + 3 * (i + 1 < last ? i + 1 : first);
                double step[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
                double offset[3] = {x[0] - a[0], x[1] - a[1], x[2] - a[2]};
                double square = step[0] * step[0] + step[1] * step[1] + step[2] * step[2];
                double length = sqrt(square);
                double t = (offset[0] * step[0] + offset[1] * step[1] + offset[2] * step[2]) /
                           fmax(square, 1e-300);
                t = fmin(fmax(t, 0.0), 1.0);
                double gap[3] = {offset[0] - t * step[0], offset[1] - t * step[1],
                                 offset[2] - t * step[2]};
                double distance = gap[0] * gap[0] + gap[1] * gap[1] + gap[2] * gap[2];
                if (distance < nearest) {
                    nearest = distance;
                    at = along + t * length;
                }
                along += length;
                total += length;
            }
            if (nearest < best) {
                best = nearest;
                which[p] = (int32_t)l;
                fraction[p] = total > 0.0 ? at / total : 0.0;
            }
        }
    }
    return SM_OK;
}
