/* Placing vertices at the weighted mean of their neighbours, the others
 * held (Tutte, Floater): one sparse solve, CHOLMOD where the weights are
 * the same both ways along every edge (an SPD system), LU otherwise (KLU
 * or UMFPACK, csrc/sparse_lu.c); and Floater's mean value weights for it.
 * The unfolding's placings and its disks' mean value parameterizations,
 * some 250 a compatible mesh of a few hundred vertices each: their
 * numbering, check and assembly took a quarter of their time in numpy,
 * the weights 0.3 ms a patch. */
#include <math.h>
#include <stdlib.h>

#include "seqmorph.h"

/* Floater's weights for corner `corner` of each face, into the blocks
 * `corner` * 2 (towards the next corner) and `corner` * 2 + 1 (towards the
 * one after) of face_count entries each. */
static void corner_weights(const double *v, const int32_t *faces, size_t face_count, int corner,
                           int32_t *rows, int32_t *cols, double *weights)
{
    size_t to_next = 2 * (size_t)corner * face_count, to_last = to_next + face_count;
    for (size_t k = 0; k < face_count; k++) {
        const int32_t *f = faces + 3 * k;
        int32_t i = f[corner], j = f[(corner + 1) % 3], l = f[(corner + 2) % 3];
        double a[3], b[3];
        for (int d = 0; d < 3; d++) {
            a[d] = v[3 * j + d] - v[3 * i + d];
            b[d] = v[3 * l + d] - v[3 * i + d];
        }
        double length_a = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        double length_b = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
        double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2], lengths = length_a * length_b;
        double cross[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                           a[0] * b[1] - a[1] * b[0]};
        double sine = sqrt(cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]);
        /* tan(angle / 2) = |a x b| / (|a||b| + a.b) = (|a||b| - a.b) / |a x b|, each
         * where it does not cancel: acos of the cosine lost up to a third of
         * the digits at thin corners. A corner with an edge of no length
         * takes 1, as an angle of 90 degrees (its weight then pulls the two
         * ends together). */
        double half_tangent = lengths < 1e-300 ? 1.0
                              : dot >= 0.0     ? sine / (lengths + dot)
                              : sine > 0.0     ? (lengths - dot) / sine
                                               : tan(0.5 * acos(-1.0)); /* as acos gave it */
        rows[to_next + k] = rows[to_last + k] = i;
        cols[to_next + k] = j;
        cols[to_last + k] = l;
        weights[to_next + k] = half_tangent / fmax(length_a, 1e-300);
        weights[to_last + k] = half_tangent / fmax(length_b, 1e-300);
    }
}

sm_status sm_mean_value_weights(int32_t *rows, int32_t *cols, double *weights,
                                const double *vertices, size_t vertex_count,
                                const int32_t *faces, size_t face_count)
{
    if (vertex_count > INT32_MAX || face_count > INT32_MAX / 6)
        return SM_ERR_BAD_COUNT;
    sm_status status = sm_check_face_indices(faces, face_count, vertex_count, NULL);
    if (status == SM_OK)
        status = sm_check_finite(vertices, 3 * vertex_count, NULL);
    if (status != SM_OK)
        return status;
    for (int corner = 0; corner < 3; corner++)
        corner_weights(vertices, faces, face_count, corner, rows, cols, weights);
    return SM_OK;
}

