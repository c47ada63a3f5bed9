/* Connected components of a graph given as an edge list (union-find with
 * path halving): the pieces a mesh falls into when cut along
 * cross-sections. */
#include <stdlib.h>

#include "seqmorph.h"

static int32_t find_root(int32_t *parent, int32_t i)
{
    while (parent[i] != i) {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    return i;
}

sm_status sm_connected_components(int32_t *labels, size_t *component_count, size_t vertex_count,
                                  const int32_t *edges, size_t edge_count)
{
    if (vertex_count == 0 || vertex_count > INT32_MAX)
        return SM_ERR_BAD_COUNT;
    if (sm_check_indices(edges, 2 * edge_count, vertex_count, NULL) != SM_OK)
        return SM_ERR_INDEX_OUT_OF_RANGE;
    int32_t *parent = malloc(vertex_count * sizeof *parent);
    if (!parent)
        return SM_ERR_NO_MEMORY;
    for (size_t i = 0; i < vertex_count; i++)
        parent[i] = (int32_t)i;
    for (size_t e = 0; e < edge_count; e++) {
        int32_t a = find_root(parent, edges[2 * e]), b = find_root(parent, edges[2 * e + 1]);
        if (a != b)  /* the smaller index becomes the root: labels do not depend on edge order */
            parent[a > b ? a : b] = a < b ? a : b;
    }
    /* Number the components by their lowest vertex, in vertex order. */
    size_t count = 0;
    for (size_t i = 0; i < vertex_count; i++) {
        int32_t root = find_root(parent, (int32_t)i);
        labels[i] = root == (int32_t)i ? (int32_t)count++ : labels[root];
    }
    free(parent);
    *component_count = count;
    return SM_OK;
}
