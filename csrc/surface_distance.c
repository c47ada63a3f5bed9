/* Shortest paths along a mesh's edges from a set of seeds, up to a limit:
 * how far each vertex is from a curve on the surface for someone walking
 * on it (seqmorph.geometry.surface_distance; the limb roots' creases). In
 * numpy it was a label-correcting loop of some ten array calls a round,
 * a round per edge of the band walked; here Dijkstra's algorithm over the
 * same band, on the edges' vertex graph (vertex_graph.c), with a binary
 * heap.
 *
 * The distances are those of the loop to the bit: a vertex's is the least,
 * over the paths to it, of its seed's start plus each edge's length added
 * in path order, every sum and length rounded as numpy's were (a length is
 * the square root of dx^2 + dy^2 + dz^2 summed in that order). Rounded
 * addition of a length >= 0 is monotonic and never decreases a sum, which
 * is all the correctness of either algorithm asks, so both reach the one
 * least solution. */
#include <math.h>
#include <stdlib.h>

#include "seqmorph.h"

typedef struct {
    double distance;
    int32_t vertex;
} heap_entry;

static void heap_push(heap_entry *heap, size_t *count, double distance, int32_t vertex)
{
    size_t k = (*count)++;
    while (k > 0) {
        size_t parent = (k - 1) / 2;
        if (heap[parent].distance <= distance)
            break;
        heap[k] = heap[parent];
        k = parent;
    }
    heap[k].distance = distance;
    heap[k].vertex = vertex;
}

static heap_entry heap_pop(heap_entry *heap, size_t *count)
{
    heap_entry top = heap[0], last = heap[--*count];
    size_t k = 0;
    for (;;) {
        size_t child = 2 * k + 1;
        if (child >= *count)
            break;
        if (child + 1 < *count && heap[child + 1].distance < heap[child].distance)
            child++;
        if (last.distance <= heap[child].distance)
            break;
        heap[k] = heap[child];
        k = child;
    }
    if (*count)
        heap[k] = last;
    return top;
}

sm_status sm_edge_path_distances(double *distance, const double *vertices, size_t vertex_count,
                                 const int32_t *edges, size_t edge_count, const int32_t *seeds,
                                 const double *start, size_t seed_count, double limit)
{
    if (edge_count > (INT32_MAX - 1) / 2 || seed_count > INT32_MAX)
        return SM_ERR_BAD_COUNT;
    sm_status status = sm_check_indices(seeds, seed_count, vertex_count, NULL);
    if (status == SM_OK)
        status = sm_check_finite(vertices, 3 * vertex_count, NULL);
    sm_vertex_graph *graph = NULL;
    if (status != SM_OK || (status = sm_vertex_graph_build(&graph, vertex_count, edges,
                                                           edge_count)) != SM_OK)
        return status;
    /* a vertex enters the heap once per improvement: at most once per seed
     * and once per edge direction */
    heap_entry *heap = malloc((2 * edge_count + seed_count + 1) * sizeof *heap);
    if (!heap) {
        sm_vertex_graph_free(graph);
        return SM_ERR_NO_MEMORY;
    }
    size_t count = 0;
    for (size_t v = 0; v < vertex_count; v++)
        distance[v] = INFINITY;
    for (size_t s = 0; s < seed_count; s++)
        if (start[s] < limit && start[s] < distance[seeds[s]]) { /* NaN: no seed */
            distance[seeds[s]] = start[s];
            heap_push(heap, &count, start[s], seeds[s]);
        }
    while (count) {
        heap_entry top = heap_pop(heap, &count);
        if (top.distance > distance[top.vertex])
            continue; /* improved since it was pushed */
        size_t neighbour_count;
        const int32_t *neighbours =
            sm_vertex_graph_neighbours(graph, (size_t)top.vertex, &neighbour_count);
        const double *a = vertices + 3 * (size_t)top.vertex;
        for (size_t k = 0; k < neighbour_count; k++) {
            const double *b = vertices + 3 * (size_t)neighbours[k];
            const double dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
            const double reach = top.distance + sqrt(dx * dx + dy * dy + dz * dz);
            if (reach < distance[neighbours[k]] && reach < limit) {
                distance[neighbours[k]] = reach;
                heap_push(heap, &count, reach, neighbours[k]);
            }
        }
    }
    free(heap);
    sm_vertex_graph_free(graph);
    return SM_OK;
}
