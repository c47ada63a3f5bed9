/* Each vertex's faces (or edges) as offsets into one list, ascending: a
 * counting sort, one pass over the corners to count and one to place them
 * (numpy's stable argsort of the corners took 29 ms of a 270k-triangle
 * mesh, and an xparam asks five times). */
#include <stdlib.h>

#include "seqmorph.h"

sm_status sm_faces_around(int32_t *start, int32_t *ids, const int32_t *faces, size_t face_count,
                          size_t width, size_t vertex_count)
{
    if (width == 0 || vertex_count >= INT32_MAX || face_count > INT32_MAX / width)
        return SM_ERR_BAD_COUNT;
    size_t corners = face_count * width;
    for (size_t v = 0; v <= vertex_count; v++)
        start[v] = 0;
    for (size_t e = 0; e < corners; e++) {
        if (faces[e] < 0 || (size_t)faces[e] >= vertex_count)
            return SM_ERR_INDEX_OUT_OF_RANGE;
        start[faces[e] + 1]++;
    }
    for (size_t v = 0; v < vertex_count; v++)
        start[v + 1] += start[v];
    int32_t *next = malloc((vertex_count + 1) * sizeof *next); /* each vertex's next slot */
    if (!next)
        return SM_ERR_NO_MEMORY;
    for (size_t v = 0; v < vertex_count; v++)
        next[v] = start[v];
    for (size_t e = 0; e < corners; e++)
        ids[next[faces[e]]++] = (int32_t)(e / width);
    free(next);
    return SM_OK;
}

sm_status sm_faces_of(int32_t *out, size_t *out_count, const int32_t *start, const int32_t *ids,
                      size_t id_count, size_t vertex_count, size_t face_count,
                      const int32_t *vertices, size_t count)
{
    *out_count = 0;
    if (face_count > INT32_MAX)
        return SM_ERR_BAD_COUNT;
    /* one bit per face: marked, then read back in order a word at a time
     * (numpy's gather, mask and flatnonzero took 0.3 ms a call of the
     * unfolding's at 135k vertices) */
    size_t words = face_count / 64 + 1;
    uint64_t *mark = calloc(words, sizeof *mark);
    if (!mark)
        return SM_ERR_NO_MEMORY;
    sm_status status = SM_OK;
    for (size_t k = 0; k < count; k++) {
        int32_t v = vertices[k];
        if (v < 0 || (size_t)v >= vertex_count) {
            status = SM_ERR_INDEX_OUT_OF_RANGE;
            goto done;
        }
        int32_t first = start[v], end = start[v + 1];
        if (first < 0 || end < first || (size_t)end > id_count) {
            status = SM_ERR_INDEX_OUT_OF_RANGE;
            goto done;
        }
        for (int32_t e = first; e < end; e++) {
            int32_t f = ids[e];
            if (f < 0 || (size_t)f >= face_count) {
                status = SM_ERR_INDEX_OUT_OF_RANGE;
                goto done;
            }
            mark[f / 64] |= (uint64_t)1 << (f % 64);
        }
    }
    size_t n = 0;
    for (size_t w = 0; w < words; w++)
        for (uint64_t bits = mark[w]; bits; bits &= bits - 1)
            out[n++] = (int32_t)(64 * w + (size_t)__builtin_ctzll(bits));
    *out_count = n;
done:
    free(mark);
    return status;
}