sm_status sm_place_by_weights(double *uv, size_t vertex_count, const unsigned char *placed,
                              const int32_t *rows, const int32_t *cols, const double *weights,
                              size_t entry_count, int symmetric)
{
    if (vertex_count == 0 || vertex_count > INT32_MAX || entry_count > INT32_MAX / 2)
        return SM_ERR_BAD_COUNT;
    for (size_t e = 0; e < entry_count; e++)
        if (rows[e] < 0 || (size_t)rows[e] >= vertex_count || cols[e] < 0 ||
            (size_t)cols[e] >= vertex_count)
            return SM_ERR_INDEX_OUT_OF_RANGE;
    sm_status status = sm_check_finite(weights, entry_count, NULL);
    if (status == SM_OK)
        status = sm_check_finite(uv, 2 * vertex_count, NULL);
    if (status != SM_OK)
        return status;
    /* the placed vertices numbered apart, in the mesh's order */
    int32_t *local = malloc(vertex_count * sizeof *local);
    if (!local)
        return SM_ERR_NO_MEMORY;
    size_t count = 0;
    for (size_t v = 0; v < vertex_count; v++)
        local[v] = placed[v] ? (int32_t)count++ : -1;
    if (count == 0) {
        free(local);
        return SM_OK;
    }
    /* Between placed vertices: a pair to check they reach a held one, an
     * entry off the diagonal (upper only when symmetric); to a held vertex:
     * its weight times its position on the right-hand side. Every sum runs
     * in the entries' order. */
    size_t among = 0;
    for (size_t e = 0; e < entry_count; e++)
        among += local[rows[e]] >= 0 && local[cols[e]] >= 0;
    int32_t *pairs = malloc((2 * among + 1) * sizeof *pairs);
    int32_t *t_rows = malloc((among + count) * sizeof *t_rows);
    int32_t *t_cols = malloc((among + count) * sizeof *t_cols);
    double *t_values = malloc((among + count) * sizeof *t_values);
    double *total = calloc(count, sizeof *total), *rhs = calloc(2 * count, sizeof *rhs);
    double *solution = malloc(2 * count * sizeof *solution);
    int32_t *piece = malloc(count * sizeof *piece);
    unsigned char *anchored = calloc(count, 1);
    if (!pairs || !t_rows || !t_cols || !t_values || !total || !rhs || !solution || !piece ||
        !anchored) {
        status = SM_ERR_NO_MEMORY;
        goto done;
    }
    size_t pair_count = 0, entries = 0;
    for (size_t e = 0; e < entry_count; e++) {
        int32_t r = local[rows[e]], c = local[cols[e]];
        if (r < 0)
            continue;
        total[r] += weights[e];
        if (c < 0)
            continue;
        pairs[2 * pair_count] = r;
        pairs[2 * pair_count++ + 1] = c;
        if (!symmetric || r <= c) {
            t_rows[entries] = r;
            t_cols[entries] = c;
            t_values[entries++] = -weights[e];
        }
    }
    size_t piece_count = 0;
    if ((status = sm_connected_components(piece, &piece_count, count, pairs, pair_count)) != SM_OK)
        goto done;
    for (size_t e = 0; e < entry_count; e++) {
        int32_t r = local[rows[e]], c = local[cols[e]];
        if (r < 0 || c >= 0)
            continue;
        anchored[piece[r]] = 1;
        for (int axis = 0; axis < 2; axis++)
            rhs[2 * r + axis] += weights[e] * uv[2 * cols[e] + axis];
    }
    for (size_t i = 0; i < count; i++) {
        if (!anchored[piece[i]]) {
            status = SM_ERR_UNANCHORED;
            goto done;
        }
        t_rows[entries] = t_cols[entries] = (int32_t)i;
        t_values[entries++] = total[i];
    }
    sm_triplets matrix = {count, count, entries, t_rows, t_cols, t_values};
    if (symmetric) {
        sm_cholesky *factor = NULL;
        if ((status = sm_cholesky_factor_spd(&factor, &matrix, 0)) == SM_OK)
            status = sm_cholesky_solve(factor, solution, rhs, 2);
        sm_cholesky_free(factor);
    } else {
        sm_lu *factor = NULL;
        if ((status = sm_lu_factor(&factor, &matrix)) == SM_OK)
            status = sm_lu_solve(factor, solution, rhs, 2);
        sm_lu_free(factor);
    }
    if (status != SM_OK)
        goto done;
    for (size_t v = 0; v < vertex_count; v++) {
        if (local[v] < 0)
            continue;
        uv[2 * v] = solution[2 * local[v]];
        uv[2 * v + 1] = solution[2 * local[v] + 1];
    }
done:
    free(local);
    free(pairs);
    free(t_rows);
    free(t_cols);
    free(t_values);
    free(total);
    free(rhs);
    free(solution);
    free(piece);
    free(anchored);
    return status;
}
