/* Mean value coordinates of points with respect to a closed triangle cage
 * (Ju, Schaefer, Warren, "Mean value coordinates for closed triangular
 * meshes", 2005), with the degenerate cases of their pseudo-code: a point
 * at a cage vertex, on a face or edge, and in the plane of a face but
 * outside it. */
#include <math.h>
#include <stdlib.h>

#include "edge_table.h"
#include "fast_atan.h"
#include "lanes.h"
#include "parallel.h"
#include "seqmorph.h"

/* A point this close to a cage vertex (relative to the cage's size) takes
 * that vertex's value. */
#define VERTEX_SNAP 1e-12
/* pi - h below this: the point lies on the triangle (h is half the sum of
 * the triangle's three projected arc lengths, pi on the triangle). */
#define ON_FACE_EPS 1e-10
/* |s_i| below this: the point lies in the triangle's plane, outside it, and
 * the triangle contributes nothing. */
#define COPLANAR_EPS 1e-10
/* sin(theta) below this: the point is on the line through a cage edge (and
 * so in the plane of both faces beside it). */
#define COLLINEAR_EPS 1e-14

/* Per-point scratch: unit directions and distances (and their inverses) to
 * cage vertices, and for every cage edge its projected arc length (angle)
 * theta, with the half-angle sine and cosine, sin and cos of theta, and
 * 1 / sin theta: per edge once rather than per face corner twice. */
typedef struct mvc_scratch {
    double *unit, *dist, *inv_dist;
    double *theta, *half_sin, *half_cos, *sin_theta, *cos_theta, *inv_sin;
} mvc_scratch;

static int scratch_alloc(mvc_scratch *s, size_t vertex_count, size_t edge_count)
{
    s->unit = malloc(3 * vertex_count * sizeof(double));
    s->dist = malloc(2 * vertex_count * sizeof(double));
    s->theta = malloc(6 * edge_count * sizeof(double));
    if (!s->unit || !s->dist || !s->theta) {
        free(s->unit);
        free(s->dist);
        free(s->theta);
        return 0;
    }
    s->inv_dist = s->dist + vertex_count;
    s->half_sin = s->theta + edge_count;
    s->half_cos = s->theta + 2 * edge_count;
    s->sin_theta = s->theta + 3 * edge_count;
    s->cos_theta = s->theta + 4 * edge_count;
    s->inv_sin = s->theta + 5 * edge_count;
    return 1;
}

static void scratch_free(mvc_scratch *s)
{
    free(s->unit);
    free(s->dist);
    free(s->theta);
}

static double cage_diagonal(const double *v, size_t n)
{
    double lo[3] = {v[0], v[1], v[2]}, hi[3] = {v[0], v[1], v[2]};
    for (size_t i = 1; i < n; i++)
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], v[3 * i + k]);
            hi[k] = fmax(hi[k], v[3 * i + k]);
        }
    return sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

/* Coordinates of one point x; row has vertex_count entries. Returns 0 when
 * they cannot be normalised. */
