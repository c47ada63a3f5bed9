/* A mesh's vertices and the edges between them, built once, for growing
 * parts of the mesh ring by ring at a cost that follows the part, not the
 * mesh: the unfolding asks it, for each piece (some 80 times a compatible
 * mesh), which parts of the mesh outside the piece the piece encloses. */
#include <stdlib.h>
#include <string.h>

#include "seqmorph.h"

struct sm_vertex_graph {
    size_t vertex_count;
    int32_t *start;      /* vertex v's neighbours: neighbour[start[v] .. start[v + 1]) */
    int32_t *neighbour;
};

sm_status sm_vertex_graph_build(sm_vertex_graph **out, size_t vertex_count, const int32_t *edges,
                                size_t edge_count)
{
    *out = NULL;
    if (vertex_count == 0 || vertex_count > INT32_MAX || edge_count > INT32_MAX / 2)
        return SM_ERR_BAD_COUNT;
    if (sm_check_indices(edges, 2 * edge_count, vertex_count, NULL) != SM_OK)
        return SM_ERR_INDEX_OUT_OF_RANGE;
    sm_vertex_graph *g = malloc(sizeof *g);
    int32_t *start = calloc(vertex_count + 1, sizeof *start);
    int32_t *neighbour = malloc((2 * edge_count + 1) * sizeof *neighbour);
    if (!g || !start || !neighbour) {
        free(g);
        free(start);
        free(neighbour);
        return SM_ERR_NO_MEMORY;
    }
    for (size_t e = 0; e < 2 * edge_count; e++)
        start[edges[e] + 1]++;
    for (size_t v = 0; v < vertex_count; v++)
        start[v + 1] += start[v];
    for (size_t e = 0; e < 2 * edge_count; e++)
        neighbour[start[edges[e]]++] = edges[e ^ 1];
    memmove(start + 1, start, vertex_count * sizeof *start);
    start[0] = 0;
    g->vertex_count = vertex_count;
    g->start = start;
    g->neighbour = neighbour;
    *out = g;
    return SM_OK;
}

void sm_vertex_graph_free(sm_vertex_graph *graph)
{
    if (!graph)
        return;
    free(graph->start);
    free(graph->neighbour);
    free(graph);
}

size_t sm_vertex_graph_vertex_count(const sm_vertex_graph *graph) { return graph->vertex_count; }

const int32_t *sm_vertex_graph_neighbours(const sm_vertex_graph *graph, size_t vertex,
                                          size_t *count)
{
    *count = (size_t)(graph->start[vertex + 1] - graph->start[vertex]);
    return graph->neighbour + graph->start[vertex];
}

/* The part grown so far: its vertices in the order they joined, each
 * vertex's place among them (valid where in_part), and its pieces: each
 * place's piece, and per piece its size, lowest vertex id and whether it
 * is still growing. */
typedef struct {
    int32_t *vertices, *local, *piece, *size, *lowest, *pairs;
    unsigned char *in_part, *growing;
    size_t count, piece_count;
} grown;

/* Adds the neighbours of vertices[from .. to) that are neither inside nor
 * in the part yet; returns the new count. */
static size_t next_ring(const sm_vertex_graph *g, const unsigned char *inside, grown *p,
                        size_t from, size_t to)
{
    size_t count = p->count;
    for (size_t i = from; i < to; i++) {
        int32_t v = p->vertices[i];
        for (int32_t k = g->start[v]; k < g->start[v + 1]; k++) {
            int32_t u = g->neighbour[k];
            if (inside[u] || p->in_part[u])
                continue;
            p->in_part[u] = 1;
            p->local[u] = (int32_t)count;
            p->vertices[count++] = u;
        }
    }
    return count;
}

/* The part's connected pieces along the edges among its vertices. */
static sm_status pieces(const sm_vertex_graph *g, grown *p)
{
    size_t pair_count = 0;
    for (size_t i = 0; i < p->count; i++) {
        int32_t v = p->vertices[i];
        for (int32_t k = g->start[v]; k < g->start[v + 1]; k++) {
            int32_t u = g->neighbour[k];
            if (p->in_part[u]) {
                p->pairs[2 * pair_count] = (int32_t)i;
                p->pairs[2 * pair_count++ + 1] = p->local[u];
            }
        }
    }
    sm_status status = sm_connected_components(p->piece, &p->piece_count, p->count, p->pairs,
                                               pair_count);
    if (status != SM_OK)
        return status;
    for (size_t c = 0; c < p->piece_count; c++) {
        p->size[c] = 0;
        p->lowest[c] = INT32_MAX;
        p->growing[c] = 0;
    }
    for (size_t i = 0; i < p->count; i++) {
        int32_t c = p->piece[i];
        p->size[c]++;
        if (p->vertices[i] < p->lowest[c])
            p->lowest[c] = p->vertices[i];
    }
    return SM_OK;
}

