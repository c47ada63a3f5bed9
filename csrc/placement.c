/* Placing vertices at the weighted mean of their neighbours, the others
 * held (Tutte, Floater): one sparse solve, CHOLMOD where the weights are
 * the same both ways along every edge (an SPD system), UMFPACK otherwise.
 * The unfolding's placings and its disks' mean value parameterizations,
 * some 250 a compatible mesh of a few hundred vertices each: their
 * numbering, check and assembly took a quarter of their time in numpy. */
#include <stdlib.h>

#include "seqmorph.h"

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