static int point_weights(double *row, const double *x, const double *cage,
                         size_t vertex_count, const int32_t *faces, size_t face_count,
                         const sm_edge_table *edges, double snap, mvc_scratch *s)
{
    for (size_t j = 0; j < vertex_count; j++)
        row[j] = 0.0;

    for (size_t j = 0; j < vertex_count; j++) {
        double dx = cage[3 * j] - x[0], dy = cage[3 * j + 1] - x[1], dz = cage[3 * j + 2] - x[2];
        double d = sqrt(dx * dx + dy * dy + dz * dz);
        if (d < snap) {
            row[j] = 1.0;
            return 1;
        }
        double inv = 1.0 / d;
        s->dist[j] = d;
        s->inv_dist[j] = inv;
        s->unit[3 * j] = dx * inv;
        s->unit[3 * j + 1] = dy * inv;
        s->unit[3 * j + 2] = dz * inv;
    }

    /* Each edge's angle theta seen from x, shared by its two faces, kept as
     * its half-angle sine and cosine: for unit vectors a, b those are
     * |a - b| / 2 and |a + b| / 2, accurate near 0 and pi, where the paper's
     * 2 asin(l / 2) loses half the digits; and they give sin(h) and cos(h)
     * of every face by angle addition, without further sines. */
    for (size_t e = 0; e < edges->edge_count; e++) {
        const double *a = s->unit + 3 * edges->edge_vertices[2 * e];
        const double *b = s->unit + 3 * edges->edge_vertices[2 * e + 1];
        double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
        double px = a[0] + b[0], py = a[1] + b[1], pz = a[2] + b[2];
        double half_sin = 0.5 * sqrt(dx * dx + dy * dy + dz * dz);
        double half_cos = 0.5 * sqrt(px * px + py * py + pz * pz);
        s->theta[e] = 2.0 * sm_quadrant_atan(half_sin, half_cos);
        s->half_sin[e] = half_sin;
        s->half_cos[e] = half_cos;
        s->sin_theta[e] = 2.0 * half_sin * half_cos;
        s->cos_theta[e] = half_cos * half_cos - half_sin * half_sin;
        s->inv_sin[e] = 1.0 / s->sin_theta[e]; /* infinite on an edge's line: skipped below */
    }

    for (size_t f = 0; f < face_count; f++) {
        const int32_t *vid = faces + 3 * f;
        double th[3], sn[3], cs[3], hs[3], hc[3], inv_sn[3], d[3];
        for (int i = 0; i < 3; i++) {
            /* theta_i is the arc opposite corner i: edge (i+1 -> i+2). */
            int32_t e = edges->face_edges[3 * f + (i + 1) % 3];
            th[i] = s->theta[e];
            hs[i] = s->half_sin[e];
            hc[i] = s->half_cos[e];
            sn[i] = s->sin_theta[e];
            cs[i] = s->cos_theta[e];
            inv_sn[i] = s->inv_sin[e];
            d[i] = s->dist[vid[i]];
        }
        double h = 0.5 * (th[0] + th[1] + th[2]);
        if (SM_PI - h < ON_FACE_EPS) {
            /* x lies on this face: 2D barycentric coordinates. */
            double w[3], sum = 0.0;
            for (int i = 0; i < 3; i++) {
                w[i] = sn[i] * d[(i + 2) % 3] * d[(i + 1) % 3];
                sum += w[i];
            }
            if (!(sum > 0.0))
                return 0;
            for (size_t j = 0; j < vertex_count; j++)
                row[j] = 0.0;
            for (int i = 0; i < 3; i++)
                row[vid[i]] += w[i] / sum;
            return 1;
        }
        if (sn[0] < COLLINEAR_EPS || sn[1] < COLLINEAR_EPS || sn[2] < COLLINEAR_EPS)
            continue; /* x is in the face's plane, outside it */

        const double *u0 = s->unit + 3 * vid[0], *u1 = s->unit + 3 * vid[1],
                     *u2 = s->unit + 3 * vid[2];
        double det = u0[0] * (u1[1] * u2[2] - u1[2] * u2[1]) -
                     u0[1] * (u1[0] * u2[2] - u1[2] * u2[0]) +
                     u0[2] * (u1[0] * u2[1] - u1[1] * u2[0]);
        double sign = det < 0.0 ? -1.0 : 1.0;
        /* h is the sum of the three half-angles. */
        double sin01 = hs[0] * hc[1] + hc[0] * hs[1], cos01 = hc[0] * hc[1] - hs[0] * hs[1];
        double sin_h = sin01 * hc[2] + cos01 * hs[2], cos_h = cos01 * hc[2] - sin01 * hs[2];
        double c[3], sgn_s[3];
        int coplanar = 0;
        for (int i = 0; i < 3; i++) {
            int ip = (i + 1) % 3, im = (i + 2) % 3;
            /* sin(h - theta_i) expanded so no further sine is evaluated. */
            double sin_h_minus = sin_h * cs[i] - cos_h * sn[i];
            c[i] = 2.0 * sin_h * sin_h_minus * inv_sn[ip] * inv_sn[im] - 1.0;
            c[i] = c[i] < -1.0 ? -1.0 : (c[i] > 1.0 ? 1.0 : c[i]);
            sgn_s[i] = sign * sqrt(1.0 - c[i] * c[i]);
            if (fabs(sgn_s[i]) <= COPLANAR_EPS)
                coplanar = 1;
        }
        if (coplanar)
            continue;
        for (int i = 0; i < 3; i++) {
            int ip = (i + 1) % 3, im = (i + 2) % 3;
            row[vid[i]] += (th[i] - c[ip] * th[im] - c[im] * th[ip]) * s->inv_dist[vid[i]] *
                           inv_sn[ip] / sgn_s[im];
        }
    }

    double total = 0.0;
    for (size_t j = 0; j < vertex_count; j++)
        total += row[j];
    if (!isfinite(total) || fabs(total) < 1e-300)
        return 0;
    for (size_t j = 0; j < vertex_count; j++)
        row[j] /= total;
    return 1;
}

