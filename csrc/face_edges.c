/* A triangle mesh's undirected edges, each once, ordered by their lower
 * then their higher vertex, and each face's sides as edge numbers: the
 * sides counted and placed by their lower vertex, each vertex's few sorted
 * by the higher (numpy's np.unique of the sides' keys took 52 ms of 270k
 * triangles, asked three times an xparam). */
#include <stdlib.h>

#include "seqmorph.h"

/* a side: its higher vertex, then where it lies (3 * face + corner) */
typedef struct {
    int32_t high;
    int32_t at;
} side;

static int by_high_then_place(const void *a, const void *b)
{
    const side *x = a, *y = b;
    if (x->high != y->high)
        return x->high < y->high ? -1 : 1;
    return (x->at > y->at) - (x->at < y->at);
}

/* A vertex's sides in order; insertion sort for the few a vertex has, qsort
 * past that (a fan's centre). */
static void sort_sides(side *s, size_t count)
{
    if (count > 16) {
        qsort(s, count, sizeof *s, by_high_then_place);
        return;
    }
    for (size_t i = 1; i < count; i++) {
        side key = s[i];
        size_t j = i;
        for (; j > 0 && by_high_then_place(&s[j - 1], &key) > 0; j--)
            s[j] = s[j - 1];
        s[j] = key;
    }
}

sm_status sm_face_edges(int32_t *edges, size_t *edge_count, int32_t *sides,
                        const int32_t *faces, size_t face_count, size_t vertex_count)
{
    *edge_count = 0;
    if (vertex_count >= INT32_MAX || face_count > INT32_MAX / 3)
        return SM_ERR_BAD_COUNT;
    sm_status status = sm_check_face_indices(faces, face_count, vertex_count, NULL);
    if (status != SM_OK)
        return status;
    size_t total = 3 * face_count;
    int32_t *start = calloc(vertex_count + 2, sizeof *start);
    side *placed = malloc((total + 1) * sizeof *placed);
    if (!start || !placed) {
        free(start);
        free(placed);
        return SM_ERR_NO_MEMORY;
    }
    for (size_t e = 0; e < total; e++) {
        int32_t a = faces[e], b = faces[e - e % 3 + (e % 3 + 1) % 3];
        start[(a < b ? a : b) + 2]++;
    }
    for (size_t v = 0; v < vertex_count; v++)
        start[v + 2] += start[v + 1];
    /* start[v + 1] is now vertex v's next free slot; after placing, its end */
    for (size_t e = 0; e < total; e++) {
        int32_t a = faces[e], b = faces[e - e % 3 + (e % 3 + 1) % 3];
        int32_t low = a < b ? a : b;
        placed[start[low + 1]++] = (side){a < b ? b : a, (int32_t)e};
    }
    size_t count = 0;
    for (size_t v = 0; v < vertex_count; v++) {
        side *s = placed + start[v];
        size_t n = (size_t)(start[v + 1] - start[v]);
        sort_sides(s, n);
        for (size_t i = 0; i < n; i++) {
            if (i == 0 || s[i].high != s[i - 1].high) {
                edges[2 * count] = (int32_t)v;
                edges[2 * count + 1] = s[i].high;
                count++;
            }
            sides[s[i].at] = (int32_t)(count - 1);
        }
    }
    *edge_count = count;
    free(start);
    free(placed);
    return SM_OK;
}
