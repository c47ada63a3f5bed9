/* The cut of a triangle mesh by a plane, as chains of points on edges: the
 * cross-sections that locate joints and shape cages (seqmorph/geometry/
 * cross_section.py). Each crossed face holds one segment between its two
 * crossed edges; the segments are walked into chains, open ones first (from
 * the cut points where an odd number of segments meet: the rim of a hole),
 * then closed loops. An edge shared by three faces is walked through once
 * per pair of its faces. */
#include <stdlib.h>

#include "seqmorph.h"

static int compare_keys(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* Index of `key` in the sorted, distinct keys[0..count). */
static size_t find_key(const int64_t *keys, size_t count, int64_t key)
{
    size_t low = 0, high = count;
    while (high - low > 1) {
        size_t middle = low + (high - low) / 2;
        if (keys[middle] <= key)
            low = middle;
        else
            high = middle;
    }
    return low;
}

/* The cut points (nodes, one per crossed edge, numbered in the order of the
 * edge's (low, high) vertex pair) and segments (one per crossed face, in face
 * order, joining the nodes of its two crossed edges in corner order). */
typedef struct cut {
    int64_t *keys;        /* node_count edge keys low * vertex_count + high, sorted */
    size_t node_count;
    int32_t *segment_end; /* 2 per segment: its two nodes */
    size_t segment_count;
} cut;

static sm_status find_cut(cut *c, const double *distance, size_t vertex_count,
                          const int32_t *faces, size_t face_count)
{
    size_t crossed = 0;
    for (size_t f = 0; f < face_count; f++) {
        int positive = 0;
        for (int k = 0; k < 3; k++)
            positive += distance[faces[3 * f + k]] >= 0;
        crossed += positive == 1 || positive == 2;
    }
    c->segment_count = crossed;
    c->keys = malloc((2 * crossed + 1) * sizeof *c->keys);
    c->segment_end = malloc((2 * crossed + 1) * sizeof *c->segment_end);
    int64_t *ends = malloc((2 * crossed + 1) * sizeof *ends);
    if (!c->keys || !c->segment_end || !ends) {
        free(ends);
        return SM_ERR_NO_MEMORY;
    }
    size_t written = 0;
    for (size_t f = 0; f < face_count; f++) {
        const int32_t *corner = faces + 3 * f;
        for (int k = 0; k < 3; k++) {
            int32_t a = corner[k], b = corner[(k + 1) % 3];
            if ((distance[a] >= 0) == (distance[b] >= 0))
                continue;
            int32_t low = a < b ? a : b, high = a < b ? b : a;
            ends[written++] = (int64_t)low * (int64_t)vertex_count + high;
        }
    }
    for (size_t i = 0; i < written; i++)
        c->keys[i] = ends[i];
    qsort(c->keys, written, sizeof *c->keys, compare_keys);
    size_t distinct = 0;
    for (size_t i = 0; i < written; i++)
        if (distinct == 0 || c->keys[i] != c->keys[distinct - 1])
            c->keys[distinct++] = c->keys[i];
    c->node_count = distinct;
    for (size_t i = 0; i < written; i++)
        c->segment_end[i] = (int32_t)find_key(c->keys, distinct, ends[i]);
    free(ends);
    return SM_OK;
}

/* Segments meeting at each node, in segment order: incident[start[i] ..
 * start[i + 1]) for node i (start has node_count + 1 entries). */
static sm_status incidence(const cut *c, size_t **start_out, int32_t **incident_out)
{
    size_t *start = calloc(c->node_count + 1, sizeof *start);
    int32_t *incident = malloc((2 * c->segment_count + 1) * sizeof *incident);
    size_t *filled = malloc((c->node_count + 1) * sizeof *filled);
    if (!start || !incident || !filled) {
        free(start);
        free(incident);
        free(filled);
        return SM_ERR_NO_MEMORY;
    }
    for (size_t e = 0; e < 2 * c->segment_count; e++)
        start[c->segment_end[e] + 1]++;
    for (size_t i = 0; i < c->node_count; i++)
        start[i + 1] += start[i];
    for (size_t i = 0; i <= c->node_count; i++)
        filled[i] = start[i];
    for (size_t e = 0; e < 2 * c->segment_count; e++)
        incident[filled[c->segment_end[e]]++] = (int32_t)(e / 2);
    free(filled);
    *start_out = start;
    *incident_out = incident;
    return SM_OK;
}

/* The first segment at `node` not yet walked (-1: none left); next_unused
 * keeps where the search may start, as walked segments stay walked. */
static int32_t first_unused(size_t node, const size_t *start, const int32_t *incident,
                            const unsigned char *used, size_t *next_unused)
{
    while (next_unused[node] < start[node + 1] && used[incident[next_unused[node]]])
        next_unused[node]++;
    return next_unused[node] < start[node + 1] ? incident[next_unused[node]] : -1;
}

sm_status sm_plane_sections(int32_t *point_edges, double *point_t, int32_t *chain_ends,
                            int32_t *chain_closed, size_t *point_count, size_t *chain_count,
                            const double *distance, size_t vertex_count, const int32_t *faces,
                            size_t face_count)
{
    *point_count = 0;
    *chain_count = 0;
    if (vertex_count == 0 || vertex_count > INT32_MAX || face_count > INT32_MAX / 2)
        return SM_ERR_BAD_COUNT;
    sm_status status = sm_check_face_indices(faces, face_count, vertex_count, NULL);
    if (status != SM_OK)
        return status;
    status = sm_check_finite(distance, vertex_count, NULL);
    if (status != SM_OK)
        return status;

    cut c = {0};
    size_t *start = NULL, *next_unused = NULL;
    int32_t *incident = NULL;
    unsigned char *used = NULL;
    status = find_cut(&c, distance, vertex_count, faces, face_count);
    if (status == SM_OK)
        status = incidence(&c, &start, &incident);
    if (status == SM_OK) {
        next_unused = malloc((c.node_count + 1) * sizeof *next_unused);
        used = calloc(c.segment_count + 1, 1);
        if (!next_unused || !used)
            status = SM_ERR_NO_MEMORY;
    }
    if (status != SM_OK)
        goto done;
    for (size_t i = 0; i < c.node_count; i++)
        next_unused[i] = start[i];

    /* Chains start first from nodes of odd degree, then from the others; a
     * chain follows the first unused segment at each node until none is left
     * or it is back at its start. Each chain has one point more than it has
     * segments at most, so there are at most 2 points per crossed face and a
     * chain per crossed face: what the caller's buffers hold (2 * face_count
     * points, face_count chains). */
    size_t points = 0, chains = 0;
    for (int odd_pass = 1; odd_pass >= 0; odd_pass--) {
        for (size_t first = 0; first < c.node_count; first++) {
            if ((int)((start[first + 1] - start[first]) % 2) != odd_pass)
                continue;
            while (first_unused(first, start, incident, used, next_unused) >= 0) {
                size_t current = first, length = 0;
                int closed = 0;
                for (;;) {
                    point_edges[2 * points] = (int32_t)(c.keys[current] / (int64_t)vertex_count);
                    point_edges[2 * points + 1] = (int32_t)(c.keys[current] % (int64_t)vertex_count);
                    point_t[points] = distance[point_edges[2 * points]] /
                                      (distance[point_edges[2 * points]] -
                                       distance[point_edges[2 * points + 1]]);
                    points++;
                    length++;
                    int32_t step = first_unused(current, start, incident, used, next_unused);
                    if (step < 0)
                        break;
                    used[step] = 1;
                    int32_t a = c.segment_end[2 * step], b = c.segment_end[2 * step + 1];
                    current = (size_t)(a == (int32_t)current ? b : a);
                    if (current == first) {
                        closed = length > 2;
                        break;
                    }
                }
                chain_ends[chains] = (int32_t)points;
                chain_closed[chains] = closed;
                chains++;
            }
        }
    }
    *point_count = points;
    *chain_count = chains;
done:
    free(c.keys);
    free(c.segment_end);
    free(start);
    free(incident);
    free(next_unused);
    free(used);
    return status;
}