/* ---- Four points at a time ----
 *
 * The general case of point_weights for LANES points at once, on lanes.h's
 * vector types (0.77 -> 0.28 s for 42k points in a 484-face cage with
 * AVX2). Every lane performs the same operations in the same order as
 * point_weights, so a point gets the same coordinates either way. A lane
 * that meets any degenerate case (a cage vertex within snap, the point on
 * a face, on an edge's line or in a face's plane) is flagged and left to
 * point_weights. */

/* Per-batch scratch, lane-interleaved: [vertex or edge][lane]. */
typedef struct lanes_scratch {
    lanes_d *unit, *inv_dist, *sum; /* sum: each cage vertex's weight before normalising */
    lanes_d *theta, *half_sin, *half_cos, *inv_sin;
} lanes_scratch;

static int lanes_scratch_alloc(lanes_scratch *s, size_t vertex_count, size_t edge_count)
{
    s->unit = aligned_alloc(sizeof(lanes_d), 5 * vertex_count * sizeof(lanes_d));
    s->theta = aligned_alloc(sizeof(lanes_d), 4 * edge_count * sizeof(lanes_d));
    if (!s->unit || !s->theta) {
        free(s->unit);
        free(s->theta);
        return 0;
    }
    s->inv_dist = s->unit + 3 * vertex_count;
    s->sum = s->unit + 4 * vertex_count;
    s->half_sin = s->theta + edge_count;
    s->half_cos = s->theta + 2 * edge_count;
    s->inv_sin = s->theta + 3 * edge_count;
    return 1;
}

static void lanes_scratch_free(lanes_scratch *s)
{
    free(s->unit);
    free(s->theta);
}

/* Coordinates of the LANES points at x into the LANES rows from `weights` on.
 * Returns a bit mask of the lanes left to point_weights. */
