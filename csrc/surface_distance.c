/* Shortest paths along a mesh's edges from a set of seeds, up to a limit:
 * how far each vertex is from a curve on the surface for someone walking
 * on it (seqmorph.geometry.surface_distance; the limb roots' creases). In
 * numpy it was a label-correcting loop of some ten array calls a round,
 * a round per edge of the band walked; here Dijkstra's algorithm over the
 * same band, with a binary heap.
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
#include <string.h>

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
    if (vertex_count > INT32_MAX || edge_count > (INT32_MAX - 1) / 2 ||
        seed_count > INT32_MAX)
        return SM_ERR_BAD_COUNT;
    for (size_t e = 0; e < 2 * edge_count; e++)
        if (edges[e] < 0 || (size_t)edges[e] >= vertex_count)
            return SM_ERR_INDEX_OUT_OF_RANGE;
    for (size_t s = 0; s < seed_count; s++)
        if (seeds[s] < 0 || (size_t)seeds[s] >= vertex_count)
            return SM_ERR_INDEX_OUT_OF_RANGE;
    sm_status status = sm_check_finite(vertices, 3 * vertex_count, NULL);
    if (status != SM_OK)
        return status;
    /* each vertex's edges both ways, with their lengths */
    int32_t *first = calloc(vertex_count + 1, sizeof *first);
    int32_t *head = malloc((2 * edge_count + 1) * sizeof *head);
    double *length = malloc((2 * edge_count + 1) * sizeof *length);
    /* a vertex enters the heap once per improvement: at most once per seed
     * and once per edge direction */
    heap_entry *heap = malloc((2 * edge_count + seed_count + 1) * sizeof *heap);
    if (!first || !head || !length || !heap) {
        free(first);
        free(head);
        free(length);
        free(heap);
        return SM_ERR_NO_MEMORY;
    }
    for (size_t e = 0; e < 2 * edge_count; e++)
        first[edges[e] + 1]++;
    for (size_t v = 0; v < vertex_count; v++)
        first[v + 1] += first[v];
    for (size_t e = 0; e < edge_count; e++) {
        const double *a = vertices + 3 * (size_t)edges[2 * e];
        const double *b = vertices + 3 * (size_t)edges[2 * e + 1];
        const double dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
        const double l = sqrt(dx * dx + dy * dy + dz * dz);
        for (int side = 0; side < 2; side++) {
            int32_t slot = first[edges[2 * e + side]]++;
            head[slot] = edges[2 * e + (side ^ 1)];
            length[slot] = l;
        }
    }
    memmove(first + 1, first, vertex_count * sizeof *first);
    first[0] = 0;

    size_t count = 0;
    for (size_t v = 0; v < vertex_count; v++)
        distance[v] = INFINITY;
    for (size_t s = 0; s < seed_count; s++)
        if (start[s] < limit && start[s] < distance[seeds[s]]) {  /* NaN: no seed */
            distance[seeds[s]] = start[s];
            heap_push(heap, &count, start[s], seeds[s]);
        }
    while (count) {
        heap_entry top = heap_pop(heap, &count);
        if (top.distance > distance[top.vertex])
            continue; /* improved since it was pushed */
        for (int32_t k = first[top.vertex]; k < first[top.vertex + 1]; k++) {
            const double reach = top.distance + length[k];
            if (reach < distance[head[k]] && reach < limit) {
                distance[head[k]] = reach;
                heap_push(heap, &count, reach, head[k]);
            }
        }
    }
    free(first);
    free(head);
    free(length);
    free(heap);
    return SM_OK;
}