sm_status sm_enclosed_parts(const sm_vertex_graph *graph, const unsigned char *inside,
                            const unsigned char *held, double limit, unsigned char *enclosed)
{
    size_t n = graph->vertex_count;
    memset(enclosed, 0, n);
    grown p = {0};
    p.vertices = malloc(n * sizeof *p.vertices);
    p.local = malloc(n * sizeof *p.local);
    p.piece = malloc(n * sizeof *p.piece);
    p.size = malloc(n * sizeof *p.size);
    p.lowest = malloc(n * sizeof *p.lowest);
    /* each edge both ways, at most */
    p.pairs = malloc(((size_t)graph->start[n] + 1) * 2 * sizeof *p.pairs);
    p.in_part = calloc(n, 1);
    p.growing = malloc(n);
    sm_status status = SM_OK;
    if (!p.vertices || !p.local || !p.piece || !p.size || !p.lowest || !p.pairs || !p.in_part ||
        !p.growing) {
        status = SM_ERR_NO_MEMORY;
        goto done;
    }
    /* the first ring: the outside vertices next to the inside */
    for (size_t v = 0; v < n; v++) {
        if (!inside[v])
            continue;
        for (int32_t k = graph->start[v]; k < graph->start[v + 1]; k++) {
            int32_t u = graph->neighbour[k];
            if (inside[u] || p.in_part[u])
                continue;
            p.in_part[u] = 1;
            p.local[u] = (int32_t)p.count;
            p.vertices[p.count++] = u;
        }
    }
    if (p.count == 0)
        goto done; /* nothing outside borders the inside */
    /* Grown a few rings before the pieces are first looked at, twice as
     * many each time after, until no piece that is still growing is
     * smaller than `limit`. */
    size_t ring_start = 0, rings = 4;
    for (;;) {
        for (size_t r = 0; r < rings && ring_start < p.count; r++) {
            size_t end = p.count;
            p.count = next_ring(graph, inside, &p, ring_start, end);
            ring_start = end;
        }
        if ((status = pieces(graph, &p)) != SM_OK)
            goto done;
        int small_and_growing = 0;
        for (size_t i = ring_start; i < p.count; i++) {
            int32_t c = p.piece[i];
            p.growing[c] = 1;
            small_and_growing |= p.size[c] < limit;
        }
        if (!small_and_growing)
            break;
        rings *= 2;
    }
    /* the largest piece (of equals, the one with the lowest vertex) is the
     * rest of the body */
    size_t largest = 0;
    for (size_t c = 1; c < p.piece_count; c++)
        if (p.size[c] > p.size[largest] ||
            (p.size[c] == p.size[largest] && p.lowest[c] < p.lowest[largest]))
            largest = c;
    /* a piece holding a held vertex is not enclosed: marked as growing */
    for (size_t i = 0; i < p.count; i++)
        if (held[p.vertices[i]])
            p.growing[p.piece[i]] = 1;
    for (size_t i = 0; i < p.count; i++) {
        size_t c = (size_t)p.piece[i];
        if (c != largest && !p.growing[c] && p.size[c] < limit)
            enclosed[p.vertices[i]] = 1;
    }
done:
    free(p.vertices);
    free(p.local);
    free(p.piece);
    free(p.pairs);
    free(p.size);
    free(p.lowest);
    free(p.in_part);
    free(p.growing);
    return status;
}

sm_status sm_vertex_graph_grow(const sm_vertex_graph *graph, const int32_t *local_of,
                               const int32_t *ids, size_t count, size_t rings,
                               unsigned char *reached)
{
    if (count > INT32_MAX)
        return SM_ERR_BAD_COUNT;
    for (size_t i = 0; i < count; i++)
        if (ids[i] < 0 || (size_t)ids[i] >= graph->vertex_count)
            return SM_ERR_INDEX_OUT_OF_RANGE;
    /* ring by ring from the vertices reached last: the cost follows the
     * rings grown, not the part (numpy's pass over all the part's edges
     * for each ring took 190 ms of the unfolding at 135k vertices) */
    int32_t *room = malloc((2 * count + 1) * sizeof *room), *frontier = room, *next = room + count;
    if (!room)
        return SM_ERR_NO_MEMORY;
    size_t size = 0;
    for (size_t i = 0; i < count; i++)
        if (reached[i])
            frontier[size++] = (int32_t)i;
    sm_status status = SM_OK;
    for (size_t ring = 0; ring < rings && size > 0; ring++) {
        size_t next_size = 0;
        for (size_t f = 0; f < size; f++) {
            int32_t v = ids[frontier[f]];
            for (int32_t e = graph->start[v]; e < graph->start[v + 1]; e++) {
                int32_t local = local_of[graph->neighbour[e]];
                if (local < 0)
                    continue; /* not in the part */
                if ((size_t)local >= count) {
                    status = SM_ERR_INDEX_OUT_OF_RANGE;
                    goto done;
                }
                if (!reached[local]) {
                    reached[local] = 1;
                    next[next_size++] = local;
                }
            }
        }
        int32_t *kept = frontier;
        frontier = next;
        next = kept;
        size = next_size;
    }
done:
    free(room);
    return status;
}