SM_LANE_CLONES
static unsigned lanes_weights(double *weights, const double *x, const double *cage,
                              size_t vertex_count, const int32_t *faces, size_t face_count,
                              const sm_edge_table *edges, double snap, lanes_scratch *s)
{
    lanes_d px, py, pz;
    for (int k = 0; k < LANES; k++) {
        px[k] = x[3 * k];
        py[k] = x[3 * k + 1];
        pz[k] = x[3 * k + 2];
    }
    lanes_i flagged = {0};
    for (size_t j = 0; j < vertex_count; j++) {
        lanes_d dx = cage[3 * j] - px, dy = cage[3 * j + 1] - py, dz = cage[3 * j + 2] - pz;
        lanes_d d = lanes_sqrt(dx * dx + dy * dy + dz * dz);
        flagged |= d < snap;
        lanes_d inv = 1.0 / d;
        s->inv_dist[j] = inv;
        s->unit[3 * j] = dx * inv;
        s->unit[3 * j + 1] = dy * inv;
        s->unit[3 * j + 2] = dz * inv;
        s->sum[j] = lanes_splat(0.0);
    }

    for (size_t e = 0; e < edges->edge_count; e++) {
        const lanes_d *a = s->unit + 3 * edges->edge_vertices[2 * e];
        const lanes_d *b = s->unit + 3 * edges->edge_vertices[2 * e + 1];
        lanes_d dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
        lanes_d qx = a[0] + b[0], qy = a[1] + b[1], qz = a[2] + b[2];
        lanes_d half_sin = 0.5 * lanes_sqrt(dx * dx + dy * dy + dz * dz);
        lanes_d half_cos = 0.5 * lanes_sqrt(qx * qx + qy * qy + qz * qz);
        s->theta[e] = 2.0 * lanes_quadrant_atan(half_sin, half_cos);
        s->half_sin[e] = half_sin;
        s->half_cos[e] = half_cos;
        s->inv_sin[e] = 1.0 / (2.0 * half_sin * half_cos);
    }

    for (size_t f = 0; f < face_count; f++) {
        const int32_t *vid = faces + 3 * f;
        lanes_d th[3], sn[3], cs[3], hs[3], hc[3], inv_sn[3];
        for (int i = 0; i < 3; i++) {
            int32_t e = edges->face_edges[3 * f + (i + 1) % 3];
            th[i] = s->theta[e];
            hs[i] = s->half_sin[e];
            hc[i] = s->half_cos[e];
            sn[i] = 2.0 * hs[i] * hc[i];
            cs[i] = hc[i] * hc[i] - hs[i] * hs[i];
            inv_sn[i] = s->inv_sin[e];
        }
        lanes_d h = 0.5 * (th[0] + th[1] + th[2]);
        flagged |= SM_PI - h < ON_FACE_EPS;
        flagged |= (sn[0] < COLLINEAR_EPS) | (sn[1] < COLLINEAR_EPS) | (sn[2] < COLLINEAR_EPS);

        const lanes_d *u0 = s->unit + 3 * vid[0], *u1 = s->unit + 3 * vid[1],
                      *u2 = s->unit + 3 * vid[2];
        lanes_d det = u0[0] * (u1[1] * u2[2] - u1[2] * u2[1]) -
                      u0[1] * (u1[0] * u2[2] - u1[2] * u2[0]) +
                      u0[2] * (u1[0] * u2[1] - u1[1] * u2[0]);
        lanes_d sign = lanes_select(det < 0.0, lanes_splat(-1.0), lanes_splat(1.0));
        lanes_d sin01 = hs[0] * hc[1] + hc[0] * hs[1], cos01 = hc[0] * hc[1] - hs[0] * hs[1];
        lanes_d sin_h = sin01 * hc[2] + cos01 * hs[2], cos_h = cos01 * hc[2] - sin01 * hs[2];
        lanes_d c[3], sgn_s[3];
        for (int i = 0; i < 3; i++) {
            int ip = (i + 1) % 3, im = (i + 2) % 3;
            lanes_d sin_h_minus = sin_h * cs[i] - cos_h * sn[i];
            c[i] = 2.0 * sin_h * sin_h_minus * inv_sn[ip] * inv_sn[im] - 1.0;
            c[i] = lanes_select(c[i] < -1.0, lanes_splat(-1.0),
                                lanes_select(c[i] > 1.0, lanes_splat(1.0), c[i]));
            sgn_s[i] = sign * lanes_sqrt(1.0 - c[i] * c[i]);
            lanes_d magnitude = lanes_select(sgn_s[i] < 0.0, -sgn_s[i], sgn_s[i]);
            flagged |= magnitude <= COPLANAR_EPS;
        }
        for (int i = 0; i < 3; i++) {
            int ip = (i + 1) % 3, im = (i + 2) % 3;
            s->sum[vid[i]] += (th[i] - c[ip] * th[im] - c[im] * th[ip]) * s->inv_dist[vid[i]] *
                              inv_sn[ip] / sgn_s[im];
        }
    }

    lanes_d total = lanes_splat(0.0);
    for (size_t j = 0; j < vertex_count; j++)
        total += s->sum[j];
    unsigned left = 0;
    for (int k = 0; k < LANES; k++) {
        if (flagged[k] || !isfinite(total[k]) || fabs(total[k]) < 1e-300) {
            left |= 1u << k;
            continue;
        }
        double *row = weights + (size_t)k * vertex_count;
        for (size_t j = 0; j < vertex_count; j++)
            row[j] = s->sum[j][k] / total[k];
    }
    return left;
}

