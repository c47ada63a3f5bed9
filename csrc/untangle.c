/* Untangling a plane triangle mesh: the free vertices of folded triangles
 * are moved, one at a time, to where their triangles all have area again.
 *
 * Each vertex minimises a convex penalty of its own position x: over its
 * triangles k, phi(r_k) with r_k = s_k(x) - min_area, s_k the triangle's
 * doubled signed area (linear in x), and phi(r) = sqrt(r^2 + smoothing^2) - r,
 * which is about -2r for a folded triangle and falls towards 0 as the
 * triangle opens (the untangling function of Escobar et al., 2003). Being
 * convex in x, it is minimised by damped Newton steps; sweeps over the
 * vertices (Gauss-Seidel) repeat while triangles stay below min_area. A
 * vertex whose neighbours leave it no place (its star has an empty kernel)
 * settles where the folds are least, and later sweeps may free it as its
 * neighbours move. Also the triangles' doubled signed areas alone, by which
 * the unfolding finds the folds of each placing (some 380 times a
 * compatible mesh; 0.7 ms a call in numpy at 135k vertices). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "seqmorph.h"

#define NEWTON_STEPS 8
/* A vertex has settled when its last step moved it less than this part of
 * sqrt(smoothing) (a length at the triangles' scale): the steps after that
 * only crept towards the minimum, and were most of the untangling's time
 * (135k vertices onto the lion: 6.2 -> 2.7 s, flipped triangles 0.32 %
 * either way). */
#define SETTLED 1e-3
/* Sweeps go on while they remove folds: they stop once this many in a row
 * have left no fewer folded triangles than the fewest seen, and the
 * vertices are given back as they were then. Sweeps only creep once the
 * folds left are held in place (by held vertices around them), and later
 * sweeps sometimes fold more again. The 135k horse onto the lion's 349
 * untanglings, all but 13 of which had run all 30 sweeps: 68 % of the
 * sweeps (1.80 -> 1.38 s), 82.2k triangles left folded in their planes
 * instead of 87.2k; 4 or 6 in a row flipped 20-40 more triangles in the end
 * at 135k vertices, 8 no more than before. */
#define PATIENCE 8

