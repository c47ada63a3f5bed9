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