sm_status sm_mvc_weights(double *weights,
                         const double *cage_vertices, size_t cage_vertex_count,
                         const int32_t *cage_faces, size_t cage_face_count,
                         const double *points, size_t point_count,
                         size_t *bad_index)
{
    if (cage_vertex_count < 4 || cage_face_count < 4 || cage_vertex_count > INT32_MAX ||
        point_count > SIZE_MAX / cage_vertex_count)
        return SM_ERR_BAD_COUNT;
    sm_status status;
    if ((status = sm_check_finite(cage_vertices, 3 * cage_vertex_count, NULL)) != SM_OK ||
        (status = sm_check_finite(points, 3 * point_count, NULL)) != SM_OK ||
        (status = sm_check_triangles(cage_faces, cage_face_count, cage_vertex_count, NULL)) != SM_OK)
        return status;
    sm_edge_table edges;
    if ((status = sm_edge_table_build(&edges, cage_faces, cage_face_count, NULL)) != SM_OK)
        return status;

    double snap = VERTEX_SNAP * cage_diagonal(cage_vertices, cage_vertex_count);
    int out_of_memory = 0;
    size_t first_undefined = SIZE_MAX;
    ptrdiff_t count = (ptrdiff_t)point_count;
    ptrdiff_t batch_count = (count + LANES - 1) / LANES;

#pragma omp parallel if ((double)count * (double)cage_face_count >= SM_PARALLEL_WORK)
    {
        mvc_scratch scratch = {0};
        lanes_scratch lanes = {0};
        int ok = scratch_alloc(&scratch, cage_vertex_count, edges.edge_count);
        if (ok && !lanes_scratch_alloc(&lanes, cage_vertex_count, edges.edge_count)) {
            scratch_free(&scratch);
            ok = 0;
        }
        if (!ok) {
#pragma omp atomic write
            out_of_memory = 1;
        }
#pragma omp for schedule(dynamic, 16)
        for (ptrdiff_t b = 0; b < batch_count; b++) {
            if (!ok)
                continue;
            size_t first = (size_t)b * LANES;
            size_t n = point_count - first < LANES ? point_count - first : LANES;
            unsigned left = (1u << n) - 1;
            if (n == LANES)
                left = lanes_weights(weights + first * cage_vertex_count, points + 3 * first,
                                     cage_vertices, cage_vertex_count, cage_faces,
                                     cage_face_count, &edges, snap, &lanes);
            for (size_t k = 0; k < n; k++) {
                size_t p = first + k;
                if (!(left >> k & 1u) ||
                    point_weights(weights + p * cage_vertex_count, points + 3 * p, cage_vertices,
                                  cage_vertex_count, cage_faces, cage_face_count, &edges, snap,
                                  &scratch))
                    continue;
#pragma omp critical(sm_mvc_undefined)
                if (p < first_undefined)
                    first_undefined = p;
            }
        }
        if (ok) {
            scratch_free(&scratch);
            lanes_scratch_free(&lanes);
        }
    }
    sm_edge_table_free(&edges);
    if (out_of_memory)
        return SM_ERR_NO_MEMORY;
    if (first_undefined != SIZE_MAX) {
        if (bad_index)
            *bad_index = first_undefined;
        return SM_ERR_UNDEFINED_WEIGHTS;
    }
    return SM_OK;
}