static double doubled_area(const double *uv, const int32_t *f)
{
    const double *a = uv + 2 * f[0], *b = uv + 2 * f[1], *c = uv + 2 * f[2];
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

static int repeats_a_corner(const int32_t *f)
{
    return f[0] == f[1] || f[1] == f[2] || f[2] == f[0];
}

/* The other two corners (a, b) of each of vertex v's triangles `around`
 * (count), in the order that makes (v, a, b) counter-clockwise: ab (4 per
 * triangle). Gathered once per vertex, as its neighbours stay put while it
 * settles. */
static void gather_corners(const double *uv, const int32_t *faces, const int32_t *around,
                           size_t count, int32_t v, double *ab)
{
    for (size_t k = 0; k < count; k++) {
        const int32_t *f = faces + 3 * around[k];
        int corner = f[0] == v ? 0 : f[1] == v ? 1 : 2;
        const double *a = uv + 2 * f[(corner + 1) % 3], *b = uv + 2 * f[(corner + 2) % 3];
        ab[4 * k] = a[0];
        ab[4 * k + 1] = a[1];
        ab[4 * k + 2] = b[0];
        ab[4 * k + 3] = b[1];
    }
}

/* The penalty at x over the triangles whose other corners are `ab` (count),
 * keeping each triangle's r and q (rq, 2 per triangle), from which slopes()
 * takes the gradient at x without a second square root. s2: smoothing^2. */
static double penalty(const double *ab, size_t count, const double *x, double min_area,
                      double s2, double *rq)
{
    double total = 0.0;
    for (size_t k = 0; k < count; k++) {
        const double *a = ab + 4 * k, *b = a + 2;
        /* s = (a - x) x (b - x), counter-clockwise (x, a, b) positive */
        double s = (a[0] - x[0]) * (b[1] - x[1]) - (a[1] - x[1]) * (b[0] - x[0]);
        double r = s - min_area, q = sqrt(r * r + s2);
        total += q - r;
        rq[2 * k] = r;
        rq[2 * k + 1] = q;
    }
    return total;
}

/* The penalty's gradient (2) and Hessian (3: xx, xy, yy) where penalty()
 * kept `rq`. */
static void slopes(const double *ab, size_t count, const double *rq, double s2,
                   double *gradient, double *hessian)
{
    gradient[0] = gradient[1] = hessian[0] = hessian[1] = hessian[2] = 0.0;
    for (size_t k = 0; k < count; k++) {
        const double *a = ab + 4 * k, *b = a + 2;
        double n0 = a[1] - b[1], n1 = b[0] - a[0];
        double r = rq[2 * k], q = rq[2 * k + 1];
        double slope = r / q - 1.0, curve = s2 / (q * q * q);
        gradient[0] += slope * n0;
        gradient[1] += slope * n1;
        hessian[0] += curve * n0 * n0;
        hessian[1] += curve * n0 * n1;
        hessian[2] += curve * n1 * n1;
    }
}

/* Newton steps for the vertex at x, whose triangles' other corners are
 * `ab` (count); returns whether it moved. rq, trial_rq: room for penalty()'s
 * 2 * count values each. A step's gradient is taken from the rq its last
 * accepted trial left, not computed afresh with a second square root per
 * triangle (the 135k horse's 349 untanglings 1.99 -> 1.79 s, the same
 * numbers to the bit). */
static int settle(double *x, const double *ab, size_t count, double min_area, double smoothing,
                  double *rq, double *trial_rq)
{
    double s2 = smoothing * smoothing;
    double now = penalty(ab, count, x, min_area, s2, rq);
    int step = 0;
    for (; step < NEWTON_STEPS; step++) {
        double g[2], h[3];
        slopes(ab, count, rq, s2, g, h);
        /* a little of the diagonal keeps the step defined where all
         * triangles pull along one line */
        double ridge = 1e-9 * (h[0] + h[2]) + 1e-300;
        double h0 = h[0] + ridge, h2 = h[2] + ridge, det = h0 * h2 - h[1] * h[1];
        double d0 = -(h2 * g[0] - h[1] * g[1]) / det, d1 = -(h0 * g[1] - h[1] * g[0]) / det;
        if (!isfinite(d0) || !isfinite(d1))
            break;
        double t = 1.0, trial[2], then = now;
        for (; t > 1e-4; t *= 0.5) {
            trial[0] = x[0] + t * d0;
            trial[1] = x[1] + t * d1;
            if ((then = penalty(ab, count, trial, min_area, s2, trial_rq)) < now)
                break;
        }
        if (t <= 1e-4)
            break;
        x[0] = trial[0];
        x[1] = trial[1];
        now = then;
        double *kept = rq;
        rq = trial_rq;
        trial_rq = kept;
        if (t * t * (d0 * d0 + d1 * d1) < SETTLED * SETTLED * smoothing)
            return 1; /* moved, and settled */
    }
    return step > 0;
}

sm_status sm_untangle_plane(double *uv, size_t vertex_count, const int32_t *faces,
                            size_t face_count, const int32_t *movable, double min_area,
                            double smoothing, size_t sweeps, size_t *folded_left)
{
    if (vertex_count == 0 || vertex_count > INT32_MAX || face_count > INT32_MAX)
        return SM_ERR_BAD_COUNT;
    if (!isfinite(min_area) || min_area < 0.0 || !isfinite(smoothing) || smoothing <= 0.0)
        return SM_ERR_NOT_FINITE;
    sm_status status = sm_check_face_indices(faces, face_count, vertex_count, NULL);
    if (status != SM_OK)
        return status;
    if ((status = sm_check_finite(uv, 2 * vertex_count, NULL)) != SM_OK)
        return status;
    /* each vertex's triangles, as offsets into one list */
    size_t *start = calloc(vertex_count + 1, sizeof *start);
    size_t *fill = malloc(vertex_count * sizeof *fill);
    int32_t *around = malloc((3 * face_count + 1) * sizeof *around);
    /* Which triangles are below min_area, and how many of them each vertex
     * has, kept from sweep to sweep: only the triangles of vertices that
     * moved are checked again (with the corners gathered once per settle:
     * the 135k horse onto the lion, all its calls, 2.55 -> 2.1 s). */
    unsigned char *below = malloc(face_count + 1);
    int32_t *below_at = calloc(vertex_count, sizeof *below_at);
    unsigned char *is_stale = calloc(face_count + 1, 1);
    int32_t *stale = malloc((face_count + 1) * sizeof *stale);
    /* which triangles are folded (area <= 0), and the vertices where the
     * fewest were */
    unsigned char *folded = malloc(face_count + 1);
    double *fewest_uv = malloc(2 * vertex_count * sizeof *fewest_uv);
    double *corners = NULL; /* a vertex's triangles' other corners, 4 per triangle */
    double *rq = NULL;      /* settle()'s r and q, 2 per triangle, twice */
    if (!start || !fill || !around || !below || !below_at || !is_stale || !stale || !folded ||
        !fewest_uv) {
        status = SM_ERR_NO_MEMORY;
        goto done;
    }
    /* A triangle with a corner twice has no area wherever its corners go:
     * it is left out, or its vertices would chase it every sweep. */
    for (size_t e = 0; e < 3 * face_count; e++)
        if (!repeats_a_corner(faces + 3 * (e / 3)))
            start[faces[e] + 1]++;
    for (size_t v = 0; v < vertex_count; v++) {
        start[v + 1] += start[v];
        fill[v] = start[v];
    }
    for (size_t e = 0; e < 3 * face_count; e++)
        if (!repeats_a_corner(faces + 3 * (e / 3)))
            around[fill[faces[e]]++] = (int32_t)(e / 3);
    size_t most = 1;
    for (size_t v = 0; v < vertex_count; v++)
        if (start[v + 1] - start[v] > most)
            most = start[v + 1] - start[v];
    corners = malloc(4 * most * sizeof *corners);
    rq = malloc(4 * most * sizeof *rq);
    if (!corners || !rq) {
        status = SM_ERR_NO_MEMORY;
        goto done;
    }

    size_t below_count = 0, stale_count = 0, folded_count = 0;
    for (size_t k = 0; k < face_count; k++) {
        const int32_t *f = faces + 3 * k;
        double area = doubled_area(uv, f);
        folded[k] = area <= 0.0;
        folded_count += folded[k];
        below[k] = !repeats_a_corner(f) && area < min_area;
        below_count += below[k];
        for (int c = 0; c < 3 && below[k]; c++)
            below_at[f[c]]++;
    }
    size_t fewest = folded_count, fewest_at = 0, sweep = 0;
    memcpy(fewest_uv, uv, 2 * vertex_count * sizeof *uv);
    while (sweep < sweeps && below_count > 0 && sweep - fewest_at < PATIENCE) {
        /* a sweep moves the vertices with a triangle below min_area as it began */
        int moved = 0;
        for (size_t v = 0; v < vertex_count; v++) {
            if (!below_at[v] || !movable[v])
                continue;
            size_t count = start[v + 1] - start[v];
            gather_corners(uv, faces, around + start[v], count, (int32_t)v, corners);
            if (!settle(uv + 2 * v, corners, count, min_area, smoothing, rq, rq + 2 * most))
                continue;
            moved = 1;
            for (size_t k = start[v]; k < start[v + 1]; k++)
                if (!is_stale[around[k]]) {
                    is_stale[around[k]] = 1;
                    stale[stale_count++] = around[k];
                }
        }
        if (!moved)
            break; /* every later sweep would be the same */
        for (size_t i = 0; i < stale_count; i++) {
            int32_t k = stale[i];
            const int32_t *f = faces + 3 * k;
            double area = doubled_area(uv, f);
            unsigned char now = area < min_area;
            is_stale[k] = 0;
            folded_count = folded_count - folded[k] + (area <= 0.0);
            folded[k] = area <= 0.0;
            if (now == below[k])
                continue;
            below[k] = now;
            below_count = now ? below_count + 1 : below_count - 1;
            for (int c = 0; c < 3; c++)
                below_at[f[c]] += now ? 1 : -1;
        }
        stale_count = 0;
        sweep++;
        if (folded_count < fewest) {
            fewest = folded_count;
            fewest_at = sweep;
            memcpy(fewest_uv, uv, 2 * vertex_count * sizeof *uv);
        }
    }
    if (folded_count > fewest)
        memcpy(uv, fewest_uv, 2 * vertex_count * sizeof *uv);
    *folded_left = fewest;
done:
    free(start);
    free(fill);
    free(around);
    free(below);
    free(below_at);
    free(is_stale);
    free(stale);
    free(folded);
    free(fewest_uv);
    free(corners);
    free(rq);
    return status;
}

sm_status sm_plane_doubled_areas(double *areas, const double *uv, size_t vertex_count,
                                 const int32_t *faces, size_t face_count)
{
    sm_status status = sm_check_face_indices(faces, face_count, vertex_count, NULL);
    if (status != SM_OK)
        return status;
    for (size_t k = 0; k < face_count; k++)
        areas[k] = doubled_area(uv, faces + 3 * k);
    return SM_OK;
}
